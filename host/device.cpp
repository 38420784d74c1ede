#include "device.hpp"

#include "scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace fdemcl {

const std::map<std::string, std::string>& embedded_kernel_sources(); // generated

const char* cl_error_name(cl_int code) {
  switch (code) {
  case CL_DEVICE_NOT_FOUND:
    return "CL_DEVICE_NOT_FOUND";
  case CL_DEVICE_NOT_AVAILABLE:
    return "CL_DEVICE_NOT_AVAILABLE";
  case CL_COMPILER_NOT_AVAILABLE:
    return "CL_COMPILER_NOT_AVAILABLE";
  case CL_MEM_OBJECT_ALLOCATION_FAILURE:
    return "CL_MEM_OBJECT_ALLOCATION_FAILURE";
  case CL_OUT_OF_RESOURCES:
    return "CL_OUT_OF_RESOURCES";
  case CL_OUT_OF_HOST_MEMORY:
    return "CL_OUT_OF_HOST_MEMORY";
  case CL_BUILD_PROGRAM_FAILURE:
    return "CL_BUILD_PROGRAM_FAILURE";
  case CL_INVALID_VALUE:
    return "CL_INVALID_VALUE";
  case CL_INVALID_DEVICE:
    return "CL_INVALID_DEVICE";
  case CL_INVALID_CONTEXT:
    return "CL_INVALID_CONTEXT";
  case CL_INVALID_COMMAND_QUEUE:
    return "CL_INVALID_COMMAND_QUEUE";
  case CL_INVALID_MEM_OBJECT:
    return "CL_INVALID_MEM_OBJECT";
  case CL_INVALID_BUILD_OPTIONS:
    return "CL_INVALID_BUILD_OPTIONS";
  case CL_INVALID_PROGRAM:
    return "CL_INVALID_PROGRAM";
  case CL_INVALID_PROGRAM_EXECUTABLE:
    return "CL_INVALID_PROGRAM_EXECUTABLE";
  case CL_INVALID_KERNEL_NAME:
    return "CL_INVALID_KERNEL_NAME";
  case CL_INVALID_KERNEL:
    return "CL_INVALID_KERNEL";
  case CL_INVALID_ARG_INDEX:
    return "CL_INVALID_ARG_INDEX";
  case CL_INVALID_ARG_VALUE:
    return "CL_INVALID_ARG_VALUE";
  case CL_INVALID_ARG_SIZE:
    return "CL_INVALID_ARG_SIZE";
  case CL_INVALID_KERNEL_ARGS:
    return "CL_INVALID_KERNEL_ARGS";
  case CL_INVALID_WORK_GROUP_SIZE:
    return "CL_INVALID_WORK_GROUP_SIZE";
  case CL_INVALID_GLOBAL_WORK_SIZE:
    return "CL_INVALID_GLOBAL_WORK_SIZE";
  case CL_INVALID_BUFFER_SIZE:
    return "CL_INVALID_BUFFER_SIZE";
  case CL_INVALID_EVENT:
    return "CL_INVALID_EVENT";
  case CL_PLATFORM_NOT_FOUND_KHR:
    return "CL_PLATFORM_NOT_FOUND_KHR";
  default:
    return "an unknown OpenCL error";
  }
}

