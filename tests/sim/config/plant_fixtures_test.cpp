// The plant-variant sim configs in tests/fixtures/plants/: each loads with sim::loadSimConfig and
// changes exactly what its name promises, every other parameter being the default; each says in
// its _comment what it is. The folder holds exactly the variants listed here.
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <string>

#include "shared/util/json.hpp"
#include "sim/config/sim_config.hpp"

#ifndef COVERBAL_FIXTURES_DIR
#error "COVERBAL_FIXTURES_DIR must be defined by the build"
#endif

namespace coverbal::sim {
namespace {

const std::string kPlantsDir = std::string(COVERBAL_FIXTURES_DIR) + "/plants";

void servoBandwidth(SimConfig& c, double hz) {
  c.arm.bandwidth_hz = c.hand.bandwidth_hz = c.head.bandwidth_hz = hz;
}
void servoFeedforward(SimConfig& c, double kff) {
  c.arm.velocity_feedforward = c.hand.velocity_feedforward = c.head.velocity_feedforward = kff;
}

// File name -> what it promises, applied to the built-in defaults.
const std::map<std::string, std::function<void(SimConfig&)>>& variants() {
  static const std::map<std::string, std::function<void(SimConfig&)>> v{
      {"bandwidth_3hz.json", [](SimConfig& c) { servoBandwidth(c, 3.0); }},
      {"bandwidth_10hz.json", [](SimConfig& c) { servoBandwidth(c, 10.0); }},
      {"feedforward_0.json", [](SimConfig& c) { servoFeedforward(c, 0.0); }},
      {"feedforward_0_7.json", [](SimConfig& c) { servoFeedforward(c, 0.7); }},
      {"latency_3_sync.json", [](SimConfig& c) { c.command_latency_sync_periods = 3; }},
      {"latency_5_sync.json", [](SimConfig& c) { c.command_latency_sync_periods = 5; }},
      {"slow_combined.json",
       [](SimConfig& c) {
         servoBandwidth(c, 3.0);
         servoFeedforward(c, 0.0);
         c.command_latency_sync_periods = 5;
       }},
      {"fast_combined.json",
       [](SimConfig& c) {
         servoBandwidth(c, 10.0);
         servoFeedforward(c, 0.7);
         c.command_latency_sync_periods = 1;
       }},
  };
  return v;
}

TEST(PlantFixtures, TheFolderHoldsExactlyTheListedVariants) {
  std::set<std::string> on_disk, listed;
  for (const auto& e : std::filesystem::directory_iterator(kPlantsDir))
    if (e.path().extension() == ".json") on_disk.insert(e.path().filename().string());
  for (const auto& [name, _] : variants()) listed.insert(name);
  EXPECT_EQ(on_disk, listed) << kPlantsDir;
}

TEST(PlantFixtures, EachChangesExactlyWhatItsNamePromises) {
  for (const auto& e : std::filesystem::directory_iterator(kPlantsDir)) {
    if (e.path().extension() != ".json") continue;
    const std::string name = e.path().filename().string();
    SCOPED_TRACE(name);
    const auto it = variants().find(name);
    ASSERT_NE(it, variants().end()) << "no expectation for " << name;
    SimConfig loaded = loadSimConfig(e.path().string());
    EXPECT_EQ(loaded.source, e.path().string());
    SimConfig expected;
    it->second(expected);
    // The promised fields one by one (readable failures), then every parameter at once.
    EXPECT_EQ(loaded.command_latency_sync_periods, expected.command_latency_sync_periods);
    for (const auto* group : {"arm", "hand", "head"}) {
      const std::string g = group;
      const ServoTuning& l = g == "arm" ? loaded.arm : g == "hand" ? loaded.hand : loaded.head;
      const ServoTuning& x = g == "arm"    ? expected.arm
                             : g == "hand" ? expected.hand
                                           : expected.head;
      EXPECT_EQ(l.bandwidth_hz, x.bandwidth_hz) << g;
      EXPECT_EQ(l.velocity_feedforward, x.velocity_feedforward) << g;
    }
    loaded.source = expected.source;
    EXPECT_EQ(describe(loaded), describe(expected));
  }
}

TEST(PlantFixtures, EachSaysWhatItIsInItsComment) {
  for (const auto& [name, _] : variants()) {
    SCOPED_TRACE(name);
    const json::Value root = json::parseFile(kPlantsDir + "/" + name);
    const json::Value* comment = root.find("_comment");
    ASSERT_NE(comment, nullptr);
    ASSERT_TRUE(comment->isString());
    EXPECT_GT(comment->asString().size(), 60u);
    EXPECT_NE(comment->asString().find("Why:"), std::string::npos);
  }
}

}  // namespace
}  // namespace coverbal::sim
