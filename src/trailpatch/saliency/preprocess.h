// Stage I of the automatic pipeline (paper Sec. III, steps 2-4): depth -> bilateral-filtered
// full-resolution organized cloud C (steps 2-3) and its 2x2 median-downsampled cloud D (step 4).
// C feeds the neighbourhood search of step 11; D feeds stages II and III.
#pragma once

#include <string>

#include "trailpatch/codec/image.h"
#include "trailpatch/util/option_table.h"
#include "trailpatch/saliency/bilateral.h"
#include "trailpatch/saliency/downsample.h"
#include "trailpatch/sensor/intrinsics.h"
#include "trailpatch/sensor/organized_cloud.h"

namespace trailpatch {

// Which depth stage IV (steps 11-15: neighbourhood and fit) reads.
enum class PatchCloud {
  kFiltered,  // C: the stage I bilateral-filtered depth (the paper).
  kRaw,       // The input depth, unfiltered (the accurate profile: the 15 px filter flattens
              // convex tops and bends the normals near them).
};
const char* PatchCloudName(PatchCloud c);  // "filtered", "raw"
bool ParsePatchCloud(const std::string& name, PatchCloud* c);

struct PreprocessOptions {
  BilateralOptions bilateral;    // Step 3.
  DownsampleOptions downsample;  // Step 4.
  bool Check(std::string* why = nullptr) const;
  static const OptionTableOf<PreprocessOptions>& Table();  // Names, units, ranges (util/option_table.h).
};

struct PreprocessedFrame {
  Intrinsics intrinsics;       // Of C (the input's).
  DepthImage depth_m;          // C's depth after the bilateral filter [m], NaN invalid.
  OrganizedCloud cloud;        // C: depth_m back-projected (step 2 + 3); see full_cloud.
  Intrinsics down_intrinsics;  // Of D (downsample.h: fx / 2, (cx - 0.5) / 2).
  DepthImage down_depth_m;     // D's depth [m], NaN invalid.
  OrganizedCloud down_cloud;   // D: down_depth_m back-projected with down_intrinsics (step 4).
};

// Throws Error for bad options or when depth's size differs from the intrinsics'.
PreprocessedFrame Preprocess(const DepthImage& depth, const Intrinsics& intrinsics,
                             const PreprocessOptions& options = {});
// Same, reusing the buffers of *out (for per-frame loops). With full_cloud false, C is not
// back-projected (out->cloud is left empty): for callers that read C from depth_m, as the
// pipeline's neighbourhood search does (FindNeighbourhood's depth-image overload).
void Preprocess(const DepthImage& depth, const Intrinsics& intrinsics,
                const PreprocessOptions& options, PreprocessedFrame* out, bool full_cloud = true);

}  // namespace trailpatch
