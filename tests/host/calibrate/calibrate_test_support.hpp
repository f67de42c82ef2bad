// Helpers of the calibrate tests (calibrate_test, calibrate_plant_test): output folders, sim
// config variants of the reference plant, the report on stdout.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "host/calibrate/calibrate.hpp"

namespace coverbal::calibrate::testing {

// A fresh folder under the test binary's output folder (COVERBAL_CALIBRATE_TEST_OUT).
inline std::filesystem::path outDir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::path(COVERBAL_CALIBRATE_TEST_OUT) / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

// The reference plant with the arm's drives changed (sim config JSON, every other field default).
inline std::string armVariant(const std::filesystem::path& dir, const std::string& name,
                              const std::string& arm, int latency_sync_periods = 1) {
  return writeFile(dir / (name + ".json"), "{\"drives\": {\"command_latency_sync_periods\": " +
                                               std::to_string(latency_sync_periods) +
                                               ", \"arm\": " + arm + "}}");
}

inline void print(const CalibrateResult& r) {
  std::printf("%s", calibrationReport(r).c_str());
}

}  // namespace coverbal::calibrate::testing
