#include "host/study/session_log.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace coverbal::study {

namespace {

std::string ioError(const std::string& path, const char* what) {
  return path + ": error: " + what + ": " + std::strerror(errno);
}

void writeAll(int fd, const std::string& s, const std::string& path) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(ioError(path, "cannot write the session log"));
    }
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

std::string utcNow() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  std::tm tm{};
  ::gmtime_r(&ts.tv_sec, &tm);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03ldZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, ts.tv_nsec / 1000000);
  return buf;
}

LogLine::LogLine(std::string_view event) : event_(event) {}

void LogLine::key(std::string_view k) {
  body_ += ",";
  body_ += json::quote(k);
  body_ += ":";
}

LogLine& LogLine::str(std::string_view k, std::string_view v) {
  key(k);
  body_ += json::quote(v);
  return *this;
}

LogLine& LogLine::num(std::string_view k, double v) {
  key(k);
  if (!std::isfinite(v)) {
    body_ += "null";
  } else {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    body_ += buf;
  }
  return *this;
}

LogLine& LogLine::integer(std::string_view k, long long v) {
  key(k);
  body_ += std::to_string(v);
  return *this;
}

LogLine& LogLine::boolean(std::string_view k, bool v) {
  key(k);
  body_ += v ? "true" : "false";
  return *this;
}

LogLine& LogLine::raw(std::string_view k, std::string_view j) {
  key(k);
  body_ += j;
  return *this;
}

std::vector<json::Value> readLogLines(const std::string& path, bool* dropped_cut_off,
                                      bool* ends_with_newline) {
  std::vector<json::Value> lines;
  if (dropped_cut_off) *dropped_cut_off = false;
  if (ends_with_newline) *ends_with_newline = true;
  std::ifstream in(path, std::ios::binary);
  if (!in) return lines;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  if (ends_with_newline) *ends_with_newline = text.empty() || text.back() == '\n';
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    const bool last = nl == std::string::npos;
    const std::string line = text.substr(pos, last ? std::string::npos : nl - pos);
    ++line_no;
    pos = last ? text.size() : nl + 1;
    if (line.empty()) continue;
    try {
      json::Value v = json::parse(line, path + ":" + std::to_string(line_no));
      if (v.kind() != json::Value::Kind::kObject)
        throw json::Error(v.error("a session log line must be a JSON object"));
      lines.push_back(std::move(v));
    } catch (const json::Error&) {
      // Only the last line may be cut off (killed mid-write); anything else is damage the
      // experimenter must look at.
      if (!(last || (pos >= text.size()))) throw;
      if (dropped_cut_off) *dropped_cut_off = true;
    }
  }
  return lines;
}

SessionLog::SessionLog(const std::string& path) : path_(path) {
  const std::filesystem::path p(path);
  if (p.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(p.parent_path(), ec);
    if (ec) throw std::runtime_error(path + ": error: cannot create its folder: " + ec.message());
  }
  // Read what is there (resume).
  bool ends_with_newline = true;
  previous_ = readLogLines(path, &dropped_, &ends_with_newline);
  seq_ = static_cast<long long>(previous_.size());
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error(ioError(path, "cannot open the session log"));
  if (!ends_with_newline) {
    writeAll(fd_, "\n", path_);
    ::fsync(fd_);
  }
}

SessionLog::~SessionLog() {
  if (fd_ >= 0) ::close(fd_);
}

void SessionLog::append(const LogLine& line) {
  ++seq_;
  std::string s = "{\"seq\":" + std::to_string(seq_) + ",\"t_utc\":" + json::quote(utcNow()) +
                  ",\"event\":" + json::quote(line.event()) + line.body() + "}\n";
  // One write() per line: a kill leaves whole lines (or, at worst, a cut-off last one).
  writeAll(fd_, s, path_);
  if (::fsync(fd_) != 0) throw std::runtime_error(ioError(path_, "cannot flush the session log"));
}

}  // namespace coverbal::study
