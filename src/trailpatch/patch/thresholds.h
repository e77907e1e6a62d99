// Sec. IV-B: the four thresholds a salient, valid patch meets: phi_d (step 8, DoN), phi_g
// (step 9, DoNG), kappa_min and kappa_max (step 13, curvature). Their defaults are the paper's,
// and this is the one place they are written: SaliencyOptions and ValidationOptions start from
// them, `trailpatch thresholds` computes new ones from human patches (study/table1.h) and a
// thresholds file (pipeline/options.h ThresholdsFile) carries them to `auto`.
#pragma once

namespace trailpatch {

struct Thresholds {
  double don_max_deg = 15.0;   // [deg] phi_d.
  double dong_max_deg = 35.0;  // [deg] phi_g.
  double kmin_min = -13.6;     // [1/m] kappa_min.
  double kmax_max = 19.7;      // [1/m] kappa_max.
};

}  // namespace trailpatch
