#include "trailpatch/sensor/grabber_directory.h"

#include <algorithm>

#include "trailpatch/sensor/organized_cloud.h"
#include "trailpatch/sensor/pclzf.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {

namespace fs = std::filesystem;

void ForEachDirectoryEntry(const std::string& dir,
                           const std::function<void(const fs::path&)>& visit) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) ThrowError(dir, "not a directory");
  for (const auto& de : fs::directory_iterator(dir, ec)) visit(de.path());
  if (ec) ThrowError(dir, "cannot list directory: " + ec.message());
}

std::vector<FrameEntry> ListGrabberFrames(const std::string& dir,
                                          const std::vector<std::string>& exts) {
  std::vector<FrameEntry> frames;
  ForEachDirectoryEntry(dir, [&](const fs::path& p) {
    const std::string file = p.filename().string();
    for (const std::string& ext : exts) {
      const std::string suffix = "_depth" + ext;
      if (!EndsWith(file, suffix)) continue;
      FrameEntry e;
      size_t prefix = 0;
      if (!ParseFrameTimestamp(file, &e.timestamp_s, &prefix) ||
          prefix != file.size() - suffix.size())
        ThrowError(p.string(), "expected a name frame_YYYYMMDDTHHMMSS.ffffff_depth" + exts[0]);
      const std::string stem = file.substr(0, prefix);
      e.depth_file = p.string();
      std::error_code ec;
      for (const std::string& rgb_ext : exts) {
        const fs::path rgb = fs::path(dir) / (stem + "_rgb" + rgb_ext);
        if (fs::exists(rgb, ec)) {
          e.rgb_file = rgb.string();
          break;
        }
      }
      const fs::path xml = fs::path(dir) / (stem + ".xml");
      if (fs::exists(xml, ec)) e.calib_file = xml.string();
      frames.push_back(std::move(e));
      return;
    }
  });
  if (frames.empty()) ThrowError(dir, "no frame_<ts>_depth" + exts[0] + " files");
  std::sort(frames.begin(), frames.end(), [](const FrameEntry& a, const FrameEntry& b) {
    return a.timestamp_s < b.timestamp_s;
  });
  return frames;
}

void ReadGrabberCalibration(const FrameEntry& first, int width, int height,
                            Intrinsics* intrinsics, double* depth_scale_m, std::string* sensor) {
  if (!first.calib_file.empty()) {
    const PclzfCalibration c = ReadPclzfCalibration(first.calib_file);
    *intrinsics = c.DepthIntrinsics(width, height);
    *depth_scale_m = c.z_multiplication_factor;
  } else {
    *intrinsics = Intrinsics();
    intrinsics->width = width;
    intrinsics->height = height;
    *depth_scale_m = 0.001;
    *sensor += "; no frame_<ts>.xml: default intrinsics 525/525/320/240, depth in mm";
  }
}

void DecodeGrabberFrame(const FrameEntry& e, size_t i, GrabberDepthReader read_depth,
                        GrabberRgbReader read_rgb, Frame* frame) {
  const int width = frame->intrinsics.width, height = frame->intrinsics.height;
  if (!e.calib_file.empty() && i != 0) {
    const PclzfCalibration c = ReadPclzfCalibration(e.calib_file);
    frame->intrinsics = c.DepthIntrinsics(width, height);
    frame->depth_scale_m = c.z_multiplication_factor;
  }
  frame->depth_raw = read_depth(e.depth_file, width, height);
  frame->depth_m = RawToMetres(frame->depth_raw, frame->depth_scale_m);
  if (!e.rgb_file.empty()) frame->rgb = read_rgb(e.rgb_file, width, height);
}

}  // namespace trailpatch
