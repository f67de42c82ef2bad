// The table of `coverbal` subcommands. Exit codes: 0 success, 1 the job failed (bad input,
// failed check), 2 usage error.
#pragma once

#include <string>
#include <vector>

namespace coverbal::cli {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>& args);
};

const std::vector<Command>& commands();

int runRobot(const std::vector<std::string>& args);
int runCheck(const std::vector<std::string>& args);      // host/murml/check_command.cpp
int runSay(const std::vector<std::string>& args);        // host/speech/say_command.cpp
int runAnalyze(const std::vector<std::string>& args);    // host/study
int runPlan(const std::vector<std::string>& args);       // host/scheduler/plan_command.cpp
int runBuses(const std::vector<std::string>& args);      // host/hardware
int runStudy(const std::vector<std::string>& args);      // host/study
int runPerform(const std::vector<std::string>& args);    // host/perform/perform_command.cpp
int runCalibrate(const std::vector<std::string>& args);  // host/calibrate/calibrate_command.cpp

}  // namespace coverbal::cli
