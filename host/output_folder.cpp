#include "output_folder.hpp"

#include "checkpoint.hpp"
#include "input_error.hpp"
#include "output_estimate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/statvfs.h>
#include <unistd.h>

namespace fdemcl {

namespace fs = std::filesystem;

namespace {

bool all_digits(const std::string& s) {
  return !s.empty() && s.size() <= 9 &&
         std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// What a run writes at the top of its folder (DESIGN.md "Outputs"), frames/ and checkpoints/
// aside.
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
  return all_digits(digits) ? std::stoi(digits) : -1;
}

bool process_gone(const std::string& digits) {
  if (!all_digits(digits)) return false;
  const pid_t pid = static_cast<pid_t>(std::stol(digits));
  return pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH;
}

// A temporary of write_atomically (.NAME.tmpPID) whose writer is gone: a killed run's.
bool stale_temporary(const std::string& name) {
  const auto tmp = name.rfind(".tmp");
  return name.starts_with(".") && tmp != std::string::npos && process_gone(name.substr(tmp + 4));
}

// Everything of a run's at the top of its folder; other entries are the user's.
bool owned_by_runs(const std::string& name) {
  return run_output(name) || name == "frames" || name == "checkpoints" || name == ".fdemcl.lock" ||
         stale_temporary(name);
}

fs::path parent_of(const fs::path& folder) {
  return folder.has_parent_path() ? folder.parent_path() : fs::path(".");
}

// DIR.replaced-PID: a previous run's outputs on their way out once a new run has committed.
fs::path replaced_folder(const fs::path& target, long pid) {
  return parent_of(target) / fmt::format("{}.replaced-{}", target.filename().string(), pid);
}

void remove_stale_temporaries(const fs::path& folder) {
  if (!fs::is_directory(folder)) return;
  for (const auto& entry : fs::directory_iterator(folder))
    if (stale_temporary(entry.path().filename().string())) fs::remove(entry.path());
}

// Removes what a commit killed half way left: DIR.replaced-PID of a process that is gone.
void remove_stale_replaced(const fs::path& target) {
  const std::string head = target.filename().string() + ".replaced-";
  for (const auto& entry : fs::directory_iterator(parent_of(target))) {
    const std::string name = entry.path().filename().string();
    if (name.starts_with(head) && process_gone(name.substr(head.size())))
      fs::remove_all(entry.path());
  }
}

// flock on FOLDER/.fdemcl.lock; -1 with `error` set when it cannot be opened, -2 when it is held.
int lock_folder(const fs::path& folder, int& error) {
  const fs::path lock = folder / ".fdemcl.lock";
  const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    error = errno;
    return -1;
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -2;
  }
  return fd;
}

bool in_folder(const fs::path& file, const fs::path& folder) {
  std::error_code error;
  const fs::path parent = fs::weakly_canonical(file, error).parent_path();
  return !error && parent.filename() == "checkpoints" &&
         fs::equivalent(parent.parent_path(), folder, error);
}

// Links (or, across file systems, copies) `from` to `to`.
void link_or_copy(const fs::path& from, const fs::path& to) {
  std::error_code error;
  fs::create_hard_link(from, to, error);
  if (error) fs::copy_file(from, to, fs::copy_options::overwrite_existing);
}

} // namespace

namespace {

// `dir` without a trailing separator ("out/" names "out"), as given otherwise: messages show
// the paths the user wrote.
fs::path folder_name(const fs::path& dir) {
  fs::path d = dir.lexically_normal();
  return d.filename().empty() && d.has_parent_path() ? d.parent_path() : d;
}

} // namespace

fs::path staging_folder(const fs::path& dir) {
  const fs::path d = folder_name(dir);
  return d.parent_path() / (d.filename().string() + ".partial");
}

