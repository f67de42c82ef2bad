// Milliseconds on CLOCK_MONOTONIC, for the deadlines of the speech worker's I/O (child
// processes, the synthesis zygote). Not wall-clock time: immune to clock steps.
#pragma once

#include <time.h>

#include <cstdint>

namespace coverbal::speech {

inline std::int64_t monotonicNowMs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000 + ts.tv_nsec / 1000000;
}

}  // namespace coverbal::speech
