#include "output_folder.hpp"

#include "checkpoint.hpp"
#include "input_error.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace fdemcl {

namespace fs = std::filesystem;

namespace {

// What a run writes (DESIGN.md "Outputs"); frames/ holds the numbered frames of frames.pvd.
bool run_output(const fs::path& name) {
  static const char* files[] = {"histories.csv",    "histories.h5", "summary.json",
                                "fragments.csv",    "state.h5",     "frames.pvd",
                                "insitu_blocks.csv"};
  for (const char* f : files)
    if (name == f) return true;
  return false;
}

// The frame index of frames/triangles_NNNN.vtu or frames/joints_NNNN.vtu, else -1.
int frame_index(const std::string& name) {
  if (!name.ends_with(".vtu")) return -1;
  std::string digits;
  for (const char* head : {"triangles_", "joints_"})
    if (name.starts_with(head))
      digits = name.substr(std::strlen(head), name.size() - std::strlen(head) - 4);
  if (digits.empty() || digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    return -1;
  return std::stoi(digits);
}

// A temporary of write_atomically (.NAME.tmpPID) whose writer is gone: a killed run's.
bool stale_temporary(const std::string& name) {
  const auto tmp = name.rfind(".tmp");
  if (!name.starts_with(".") || tmp == std::string::npos || tmp + 4 == name.size()) return false;
  const std::string digits = name.substr(tmp + 4);
  if (digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
    return false;
  const pid_t pid = static_cast<pid_t>(std::stol(digits));
  return pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH;
}

void remove_stale_temporaries(const fs::path& folder) {
  if (!fs::is_directory(folder)) return;
  for (const auto& entry : fs::directory_iterator(folder))
    if (stale_temporary(entry.path().filename().string())) fs::remove(entry.path());
}

} // namespace

OutputFolder::OutputFolder(const fs::path& dir, const std::string& what,
                           std::optional<FolderContinuation> continuation) {
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw InputError(
        fmt::format("{}: expected an output folder, \"{}\" is a file", what, dir.string()));
  fs::create_directories(dir);
  const fs::path lock = dir / ".fdemcl.lock";
  lock_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_ < 0)
    throw InputError(fmt::format("{}: cannot write in the output folder \"{}\": {}", what,
                                 dir.string(), std::strerror(errno)));
  if (::flock(lock_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_);
    lock_ = -1;
    throw InputError(fmt::format("{}: the output folder \"{}\" is in use by another run: wait for "
                                 "it, or give this run another folder",
                                 what, dir.string()));
  }
  for (const fs::path& folder : {dir, dir / "frames", checkpoint_folder(dir)})
    remove_stale_temporaries(folder);
  for (const auto& entry : fs::directory_iterator(dir))
    if (run_output(entry.path().filename())) fs::remove(entry.path());
  const int keep_frames = continuation ? continuation->frames : 0;
  if (fs::is_directory(dir / "frames"))
    for (const auto& entry : fs::directory_iterator(dir / "frames"))
      if (frame_index(entry.path().filename().string()) >= keep_frames) fs::remove(entry.path());
  for (const auto& [sequence, file] : list_checkpoints(dir))
    if (!continuation || sequence > continuation->checkpoint) fs::remove(file);
}

OutputFolder::~OutputFolder() {
  if (lock_ >= 0) ::close(lock_); // releases the lock
}

} // namespace fdemcl