OutputFolder::OutputFolder(const fs::path& dir, const std::string& what,
                           const std::optional<ContinuedFrom>& from) {
  std::error_code error;
  target_ = folder_name(dir);
  const fs::path absolute = fs::absolute(target_, error).lexically_normal();
  if (error || target_.empty() || absolute == absolute.root_path() || target_.filename() == "." ||
      target_.filename() == "..")
    throw InputError(
        fmt::format("{}: expected an output folder, \"{}\" names none", what, dir.string()));
  work_ = staging_folder(target_);
  for (const fs::path& p : {target_, work_})
    if (fs::exists(p, error) && !fs::is_directory(p, error))
      throw InputError(
          fmt::format("{}: expected an output folder, \"{}\" is a file", what, p.string()));
  const bool created = !fs::exists(work_, error);
  fs::create_directories(work_, error);
  if (error)
    throw InputError(fmt::format("{}: cannot create the run's working folder \"{}\": {}", what,
                                 work_.string(), error.message()));
  const auto claim = [&](const fs::path& folder) {
    int open_error = 0;
    const int fd = lock_folder(folder, open_error);
    if (fd == -1)
      throw InputError(fmt::format("{}: cannot write in \"{}\": {}", what, folder.string(),
                                   std::strerror(open_error)));
    if (fd == -2)
      throw InputError(fmt::format("{}: the output folder \"{}\" is in use by another run: wait "
                                   "for it, or give this run another folder",
                                   what, target_.string()));
    return fd;
  };
  work_lock_ = claim(work_);
  try {
    if (fs::is_directory(target_)) target_lock_ = claim(target_);
  } catch (...) {
    ::close(work_lock_);
    if (created) fs::remove_all(work_, error); // a refused run leaves nothing behind
    throw;
  }

  remove_stale_replaced(target_);
  for (const fs::path& folder : {work_, work_ / "frames", checkpoint_folder(work_)})
    remove_stale_temporaries(folder);
  const bool in_place = from && in_folder(from->file, work_);
  const bool from_target = from && !in_place && in_folder(from->file, target_);
  for (const auto& entry : fs::directory_iterator(work_))
    if (run_output(entry.path().filename())) fs::remove(entry.path());
  const int keep_frames = in_place ? from->frames : 0;
  if (fs::is_directory(work_ / "frames"))
    for (const auto& entry : fs::directory_iterator(work_ / "frames"))
      if (frame_index(entry.path().filename().string()) >= keep_frames) fs::remove(entry.path());
  for (const auto& [sequence, file] : list_checkpoints(work_))
    if (!in_place || sequence > from->sequence) fs::remove(file);
  for (const fs::path& folder : {work_ / "frames", checkpoint_folder(work_)})
    if (fs::is_directory(folder) && fs::is_empty(folder)) fs::remove(folder);
  if (from_target) {
    // a continuation of DIR's completed run: its frames and checkpoints up to the checkpoint
    if (fs::is_directory(target_ / "frames")) {
      fs::create_directories(work_ / "frames");
      for (const auto& entry : fs::directory_iterator(target_ / "frames"))
        if (const int i = frame_index(entry.path().filename().string()); i >= 0 && i < from->frames)
          link_or_copy(entry.path(), work_ / "frames" / entry.path().filename());
    }
    for (const auto& [sequence, file] : list_checkpoints(target_))
      if (sequence <= from->sequence) {
        fs::create_directories(checkpoint_folder(work_));
        link_or_copy(file, checkpoint_folder(work_) / file.filename());
      }
  }
}

OutputFolder::~OutputFolder() {
  // closing releases the locks
  if (target_lock_ >= 0) ::close(target_lock_);
  if (work_lock_ >= 0) ::close(work_lock_);
}

void require_space(const fs::path& dir, const std::string& what, std::uintmax_t need,
                   const std::string& what_needs) {
  std::error_code error;
  fs::path existing = fs::absolute(dir, error);
  while (!error && !fs::exists(existing, error) && existing.has_relative_path())
    existing = existing.parent_path();
  struct statvfs fs_info {};
  // no figure to judge by (a pseudo file system such as /proc reports no blocks at all)
  if (error || ::statvfs(existing.c_str(), &fs_info) != 0 || fs_info.f_blocks == 0) return;
  const std::uintmax_t free = std::uintmax_t(fs_info.f_bavail) * fs_info.f_frsize;
  if (need > free)
    throw InputError(fmt::format(
        "{}: the run's outputs need about {} ({}), and the file system holding \"{}\" has {} "
        "free: free some space, give the run another folder, or write fewer frames "
        "(output.frame_interval) or histories (output.history_interval)",
        what, describe_bytes(double(need)), what_needs, dir.string(),
        describe_bytes(double(free))));
}

void OutputFolder::commit() {
  const fs::path replaced = replaced_folder(target_, static_cast<long>(::getpid()));
  if (fs::is_directory(target_)) {
    // the user's files in DIR go along into the new DIR first: nothing but runs' outputs is
    // ever removed
    for (const auto& entry : fs::directory_iterator(target_)) {
      const std::string name = entry.path().filename().string();
      if (!owned_by_runs(name)) fs::rename(entry.path(), work_ / name);
    }
    if (::renameat2(AT_FDCWD, work_.c_str(), AT_FDCWD, target_.c_str(), RENAME_EXCHANGE) == 0) {
      // DIR.partial now holds the previous outputs, its lock still ours: a run starting now is
      // refused until they are out of the way under a name of this process
      fs::rename(work_, replaced);
    } else if (errno == EINVAL || errno == ENOSYS || errno == ENOTSUP) {
      fs::rename(target_, replaced); // no atomic exchange here: DIR is missing for a moment
      fs::rename(work_, target_);
    } else {
      throw std::runtime_error(fmt::format("cannot move the outputs from \"{}\" to \"{}\": {}",
                                           work_.string(), target_.string(), std::strerror(errno)));
    }
    fs::remove_all(replaced);
  } else {
    fs::rename(work_, target_);
  }
}

fs::path OutputFolder::committed(const fs::path& p) const {
  if (p.empty()) return p;
  const fs::path relative = p.lexically_relative(work_);
  if (relative.empty() || relative.begin()->string() == "..") return p;
  return target_ / relative;
}

} // namespace fdemcl
