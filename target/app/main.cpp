// coverbal-target: the robot PC binary. See `coverbal-target --help` and target_app.hpp.
// SIGINT and SIGTERM are blocked in every thread (set before any thread exists) and taken here
// with sigtimedwait, so the stop runs on this thread, outside any signal handler.
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "target/app/target_app.hpp"
#include "target/app/target_options.hpp"

namespace {

using namespace coverbal::target;

std::int64_t monotonicNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// Waits up to timeout_ms for SIGINT/SIGTERM; returns the signal or 0.
int waitSignal(const sigset_t& set, long timeout_ms) {
  timespec ts{timeout_ms / 1000, (timeout_ms % 1000) * 1'000'000};
  const int s = sigtimedwait(&set, nullptr, &ts);
  return s > 0 ? s : 0;
}

int run(TargetApp& app, const sigset_t& signals) {
  const TargetOptions& o = app.options();
  try {
    app.start();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal-target: error: %s\n", e.what());
    return kExitRuntime;
  }
  std::printf("coverbal-target: started: %s\n", app.summary().c_str());
  std::fflush(stdout);

  // Boot and enable the drives.
  const std::int64_t boot_deadline =
      monotonicNs() + static_cast<std::int64_t>(o.boot_timeout_s * 1e9);
  std::string why;
  int sig = 0;
  while (!app.pollReady(&why)) {
    if (!why.empty() || monotonicNs() > boot_deadline) {
      if (why.empty())
        why = "the drives were not enabled within " + std::to_string(o.boot_timeout_s) +
              " s (check power, CAN wiring, bitrate and node ids in the hardware file)";
      std::fprintf(stderr, "coverbal-target: error: %s\n", why.c_str());
      app.shutdown();
      return kExitRuntime;
    }
    if ((sig = waitSignal(signals, 10)) != 0) break;
  }
  if (sig == 0) {
    std::printf("coverbal-target: drives enabled, running\n");
    std::fflush(stdout);
  }

  // Run until a signal (or --run-for), reporting state changes.
  const std::int64_t run_until =
      o.run_for_s > 0 ? monotonicNs() + static_cast<std::int64_t>(o.run_for_s * 1e9) : 0;
  SupervisorState last = SupervisorState::kStarting;
  std::uint64_t last_faults = 0;
  while (sig == 0) {
    const ControllerStatus s = app.status();
    if (s.state != last && !o.quiet) {
      std::printf("coverbal-target: state %s (utterance %llu, %llu frames accepted)\n",
                  toString(s.state), static_cast<unsigned long long>(s.utterance_id),
                  static_cast<unsigned long long>(s.counters.frames_accepted));
      std::fflush(stdout);
    }
    if (s.counters.drive_faults != last_faults) {
      std::fprintf(stderr,
                   "coverbal-target: drive fault: %s; the arms are stopped until the drives are "
                   "ok and a STOP acknowledges it\n",
                   app.faultReason().c_str());
      last_faults = s.counters.drive_faults;
    }
    last = s.state;
    if (run_until > 0 && monotonicNs() >= run_until) break;
    sig = waitSignal(signals, 50);
  }

  if (sig != 0)
    std::printf("coverbal-target: %s: stopping\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
  const ShutdownReport r = app.shutdown();
  const ControllerStatus s = app.status();
  std::printf(
      "coverbal-target: stopped: arms %s, drives %s; %llu ticks, %llu overruns, %llu frames "
      "accepted, %llu stream timeouts, %llu drive faults\n",
      r.held ? "held" : "not held", r.drives_stopped ? "quick-stopped" : "NOT confirmed stopped",
      static_cast<unsigned long long>(s.counters.ticks),
      static_cast<unsigned long long>(app.missedTicks()),
      static_cast<unsigned long long>(s.counters.frames_accepted),
      static_cast<unsigned long long>(s.counters.stream_timeouts),
      static_cast<unsigned long long>(s.counters.drive_faults));
  std::fflush(stdout);
  if (!r.drives_stopped) {
    std::fprintf(stderr,
                 "coverbal-target: error: not every drive confirmed the quick stop; check the "
                 "drives before approaching the robot\n");
    return kExitRuntime;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  const ParseResult p = parseTargetOptions(std::vector<std::string>(argv + 1, argv + argc));
  if (!p.error.empty()) {
    std::fprintf(stderr, "coverbal-target: error: %s\n\n%s", p.error.c_str(),
                 targetUsage().c_str());
    return kExitUsage;
  }
  if (p.options.help) {
    std::printf("%s", targetUsage().c_str());
    return kExitOk;
  }
  // Before any thread exists (DDS, RT): every thread inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  TargetApp app(p.options);
  try {
    app.configure();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal-target: error: %s\n", e.what());
    return kExitUsage;
  }
  // What loading the body approximated (collision geometry), once; a --sim plant loads it again
  // and says nothing.
  for (const auto& w : app.model().warnings())
    std::fprintf(stderr, "coverbal-target: %s\n", w.c_str());
  try {
    return run(app, signals);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal-target: error: %s\n", e.what());
    return kExitRuntime;
  }
}
