// Checkpoints (DESIGN.md "Second-wave contracts", docs/outputs.md): the whole state of a run at
// a step, written atomically to DIR/checkpoints/checkpoint_NNNN.h5 (the newest two kept) and
// read back by `fdemcl run SCENE --resume DIR` or `--restart FILE`, so that the continued run
// ends bitwise where the uninterrupted one does. A checkpoint records what a continuation must
// share with the run that wrote it (RunIdentity); a continuation that differs is bad input that
// says what differs.
//
// Each phase of the solver saves and restores its own state through one symmetric function,
// `checkpoint(CheckpointIO&)`, that names every member once: the same code writes and reads, so
// the two cannot drift apart.
#pragma once

#include "../kernels/fdem_shared.h"
#include "device.hpp"
#include "hdf5_file.hpp"
#include "input_error.hpp"
#include "model.hpp"
#include "scene.hpp"

#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace fdemcl {

using SceneValues = std::vector<std::pair<std::string, std::string>>;

// What a continuation must share with the run that wrote the checkpoint for the bitwise promise.
struct RunIdentity {
  std::string version;   // program version and the git commit it was built from
  std::string kernels;   // digest of the kernel sources and build options of the run
  std::string precision; // "double", "float" or "float, energies in double"
  SceneValues settings;  // the scene's (identity_settings)
  std::string model;     // digest of the model's arrays (the mesh as meshed, masses, joints)
  double dt = 0;
  // Differences in these are reported as warnings, not refused: the run continues correctly,
  // but its round-off may differ from an uninterrupted run's.
  std::string device;
  int work_group = 0;
};

// The scene settings a continuation must share: all but where the outputs go, when checkpoints
// are written, and run.device and run.precision (compared on their own, as what the run uses).
SceneValues identity_settings(const Scene& scene);
// 16 hex digits of the 64-bit FNV-1a hash of `bytes`.
std::string digest(std::string_view bytes);
std::string model_digest(const Model& model);
// "0.1.0 (git COMMIT)", the commit `git describe --always --dirty` gave at build time.
std::string program_version();

struct CheckpointHeader {
  RunIdentity identity;
  std::string scene_file;  // as given (messages only)
  long step = 0;           // the next step the continuation takes
  double time = 0;         // the state's time, step x dt (s)
  int sequence = 0;        // NNNN of checkpoint_NNNN.h5
  int frames = 0;          // frames written up to the checkpoint
  double wall_seconds = 0; // wall time of the run up to the checkpoint, earlier segments included
};

namespace checkpoint_detail {

// How an element is stored: `count` scalars of type `Stored` (double or int32), exactly (a float
// widened to double narrows back to itself).
template <class T> struct Layout;
template <> struct Layout<double> {
  using Stored = double;
  static constexpr std::size_t count = 1;
  static void put(const double& v, Stored* o) { *o = v; }
  static void get(const Stored* i, double& v) { v = *i; }
};
template <> struct Layout<float> {
  using Stored = double;
  static constexpr std::size_t count = 1;
  static void put(const float& v, Stored* o) { *o = v; }
  static void get(const Stored* i, float& v) { v = static_cast<float>(*i); }
};
template <> struct Layout<std::int32_t> {
  using Stored = std::int32_t;
  static constexpr std::size_t count = 1;
  static void put(const std::int32_t& v, Stored* o) { *o = v; }
  static void get(const Stored* i, std::int32_t& v) { v = *i; }
};
// step counts and sizes: exact in a double below 2^53
template <> struct Layout<long> {
  using Stored = double;
  static constexpr std::size_t count = 1;
  static void put(const long& v, Stored* o) { *o = static_cast<double>(v); }
  static void get(const Stored* i, long& v) { v = static_cast<long>(*i); }
};
template <> struct Layout<unsigned long> {
  using Stored = double;
  static constexpr std::size_t count = 1;
  static void put(const unsigned long& v, Stored* o) { *o = static_cast<double>(v); }
  static void get(const Stored* i, unsigned long& v) { v = static_cast<unsigned long>(*i); }
};
template <> struct Layout<bool> {
  using Stored = std::int32_t;
  static constexpr std::size_t count = 1;
  static void put(const bool& v, Stored* o) { *o = v ? 1 : 0; }
  static void get(const Stored* i, bool& v) { v = *i != 0; }
};
template <> struct Layout<StatusBlock> {
  using Stored = std::int32_t;
  static constexpr std::size_t count = sizeof(StatusBlock) / sizeof(fdem_int);
  static_assert(sizeof(fdem_int) == sizeof(std::int32_t) && count * 4 == sizeof(StatusBlock));
  static void put(const StatusBlock& v, Stored* o) { std::memcpy(o, &v, sizeof v); }
  static void get(const Stored* i, StatusBlock& v) { std::memcpy(&v, i, sizeof v); }
};
template <class E, std::size_t N> struct Layout<std::array<E, N>> {
  using Stored = typename Layout<E>::Stored;
  static constexpr std::size_t count = N * Layout<E>::count;
  static void put(const std::array<E, N>& v, Stored* o) {
    for (std::size_t k = 0; k < N; ++k)
      Layout<E>::put(v[k], o + k * Layout<E>::count);
  }
  static void get(const Stored* i, std::array<E, N>& v) {
    for (std::size_t k = 0; k < N; ++k)
      Layout<E>::get(i + k * Layout<E>::count, v[k]);
  }
};

} // namespace checkpoint_detail

