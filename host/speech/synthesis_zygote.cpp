#include "host/speech/synthesis_zygote.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

#include "host/speech/monotonic_ms.hpp"
#include "host/speech/speech_error.hpp"
#include "host/speech/worker_protocol.hpp"

extern char** environ;

namespace coverbal::speech {

namespace {

std::uint32_t le32(const char* p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i)
    v |= static_cast<std::uint32_t>(static_cast<unsigned char>(p[i])) << (8 * i);
  return v;
}

std::string describeStatus(int status) {
  if (WIFEXITED(status)) return "exited with code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status))
    return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" +
           strsignal(WTERMSIG(status)) + ")";
  return "ended in an unknown state";
}

// Reads exactly n bytes before the deadline. Returns "" or the reason it could not.
std::string readExact(int fd, char* dst, std::size_t n, std::int64_t deadline, int timeout_ms) {
  while (n > 0) {
    const std::int64_t left = deadline - monotonicNowMs();
    if (left <= 0) return "timed out after " + std::to_string(timeout_ms) + " ms";
    pollfd p{fd, POLLIN, 0};
    const int pr = ::poll(&p, 1, static_cast<int>(left));
    if (pr < 0 && errno != EINTR) return std::string("poll failed: ") + std::strerror(errno);
    if (pr <= 0) continue;
    const ssize_t r = ::recv(fd, dst, n, 0);
    if (r == 0) return "closed its output (the zygote died)";
    if (r < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return std::string("read failed: ") + std::strerror(errno);
    }
    dst += r;
    n -= static_cast<std::size_t>(r);
  }
  return {};
}

std::string writeAll(int fd, const std::string& data, std::int64_t deadline, int timeout_ms) {
  std::size_t off = 0;
  while (off < data.size()) {
    const std::int64_t left = deadline - monotonicNowMs();
    if (left <= 0) return "timed out after " + std::to_string(timeout_ms) + " ms";
    pollfd p{fd, POLLOUT, 0};
    const int pr = ::poll(&p, 1, static_cast<int>(left));
    if (pr < 0 && errno != EINTR) return std::string("poll failed: ") + std::strerror(errno);
    if (pr <= 0) continue;
    const ssize_t w = ::send(fd, data.data() + off, data.size() - off, MSG_NOSIGNAL);
    if (w < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      return std::string("write failed: ") + std::strerror(errno);
    }
    off += static_cast<std::size_t>(w);
  }
  return {};
}
}  // namespace

SynthesisZygote::SynthesisZygote(std::string program, std::string data_dir, std::string voice)
    : program_(std::move(program)), data_dir_(std::move(data_dir)), voice_(std::move(voice)) {}

SynthesisZygote::~SynthesisZygote() {
  stop();
}

void SynthesisZygote::start() {
  if (::access(program_.c_str(), X_OK) != 0)
    throw SpeechError("cannot run '" + program_ + "': " + std::strerror(errno));
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0)
    throw SpeechError(std::string("socketpair: ") + std::strerror(errno));
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, sv[1], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&fa, sv[1], STDOUT_FILENO);
  // espeak-ng's own messages: the worker reports failures in its responses.
  posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t all, none;
  sigfillset(&all);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attr, &all);
  posix_spawnattr_setsigmask(&attr, &none);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  std::string arg = "--zygote";
  std::vector<char*> argv{const_cast<char*>(program_.c_str()), arg.data(), data_dir_.data(),
                          voice_.data(), nullptr};
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, program_.c_str(), &fa, &attr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  ::close(sv[1]);
  if (rc != 0) {
    ::close(sv[0]);
    throw SpeechError("cannot start '" + program_ + "': " + std::strerror(rc));
  }
  pid_ = pid;
  sock_ = sv[0];
}

void SynthesisZygote::stop() {
  if (sock_ >= 0) ::close(sock_);
  sock_ = -1;
  if (pid_ > 0) {
    // Closing its stdin ends an idle zygote; a busy or hung one is killed. Its child, if any,
    // dies with it (PR_SET_PDEATHSIG).
    ::kill(pid_, SIGKILL);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
  pid_ = -1;
}

bool SynthesisZygote::alive() {
  if (pid_ <= 0 || sock_ < 0) return false;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {  // it exited while idle
    pid_ = -1;
    stop();
    return false;
  }
  // Idle zygotes write nothing: anything readable (EOF or stray bytes) means it is unusable.
  pollfd p{sock_, POLLIN, 0};
  if (::poll(&p, 1, 0) > 0) {
    stop();
    return false;
  }
  return true;
}

std::string SynthesisZygote::run(const std::string& request, int timeout_ms) {
  const std::int64_t deadline = monotonicNowMs() + timeout_ms;
  if (!alive()) start();
  auto fail = [&](const std::string& why) -> std::string {
    stop();
    throw SpeechError("synthesis worker '" + program_ + "' (zygote) " + why);
  };
  std::string hdr(4, '\0');
  const auto len = static_cast<std::uint32_t>(request.size());
  for (int i = 0; i < 4; ++i)
    hdr[static_cast<std::size_t>(i)] = static_cast<char>((len >> (8 * i)) & 0xFF);
  if (std::string e = writeAll(sock_, hdr + request, deadline, timeout_ms); !e.empty())
    return fail(e);

  std::string response;
  bool have_response = false;
  for (;;) {
    char fh[8];
    if (std::string e = readExact(sock_, fh, 8, deadline, timeout_ms); !e.empty()) return fail(e);
    const std::uint32_t tag = le32(fh), n = le32(fh + 4);
    if (tag == worker::kFrameResponse && !have_response && n <= (1u << 30)) {
      response.resize(n);
      if (std::string e = readExact(sock_, response.data(), n, deadline, timeout_ms); !e.empty())
        return fail(e);
      have_response = true;
    } else if (tag == worker::kFrameStatus && n == 4) {
      char st[4];
      if (std::string e = readExact(sock_, st, 4, deadline, timeout_ms); !e.empty()) return fail(e);
      const int status = static_cast<int>(le32(st));
      const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      if (have_response && (clean || WIFEXITED(status))) return response;
      // No response (crash before writing), or a response from a child that then crashed.
      // The zygote itself is fine and stays.
      throw SpeechError("synthesis worker '" + program_ + "' (zygote child) " +
                        describeStatus(status));
    } else {
      return fail("sent a malformed frame (tag " + std::to_string(tag) + ", length " +
                  std::to_string(n) + ")");
    }
  }
}

}  // namespace coverbal::speech
