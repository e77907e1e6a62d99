// Directory listing shared by the directory recordings (PCLZF, TIFF, PCD): the "is it a
// directory, can it be listed" checks, PCL ImageGrabber's frame_<ts>_depth/_rgb/.xml triples, and
// the per-frame calibration both ImageGrabber formats carry. Internal to sensor/.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "trailpatch/sensor/frame.h"
#include "trailpatch/sensor/intrinsics.h"
#include "trailpatch/sensor/recording.h"

namespace trailpatch {

// Calls `visit` for every entry of `dir`, in directory order. Throws Error naming `dir` when it
// is not a directory or cannot be listed.
void ForEachDirectoryEntry(const std::string& dir,
                           const std::function<void(const std::filesystem::path&)>& visit);

// The frames of a PCL ImageGrabber directory: frame_<ts>_depth<ext> for any ext of `exts` (the
// first one names the expected file in errors), with frame_<ts>_rgb<ext> (the first ext that
// exists) and frame_<ts>.xml when present, sorted by time. Throws Error naming a depth file
// without a timestamp in its name, or the directory when it has no depth file.
std::vector<FrameEntry> ListGrabberFrames(const std::string& dir,
                                          const std::vector<std::string>& exts);

// Intrinsics (for width x height images) and depth scale from the first frame's calibration, or
// PCL's defaults without one (and *sensor says so).
void ReadGrabberCalibration(const FrameEntry& first, int width, int height,
                            Intrinsics* intrinsics, double* depth_scale_m, std::string* sensor);

// The rest of an ImageGrabber recording's Decode(i), after BeginFrame and the recording's depth
// scale: frame i's own calibration when it has one (frame 0's was read at open), then its depth
// and colour read with the format's readers at the frame's image size.
using GrabberDepthReader = RawDepthImage (*)(const std::string& path, int width, int height);
using GrabberRgbReader = RgbImage (*)(const std::string& path, int width, int height);
void DecodeGrabberFrame(const FrameEntry& e, size_t i, GrabberDepthReader read_depth,
                        GrabberRgbReader read_rgb, Frame* frame);

}  // namespace trailpatch
