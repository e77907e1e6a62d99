// Terrain bounds over a box: slope and Hessian, distance-aware (the ray caster's step sizes).
#include <algorithm>
#include <cmath>
#include <vector>

#include "trailpatch/synth/terrain.h"
#include "trailpatch/synth/terrain_internal.h"

namespace trailpatch {

using synth_internal::kPhiHessFactor;
using synth_internal::kPhiMax;
using synth_internal::kRockHessFactor;
using synth_internal::kRockSlopeFactor;
using synth_internal::kStepHessFactor;
using synth_internal::kStepReach;

// Distance-aware bounds over a box. For a rock, q >= dist(centre, box)^2 / a^2 =: q0 on the
// box, and the per-rock bounds of the header fall off beyond their maxima:
//   |grad b| <= 6 |H| (1 - q)^2 sqrt(q) / b      (max 1.7174 |H| / b at q = 1/5)
//   ||Hess b|| <= 6 |H| (1 - q)(1 + 3q) / b^2    (max 8 |H| / b^2 at q = 1/3)
// For a step, z >= dist(X, [x0, x1]) / w =: z0 and s' = R/(2w) sech^2 z, |s''| = R/w^2 sech^2 z
// |tanh z| (max 0.3849 R / w^2 at z = 0.6585) decrease beyond their maxima.
void Terrain::BoxBounds(double x0, double x1, double y0, double y1, double* slope, double* hess) const {
  double sl = slope_base_, he = wave_hess_bound_;
  if (!def_.profile.empty()) {
    // Header comment: Phi = min(8 Y / 15, max |y|) over the box.
    const double Y = def_.profile.cross_reach_m;
    const double phi = std::min(kPhiMax * Y, std::max(std::abs(y0), std::abs(y1)));
    const double slack = 1e-12 * (1 + profile_dz1_ + profile_dg1_ + profile_gmax_ + profile_dz2_ + profile_dg2_);
    sl += std::hypot(profile_dz1_ + profile_dg1_ * phi, profile_gmax_) + slack;
    he += std::max(profile_dz2_ + profile_dg2_ * phi + profile_dg1_, profile_dg1_ + kPhiHessFactor * profile_gmax_ / Y) +
          slack;
  }
  if (!def_.steps.empty()) {
    const double reach = kStepReach * step_max_width_;
    const auto& st = def_.steps;
    size_t j = std::lower_bound(st.begin(), st.end(), x0 - reach,
                                [](const StepEdge& e, double v) { return e.x_m < v; }) - st.begin();
    for (; j < st.size() && st[j].x_m <= x1 + reach; ++j) {
      const double w = st[j].width_m, R = std::abs(st[j].rise_m);
      const double z0 = std::max(0.0, std::max(x0 - st[j].x_m, st[j].x_m - x1)) / w;
      const double t = std::tanh(z0), sech2 = 1 - t * t;
      sl += R / (2 * w) * sech2;
      he += R / (w * w) * (z0 <= 0.6585 ? kStepHessFactor : sech2 * t);
    }
    sl += 1e-15;  // The tails of the steps beyond the reach (< 2e-17 R / w each).
    he += 1e-15;
  }
  if (!rocks_.empty()) {
    const int ix0 = std::max(0, static_cast<int>(std::floor((x0 - cell_x0_) / kRockCellM)));
    const int ix1 = std::min(ncx_ - 1, static_cast<int>(std::floor((x1 - cell_x0_) / kRockCellM)));
    const int iy0 = std::max(0, static_cast<int>(std::floor((y0 - cell_y0_) / kRockCellM)));
    const int iy1 = std::min(ncy_ - 1, static_cast<int>(std::floor((y1 - cell_y0_) / kRockCellM)));
    // The rocks whose bounding box meets the box, each once (cell lists are sorted by index).
    uint32_t local[64];
    std::vector<uint32_t> many;
    size_t count = 0;
    for (int iy = iy0; iy <= iy1; ++iy)
      for (int ix = ix0; ix <= ix1; ++ix) {
        const size_t c = size_t(iy) * ncx_ + ix;
        for (uint32_t k = cell_start_[c]; k < cell_start_[c + 1]; ++k) {
          const uint32_t i = cell_rocks_[k];
          const RockEval& r = rocks_[i];
          if (!(r.x + rock_ex_[i] >= x0 && r.x - rock_ex_[i] <= x1 && r.y + rock_ey_[i] >= y0 &&
                r.y - rock_ey_[i] <= y1))
            continue;
          if (count < 64) local[count] = i;
          else many.push_back(i);
          ++count;
        }
      }
    if (count > 64) many.insert(many.begin(), local, local + 64);
    uint32_t* begin = count > 64 ? many.data() : local;
    std::sort(begin, begin + count);
    const size_t unique = std::unique(begin, begin + count) - begin;
    for (size_t k = 0; k < unique; ++k) {
      const uint32_t i = begin[k];
      const RockEval& r = rocks_[i];
      const Rock& rock = def_.rocks[i];
      const double dx = std::max(0.0, std::max(x0 - r.x, r.x - x1));
      const double dy = std::max(0.0, std::max(y0 - r.y, r.y - y1));
      const double q0 = (dx * dx + dy * dy) / (rock.radius_major_m * rock.radius_major_m);
      if (q0 >= 1) continue;
      const double H = std::abs(rock.height_m), b = rock.radius_minor_m;
      sl += q0 <= 0.2 ? kRockSlopeFactor * H / b : 6 * H * (1 - q0) * (1 - q0) * std::sqrt(q0) / b;
      he += (q0 <= 1.0 / 3 ? kRockHessFactor : 6 * (1 - q0) * (1 + 3 * q0)) * H / (b * b);
    }
  }
  if (slope) *slope = sl;
  if (hess) *hess = he;
}

double Terrain::HessianBound(double x0, double x1, double y0, double y1) const {
  double h;
  BoxBounds(x0, x1, y0, y1, nullptr, &h);
  return h;
}

double Terrain::SlopeBound(double x0, double x1, double y0, double y1) const {
  double s;
  BoxBounds(x0, x1, y0, y1, &s, nullptr);
  return s;
}

}  // namespace trailpatch