namespace {

std::string hint_for(cl_int code) {
  switch (code) {
  case CL_MEM_OBJECT_ALLOCATION_FAILURE:
  case CL_OUT_OF_RESOURCES:
  case CL_INVALID_BUFFER_SIZE:
    return "the device ran out of memory: use a coarser mesh or a device with more memory";
  case CL_OUT_OF_HOST_MEMORY:
    return "the host ran out of memory";
  case CL_INVALID_WORK_GROUP_SIZE:
    return "set FDEMCL_WORK_GROUP to a smaller power of two";
  default:
    return "check the device driver (clinfo lists what OpenCL sees)";
  }
}

template <class T> T device_value(cl_device_id d, cl_device_info what) {
  T value{};
  check_cl(clGetDeviceInfo(d, what, sizeof(T), &value, nullptr), "clGetDeviceInfo");
  return value;
}

std::string device_string(cl_device_id d, cl_device_info what) {
  std::size_t n = 0;
  check_cl(clGetDeviceInfo(d, what, 0, nullptr, &n), "clGetDeviceInfo");
  std::string s(n, '\0');
  check_cl(clGetDeviceInfo(d, what, n, s.data(), nullptr), "clGetDeviceInfo");
  while (!s.empty() && (s.back() == '\0' || s.back() == ' '))
    s.pop_back();
  return s;
}

std::string platform_string(cl_platform_id p, cl_platform_info what) {
  std::size_t n = 0;
  check_cl(clGetPlatformInfo(p, what, 0, nullptr, &n), "clGetPlatformInfo");
  std::string s(n, '\0');
  check_cl(clGetPlatformInfo(p, what, n, s.data(), nullptr), "clGetPlatformInfo");
  while (!s.empty() && s.back() == '\0')
    s.pop_back();
  return s;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

const char* no_device_hint =
    "no OpenCL device found: install a driver, e.g. `apt-get install pocl-opencl-icd` for the "
    "CPU (then `clinfo` should list a device)";

} // namespace

void check_cl(cl_int code, const char* call) {
  if (code == CL_SUCCESS) return;
  throw DeviceError(
      fmt::format("{} failed: {} ({}; {})", call, cl_error_name(code), code, hint_for(code)));
}

std::string DeviceInfo::describe() const {
  return fmt::format("{} ({}, {}, {} compute units, {:.1f} GiB{})", name, platform_name,
                     is_gpu ? "GPU" : "CPU", compute_units,
                     static_cast<double>(global_memory) / (1 << 30), fp64 ? ", fp64" : "");
}

std::vector<DeviceInfo> list_devices() {
  cl_uint n_platforms = 0;
  cl_int code = clGetPlatformIDs(0, nullptr, &n_platforms);
  if (code == CL_PLATFORM_NOT_FOUND_KHR || n_platforms == 0) throw DeviceError(no_device_hint);
  check_cl(code, "clGetPlatformIDs");
  std::vector<cl_platform_id> platforms(n_platforms);
  check_cl(clGetPlatformIDs(n_platforms, platforms.data(), nullptr), "clGetPlatformIDs");
  std::vector<DeviceInfo> devices;
  for (cl_platform_id p : platforms) {
    cl_uint n = 0;
    if (clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, 0, nullptr, &n) != CL_SUCCESS || n == 0) continue;
    std::vector<cl_device_id> ids(n);
    check_cl(clGetDeviceIDs(p, CL_DEVICE_TYPE_ALL, n, ids.data(), nullptr), "clGetDeviceIDs");
    for (cl_device_id id : ids) {
      DeviceInfo d;
      d.index = static_cast<int>(devices.size());
      d.platform = p;
      d.id = id;
      d.name = device_string(id, CL_DEVICE_NAME);
      d.version = device_string(id, CL_DEVICE_VERSION);
      d.platform_name = platform_string(p, CL_PLATFORM_NAME);
      d.is_gpu = (device_value<cl_device_type>(id, CL_DEVICE_TYPE) & CL_DEVICE_TYPE_GPU) != 0;
      d.fp64 = device_string(id, CL_DEVICE_EXTENSIONS).find("cl_khr_fp64") != std::string::npos;
      d.global_memory = device_value<cl_ulong>(id, CL_DEVICE_GLOBAL_MEM_SIZE);
      d.max_allocation = device_value<cl_ulong>(id, CL_DEVICE_MAX_MEM_ALLOC_SIZE);
      d.max_work_group = device_value<std::size_t>(id, CL_DEVICE_MAX_WORK_GROUP_SIZE);
      d.compute_units = device_value<cl_uint>(id, CL_DEVICE_MAX_COMPUTE_UNITS);
      devices.push_back(d);
    }
  }
  if (devices.empty()) throw DeviceError(no_device_hint);
  return devices;
}