// Saves or loads named values: host scalars and vectors, and device arrays (read back on
// saving, written to the device on loading). Names are HDF5 paths; group() prefixes them. On
// loading, a missing or misshapen dataset is bad input naming the checkpoint and the dataset.
class CheckpointIO {
public:
  static CheckpointIO saving(h5::File& file) { return CheckpointIO(&file, nullptr, ""); }
  static CheckpointIO loading(const h5::File& file) { return CheckpointIO(nullptr, &file, ""); }

  bool loading() const { return in_ != nullptr; }
  CheckpointIO group(const std::string& name) const {
    return CheckpointIO(out_, in_, prefix_ + name + "/");
  }

  template <class T> void values(const std::string& name, std::vector<T>& v) {
    using L = checkpoint_detail::Layout<T>;
    using S = typename L::Stored;
    const std::string path = prefix_ + name;
    if (!in_) {
      std::vector<S> flat(v.size() * L::count);
      for (std::size_t i = 0; i < v.size(); ++i)
        L::put(v[i], &flat[i * L::count]);
      out_->write_table(path, flat, L::count);
      return;
    }
    std::vector<S> flat;
    try {
      flat = in_->read_table<S>(path, L::count);
    } catch (const std::runtime_error& e) {
      throw InputError(fmt_error(e.what()));
    }
    v.resize(flat.size() / L::count);
    for (std::size_t i = 0; i < v.size(); ++i)
      L::get(&flat[i * L::count], v[i]);
  }

  template <class T> void value(const std::string& name, T& v) {
    std::vector<T> one{v};
    values(name, one);
    if (one.size() != 1) fail(name, one.size(), 1);
    v = one[0];
  }

  template <class T> void array(const std::string& name, DeviceArray<T>& a) {
    std::vector<T> v;
    if (!in_) v = a.read();
    values(name, v);
    if (!in_) return;
    if (v.size() != a.size()) fail(name, v.size(), a.size());
    a.write(v);
  }

  // Bad input: dataset `name` does not fit the run (`what`).
  [[noreturn]] void mismatch(const std::string& name, const std::string& what) const;

private:
  CheckpointIO(h5::File* out, const h5::File* in, std::string prefix)
      : out_(out), in_(in), prefix_(std::move(prefix)) {}
  [[noreturn]] void fail(const std::string& name, std::size_t found, std::size_t expected) const;
  std::string fmt_error(const char* what) const;

  h5::File* out_ = nullptr;
  const h5::File* in_ = nullptr;
  std::string prefix_;
};

// DIR/checkpoints, DIR/checkpoints/checkpoint_NNNN.h5 and the checkpoints there, oldest first.
std::filesystem::path checkpoint_folder(const std::filesystem::path& out_dir);
std::filesystem::path checkpoint_file(const std::filesystem::path& out_dir, int sequence);
std::vector<std::pair<int, std::filesystem::path>>
list_checkpoints(const std::filesystem::path& out_dir);
// NNNN of a file named checkpoint_NNNN.h5, else -1.
int checkpoint_sequence(const std::filesystem::path& file);

// The header of a checkpoint file; bad input naming the file when it is missing, not HDF5, or
// not a checkpoint.
CheckpointHeader read_checkpoint_header(const std::filesystem::path& file);
// Bad input naming `file` and every difference that breaks the bitwise promise (version,
// kernels, precision, scene settings, mesh, dt). Returns warnings for the device and the
// work-group size.
std::vector<std::string> check_identity(const std::filesystem::path& file,
                                        const RunIdentity& checkpoint, const RunIdentity& now);
// The newest checkpoint of output folder `dir` (`--resume DIR`): of its working folder
// DIR.partial when the last run into it did not complete, else its own; bad input when none.
std::filesystem::path newest_checkpoint(const std::filesystem::path& dir);

// Opens a checkpoint for loading (read_checkpoint_header checked it).
h5::File open_checkpoint(const std::filesystem::path& file);

struct WrittenCheckpoint {
  std::filesystem::path file;
  std::uintmax_t bytes = 0;
};
// Writes DIR/checkpoints/checkpoint_NNNN.h5 (NNNN = header.sequence) atomically: the header,
// then `state` saves the rest. Then removes all other checkpoints there but the newest one
// before it, so the last two are kept.
WrittenCheckpoint write_checkpoint(const std::filesystem::path& out_dir,
                                   const CheckpointHeader& header,
                                   const std::function<void(CheckpointIO&)>& state);

// SIGINT and SIGTERM while a run steps: the first sets a flag the step loop reads at its next
// status read (then it writes a checkpoint and its outputs and stops, status "interrupted");
// a second one ends the process at once. The previous handlers come back with the destructor.
class InterruptGuard {
public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  // The signal received (SIGINT, SIGTERM), or 0.
  static int received();
  // Name of a signal: "SIGINT", "SIGTERM".
  static const char* name(int signal);
};

} // namespace fdemcl
