// PCL ImageGrabber recordings around the PCLZF images (codec/pclzf_codec.h): the per-frame
// calibration next to the images in frame_<ts>.xml,
//   <depth><focal_length_x>525</focal_length_x>...<z_multiplication_factor>0.001</...></depth>
// (read with the one XML reader, codec/xml.h), and the frame_<ts> file names.
#pragma once

#include <string>
#include <string_view>

#include "trailpatch/codec/pclzf_codec.h"
#include "trailpatch/sensor/intrinsics.h"

namespace trailpatch {

// frame_<ts>.xml of PCL's ImageGrabber. All five <depth> tags are required; <rgb> is optional.
struct PclzfCameraParameters {
  double focal_length_x = 525.0;     // [px]
  double focal_length_y = 525.0;     // [px]
  double principal_point_x = 320.0;  // [px]
  double principal_point_y = 240.0;  // [px]
};
struct PclzfCalibration {
  PclzfCameraParameters depth;
  double z_multiplication_factor = 0.001;  // [m per raw depth unit]
  bool has_rgb = false;
  PclzfCameraParameters rgb;
  // Depth intrinsics for an image of the given size.
  Intrinsics DepthIntrinsics(int width, int height) const;
};
// Errors name `name`, the line and the tag ("depth.focal_length_x").
PclzfCalibration ParsePclzfCalibration(std::string_view text, const std::string& name);
PclzfCalibration ReadPclzfCalibration(const std::string& path);

// PCL ImageGrabber file names: "frame_20121214T142255.814212[_depth.pclzf|.pcd|...]" -> seconds
// since 1970-01-01 UTC (1355494975.814212). Returns false when `file_name` (no directory) does
// not start with "frame_YYYYMMDDTHHMMSS" (fraction optional); *prefix_length (optional) gets the
// length of the matched "frame_<ts>" part.
bool ParseFrameTimestamp(std::string_view file_name, double* t_s, size_t* prefix_length = nullptr);

}  // namespace trailpatch
