#include "target/app/target_options.hpp"

#include <gtest/gtest.h>

namespace coverbal::target {
namespace {

TEST(TargetOptions, DefaultsAreTheRobotWithRealtimeScheduling) {
  const ParseResult r = parseTargetOptions({});
  ASSERT_TRUE(r.error.empty()) << r.error;
  EXPECT_EQ(r.options.drives, DriveMode::kSocketCan);
  EXPECT_TRUE(r.options.urdf_path.empty());
  EXPECT_EQ(r.options.priority, 80);
  EXPECT_TRUE(r.options.lock_memory);
  EXPECT_FALSE(r.options.dds_domain.has_value());
  EXPECT_EQ(r.options.rate_hz, 0.0);
}

TEST(TargetOptions, ParsesEveryOption) {
  const ParseResult r =
      parseTargetOptions({"--urdf",        "a.urdf",   "--hardware", "h.json",         "--dds",
                          "n.xml,s.xml",   "--domain", "7",          "--partition",    "robot1",
                          "--virtual-can", "--rate",   "500",        "--priority",     "0",
                          "--cpu",         "1",        "--no-mlock", "--boot-timeout", "4.5",
                          "--run-for",     "2",        "--quiet"});
  ASSERT_TRUE(r.error.empty()) << r.error;
  const TargetOptions& o = r.options;
  EXPECT_EQ(o.urdf_path, "a.urdf");
  EXPECT_EQ(o.hardware_path, "h.json");
  EXPECT_EQ(o.dds_profile, "n.xml,s.xml");
  EXPECT_EQ(o.dds_domain.value(), 7u);
  EXPECT_EQ(o.partition, "robot1");
  EXPECT_EQ(o.drives, DriveMode::kVirtualCan);
  EXPECT_EQ(o.rate_hz, 500.0);
  EXPECT_EQ(o.priority, 0);
  EXPECT_EQ(o.cpu, 1);
  EXPECT_FALSE(o.lock_memory);
  EXPECT_EQ(o.boot_timeout_s, 4.5);
  EXPECT_EQ(o.run_for_s, 2.0);
  EXPECT_TRUE(o.quiet);
  EXPECT_EQ(parseTargetOptions({"--sim"}).options.drives, DriveMode::kSim);
  EXPECT_TRUE(parseTargetOptions({"--help"}).options.help);
}

TEST(TargetOptions, ErrorsNameTheOptionAndWhatIsExpected) {
  struct Case {
    std::vector<std::string> args;
    std::string expect;
  };
  const Case cases[] = {
      {{"--urdf"}, "--urdf: expected a value"},
      {{"--rate", "fast"}, "--rate 'fast': expected a control rate in Hz"},
      {{"--rate", "0"}, "--rate '0'"},
      {{"--rate", "1e6"}, "10..20000"},
      {{"--domain", "233"}, "--domain '233': expected a DDS domain id 0..232"},
      {{"--priority", "100"}, "--priority '100'"},
      {{"--cpu", "-1"}, "--cpu '-1'"},
      {{"--boot-timeout", "0"}, "--boot-timeout '0'"},
      {{"--run-for", "nan"}, "--run-for 'nan'"},
      {{"--virtual-can", "--sim"}, "exclude each other"},
      {{"--frobnicate"}, "unknown option '--frobnicate'"},
  };
  for (const Case& c : cases) {
    const ParseResult r = parseTargetOptions(c.args);
    EXPECT_NE(r.error.find(c.expect), std::string::npos) << c.args[0] << ": " << r.error;
  }
}

TEST(TargetOptions, UsageListsEveryOptionAndTheExitCodes) {
  const std::string u = targetUsage();
  for (const char* o : {"--urdf", "--hardware", "--dds", "--sim", "--virtual-can", "--rate",
                        "--domain", "--partition", "--priority", "--help", "exit codes"})
    EXPECT_NE(u.find(o), std::string::npos) << o;
}

}  // namespace
}  // namespace coverbal::target
