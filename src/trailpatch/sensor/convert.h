// `trailpatch convert`: any supported recording into trailpatch's canonical format, or into a
// ROS 1 bag (README "ROS bags"). Integer depth (PCLZF, TIFF, TUM, PNG) is copied unchanged with
// the source's scale, so the conversion is lossless; float depth (PCD) is quantised to
// `float_depth_scale_m` and the largest rounding error is reported. Frames that fail to decode
// are skipped, reported through `on_skipped` and listed in recording.json (source.skipped_frames);
// the result does not depend on the thread count.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "trailpatch/sensor/recording.h"
#include "trailpatch/sensor/rosbag.h"

namespace trailpatch {

// Called once per frame that fails to decode, in frame order, before the conversion goes on.
using SkippedFrameCallback = std::function<void(size_t frame, const std::string& error)>;

struct CanonicalConvertOptions {
  int threads = 0;                    // Decoding and encoding threads (0 = all cores).
  double float_depth_scale_m = 0.001; // [m/unit] Stored unit of float depth (the Kinect's mm).
  bool progress = true;               // Progress bar on stderr (only when it is a terminal).
  SkippedFrameCallback on_skipped;    // May be empty.
};

struct CanonicalConvertSummary {
  size_t frames_in = 0;          // Frames of the source.
  size_t frames_written = 0;     // Decoded and written (numbered 0 .. frames_written - 1).
  size_t frames_skipped = 0;     // Failed to decode (each reported through on_skipped).
  bool lossless = false;         // Integer source depth copied with its own scale.
  double depth_scale_m = 0;      // [m/unit] Of the written depth PNGs.
  double max_rounding_error_m = 0;  // [m] Largest |stored - source| when quantised (0 if lossless).
};

// Writes `rec` to the directory `out_dir`; `source_path` (the path the recording was opened
// from) is recorded as source.from_path, made absolute. Throws Error naming `source_path` when
// no frame can be decoded (nothing is then written as recording.json).
CanonicalConvertSummary ConvertToCanonical(const Recording& rec, const std::string& source_path,
                                           const std::string& out_dir,
                                           const CanonicalConvertOptions& options);

// The time base of --bag-time-base auto: a bag has one clock (the depth's) and ROS time is >= 0,
// so stamps move by the smallest whole second that keeps every frame and every IMU sample (at
// IMU time - offset) at or above 0; 0 when nothing is below 0.
double AutoRosbagTimeBase(const Recording& rec);

// Writes `rec` as the ROS 1 bag `bag_path`: to a temporary file beside it, renamed into place,
// so a .bag that exists is complete. Skipped frames are reported through `on_skipped` (with the
// frame's key as the error's subject) after writing. Throws Error naming rec.path() when no
// frame can be decoded (and then leaves no file).
RosbagWriteSummary ConvertToRosbag(const Recording& rec, const std::string& bag_path,
                                   const RosbagWriteOptions& options, int threads,
                                   const std::function<void(const std::string& skipped)>& on_skipped);

}  // namespace trailpatch
