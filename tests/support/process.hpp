// Runs a helper program as a separate process (for multi-process DDS tests): extra environment
// variables on top of this process's, stdout (and optionally stderr) captured, bounded wait
// (killed on timeout). ChildProcess: the same, started in the background, for programs that run
// until signalled (coverbal-target).
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <string>
#include <vector>

extern char** environ;

namespace coverbal::testing {

struct ProcessResult {
  int exit_code = -1;   // -1: killed by a signal or timed out
  int term_signal = 0;  // the signal that ended it, 0: exited
  bool timed_out = false;
  std::string out;  // its stdout
};

// Spawns argv[0] (a path) with stdout (and stderr if asked) into a pipe; returns the pid (-1 on
// failure) and the pipe's read end in *out_fd.
inline pid_t spawnProcess(const std::vector<std::string>& argv,
                          const std::map<std::string, std::string>& env_overrides,
                          bool capture_stderr, int* out_fd) {
  std::vector<std::string> env_strings;
  for (char** e = environ; *e; ++e) {
    const std::string kv = *e;
    const std::string key = kv.substr(0, kv.find('='));
    if (!env_overrides.count(key)) env_strings.push_back(kv);
  }
  for (const auto& [k, v] : env_overrides) env_strings.push_back(k + "=" + v);
  std::vector<char*> envp, args;
  for (auto& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> argv_copy = argv;
  for (auto& s : argv_copy) args.push_back(s.data());
  args.push_back(nullptr);

  // Close-on-exec: children spawned meanwhile from other threads do not inherit the pipe.
  int fds[2];
  if (pipe2(fds, O_CLOEXEC) != 0) return -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[1], STDOUT_FILENO);
  if (capture_stderr) posix_spawn_file_actions_adddup2(&fa, fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  // The child starts with every signal unblocked, whatever this (test) process blocks.
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t none;
  sigemptyset(&none);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &fa, &attr, args.data(), envp.data());
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&fa);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    return -1;
  }
  *out_fd = fds[0];
  return pid;
}

inline ProcessResult runProcess(
    const std::vector<std::string>& argv, const std::map<std::string, std::string>& env_overrides,
    std::chrono::milliseconds timeout = std::chrono::milliseconds(60000),
    bool capture_stderr = false) {
  ProcessResult r;
  int fd = -1;
  const pid_t pid = spawnProcess(argv, env_overrides, capture_stderr, &fd);
  if (pid < 0) {
    r.out = "posix_spawn failed";
    return r;
  }
  int fds[1] = {fd};
  const auto end = std::chrono::steady_clock::now() + timeout;
  char buf[4096];
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        end - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      r.timed_out = true;
      kill(pid, SIGKILL);
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    if (poll(&p, 1, static_cast<int>(left.count())) <= 0) continue;
    const ssize_t n = read(fds[0], buf, sizeof buf);
    if (n <= 0) break;  // EOF: the child closed stdout (exited)
    r.out.append(buf, static_cast<std::size_t>(n));
  }
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
  return r;
}

// A program running in the background; its output (stdout, and stderr if asked) accumulates in
// out() as waitForOutput/wait read it. The destructor kills it if it still runs.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv,
               const std::map<std::string, std::string>& env_overrides, bool capture_stderr = true)
      : pid_(spawnProcess(argv, env_overrides, capture_stderr, &fd_)) {}
  ~ChildProcess() {
    if (pid_ > 0 && !reaped_) {
      kill(pid_, SIGKILL);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
    if (fd_ >= 0) close(fd_);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  bool started() const { return pid_ > 0; }
  const std::string& out() const { return out_; }
  // Reads output until it contains text (true) or timeout passes / the child closes it (false).
  bool waitForOutput(const std::string& text,
                     std::chrono::milliseconds timeout = std::chrono::milliseconds(30000)) {
    return waitUntil([&](const std::string& out) { return out.find(text) != std::string::npos; },
                     timeout);
  }
  // Reads output until done(output so far) holds (true) or timeout passes / the child closes
  // it (false).
  template <typename Pred>
  bool waitUntil(Pred done, std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (!done(out_)) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !readSome(static_cast<int>(left.count()))) break;
    }
    return done(out_);
  }
  void signal(int sig) {
    if (pid_ > 0 && !reaped_) kill(pid_, sig);
  }
  // Reads the rest of its output and reaps it; killed (SIGKILL, timed_out) after timeout.
  ProcessResult wait(std::chrono::milliseconds timeout = std::chrono::milliseconds(30000)) {
    ProcessResult r;
    if (pid_ <= 0 || reaped_) {
      r.out = pid_ <= 0 ? "posix_spawn failed" : out_;
      return r;
    }
    const auto end = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          end - std::chrono::steady_clock::now());
      if (left.count() <= 0) {
        r.timed_out = true;
        kill(pid_, SIGKILL);
        break;
      }
      if (!readSome(static_cast<int>(left.count()))) break;
    }
    int status = 0;
    waitpid(pid_, &status, 0);
    reaped_ = true;
    if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
    if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
    r.out = out_;
    return r;
  }

 private:
  // false: EOF or error (the child closed its output).
  bool readSome(int timeout_ms) {
    if (fd_ < 0) return false;
    pollfd p{fd_, POLLIN, 0};
    const int n = poll(&p, 1, timeout_ms);
    if (n < 0) return false;
    if (n == 0) return true;
    char buf[4096];
    const ssize_t k = read(fd_, buf, sizeof buf);
    if (k <= 0) return false;
    out_.append(buf, static_cast<std::size_t>(k));
    return true;
  }

  int fd_ = -1;
  pid_t pid_ = -1;
  bool reaped_ = false;
  std::string out_;
};

// The integer after "key=" in text, or -1.
inline long long field(const std::string& text, const std::string& key) {
  const auto p = text.find(key + "=");
  if (p == std::string::npos) return -1;
  return std::stoll(text.substr(p + key.size() + 1));
}

}  // namespace coverbal::testing
