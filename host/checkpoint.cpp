#include "checkpoint.hpp"

#include "atomic_file.hpp"
#include "build_info.hpp"
#include "output_folder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <csignal>
#include <map>
#include <sstream>
#include <system_error>

namespace fdemcl {

namespace fs = std::filesystem;

namespace {

// The format of the file; a reader refuses others.
constexpr const char* format_name = "fdemcl checkpoint";
constexpr double format_version = 1;

// Keys that change no result: where outputs go and when checkpoints are written. run.device and
// run.precision are compared as what the run uses (RunIdentity::device, precision).
bool identity_key(const std::string& key) {
  for (const char* k : {"output.dir", "output.checkpoint_interval", "output.checkpoint_every_s",
                        "run.device", "run.precision"})
    if (key == k) return false;
  return true;
}

std::string settings_text(const SceneValues& settings) {
  std::string text;
  for (const auto& [key, value] : settings)
    text += key + " = " + value + "\n";
  return text;
}

SceneValues parse_settings(const std::string& text) {
  SceneValues out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) out.emplace_back(line.substr(0, eq), line.substr(eq + 3));
  }
  return out;
}

template <class T> void hash_bytes(std::string& bytes, const std::vector<T>& v) {
  bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  bytes.push_back('|');
}

// Scene settings that differ: "run.end_time (0.1 in the checkpoint, 0.05 now)".
std::vector<std::string> setting_differences(const SceneValues& then, const SceneValues& now) {
  const std::map<std::string, std::string> a(then.begin(), then.end()), b(now.begin(), now.end());
  std::vector<std::string> out;
  for (const auto& [key, value] : a) {
    const auto it = b.find(key);
    out.push_back(it == b.end() ? fmt::format("{} ({} in the checkpoint, not set now)", key, value)
                  : it->second != value
                      ? fmt::format("{} ({} in the checkpoint, {} now)", key, value, it->second)
                      : std::string());
    if (out.back().empty()) out.pop_back();
  }
  for (const auto& [key, value] : b)
    if (!a.contains(key))
      out.push_back(fmt::format("{} (not set in the checkpoint, {} now)", key, value));
  return out;
}

} // namespace

SceneValues identity_settings(const Scene& scene) {
  SceneValues out;
  for (const auto& s : scene.settings)
    if (identity_key(s.first)) out.push_back(s);
  return out;
}

