// Nearest-rank percentile of benchmark samples (p in [0, 1]; 0 for no samples), shared by the
// DDS benchmarks so their medians and p99s are computed alike.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace coverbal::bench {

inline double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i =
      std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size() - 1) + 0.5));
  return v[i];
}

}  // namespace coverbal::bench
