// The fdemcl binary run as a child process, for tests that signal or kill a run, or watch its
// output folder while it runs.
#pragma once

#include "test_support.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

extern char** environ;

namespace fdemcl::testing {

// A kernel cache of the tests' own unless the environment names one.
inline void ensure_pocl_cache() {
  if (std::getenv("POCL_CACHE_DIR")) return;
  const auto cache = std::filesystem::temp_directory_path() / "fdemcl_test_child_pocl_cache";
  std::filesystem::create_directories(cache);
  ::setenv("POCL_CACHE_DIR", cache.c_str(), 1);
}

// The fdemcl binary (or `program`) as a child process, its output into `log`.
class Child {
public:
  Child(const std::vector<std::string>& args, const std::filesystem::path& log)
      : Child(FDEMCL_BINARY, args, log) {}
  Child(const std::string& program, const std::vector<std::string>& args,
        const std::filesystem::path& log) {
    ensure_pocl_cache();
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<std::string> all{program};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all)
      argv.push_back(a.data());
    argv.push_back(nullptr);
    if (posix_spawn(&pid_, program.c_str(), &actions, nullptr, argv.data(), environ) != 0)
      pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
  }
  ~Child() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGKILL);
      wait();
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool started() const { return pid_ > 0; }
  // Whether it has ended (without waiting).
  bool ended() {
    if (status_) return true;
    int s = 0;
    if (::waitpid(pid_, &s, WNOHANG) == pid_) status_ = s;
    return status_.has_value();
  }
  int wait() {
    if (!status_) {
      int s = 0;
      ::waitpid(pid_, &s, 0);
      status_ = s;
    }
    return *status_;
  }
  void signal(int sig) { ::kill(pid_, sig); }

private:
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// Runs `program` (fdemcl by default) to its end: the exit code (-signal when killed) and its
// output.
struct Ran {
  int code = -1;
  std::string output;
};
inline Ran run_program(const std::string& program, const std::vector<std::string>& args,
                       const std::filesystem::path& log) {
  std::filesystem::remove(log);
  Child child(program, args, log);
  if (!child.started()) return {};
  const int status = child.wait();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status), read_file(log)};
}
inline Ran run_fdemcl(const std::vector<std::string>& args, const std::filesystem::path& log) {
  return run_program(FDEMCL_BINARY, args, log);
}

} // namespace fdemcl::testing