std::string digest(std::string_view bytes) {
  std::uint64_t h = 1469598103934665603ull; // FNV-1a 64
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

std::string model_digest(const Model& m) {
  std::string bytes;
  hash_bytes(bytes, m.X);
  hash_bytes(bytes, m.mass);
  hash_bytes(bytes, m.fix);
  hash_bytes(bytes, m.initial_velocity);
  hash_bytes(bytes, m.triangles);
  hash_bytes(bytes, m.material);
  hash_bytes(bytes, m.sigma0);
  hash_bytes(bytes, m.gas_faces);
  std::vector<std::array<int, 5>> joints;
  for (const auto& j : m.joints)
    joints.push_back({j.nodes[0], j.nodes[1], j.nodes[2], j.nodes[3], j.model});
  hash_bytes(bytes, joints);
  return digest(bytes);
}

std::string program_version() {
  return fmt::format("0.1.0 (git {})", build_commit());
}

void CheckpointIO::fail(const std::string& name, std::size_t found, std::size_t expected) const {
  const h5::File& f = in_ ? *in_ : *out_;
  throw InputError(fmt::format("{}: /{}{} has {} entries, the run has {}: a checkpoint of "
                               "another model",
                               f.shown_as().string(), prefix_, name, found, expected));
}

void CheckpointIO::mismatch(const std::string& name, const std::string& what) const {
  const h5::File& f = in_ ? *in_ : *out_;
  throw InputError(fmt::format("{}: /{}{}: {}", f.shown_as().string(), prefix_, name, what));
}

std::string CheckpointIO::fmt_error(const char* what) const {
  return fmt::format("{} (a damaged checkpoint, or one of another fdemcl)", what);
}

fs::path checkpoint_folder(const fs::path& out_dir) {
  return out_dir / "checkpoints";
}

fs::path checkpoint_file(const fs::path& out_dir, int sequence) {
  return checkpoint_folder(out_dir) / fmt::format("checkpoint_{:04d}.h5", sequence);
}

int checkpoint_sequence(const fs::path& file) {
  const std::string name = file.filename().string();
  const std::string head = "checkpoint_", tail = ".h5";
  if (!name.starts_with(head) || !name.ends_with(tail) || name.size() <= head.size() + tail.size())
    return -1;
  const std::string digits = name.substr(head.size(), name.size() - head.size() - tail.size());
  if (digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    return -1;
  return std::stoi(digits);
}

std::vector<std::pair<int, fs::path>> list_checkpoints(const fs::path& out_dir) {
  std::vector<std::pair<int, fs::path>> out;
  std::error_code error;
  const fs::path folder = checkpoint_folder(out_dir);
  if (!fs::is_directory(folder, error)) return out;
  for (const auto& entry : fs::directory_iterator(folder))
    if (const int s = checkpoint_sequence(entry.path()); s >= 0 && entry.is_regular_file())
      out.emplace_back(s, entry.path());
  std::sort(out.begin(), out.end());
  return out;
}

CheckpointHeader read_checkpoint_header(const fs::path& file) {
  std::error_code error;
  if (!fs::is_regular_file(file, error))
    throw InputError(fmt::format("{}: no such checkpoint file", file.string()));
  try {
    const h5::File h5 = h5::File::open(file);
    const auto text = [&](const char* key) { return h5.read_string_attribute(key); };
    const auto number = [&](const char* key) { return h5.read_number_attribute(key); };
    std::string format;
    try {
      format = text("format");
    } catch (const std::runtime_error&) {
    }
    if (format != format_name)
      throw InputError(fmt::format("{}: not an fdemcl checkpoint (an HDF5 file without the "
                                   "attribute format = \"{}\")",
                                   file.string(), format_name));
    if (number("format_version") != format_version)
      throw InputError(fmt::format("{}: checkpoint format {}, this fdemcl reads format {}",
                                   file.string(), number("format_version"), format_version));
    CheckpointHeader h;
    RunIdentity& id = h.identity;
    id.version = text("version");
    id.kernels = text("kernels");
    id.precision = text("precision");
    id.settings = parse_settings(text("settings"));
    id.model = text("model");
    id.dt = number("dt");
    id.device = text("device");
    id.work_group = static_cast<int>(number("work_group"));
    h.scene_file = text("scene");
    h.step = static_cast<long>(number("step"));
    h.time = number("time");
    h.sequence = static_cast<int>(number("sequence"));
    h.frames = static_cast<int>(number("frames"));
    h.wall_seconds = number("wall_seconds");
    return h;
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) { // h5's errors name the file
    throw InputError(fmt::format("{} (a damaged checkpoint?)", e.what()));
  }
}

std::vector<std::string> check_identity(const fs::path& file, const RunIdentity& then,
                                        const RunIdentity& now) {
  std::vector<std::string> differs;
  if (then.version != now.version)
    differs.push_back(
        fmt::format("it was written by fdemcl {}, this is fdemcl {}", then.version, now.version));
  else if (then.kernels != now.kernels)
    differs.push_back("its kernels differ from this run's (other kernel sources: "
                      "FDEMCL_KERNEL_DIR, or other build options)");
  if (then.precision != now.precision)
    differs.push_back(
        fmt::format("its precision is {}, this run's is {}", then.precision, now.precision));
  const auto settings = setting_differences(then.settings, now.settings);
  if (!settings.empty()) {
    std::string list;
    for (std::size_t i = 0; i < settings.size() && i < 6; ++i)
      list += (i ? ", " : "") + settings[i];
    if (settings.size() > 6) list += fmt::format(" and {} more", settings.size() - 6);
    differs.push_back("it is of another scene: " + list);
  } else if (then.model != now.model) {
    differs.push_back("its mesh differs from this run's (the same scene settings: a changed "
                      "mesh file, or another gmsh)");
  } else if (then.dt != now.dt) {
    differs.push_back(fmt::format("its dt is {:.17g} s, this run's {:.17g} s", then.dt, now.dt));
  }
  if (!differs.empty()) {
    std::string text;
    for (const auto& d : differs)
      text += (text.empty() ? "" : "; ") + d;
    throw InputError(
        fmt::format("{}: cannot continue from this checkpoint: {}", file.string(), text));
  }
  std::vector<std::string> warnings;
  if (then.device != now.device)
    warnings.push_back(fmt::format("{}: written on {}, continued on {}: the results may differ "
                                   "from an uninterrupted run's in round-off",
                                   file.string(), then.device, now.device));
  if (then.work_group != now.work_group)
    warnings.push_back(fmt::format("{}: written with work groups of {}, continued with {} "
                                   "(FDEMCL_WORK_GROUP): the sums may differ in round-off",
                                   file.string(), then.work_group, now.work_group));
  return warnings;
}

fs::path newest_checkpoint(const fs::path& dir) {
  std::error_code error;
  const fs::path staged = staging_folder(dir);
  if (!fs::is_directory(dir, error) && !fs::is_directory(staged, error))
    throw InputError(fmt::format("--resume: \"{}\" is not an output folder", dir.string()));
  // a run that did not complete left its checkpoints in its working folder
  auto all = list_checkpoints(staged);
  if (all.empty()) all = list_checkpoints(dir);
  if (all.empty())
    throw InputError(fmt::format("--resume: \"{}\" has no checkpoint to continue from "
                                 "(checkpoints/checkpoint_NNNN.h5: set output.checkpoint_interval "
                                 "or output.checkpoint_every_s)",
                                 dir.string()));
  return all.back().second;
}

h5::File open_checkpoint(const fs::path& file) {
  try {
    return h5::File::open(file);
  } catch (const std::runtime_error& e) {
    throw InputError(e.what());
  }
}

WrittenCheckpoint write_checkpoint(const fs::path& out_dir, const CheckpointHeader& header,
                                   const std::function<void(CheckpointIO&)>& state) {
  WrittenCheckpoint written;
  written.file = checkpoint_file(out_dir, header.sequence);
  write_atomically(written.file, [&](const fs::path& tmp) {
    h5::File h5 = h5::File::create(tmp, written.file);
    const RunIdentity& id = header.identity;
    h5.write_attribute("format", format_name);
    h5.write_attribute("format_version", format_version);
    h5.write_attribute("version", id.version);
    h5.write_attribute("kernels", id.kernels);
    h5.write_attribute("precision", id.precision);
    h5.write_attribute("settings", settings_text(id.settings));
    h5.write_attribute("model", id.model);
    h5.write_attribute("dt", id.dt);
    h5.write_attribute("device", id.device);
    h5.write_attribute("work_group", double(id.work_group));
    h5.write_attribute("scene", header.scene_file);
    h5.write_attribute("step", double(header.step));
    h5.write_attribute("time", header.time);
    h5.write_attribute("sequence", double(header.sequence));
    h5.write_attribute("frames", double(header.frames));
    h5.write_attribute("wall_seconds", header.wall_seconds);
    CheckpointIO io = CheckpointIO::saving(h5);
    state(io);
    h5.close();
  });
  written.bytes = fs::file_size(written.file);
  // keep this one and the newest before it
  const auto all = list_checkpoints(out_dir);
  int previous = -1;
  for (const auto& [s, path] : all)
    if (s < header.sequence) previous = s;
  for (const auto& [s, path] : all)
    if (s != header.sequence && s != previous) fs::remove(path);
  return written;
}

namespace {

std::atomic<int> interrupt_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "used in a signal handler");
struct sigaction previous_int, previous_term;

extern "C" void on_interrupt(int signal) {
  if (interrupt_signal.exchange(signal) != 0) { // the second: stop now
    std::signal(signal, SIG_DFL);
    std::raise(signal);
  }
}

} // namespace

InterruptGuard::InterruptGuard() {
  interrupt_signal = 0;
  struct sigaction action {};
  action.sa_handler = on_interrupt;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

int InterruptGuard::received() {
  return interrupt_signal.load();
}

const char* InterruptGuard::name(int signal) {
  return signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal";
}

} // namespace fdemcl
