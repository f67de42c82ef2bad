// coverbal-target's command line and configuration errors, run as the user runs it: exit code
// 2 and a message naming the file or option for anything the user must fix, 1 for a runtime
// failure (a CAN interface that does not exist), 0 for --help.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "shared/config/hardware_config.hpp"
#include "tests/support/process.hpp"

namespace coverbal::target {
namespace {

namespace fs = std::filesystem;
using testing::runProcess;

testing::ProcessResult runTarget(std::vector<std::string> args) {
  args.insert(args.begin(), COVERBAL_TARGET_BIN);
  // stdout and stderr together: the error messages are on stderr.
  return runProcess(args, {}, std::chrono::seconds(60), true);
}

class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("coverbal-cli-" + std::to_string(getpid()))) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string write(const std::string& name, const std::string& text) const {
    const fs::path p = path_ / name;
    std::ofstream(p) << text;
    return p.string();
  }

 private:
  fs::path path_;
};

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(CoverbalTargetCli, HelpPrintsUsageAndExitsZero) {
  const auto r = runTarget({"--help"});
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_NE(r.out.find("usage: coverbal-target"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--hardware FILE"), std::string::npos) << r.out;
}

TEST(CoverbalTargetCli, BadOptionsExitTwoWithTheReason) {
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--frobnicate"},
                                               {"--rate", "fast"},
                                               {"--urdf"},
                                               {"--virtual-can", "--sim"}}) {
    const auto r = runTarget(args);
    EXPECT_EQ(r.exit_code, 2) << args[0] << ": " << r.out;
    const auto error = r.out.find("coverbal-target: error: ");
    ASSERT_NE(error, std::string::npos) << r.out;
    EXPECT_NE(r.out.find(args[0], error), std::string::npos) << r.out.substr(0, 200);
    EXPECT_NE(r.out.find("usage:"), std::string::npos);
  }
}

TEST(CoverbalTargetCli, MissingFilesExitTwoNamingTheFile) {
  struct Case {
    std::vector<std::string> args;
    std::string file;
  };
  for (const Case& c :
       {Case{{"--urdf", "/nonexistent/robot.urdf"}, "/nonexistent/robot.urdf"},
        Case{{"--hardware", "/nonexistent/hw.json"}, "/nonexistent/hw.json"},
        Case{{"--dds", "/nonexistent/net.xml", "--virtual-can"}, "/nonexistent/net.xml"}}) {
    const auto r = runTarget(c.args);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_NE(r.out.find(c.args[0] + " '" + c.file + "': no such file"), std::string::npos)
        << r.out;
  }
}

TEST(CoverbalTargetCli, BrokenFilesExitTwoWithFileAndLine) {
  TempDir dir;
  const std::string hw = dir.write("broken.hardware.json", "{\n  \"robot\": \"x\",\n  oops\n}\n");
  auto r = runTarget({"--hardware", hw});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(hw + ":3"), std::string::npos) << r.out;

  const std::string urdf = dir.write("broken.urdf", "<robot name=\"x\"><link name=\"a\">\n");
  r = runTarget({"--urdf", urdf});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(urdf), std::string::npos) << r.out;

  // A hardware file that does not match the URDF (a joint without a drive).
  std::string text = readFile(config::referenceHardwarePath());
  const auto at = text.find("\"head_tilt\"", text.find("\"buses\""));
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 11, "\"no_such_joint\"");
  const std::string mismatch = dir.write("mismatch.hardware.json", text);
  r = runTarget({"--hardware", mismatch, "--virtual-can"});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find(mismatch), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("no_such_joint"), std::string::npos) << r.out;
}

TEST(CoverbalTargetCli, MissingCanInterfaceIsARuntimeFailureThatSuggestsVirtualCan) {
  // The reference hardware file with CAN interfaces no machine has.
  TempDir dir;
  std::string text = readFile(config::referenceHardwarePath());
  for (const char* bus : {"\"can0\"", "\"can1\"", "\"can2\""})
    if (const auto p = text.find(bus); p != std::string::npos)
      text.replace(p, 6, std::string("\"cvx") + bus[4] + "\"");
  const std::string hw = dir.write("nocan.hardware.json", text);
  const auto r = runTarget({"--hardware", hw, "--priority", "0", "--no-mlock"});
  EXPECT_EQ(r.exit_code, 1) << r.out;
  EXPECT_NE(r.out.find("cvx0"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("--virtual-can"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace coverbal::target
