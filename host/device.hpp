// A thin OpenCL layer (STYLE 8, 9): devices queried once, chosen by a filter, programs built
// from the embedded kernels/ sources with -D options, buffers that count their bytes, and
// OpenCL errors turned into sentences.
#pragma once

#define CL_TARGET_OPENCL_VERSION 120
#include <CL/cl.h>
#include <CL/cl_ext.h>

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdemcl {

// A device failure at run time (exit code 1).
struct DeviceError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws DeviceError "CALL failed: CL_NAME (what to try)" unless code is CL_SUCCESS.
void check_cl(cl_int code, const char* call);
const char* cl_error_name(cl_int code);

struct DeviceInfo {
  int index = 0; // position in list_devices()
  cl_platform_id platform = nullptr;
  cl_device_id id = nullptr;
  std::string name, platform_name, version;
  bool is_gpu = false;
  bool fp64 = false;
  std::size_t global_memory = 0, max_allocation = 0, max_work_group = 0;
  unsigned compute_units = 0;

  std::string describe() const; // "NAME (PLATFORM, GPU|CPU, N compute units, fp64)"
};

// Every OpenCL device of every platform. Throws DeviceError with an installation hint
// (pocl-opencl-icd) when there is none.
std::vector<DeviceInfo> list_devices();

// Chooses by "auto" (a GPU if any, else the first CPU), "cpu", "gpu", an index into
// list_devices() or a case-insensitive part of the name. An unknown choice is an InputError
// (exit 2) that lists the devices seen; `where` names the file and key it came from
// ("scene.toml: run.device").
DeviceInfo select_device(const std::string& choice, const std::string& where);

// The text of a kernel source file: from $FDEMCL_KERNEL_DIR when set (editing without
// rebuilding), else the copy embedded at build time. `#include "x.h"` lines are expanded.
std::string kernel_source(const std::string& file);
// The names of the kernel source files embedded at build time.
std::vector<std::string> embedded_kernel_files();

class Buffer {
public:
  Buffer() = default;
  // `counter` (the device's allocated bytes) is decremented when the buffer is released.
  Buffer(cl_context context, std::size_t bytes, const void* data = nullptr,
         std::size_t* counter = nullptr);
  Buffer(Buffer&& other) noexcept;
  Buffer& operator=(Buffer&& other) noexcept;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  ~Buffer();

  cl_mem get() const { return mem_; }
  std::size_t bytes() const { return bytes_; }

private:
  cl_mem mem_ = nullptr;
  std::size_t bytes_ = 0;
  std::size_t* counter_ = nullptr;
};

template <class T> class DeviceArray;

// The completion event of one enqueued command, released with it: another host thread can wait
// for that command alone while the queue runs on (OpenCL calls are thread-safe but for
// clSetKernelArg).
class Event {
public:
  Event() = default;
  Event(Event&& other) noexcept : event_(other.event_) { other.event_ = nullptr; }
  Event& operator=(Event&& other) noexcept;
  Event(const Event&) = delete;
  Event& operator=(const Event&) = delete;
  ~Event();

  cl_event* receive(); // where clEnqueue* writes the event (releasing one held before)
  void wait() const;   // returns at once for an empty Event

private:
  cl_event event_ = nullptr;
};

// A kernel whose arguments are set by the names they have in the .cl source (the programs are
// built with -cl-kernel-arg-info), so host and kernel cannot silently disagree on positions: an
// unknown name throws, naming the kernel and its arguments, and a launch with an argument never
// set throws before it reaches the device.
class Kernel {
public:
  Kernel() = default;
  Kernel(cl_program program, const std::string& name);
  Kernel(Kernel&& other) noexcept;
  Kernel& operator=(Kernel&& other) noexcept;
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;
  ~Kernel();

  // A __local argument's size in bytes.
  struct Local {
    std::size_t bytes;
  };
  template <class T> Kernel& set(const std::string& arg, const T& value) {
    set_one(index_of(arg), value);
    return *this;
  }
  // Sets arguments 0, 1, ... in order: for kernels with a handful of arguments set in one place
  // (tests, the benchmark's copy kernel).
  template <class... A> Kernel& args(const A&... a) {
    cl_uint i = 0;
    (set_one(i++, a), ...);
    return *this;
  }
  cl_kernel get() const { return kernel_; }
  const std::string& name() const { return name_; }
  // The name of an argument never set, or empty when all are.
  std::string unset_argument() const;

private:
  template <class T> void set_one(cl_uint i, const T& v) { set_arg(i, sizeof(T), &v); }
  void set_one(cl_uint i, const Buffer& b) {
    cl_mem m = b.get();
    set_arg(i, sizeof(cl_mem), &m);
  }
  template <class T> void set_one(cl_uint i, const DeviceArray<T>& a) { set_one(i, a.buffer()); }
  void set_one(cl_uint i, const Local& l) { set_arg(i, l.bytes, nullptr); }
  void set_arg(cl_uint index, std::size_t size, const void* value);
  cl_uint index_of(const std::string& arg) const;
  cl_kernel kernel_ = nullptr;
  std::string name_;
  std::vector<std::string> arg_names_; // by position, from clGetKernelArgInfo
  std::vector<bool> is_set_;
  bool complete_ = false; // every argument set at least once
};

// A context and an in-order profiling queue on one device.
class Device {
public:
  explicit Device(const DeviceInfo& info);
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  ~Device();

  const DeviceInfo& info() const { return info_; }
  cl_context context() const { return context_; }
  cl_command_queue queue() const { return queue_; }

  // Builds one program from the given kernels/ files with `options` (which must include
  // -cl-std=CL1.2, and -cl-kernel-arg-info for kernels that take their arguments by name). A
  // failed build throws DeviceError with the options and the build log. FDEMCL_BUILD_LOG=1
  // prints the log of a successful build to stderr too (a vendor compiler's warnings).
  cl_program build(const std::vector<std::string>& files, const std::string& options);

  Buffer buffer(std::size_t bytes, const void* data = nullptr);
  template <class T> Buffer buffer(const std::vector<T>& data) {
    return buffer(data.size() * sizeof(T), data.empty() ? nullptr : data.data());
  }
  // A blocking write returns once the data is on the device; a non-blocking one once it is
  // enqueued, and `data` must then stay as it is until the queue has run it.
  void write(const Buffer& b, const void* data, std::size_t bytes, std::size_t offset = 0,
             bool blocking = true);
  // A non-blocking read has filled `data` once the queue has run it (the next finish(), or
  // `done`, where given).
  void read(const Buffer& b, void* data, std::size_t bytes, std::size_t offset = 0,
            bool blocking = true, Event* done = nullptr);
  template <class T> void read(const Buffer& b, std::vector<T>& out) {
    read(b, out.data(), out.size() * sizeof(T));
  }
  void fill_zero(const Buffer& b);
  // Enqueues a copy of `bytes` from the start of `from` to offset `to_offset` of `to`.
  void copy(const Buffer& from, const Buffer& to, std::size_t bytes, std::size_t to_offset);

  // Enqueues `kernel` over n items, rounded up to the work-group size chosen for this device;
  // kernels check their bounds. With `event`, returns the launch's profiling event there (the
  // caller releases it).
  void launch(const Kernel& kernel, std::size_t n, cl_event* event = nullptr);
  std::size_t work_group_size() const { return local_size_; }
  void finish();
  void flush(); // hands the enqueued commands to the device without waiting for them

  std::size_t allocated_bytes() const { return allocated_; }

private:
  DeviceInfo info_;
  cl_context context_ = nullptr;
  cl_command_queue queue_ = nullptr;
  std::vector<cl_program> programs_;
  std::size_t local_size_ = 64;
  std::size_t allocated_ = 0;
};

// A typed device array (FluidX3D's Memory<T>): its element type, its count and a host mirror
// that read() fills, so no caller computes byte offsets or reinterprets raw bytes. T is a plain
// layout type shared with the kernels (int, REAL, ACC, std::array<REAL, 2> for REAL2, ...).
template <class T> class DeviceArray {
public:
  DeviceArray() = default;
  DeviceArray(Device& device, std::size_t count) // zero-filled
      : device_(&device), buffer_(device.buffer(count * sizeof(T))), count_(count) {
    device.fill_zero(buffer_);
  }
  DeviceArray(Device& device, const std::vector<T>& values)
      : device_(&device), buffer_(device.buffer(values)), count_(values.size()) {}

  std::size_t size() const { return count_; }
  const Buffer& buffer() const { return buffer_; }
  // Reads elements [first, first + n) into the host mirror (resized to n) and returns it.
  const std::vector<T>& read(std::size_t first, std::size_t n) {
    host_.resize(n);
    if (n) device_->read(buffer_, host_.data(), n * sizeof(T), first * sizeof(T));
    return host_;
  }
  const std::vector<T>& read() { return read(0, count_); }
  // Enqueues the read of every element into the host mirror without waiting: host() holds them
  // after the next finish(), so that several reads share one wait.
  void enqueue_read() {
    host_.resize(count_);
    if (count_) device_->read(buffer_, host_.data(), count_ * sizeof(T), 0, false);
  }
  // Enqueues the read of every element into `out` (resized) without waiting and flushes the
  // queue: `out` holds them once the returned event has completed.
  Event enqueue_read_into(std::vector<T>& out) const {
    Event done;
    out.resize(count_);
    if (count_) device_->read(buffer_, out.data(), count_ * sizeof(T), 0, false, &done);
    device_->flush();
    return done;
  }
  const std::vector<T>& host() const { return host_; }
  void write(const std::vector<T>& values, std::size_t first = 0) {
    if (!values.empty())
      device_->write(buffer_, values.data(), values.size() * sizeof(T), first * sizeof(T));
  }
  // Enqueues the write of `values` from element 0 without waiting for it: `values` must stay as
  // they are until the queue has run it (the next finish() or blocking read).
  void enqueue_write(const std::vector<T>& values) {
    if (!values.empty())
      device_->write(buffer_, values.data(), values.size() * sizeof(T), 0, false);
  }
  void fill_zero() { device_->fill_zero(buffer_); }
  // Enqueues a copy of this array's first n elements into `to` from element `at` on.
  void copy_to(const DeviceArray& to, std::size_t n, std::size_t at) const {
    device_->copy(buffer_, to.buffer_, n * sizeof(T), at * sizeof(T));
  }

private:
  Device* device_ = nullptr;
  Buffer buffer_;
  std::size_t count_ = 0;
  std::vector<T> host_;
};

} // namespace fdemcl
