// The study's session log: one JSON object per line (JSONL), appended and flushed to the disk
// (write + fsync) line by line, so a crash or a kill loses at most the line being written. Opening
// an existing log resumes it: its lines are read back (a last line cut off mid-write is dropped
// and the file continues on a fresh line), and new lines are appended after them.
//
// Every line carries "seq" (line number from 1), "t_utc" (ISO 8601, CLOCK_REALTIME) and
// "event"; the caller adds the rest through LogLine.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "shared/util/json.hpp"

namespace coverbal::study {

// Builds one JSON object line. Values are escaped; raw() takes JSON text as is.
class LogLine {
 public:
  explicit LogLine(std::string_view event);
  LogLine& str(std::string_view key, std::string_view value);
  LogLine& num(std::string_view key, double value);
  LogLine& integer(std::string_view key, long long value);
  LogLine& boolean(std::string_view key, bool value);
  LogLine& raw(std::string_view key, std::string_view json);
  const std::string& event() const { return event_; }
  // The members after seq, t_utc and event, comma-separated.
  const std::string& body() const { return body_; }

 private:
  void key(std::string_view k);
  std::string event_;
  std::string body_;
};

class SessionLog {
 public:
  // Creates the file (and its folder) or opens it for appending. Throws std::runtime_error
  // naming the path for I/O errors and file:line for an earlier line that is not a JSON object
  // (other than a cut-off last line).
  explicit SessionLog(const std::string& path);
  ~SessionLog();
  SessionLog(const SessionLog&) = delete;
  SessionLog& operator=(const SessionLog&) = delete;

  const std::string& path() const { return path_; }
  // The lines found when the log was opened, in order.
  const std::vector<json::Value>& previous() const { return previous_; }
  bool droppedCutOffLine() const { return dropped_; }
  // Appends one line and waits until it is on the disk. Throws std::runtime_error on failure.
  void append(const LogLine& line);

 private:
  std::string path_;
  int fd_ = -1;
  long long seq_ = 0;
  bool dropped_ = false;
  std::vector<json::Value> previous_;
};

// The lines of a session log (or answers log), read only: no file is created or changed, so a
// finished study's folder can be analysed where it is archived. A last line cut off mid-write is
// dropped (*dropped_cut_off set); any other line that is not a JSON object throws
// std::runtime_error naming file:line. A missing file has no lines. `ends_with_newline` (if given)
// says whether the text ends with one (an empty text does).
std::vector<json::Value> readLogLines(const std::string& path, bool* dropped_cut_off = nullptr,
                                      bool* ends_with_newline = nullptr);

// "2026-12-14T20:41:07.123Z".
std::string utcNow();

}  // namespace coverbal::study