DeviceInfo select_device(const std::string& choice, const std::string& where) {
  const auto devices = list_devices();
  const std::string c = lower(choice);
  auto first = [&](auto pred) { return std::find_if(devices.begin(), devices.end(), pred); };
  auto found = devices.end();
  if (c == "auto") {
    found = first([](const DeviceInfo& d) { return d.is_gpu; });
    if (found == devices.end()) found = devices.begin();
  } else if (c == "gpu") {
    found = first([](const DeviceInfo& d) { return d.is_gpu; });
  } else if (c == "cpu") {
    found = first([](const DeviceInfo& d) { return !d.is_gpu; });
  } else if (!c.empty() && std::all_of(c.begin(), c.end(), ::isdigit)) {
    const auto i = std::stoul(c);
    if (i < devices.size()) found = devices.begin() + static_cast<long>(i);
  } else {
    found = first([&](const DeviceInfo& d) { return lower(d.name).find(c) != std::string::npos; });
  }
  if (found != devices.end()) return *found;
  std::string seen;
  for (const auto& d : devices)
    seen += fmt::format("\n  {}: {}", d.index, d.describe());
  throw InputError(fmt::format("{}: no OpenCL device matches \"{}\" (expected auto, cpu, gpu, an "
                               "index or part of a name); devices seen:{}",
                               where, choice, seen));
}

