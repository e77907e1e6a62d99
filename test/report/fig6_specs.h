// Histograms shaped like the paper's Table I (mean, std of man and auto per measure; 867 man and
// 82052 auto samples, angles folded at 0): the Fig. 6 input of the figure tests and benchmark.
#pragma once

#include <cmath>
#include <vector>

#include "trailpatch/report/figures.h"
#include "trailpatch/util/random.h"

namespace trailpatch::test {

inline std::vector<HistogramFigureSpec> PaperShapedFig6Specs(Rng* rng) {
  struct M {
    const char* name;
    const char* unit;
    double man_mu, man_sd, auto_mu, auto_sd;
    bool angle;
  };
  const M measures[4] = {{"DoN", "deg", 4.95, 3.45, 3.65, 2.85, true},
                         {"DoNG", "deg", 12.34, 7.54, 13.40, 8.08, true},
                         {"kmin", "1/m", -1.91, 3.89, -1.14, 1.75, false},
                         {"kmax", "1/m", 4.62, 5.02, 1.32, 1.76, false}};
  std::vector<HistogramFigureSpec> specs;
  for (const M& m : measures) {
    HistogramFigureSpec s;
    s.title = m.name;
    s.unit = m.unit;
    for (int i = 0; i < 867; ++i) {
      const double v = rng->Normal(m.man_mu, m.man_sd);
      s.man.push_back(m.angle ? std::abs(v) : v);
    }
    for (int i = 0; i < 82052; ++i) {
      const double v = rng->Normal(m.auto_mu, m.auto_sd);
      s.automatic.push_back(m.angle ? std::abs(v) : v);
    }
    specs.push_back(std::move(s));
  }
  return specs;
}

}  // namespace trailpatch::test
