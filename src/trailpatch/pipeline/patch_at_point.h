// Stage IV at one point (paper steps 11-15), the one function that makes a patch: the
// neighbourhood of the point in the full-resolution depth (step 11), the fit with its vertex on
// the anchor's viewing ray (step 12; CenterMode::kRay, else the fit's own vertex model), the
// validation (steps 13-15) and the patch's DoNG. `auto` calls it at each salient seed, `human`
// and the annotator's preview at each footstep, so the two kinds of patch are made alike.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "trailpatch/patch/fit.h"
#include "trailpatch/patch/status.h"
#include "trailpatch/pipeline/options.h"
#include "trailpatch/saliency/neighbourhood.h"
#include "trailpatch/sensor/frame.h"

namespace trailpatch {

struct PatchAtPointOptions {
  NeighbourhoodOptions neighbourhood;  // Step 11 (r, n_f).
  int smoothing_px = 0;                // [px] The step-11 points' smoothing (neighbourhood.h).
  FitOptions fit;                      // Step 12.
  ValidationOptions validation;        // Steps 13-15.
};

struct PointPatch {
  int neighbourhood_points = 0;  // Step 11's; 0: no valid point near the centre.
  PatchFit fit;                  // status kOk: a valid patch; else the step that failed.
  // The fit produced a patch (valid or rejected by steps 13-15; not a failed fit).
  bool has_patch = false;
  bool has_patch_dong = false;  // has_patch and gravity known.
  double patch_dong_deg = 0;    // [deg] angle(patch normal, -g): the patch DoNG.
};

// Stage IV's options within the pipeline's (the neighbourhood's seed is the pipeline's seed):
// the same for auto's seeds and for footsteps.
PatchAtPointOptions StageFourOptions(const PipelineOptions& options);

// `centre`: the point the neighbourhood grows from (camera frame [m]); `anchor`: a point of the
// ray the vertex lies on (the seed's point, or the footstep pixel's ray); `gravity_in_cam`: unit,
// or NaN when unknown (no patch DoNG then); `stream`: the neighbourhood's random stream.
// `scratch` (may be null) is reused for the points, for per-frame loops.
PointPatch PatchAtPoint(const DepthImage& depth, const Intrinsics& intrinsics,
                        const Eigen::Vector3f& centre, const Eigen::Vector3d& anchor,
                        const Eigen::Vector3d& gravity_in_cam, uint64_t stream,
                        const PatchAtPointOptions& options,
                        std::vector<Eigen::Vector3d>* scratch = nullptr);

}  // namespace trailpatch
