#include "host/cli/commands.hpp"

namespace coverbal::cli {

const std::vector<Command>& commands() {
  static const std::vector<Command> table = {
      {"perform",
       "perform a MURML utterance on the simulated robot (or a coverbal-target): speech, motion, "
       "plots, sync",
       runPerform},
      {"calibrate",
       "measure the forward model's servo lag and rest arrival on a robot (sim or "
       "coverbal-target) and write its calibration file",
       runCalibrate},
      {"robot", "load a URDF and hardware file and print the chains, limits and capsules",
       runRobot},
      {"check",
       "check MURML files (errors as file:line:col); --dump prints the parsed tree as JSON",
       runCheck},
      {"say", "synthesise speech with espeak-ng, print its word/marker timeline, write WAV or play",
       runSay},
      {"buses", "print the CAN buses of a hardware file and check their worst-case load", runBuses},
      {"analyze",
       "analyse the study's questionnaire: M (SD) per condition, t-tests, tables, bar chart",
       runAnalyze},
      {"plan", "schedule a MURML utterance (speech, chunks, gesture phases) and print its timeline",
       runPlan},
      {"study", "the kitchen study's scenario: check it against its MURML, plan a condition",
       runStudy},
  };
  return table;
}

}  // namespace coverbal::cli
