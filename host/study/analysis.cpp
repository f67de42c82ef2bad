#include "host/study/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <boost/math/distributions/normal.hpp>

namespace coverbal::study {

namespace {

void checkOptions(const AnalysisOptions& o) {
  if (!(o.confidence > 0.0 && o.confidence < 1.0))
    throw std::invalid_argument("the confidence level must lie in (0, 1), e.g. 0.95");
  if (!(o.variance_alpha > 0.0 && o.variance_alpha < 1.0))
    throw std::invalid_argument("the variance-test level must lie in (0, 1), e.g. 0.05");
}

PairComparison compare(int a, int b, const GroupSummary& ga, const GroupSummary& gb,
                       const AnalysisOptions& o) {
  PairComparison pc;
  pc.a = a;
  pc.b = b;
  pc.student = studentTTest(ga, gb, o.confidence);
  pc.welch = welchTTest(ga, gb, o.confidence);
  const double na = ga.n, nb = gb.n;
  if (ga.n >= 2 && gb.n >= 2) {
    const double pooled =
        std::sqrt(((na - 1.0) * ga.sd * ga.sd + (nb - 1.0) * gb.sd * gb.sd) / (na + nb - 2.0));
    if (pooled > 0.0) {
      pc.d_valid = true;
      pc.d = (ga.mean - gb.mean) / pooled;
      const double se = std::sqrt((na + nb) / (na * nb) + pc.d * pc.d / (2.0 * (na + nb)));
      const double z = boost::math::quantile(boost::math::normal(), 0.5 + 0.5 * o.confidence);
      pc.d_ci_low = pc.d - z * se;
      pc.d_ci_high = pc.d + z * se;
    }
  }
  return pc;
}

// Holm's step-down correction over one item's comparisons: the k-th smallest of m p values is
// multiplied by m − k + 1, kept monotone, capped at 1.
void holm(std::vector<PairComparison>& pairs) {
  std::vector<std::size_t> order(pairs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) {
    return pairs[x].reported().p < pairs[y].reported().p;
  });
  double running = 0.0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double adj =
        std::min(1.0, static_cast<double>(order.size() - k) * pairs[order[k]].reported().p);
    running = std::max(running, adj);
    pairs[order[k]].p_holm = running;
  }
}

}  // namespace

Analysis analyze(const Responses& responses, const AnalysisOptions& options) {
  checkOptions(options);
  Analysis an;
  an.from_raw = true;
  an.options = options;
  an.participants = responses.participants;
  const Summaries s = summarize(responses);
  for (std::size_t i = 0; i < s.items.size(); ++i) {
    ItemAnalysis ia;
    ia.item = s.items[i];
    ia.groups = s.groups[i];
    for (const auto& [a, b] : kPairs) {
      const auto& ga = ia.groups[static_cast<std::size_t>(a)];
      const auto& gb = ia.groups[static_cast<std::size_t>(b)];
      if (!ga || !gb) continue;
      PairComparison pc = compare(a, b, *ga, *gb, options);
      pc.variance = brownForsythe({responses.values[i][static_cast<std::size_t>(a)],
                                   responses.values[i][static_cast<std::size_t>(b)]});
      // Without a valid variance test (a group of one) neither t-test is valid either; Welch's is
      // the safe default to name.
      pc.chosen = pc.variance->valid && pc.variance->p >= options.variance_alpha
                      ? ChosenTest::kStudent
                      : ChosenTest::kWelch;
      ia.pairs.push_back(pc);
    }
    holm(ia.pairs);
    an.items.push_back(std::move(ia));
  }
  return an;
}

Analysis analyze(const Summaries& summaries, const AnalysisOptions& options) {
  checkOptions(options);
  Analysis an;
  an.from_raw = false;
  an.options = options;
  for (std::size_t i = 0; i < summaries.items.size(); ++i) {
    ItemAnalysis ia;
    ia.item = summaries.items[i];
    ia.groups = summaries.groups[i];
    for (const auto& [a, b] : kPairs) {
      const auto& ga = ia.groups[static_cast<std::size_t>(a)];
      const auto& gb = ia.groups[static_cast<std::size_t>(b)];
      if (!ga || !gb) continue;
      PairComparison pc = compare(a, b, *ga, *gb, options);
      pc.chosen = ChosenTest::kBoth;
      ia.pairs.push_back(pc);
    }
    holm(ia.pairs);
    an.items.push_back(std::move(ia));
  }
  return an;
}

}  // namespace coverbal::study
