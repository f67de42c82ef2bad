#include "host/study/assignment.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "host/conditions/conditions.hpp"
#include "host/study/questionnaire.hpp"

namespace coverbal::study {

namespace {

// Participant id prefixes: "P" without strata; the strata's initials where they differ, else
// their whole names.
std::vector<std::string> prefixes(const std::vector<std::string>& strata) {
  if (strata.empty()) return {"P"};
  std::vector<std::string> out;
  std::set<char> initials;
  for (const auto& s : strata)
    initials.insert(static_cast<char>(std::toupper(static_cast<unsigned char>(s[0]))));
  for (const auto& s : strata)
    out.push_back(
        initials.size() == strata.size()
            ? std::string(1, static_cast<char>(std::toupper(static_cast<unsigned char>(s[0]))))
            : s + "-");
  return out;
}

std::string number(int k, int of) {
  const int width = std::max(2, static_cast<int>(std::to_string(of).size()));
  std::string n = std::to_string(k);
  return std::string(static_cast<std::size_t>(std::max(0, width - static_cast<int>(n.size()))),
                     '0') +
         n;
}

}  // namespace

std::string conditionLabel(int condition, int conditions) {
  if (conditions == kNumConditions && condition >= 1 && condition <= kNumConditions)
    return kConditionNames[static_cast<std::size_t>(condition - 1)];
  return std::to_string(condition);
}

const Assignment::Row* Assignment::find(const std::string& participant) const {
  for (const Row& r : rows)
    if (r.participant == participant) return &r;
  return nullptr;
}

Assignment assign(const AssignmentOptions& o) {
  if (o.conditions < 2 || o.conditions > 9) throw std::invalid_argument("--conditions takes 2..9");
  std::set<std::string> seen;
  for (const auto& s : o.strata)
    if (s.empty() || !seen.insert(s).second || s.find_first_of(",\n\r\"") != std::string::npos)
      throw std::invalid_argument("strata must be distinct non-empty names without commas");
  const int strata = std::max<int>(1, static_cast<int>(o.strata.size()));
  if (o.participants <= 0 || o.participants % (strata * o.conditions) != 0)
    throw std::invalid_argument(
        std::to_string(o.participants) + " participants cannot be balanced over " +
        std::to_string(strata) + (strata == 1 ? " stratum" : " strata") + " and " +
        std::to_string(o.conditions) + " conditions: give a positive multiple of " +
        std::to_string(strata * o.conditions));
  Assignment a;
  a.options = o;
  std::uint64_t state = o.seed;
  const int per_stratum = o.participants / strata;
  const std::vector<std::string> pre = prefixes(o.strata);
  for (int s = 0; s < strata; ++s) {
    for (int b = 0; b < per_stratum / o.conditions; ++b) {
      std::vector<int> block(static_cast<std::size_t>(o.conditions));
      for (int c = 0; c < o.conditions; ++c) block[static_cast<std::size_t>(c)] = c + 1;
      for (std::size_t i = 0; i + 1 < block.size(); ++i) {
        const std::size_t j =
            i + static_cast<std::size_t>(conditions::splitmix64(state) % (block.size() - i));
        std::swap(block[i], block[j]);
      }
      for (int k = 0; k < o.conditions; ++k) {
        Assignment::Row r;
        const int n = b * o.conditions + k + 1;
        r.participant = pre[static_cast<std::size_t>(s)] + number(n, per_stratum);
        r.stratum = o.strata.empty() ? "" : o.strata[static_cast<std::size_t>(s)];
        r.condition = block[static_cast<std::size_t>(k)];
        r.block = b + 1;
        a.rows.push_back(std::move(r));
      }
    }
  }
  return a;
}

std::string toCsv(const Assignment& a) {
  std::ostringstream o;
  o << "# coverbal study assign --participants " << a.options.participants << " --conditions "
    << a.options.conditions << " --seed " << a.options.seed;
  if (!a.options.strata.empty()) {
    o << " --strata ";
    for (std::size_t i = 0; i < a.options.strata.size(); ++i)
      o << (i ? "," : "") << a.options.strata[i];
  }
  o << "\n# blocked randomisation per stratum, blocks of " << a.options.conditions
    << " (one per condition); conditions numbered as in the paper\n";
  o << "participant,stratum,condition,block\n";
  for (const auto& r : a.rows)
    o << r.participant << "," << r.stratum << ","
      << conditionLabel(r.condition, a.options.conditions) << "," << r.block << "\n";
  return o.str();
}

Assignment readAssignment(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": error: cannot open the assignment file");
  Assignment a;
  std::string line;
  int no = 0;
  bool header = false;
  std::set<std::string> ids;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(path + ":" + std::to_string(no) + ": error: " + what);
  };
  while (std::getline(in, line)) {
    ++no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    if (line[0] == '#') {
      const auto at = line.find("--conditions ");
      if (at != std::string::npos) a.options.conditions = std::atoi(line.c_str() + at + 13);
      continue;
    }
    if (!header) {
      if (line != "participant,stratum,condition,block")
        fail("expected the header participant,stratum,condition,block");
      header = true;
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f.size() != 4)
      fail("expected 4 fields (participant,stratum,condition,block), got " +
           std::to_string(f.size()));
    Assignment::Row r;
    r.participant = f[0];
    r.stratum = f[1];
    if (r.participant.empty()) fail("empty participant id");
    if (!ids.insert(r.participant).second) fail("participant '" + r.participant + "' twice");
    const auto c = a.options.conditions == kNumConditions ? parseCondition(f[2]) : std::nullopt;
    if (c) {
      r.condition = *c + 1;
    } else {
      char* end = nullptr;
      const long v = std::strtol(f[2].c_str(), &end, 10);
      if (end == f[2].c_str() || *end != '\0' || v < 1 || v > a.options.conditions)
        fail(
            "condition '" + f[2] + "': expected 1.." + std::to_string(a.options.conditions) +
            (a.options.conditions == kNumConditions ? " or unimodal, congruent, incongruent" : ""));
      r.condition = static_cast<int>(v);
    }
    r.block = std::atoi(f[3].c_str());
    a.rows.push_back(std::move(r));
  }
  if (!header) throw std::runtime_error(path + ": error: no assignment in the file");
  a.options.participants = static_cast<int>(a.rows.size());
  return a;
}

}  // namespace coverbal::study
