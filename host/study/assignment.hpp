// Who is in which condition: the study's assignment of participants to conditions, made before
// the first session and kept (the paper: 60 participants, 20 per condition, randomly assigned,
// gender-balanced). Blocked randomisation, per stratum: each stratum's participants are taken in
// blocks of one per condition, each block a random permutation of the conditions — so every
// stratum and the whole study have equal counts, and a study stopped early is still nearly
// balanced. Reproducible: the same options and seed give the same file on every machine
// (conditions::splitmix64 and Fisher–Yates).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace coverbal::study {

struct AssignmentOptions {
  int participants = 0;
  int conditions = 3;
  std::uint64_t seed = 0;
  // Strata to balance over (e.g. {"female", "male"} for --balance gender); empty: one.
  std::vector<std::string> strata;
};

struct Assignment {
  struct Row {
    std::string participant;  // "P07"; with strata, the stratum's initial ("F07", "M07")
    std::string stratum;      // empty without strata
    int condition = 1;        // 1-based, the paper's numbering
    int block = 1;            // 1-based, within the stratum
  };
  AssignmentOptions options;
  std::vector<Row> rows;  // by stratum, then participant number
  const Row* find(const std::string& participant) const;
};

// Throws std::invalid_argument for counts that cannot be balanced (participants not a multiple
// of strata × conditions), fewer than 2 conditions, duplicate or empty strata.
Assignment assign(const AssignmentOptions& options);

// The file: comment lines naming how it was made (the command's options), then CSV
// `participant,stratum,condition,block`. Conditions are written by name where there are the
// kitchen study's three (unimodal, congruent, incongruent), else by number.
std::string toCsv(const Assignment& a);
// Reads that file; throws std::runtime_error "path:line: what was expected".
Assignment readAssignment(const std::string& path);

// "unimodal" for 1 of 3, …; the number otherwise.
std::string conditionLabel(int condition, int conditions);

}  // namespace coverbal::study
