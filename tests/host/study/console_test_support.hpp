// Helpers of the Wizard-of-Oz console tests: the console run as the experimenter runs it (the
// real `coverbal study run` on a pseudo-terminal) or in-process on pipes (PipedConsole), its
// display read until a text appears, and its session log parsed line by line.
#pragma once

#include <poll.h>
#include <pty.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "host/study/wizard_console.hpp"
#include "shared/util/json.hpp"

namespace coverbal::study::console_test {

inline std::string readFile(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every line of a session log, each checked to be a complete JSON object numbered in order.
inline std::vector<json::Value> parseLines(const std::string& path,
                                           std::string* text_out = nullptr) {
  const std::string text = readFile(path);
  if (text_out != nullptr) *text_out = text;
  EXPECT_TRUE(!text.empty() && text.back() == '\n') << "every line is complete";
  std::vector<json::Value> lines;
  std::stringstream ss(text);
  std::string line;
  int n = 0;
  while (std::getline(ss, line)) {
    ++n;
    json::Value v = json::parse(line, path + ":" + std::to_string(n));  // throws if damaged
    EXPECT_EQ(v.kind(), json::Value::Kind::kObject);
    EXPECT_EQ(v.at("seq").asInt(), n);
    lines.push_back(std::move(v));
  }
  return lines;
}

// Reads from fd until `needle` appears in the accumulated output at or after `from` (returns
// where, else std::string::npos once the time runs out or the fd closes).
inline std::size_t readUntilFrom(int fd, std::string& acc, const std::string& needle,
                                 std::size_t from, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    if (const auto at = acc.find(needle, from); at != std::string::npos) return at;
    if (std::chrono::steady_clock::now() > deadline) return std::string::npos;
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    char buf[4096];
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) return acc.find(needle, from);
    acc.append(buf, static_cast<std::size_t>(n));
  }
}

inline bool readUntil(int fd, std::string& acc, const std::string& needle, double timeout_s) {
  return readUntilFrom(fd, acc, needle, 0, timeout_s) != std::string::npos;
}

struct Child {
  pid_t pid = -1;
  int master = -1;
};

// `exe args...` on a new pseudo-terminal, in `dir`, with `env` added to the environment.
inline Child spawnOnPty(const std::string& exe, const std::vector<std::string>& args,
                        const std::string& dir,
                        const std::map<std::string, std::string>& env = {}) {
  Child c;
  c.pid = ::forkpty(&c.master, nullptr, nullptr, nullptr);
  if (c.pid == 0) {
    if (::chdir(dir.c_str()) != 0) _exit(127);
    for (const auto& [k, v] : env) ::setenv(k.c_str(), v.c_str(), 1);
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>("coverbal"));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    _exit(127);
  }
  return c;
}

inline void sendKey(int fd, char key) {
  ASSERT_EQ(::write(fd, &key, 1), 1);
}

// The first log line of `event` (for `utterance` unless empty), or null.
inline const json::Value* findEvent(const std::vector<json::Value>& lines, const std::string& event,
                                    const std::string& utterance = {}) {
  for (const auto& v : lines)
    if (v.at("event").asString() == event &&
        (utterance.empty() || v.stringOr("utterance", "") == utterance))
      return &v;
  return nullptr;
}

// The console in-process: keys through one pipe, the display through another, on its own
// thread. Destroying it closes the keys (the console then ends as at the end of input) and joins.
class PipedConsole {
 public:
  // session: everything but the fds, which are set here.
  explicit PipedConsole(const ConsoleSession& session) : cs_(session) {
    ok_ = ::pipe(keys_) == 0 && ::pipe(display_) == 0;
    cs_.in_fd = keys_[0];
    cs_.out_fd = display_[1];
    if (ok_) thread_ = std::thread([this] { rc_ = runWizardConsole(cs_); });
  }
  ~PipedConsole() {
    closeFd(keys_[1]);
    join();
    for (int* fd : {&keys_[0], &display_[0], &display_[1]}) closeFd(*fd);
  }
  PipedConsole(const PipedConsole&) = delete;
  PipedConsole& operator=(const PipedConsole&) = delete;

  bool ok() const { return ok_; }
  void key(char k) { sendKey(keys_[1], k); }
  // Whether `text` appears on the display at or after `from` within timeout_s.
  bool waitFor(const std::string& text, double timeout_s, std::size_t from = 0) {
    return readUntilFrom(display_[0], out_, text, from, timeout_s) != std::string::npos;
  }
  const std::string& out() const { return out_; }
  // The console's return code once it has ended.
  int join() {
    if (thread_.joinable()) thread_.join();
    return rc_;
  }

 private:
  static void closeFd(int& fd) {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
  ConsoleSession cs_;
  int keys_[2] = {-1, -1}, display_[2] = {-1, -1};
  bool ok_ = false;
  int rc_ = -1;
  std::string out_;
  std::thread thread_;
};

inline std::vector<std::string> eventNames(const std::vector<json::Value>& lines) {
  std::vector<std::string> events;
  for (const auto& v : lines) events.push_back(v.at("event").asString());
  return events;
}

}  // namespace coverbal::study::console_test
