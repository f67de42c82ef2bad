// The study's analysis: per item, descriptives per condition and the pairwise comparisons 1–2,
// 1–3, 2–3 by independent-samples t-tests. With raw answers the test is chosen per pair by a
// Brown–Forsythe test (Welch's where the variances differ at `variance_alpha`, Student's
// otherwise); with summaries only, the variance test is impossible and both are reported.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "host/study/questionnaire.hpp"
#include "host/study/t_test.hpp"

namespace coverbal::study {

enum class ChosenTest { kStudent, kWelch, kBoth };

struct PairComparison {
  int a = 0, b = 1;  // condition indices (0..2); the difference is mean(a) − mean(b)
  TTestResult student;
  TTestResult welch;
  std::optional<VarianceTestResult> variance;  // raw data only
  ChosenTest chosen = ChosenTest::kBoth;
  // Cohen's d: the difference over the pooled SD (the effect size the paper omits), with its
  // approximate CI at the analysis' confidence (Hedges & Olkin 1985: SE² = (n_a + n_b)/(n_a n_b) +
  // d²/(2 (n_a + n_b)), normal quantiles). Not valid without variance or with a group of one.
  bool d_valid = false;
  double d = 0.0, d_ci_low = 0.0, d_ci_high = 0.0;
  // The reported test's p after Holm's step-down correction over the item's comparisons (the
  // three pairs, or as many as both groups have data for).
  double p_holm = 1.0;
  // The reported test (Welch's when both are shown: it is valid either way).
  const TTestResult& reported() const { return chosen == ChosenTest::kStudent ? student : welch; }
};

struct ItemAnalysis {
  std::string item;
  std::array<std::optional<GroupSummary>, kNumConditions> groups;
  std::vector<PairComparison> pairs;  // 1–2, 1–3, 2–3 where both groups have data
};

struct AnalysisOptions {
  double confidence = 0.95;      // of the CI of the difference
  double variance_alpha = 0.05;  // Brown–Forsythe level that switches to Welch's test
};

struct Analysis {
  bool from_raw = false;
  AnalysisOptions options;
  std::array<int, kNumConditions> participants{};  // raw data: rows per condition
  std::vector<ItemAnalysis> items;
};

Analysis analyze(const Responses& responses, const AnalysisOptions& options = {});
Analysis analyze(const Summaries& summaries, const AnalysisOptions& options = {});

// The pairs in the paper's order.
inline constexpr std::array<std::array<int, 2>, 3> kPairs = {{{0, 1}, {0, 2}, {1, 2}}};

}  // namespace coverbal::study
