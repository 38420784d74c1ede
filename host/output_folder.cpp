#include "output_folder.hpp"

#include "input_error.hpp"

#include <fmt/format.h>

#include <cerrno>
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

bool frame_file(const std::string& name) {
  return name.ends_with(".vtu") && (name.starts_with("triangles_") || name.starts_with("joints_"));
}

} // namespace

OutputFolder::OutputFolder(const fs::path& dir, const std::string& what) {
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
  for (const auto& entry : fs::directory_iterator(dir))
    if (run_output(entry.path().filename())) fs::remove(entry.path());
  if (fs::is_directory(dir / "frames"))
    for (const auto& entry : fs::directory_iterator(dir / "frames"))
      if (frame_file(entry.path().filename().string())) fs::remove(entry.path());
}

OutputFolder::~OutputFolder() {
  if (lock_ >= 0) ::close(lock_); // releases the lock
}

} // namespace fdemcl
