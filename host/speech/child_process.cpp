#include "host/speech/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

#include "host/speech/monotonic_ms.hpp"
#include "host/speech/speech_error.hpp"

extern char** environ;

namespace coverbal::speech {

namespace {

class Fd {
 public:
  Fd() = default;
  explicit Fd(int fd) : fd_(fd) {}
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() { reset(); }
  int get() const { return fd_; }
  void reset(int fd = -1) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
  }

 private:
  int fd_ = -1;
};

std::string sysError(const std::string& what) {
  return what + ": " + std::strerror(errno);
}

void setNonBlocking(int fd) {
  const int fl = fcntl(fd, F_GETFL);
  if (fl < 0 || fcntl(fd, F_SETFL, fl | O_NONBLOCK) < 0)
    throw SpeechError(sysError("fcntl(O_NONBLOCK)"));
}

// Reads what is available; returns false on EOF.
bool drain(int fd, std::string& into, std::size_t keep_last) {
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n > 0) {
      into.append(buf, static_cast<std::size_t>(n));
      if (keep_last != 0 && into.size() > keep_last) into.erase(0, into.size() - keep_last);
      continue;
    }
    if (n == 0) return false;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) return true;
    return false;
  }
}
}  // namespace

ChildResult runChild(const std::string& program, const std::vector<std::string>& args,
                     const std::string& stdin_bytes, int timeout_ms, std::size_t max_output_bytes) {
  if (::access(program.c_str(), X_OK) != 0)
    throw SpeechError(sysError("cannot run '" + program + "'"));

  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw SpeechError(sysError("socketpair"));
  Fd in_parent(sv[0]), in_child(sv[1]);
  int po[2], pe[2];
  if (::pipe2(po, O_CLOEXEC) != 0) throw SpeechError(sysError("pipe2"));
  Fd out_parent(po[0]), out_child(po[1]);
  if (::pipe2(pe, O_CLOEXEC) != 0) throw SpeechError(sysError("pipe2"));
  Fd err_parent(pe[0]), err_child(pe[1]);

  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  // dup2 clears FD_CLOEXEC on the target, so only 0/1/2 survive the exec.
  posix_spawn_file_actions_adddup2(&fa, in_child.get(), STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&fa, out_child.get(), STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&fa, err_child.get(), STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // The child starts with default signal handling and an empty mask, whatever the host set up.
  sigset_t all, none;
  sigfillset(&all);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);

  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, program.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  if (rc != 0) {
    errno = rc;
    throw SpeechError(sysError("cannot start '" + program + "'"));
  }
  in_child.reset();
  out_child.reset();
  err_child.reset();
  setNonBlocking(in_parent.get());
  setNonBlocking(out_parent.get());
  setNonBlocking(err_parent.get());

  ChildResult r;
  const std::int64_t deadline = monotonicNowMs() + timeout_ms;
  std::size_t written = 0;
  if (stdin_bytes.empty()) {
    ::shutdown(in_parent.get(), SHUT_WR);
    in_parent.reset();
  }
  bool out_open = true, err_open = true;
  bool killed = false;
  while (out_open || err_open) {
    const std::int64_t left = deadline - monotonicNowMs();
    if (left <= 0) {
      r.timed_out = true;
      break;
    }
    pollfd fds[3];
    nfds_t n = 0;
    int out_i = -1, err_i = -1, in_i = -1;
    if (out_open) {
      out_i = static_cast<int>(n);
      fds[n++] = {out_parent.get(), POLLIN, 0};
    }
    if (err_open) {
      err_i = static_cast<int>(n);
      fds[n++] = {err_parent.get(), POLLIN, 0};
    }
    if (in_parent.get() >= 0) {
      in_i = static_cast<int>(n);
      fds[n++] = {in_parent.get(), POLLOUT, 0};
    }
    const int pr = ::poll(fds, n, static_cast<int>(left));
    if (pr < 0) {
      if (errno == EINTR) continue;
      break;
    }
    if (in_i >= 0 && fds[in_i].revents != 0) {
      if (fds[in_i].revents & (POLLERR | POLLHUP)) {
        in_parent.reset();  // the child closed its stdin: it will tell us why on stdout/stderr
      } else {
        const ssize_t w = ::send(in_parent.get(), stdin_bytes.data() + written,
                                 stdin_bytes.size() - written, MSG_NOSIGNAL);
        if (w > 0) written += static_cast<std::size_t>(w);
        if (w < 0 && errno != EAGAIN && errno != EINTR) in_parent.reset();
        if (in_parent.get() >= 0 && written == stdin_bytes.size()) {
          ::shutdown(in_parent.get(), SHUT_WR);
          in_parent.reset();
        }
      }
    }
    if (out_i >= 0 && fds[out_i].revents != 0) {
      out_open = drain(out_parent.get(), r.out, 0);
      if (r.out.size() > max_output_bytes) {
        r.output_overflow = true;
        break;
      }
    }
    if (err_i >= 0 && fds[err_i].revents != 0) err_open = drain(err_parent.get(), r.err, 64 * 1024);
  }
  if (r.timed_out || r.output_overflow) {
    ::kill(pid, SIGKILL);
    killed = true;
  }
  int status = 0;
  for (;;) {
    // After both pipes hit EOF the child is exiting; give it until the deadline, then kill.
    const pid_t w = ::waitpid(pid, &status, killed ? 0 : WNOHANG);
    if (w == pid) break;
    if (w < 0 && errno != EINTR) break;
    if (w == 0) {
      if (monotonicNowMs() >= deadline) {
        r.timed_out = true;
        ::kill(pid, SIGKILL);
        killed = true;
      } else {
        timespec ts{0, 1000000};
        nanosleep(&ts, nullptr);
      }
    }
  }
  if (WIFEXITED(status)) {
    r.exited = true;
    r.exit_code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.signal = WTERMSIG(status);
  }
  return r;
}

std::string describeOutcome(const ChildResult& r, int timeout_ms) {
  if (r.timed_out) return "timed out after " + std::to_string(timeout_ms) + " ms and was killed";
  if (r.output_overflow) return "produced more output than allowed and was killed";
  if (r.exited) return "exited with code " + std::to_string(r.exit_code);
  if (r.signal != 0)
    return "was killed by signal " + std::to_string(r.signal) + " (" + strsignal(r.signal) + ")";
  return "ended in an unknown state";
}

}  // namespace coverbal::speech
