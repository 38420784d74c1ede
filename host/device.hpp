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

class Kernel {
public:
  Kernel() = default;
  Kernel(cl_program program, const std::string& name);
  Kernel(Kernel&& other) noexcept;
  Kernel& operator=(Kernel&& other) noexcept;
  Kernel(const Kernel&) = delete;
  Kernel& operator=(const Kernel&) = delete;
  ~Kernel();

  template <class T> Kernel& arg(cl_uint index, const T& value) {
    set_arg(index, sizeof(T), &value);
    return *this;
  }
  Kernel& arg(cl_uint index, const Buffer& buffer) {
    cl_mem m = buffer.get();
    set_arg(index, sizeof(cl_mem), &m);
    return *this;
  }
  Kernel& local(cl_uint index, std::size_t bytes) {
    set_arg(index, bytes, nullptr);
    return *this;
  }
  // Sets arguments 0, 1, ... in order; a Local{bytes} argument reserves local memory.
  struct Local {
    std::size_t bytes;
  };
  template <class... A> Kernel& args(const A&... a) {
    cl_uint i = 0;
    (set_one(i++, a), ...);
    return *this;
  }
  cl_kernel get() const { return kernel_; }
  const std::string& name() const { return name_; }

private:
  template <class T> void set_one(cl_uint i, const T& v) { arg(i, v); }
  void set_one(cl_uint i, const Buffer& b) { arg(i, b); }
  void set_one(cl_uint i, const Local& l) { local(i, l.bytes); }
  void set_arg(cl_uint index, std::size_t size, const void* value);
  cl_kernel kernel_ = nullptr;
  std::string name_;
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
  // -cl-std=CL1.2). A failed build throws DeviceError with the options and the build log.
  cl_program build(const std::vector<std::string>& files, const std::string& options);

  Buffer buffer(std::size_t bytes, const void* data = nullptr);
  template <class T> Buffer buffer(const std::vector<T>& data) {
    return buffer(data.size() * sizeof(T), data.empty() ? nullptr : data.data());
  }
  void write(const Buffer& b, const void* data, std::size_t bytes, std::size_t offset = 0);
  void read(const Buffer& b, void* data, std::size_t bytes, std::size_t offset = 0);
  template <class T> void read(const Buffer& b, std::vector<T>& out) {
    read(b, out.data(), out.size() * sizeof(T));
  }
  void fill_zero(const Buffer& b);

  // Enqueues `kernel` over n items, rounded up to the work-group size chosen for this device;
  // kernels check their bounds. Returns the event when `profile` is set (caller releases).
  void launch(const Kernel& kernel, std::size_t n, cl_event* event = nullptr);
  std::size_t work_group_size() const { return local_size_; }
  void finish();

  std::size_t allocated_bytes() const { return allocated_; }

private:
  DeviceInfo info_;
  cl_context context_ = nullptr;
  cl_command_queue queue_ = nullptr;
  std::vector<cl_program> programs_;
  std::size_t local_size_ = 64;
  std::size_t allocated_ = 0;
};

} // namespace fdemcl