namespace {

std::string read_kernel_file(const std::string& file) {
  if (const char* dir = std::getenv("FDEMCL_KERNEL_DIR")) {
    std::ifstream in(std::string(dir) + "/" + file);
    if (!in)
      throw DeviceError(fmt::format("cannot read kernel {}/{} (FDEMCL_KERNEL_DIR)", dir, file));
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  const auto& sources = embedded_kernel_sources();
  const auto it = sources.find(file);
  if (it == sources.end()) throw DeviceError("kernel file " + file + " is not embedded");
  return it->second;
}

// Expands `#include "x.h"` lines, each header once (they all have include guards anyway).
std::string expand_includes(const std::string& file, std::set<std::string>& seen) {
  if (!seen.insert(file).second) return "";
  std::istringstream in(read_kernel_file(file));
  std::string out, line;
  while (std::getline(in, line)) {
    const auto q = line.find('"');
    if (line.rfind("#include \"", 0) == 0 && q != std::string::npos) {
      const auto q2 = line.find('"', q + 1);
      out += expand_includes(line.substr(q + 1, q2 - q - 1), seen);
    } else {
      out += line + "\n";
    }
  }
  return out;
}

} // namespace

std::string kernel_source(const std::string& file) {
  std::set<std::string> seen;
  return expand_includes(file, seen);
}

std::vector<std::string> embedded_kernel_files() {
  std::vector<std::string> files;
  for (const auto& [name, text] : embedded_kernel_sources())
    files.push_back(name);
  return files;
}

Buffer::Buffer(cl_context context, std::size_t bytes, const void* data, std::size_t* counter)
    : bytes_(bytes), counter_(counter) {
  cl_int code = CL_SUCCESS;
  const cl_mem_flags flags = CL_MEM_READ_WRITE | (data ? CL_MEM_COPY_HOST_PTR : 0);
  // zero-sized buffers are invalid in OpenCL; a one-byte buffer keeps kernel arguments valid
  mem_ = clCreateBuffer(context, flags, std::max<std::size_t>(bytes, 1),
                        bytes ? const_cast<void*>(data) : nullptr, &code);
  check_cl(code, "clCreateBuffer");
}
Buffer::Buffer(Buffer&& o) noexcept : mem_(o.mem_), bytes_(o.bytes_), counter_(o.counter_) {
  o.mem_ = nullptr;
  o.counter_ = nullptr;
}
Buffer& Buffer::operator=(Buffer&& o) noexcept {
  std::swap(mem_, o.mem_);
  std::swap(bytes_, o.bytes_);
  std::swap(counter_, o.counter_);
  return *this;
}
Buffer::~Buffer() {
  if (mem_) clReleaseMemObject(mem_);
  if (mem_ && counter_) *counter_ -= bytes_;
}

Kernel::Kernel(cl_program program, const std::string& name) : name_(name) {
  cl_int code = CL_SUCCESS;
  kernel_ = clCreateKernel(program, name.c_str(), &code);
  check_cl(code, ("clCreateKernel(" + name + ")").c_str());
  cl_uint n = 0;
  check_cl(clGetKernelInfo(kernel_, CL_KERNEL_NUM_ARGS, sizeof n, &n, nullptr),
           "clGetKernelInfo(CL_KERNEL_NUM_ARGS)");
  is_set_.assign(n, false);
  complete_ = n == 0;
  for (cl_uint i = 0; i < n; ++i) {
    std::size_t size = 0;
    // without -cl-kernel-arg-info (a program built elsewhere) the names stay unknown
    if (clGetKernelArgInfo(kernel_, i, CL_KERNEL_ARG_NAME, 0, nullptr, &size) != CL_SUCCESS) {
      arg_names_.clear();
      break;
    }
    std::string arg(size, '\0');
    clGetKernelArgInfo(kernel_, i, CL_KERNEL_ARG_NAME, size, arg.data(), nullptr);
    arg.resize(std::strlen(arg.c_str()));
    arg_names_.push_back(arg);
  }
}
Kernel::Kernel(Kernel&& o) noexcept
    : kernel_(o.kernel_), name_(std::move(o.name_)), arg_names_(std::move(o.arg_names_)),
      is_set_(std::move(o.is_set_)), complete_(o.complete_) {
  o.kernel_ = nullptr;
}
Kernel& Kernel::operator=(Kernel&& o) noexcept {
  std::swap(kernel_, o.kernel_);
  std::swap(name_, o.name_);
  std::swap(arg_names_, o.arg_names_);
  std::swap(is_set_, o.is_set_);
  std::swap(complete_, o.complete_);
  return *this;
}
Kernel::~Kernel() {
  if (kernel_) clReleaseKernel(kernel_);
}
void Kernel::set_arg(cl_uint index, std::size_t size, const void* value) {
  check_cl(clSetKernelArg(kernel_, index, size, value),
           fmt::format("clSetKernelArg({}, {})", name_, index).c_str());
  if (complete_) return;
  is_set_.at(index) = true;
  complete_ = std::all_of(is_set_.begin(), is_set_.end(), [](bool b) { return b; });
}
cl_uint Kernel::index_of(const std::string& arg) const {
  const auto it = std::find(arg_names_.begin(), arg_names_.end(), arg);
  if (it == arg_names_.end())
    throw DeviceError(
        fmt::format("kernel {} has no argument named {} (its arguments: {})", name_, arg,
                    arg_names_.empty() ? "unknown, built without "
                                         "-cl-kernel-arg-info"
                                       : fmt::format("{}", fmt::join(arg_names_, ", "))));
  return static_cast<cl_uint>(it - arg_names_.begin());
}
std::string Kernel::unset_argument() const {
  if (complete_) return {};
  for (std::size_t i = 0; i < is_set_.size(); ++i)
    if (!is_set_[i]) return i < arg_names_.size() ? arg_names_[i] : fmt::format("#{}", i);
  return {};
}

Device::Device(const DeviceInfo& info) : info_(info) {
  cl_int code = CL_SUCCESS;
  const cl_context_properties props[] = {CL_CONTEXT_PLATFORM,
                                         reinterpret_cast<cl_context_properties>(info.platform), 0};
  context_ = clCreateContext(props, 1, &info.id, nullptr, nullptr, &code);
  check_cl(code, "clCreateContext");
  queue_ = clCreateCommandQueue(context_, info.id, CL_QUEUE_PROFILING_ENABLE, &code);
  check_cl(code, "clCreateCommandQueue");
  // Work-group size: a multiple of the warp on GPUs; on CPUs 64 measured best (README
  // "Performance"; PoCL 3.1 runs these kernels as scalar code, it does not vectorise them
  // across items). FDEMCL_WORK_GROUP overrides (rounded down to a power of two, which the
  // kernels need).
  local_size_ = info.is_gpu ? 128 : 64;
  if (const char* env = std::getenv("FDEMCL_WORK_GROUP")) {
    const std::string_view text(env);
    const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), local_size_);
    if (error != std::errc() || end != text.data() + text.size() || local_size_ == 0)
      throw InputError(fmt::format("FDEMCL_WORK_GROUP: expected a work-group size (a whole number "
                                   "> 0, rounded down to a power of two), got \"{}\"",
                                   text));
  }
  // The other variables act later, when the kernels are built: checked here, before the run
  // touches its output folder.
  if (const char* dir = std::getenv("FDEMCL_KERNEL_DIR");
      dir && !std::filesystem::is_directory(dir))
    throw InputError(fmt::format("FDEMCL_KERNEL_DIR: expected a folder of kernel sources "
                                 "(kernels/), got \"{}\", which is no folder",
                                 dir));
  if (const char* env = std::getenv("FDEMCL_BUILD_LOG");
      env && std::string_view(env) != "0" && std::string_view(env) != "1")
    throw InputError(fmt::format("FDEMCL_BUILD_LOG: expected 1 (print the kernels' build logs) or "
                                 "0, got \"{}\"",
                                 env));
  local_size_ = std::min(local_size_, info.max_work_group);
  // the reductions halve the work-group: keep it a power of two
  std::size_t power = 1;
  while (2 * power <= local_size_)
    power *= 2;
  local_size_ = power;
}

