// Every parameter of the automatic salient-patch pipeline (paper Sec. III, steps 1-15) in one
// struct. Loadable from a JSON config that rejects unknown keys; a thresholds file written by
// `trailpatch thresholds` replaces phi_d, phi_g, kappa_min, kappa_max.
//
// Two profiles (`"profile"` in a config, `--profile` on the commands):
//   accurate (the default)  the paper's stages I-III and parameters, but stage IV fits the patch
//                           to the unfiltered depth (the bilateral filter's 15 px flatten convex
//                           tops and bend normals near them; it stays where it belongs, in the
//                           stage III normals), 100 points (n_f, AccurateNeighbourhoodOptions),
//                           each its 5x5 discontinuity-preserving mean (patch_smoothing_px 2),
//                           with the vertex on the seed's (the footstep's) viewing ray
//                           (CenterMode::kRay) and the quartic jet of the surface there under a
//                           3 cm Gaussian kernel (fit.surface_order 4, fit.ray_kernel_m), its
//                           second pass robust to points the first jet does not describe
//                           (fit.robust_c 3: another stone, the far side of a ledge), so a
//                           patch describes the ground where the foot is, also where its
//                           curvature changes across the foot;
//   paper                   exactly the paper's method as this project built it first: stage IV
//                           on the filtered cloud C, the vertex on the centroid's normal line
//                           (refined to a free vertex only where significantly better:
//                           CenterMode::kAuto). Reproduces the paper's Table I procedure.
#pragma once

#include <cstdint>
#include <string>

#include "trailpatch/patch/fit.h"
#include "trailpatch/saliency/neighbourhood.h"
#include "trailpatch/saliency/preprocess.h"
#include "trailpatch/saliency/saliency.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

struct PipelineOptions {
  // The profile these options started from ("accurate" or "paper"; see above). Informative once
  // fields were overridden: ToJson writes every resolved field beside it.
  std::string profile = "accurate";
  PreprocessOptions preprocess;         // Stage I: steps 3-4.
  SaliencyOptions saliency;             // Stages II-III: steps 5-9 (phi_d = 15, phi_g = 35 deg).
  int max_seeds = 100;                  // n_s, step 10.
  // Step 11 (r = 0.10 m; n_f = 100, the paper profile: 50).
  NeighbourhoodOptions neighbourhood = AccurateNeighbourhoodOptions();
  PatchCloud patch_cloud = PatchCloud::kRaw;  // Steps 11-15 read this depth (preprocess.h).
  // [px] FindNeighbourhood's smoothing_px (saliency/neighbourhood.h): the step-11 points' light
  // smoothing, a 5x5 discontinuity-preserving mean depth; 0: none (paper).
  int patch_smoothing_px = kAccurateSmoothingPx;
  FitOptions fit = AccurateFitOptions();  // Step 12 (centre kRay; the paper profile: kAuto).
  ValidationOptions validation;         // Steps 13-15 (kappa: patch/thresholds.h; d_max 0.01 m).
  uint64_t seed = 1;                    // Steps 10-11 randomness (deterministic per frame).

  // The options of a profile: "accurate" (the default-constructed options) or "paper". Throws
  // Error for another name.
  static PipelineOptions ForProfile(const std::string& name);
  static bool IsProfile(const std::string& name);  // "accurate" or "paper".

  bool Check(std::string* why = nullptr) const;
  static const OptionTableOf<PipelineOptions>& Table();  // Names, units, ranges; the config keys.
  // Every resolved value (written into each output so a result says how it was made).
  Json ToJson() const;
  // Overrides the fields present in `j`; unknown keys are errors naming the key. A "profile" key
  // first resets every field to that profile's, then the object's other keys apply.
  void UpdateFromJson(const JsonReader& j);
  static PipelineOptions FromJsonFile(const std::string& path);
};

// Sets phi_d, phi_g (saliency) and kappa_min, kappa_max (validation) of `options`.
void ApplyThresholds(const Thresholds& thresholds, PipelineOptions* options);

// A thresholds file as `trailpatch thresholds` writes it: the values and where they came from.
struct ThresholdsFile {
  Thresholds values;
  Json source = Json::object();

  Json ToJson() const;  // {"don_max_deg", "dong_max_deg", "kmin_min", "kmax_max", "source"}.
  // Throws Error naming the file and the field; its "statistics" are accepted and ignored.
  static ThresholdsFile Read(const std::string& path);
  static ThresholdsFile FromJson(const JsonReader& j);  // The same checks, errors naming j's file.
};

}  // namespace trailpatch
