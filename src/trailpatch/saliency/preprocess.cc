#include "trailpatch/saliency/preprocess.h"

#include "trailpatch/util/error.h"

namespace trailpatch {

const char* PatchCloudName(PatchCloud c) {
  return c == PatchCloud::kFiltered ? "filtered" : "raw";
}

bool ParsePatchCloud(const std::string& name, PatchCloud* c) {
  if (name == "filtered") {
    *c = PatchCloud::kFiltered;
  } else if (name == "raw") {
    *c = PatchCloud::kRaw;
  } else {
    return false;
  }
  return true;
}


const OptionTableOf<PreprocessOptions>& PreprocessOptions::Table() {
  using O = PreprocessOptions;
  static const auto t = OptionTableOf<O>("preprocess")
                            .Group("bilateral", &O::bilateral, BilateralOptions::Table())
                            .Group("downsample", &O::downsample, DownsampleOptions::Table());
  return t;
}

bool PreprocessOptions::Check(std::string* why) const { return Table().Check(*this, why); }

PreprocessedFrame Preprocess(const DepthImage& depth, const Intrinsics& intrinsics,
                             const PreprocessOptions& options) {
  PreprocessedFrame out;
  Preprocess(depth, intrinsics, options, &out);
  return out;
}

void Preprocess(const DepthImage& depth, const Intrinsics& intrinsics,
                const PreprocessOptions& options, PreprocessedFrame* out, bool full_cloud) {
  ThrowIfInvalid(options, "PreprocessOptions");
  ThrowIfInvalid(intrinsics, "intrinsics");
  if (depth.width != intrinsics.width || depth.height != intrinsics.height)
    ThrowError("", 0, "depth",
               "image is " + std::to_string(depth.width) + "x" + std::to_string(depth.height) +
                   " px but the intrinsics say " + std::to_string(intrinsics.width) + "x" +
                   std::to_string(intrinsics.height));
  out->intrinsics = intrinsics;
  BilateralFilterDepth(depth, options.bilateral, &out->depth_m);  // Step 3.
  if (full_cloud) {
    BackProject(out->depth_m, intrinsics, &out->cloud);  // Step 2 on the result.
  } else {
    out->cloud = OrganizedCloud();
  }
  out->down_intrinsics = DownsampleIntrinsics(intrinsics, options.downsample);
  MedianDownsample(out->depth_m, options.downsample, &out->down_depth_m);  // Step 4.
  BackProject(out->down_depth_m, out->down_intrinsics, &out->down_cloud);
}

}  // namespace trailpatch