Device::~Device() {
  for (cl_program p : programs_)
    clReleaseProgram(p);
  if (queue_) clReleaseCommandQueue(queue_);
  if (context_) clReleaseContext(context_);
}

cl_program Device::build(const std::vector<std::string>& files, const std::string& options) {
  std::string source;
  std::set<std::string> seen;
  for (const auto& f : files)
    source += expand_includes(f, seen);
  const std::string prelude = info_.fp64 ? "#pragma OPENCL EXTENSION cl_khr_fp64 : enable\n" : "";
  source = prelude + source;
  const char* text = source.c_str();
  cl_int code = CL_SUCCESS;
  cl_program program = clCreateProgramWithSource(context_, 1, &text, nullptr, &code);
  check_cl(code, "clCreateProgramWithSource");
  programs_.push_back(program);
  // What the kernels adapt to the kind of device: a CPU runs a work group on one core, where the
  // reductions walk their tree in one item (group_sums.h; the same bits as a GPU's tree)
  const std::string device_options = options + (info_.is_gpu ? "" : " -DSERIAL_GROUP_SUMS=1");
  code = clBuildProgram(program, 1, &info_.id, device_options.c_str(), nullptr, nullptr);
  const auto log = [&] {
    std::size_t n = 0;
    clGetProgramBuildInfo(program, info_.id, CL_PROGRAM_BUILD_LOG, 0, nullptr, &n);
    std::string build_log(n, '\0');
    clGetProgramBuildInfo(program, info_.id, CL_PROGRAM_BUILD_LOG, n, build_log.data(), nullptr);
    build_log.resize(std::strlen(build_log.c_str())); // without the terminating NUL
    return build_log;
  };
  if (code != CL_SUCCESS)
    throw DeviceError(fmt::format("building the kernels failed ({}) on {}\noptions: {}\nlog:\n{}",
                                  cl_error_name(code), info_.name, device_options, log()));
  if (const char* env = std::getenv("FDEMCL_BUILD_LOG"); env && std::string(env) == "1")
    fmt::print(stderr, "build log of {} on {}\noptions: {}\nlog:\n{}\n", fmt::join(files, ", "),
               info_.name, device_options, log());
  return program;
}

Buffer Device::buffer(std::size_t bytes, const void* data) {
  if (bytes > info_.max_allocation)
    throw DeviceError(fmt::format("a buffer of {} MiB exceeds the device's largest allocation "
                                  "({} MiB): use a coarser mesh or a larger device",
                                  bytes >> 20, info_.max_allocation >> 20));
  if (allocated_ + bytes > info_.global_memory)
    throw DeviceError(fmt::format("the model needs more than the device's {} MiB of memory",
                                  info_.global_memory >> 20));
  Buffer b(context_, bytes, data, &allocated_);
  allocated_ += bytes;
  return b;
}

void Device::write(const Buffer& b, const void* data, std::size_t bytes, std::size_t offset,
                   bool blocking) {
  check_cl(clEnqueueWriteBuffer(queue_, b.get(), blocking ? CL_TRUE : CL_FALSE, offset, bytes, data,
                                0, nullptr, nullptr),
           "clEnqueueWriteBuffer");
}

void Device::read(const Buffer& b, void* data, std::size_t bytes, std::size_t offset, bool blocking,
                  Event* done) {
  if (bytes == 0) return;
  check_cl(clEnqueueReadBuffer(queue_, b.get(), blocking ? CL_TRUE : CL_FALSE, offset, bytes, data,
                               0, nullptr, done ? done->receive() : nullptr),
           "clEnqueueReadBuffer");
}

Event& Event::operator=(Event&& other) noexcept {
  if (this != &other) {
    if (event_) clReleaseEvent(event_);
    event_ = other.event_;
    other.event_ = nullptr;
  }
  return *this;
}

Event::~Event() {
  if (event_) clReleaseEvent(event_);
}

cl_event* Event::receive() {
  if (event_) clReleaseEvent(event_);
  event_ = nullptr;
  return &event_;
}

void Event::wait() const {
  if (event_) check_cl(clWaitForEvents(1, &event_), "clWaitForEvents");
}

void Device::fill_zero(const Buffer& b) {
  const cl_uchar zero = 0;
  check_cl(clEnqueueFillBuffer(queue_, b.get(), &zero, 1, 0, std::max<std::size_t>(b.bytes(), 1), 0,
                               nullptr, nullptr),
           "clEnqueueFillBuffer");
}

void Device::launch(const Kernel& kernel, std::size_t n, cl_event* event) {
  if (n == 0) return;
  if (const std::string arg = kernel.unset_argument(); !arg.empty())
    throw DeviceError(fmt::format("kernel {} launched with its argument {} never set (a bug: "
                                  "please report it)",
                                  kernel.name(), arg));
  const std::size_t global = (n + local_size_ - 1) / local_size_ * local_size_;
  check_cl(clEnqueueNDRangeKernel(queue_, kernel.get(), 1, nullptr, &global, &local_size_, 0,
                                  nullptr, event),
           ("clEnqueueNDRangeKernel(" + kernel.name() + ")").c_str());
}

void Device::copy(const Buffer& from, const Buffer& to, std::size_t bytes, std::size_t to_offset) {
  if (bytes == 0) return;
  check_cl(
      clEnqueueCopyBuffer(queue_, from.get(), to.get(), 0, to_offset, bytes, 0, nullptr, nullptr),
      "clEnqueueCopyBuffer");
}

void Device::finish() {
  check_cl(clFinish(queue_), "clFinish");
}

void Device::flush() {
  check_cl(clFlush(queue_), "clFlush");
}

} // namespace fdemcl
