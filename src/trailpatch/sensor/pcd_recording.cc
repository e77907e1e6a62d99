// The organized-PCD recording, a directory of *.pcd files, one organized cloud per frame, and
// the pinhole intrinsics fitted to such a cloud.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "trailpatch/sensor/grabber_directory.h"
#include "trailpatch/sensor/pcd.h"
#include "trailpatch/sensor/pclzf.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {

PcdIntrinsicsFit EstimatePcdIntrinsics(const PcdCloud& cloud, size_t min_points) {
  PcdIntrinsicsFit fit;
  fit.intrinsics.width = cloud.width;
  fit.intrinsics.height = cloud.height;
  if (cloud.width <= 0 || cloud.height <= 0 ||
      cloud.points.size() != size_t(cloud.width) * cloud.height) {
    fit.note = "not an organized cloud";
    return fit;
  }
  auto valid = [](const Eigen::Vector3f& p) {
    return std::isfinite(p.x()) && std::isfinite(p.y()) && std::isfinite(p.z()) && p.z() > 0;
  };
  // Two passes (means, then centred sums) keep the normal equations well conditioned.
  double su = 0, sv = 0, sa = 0, sb = 0;
  size_t count = 0;
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u) {
      const Eigen::Vector3f& p = cloud.points[size_t(v) * cloud.width + u];
      if (!valid(p)) continue;
      su += u;
      sv += v;
      sa += double(p.x()) / p.z();
      sb += double(p.y()) / p.z();
      ++count;
    }
  fit.points_used = count;
  if (count < std::max<size_t>(min_points, 3)) {
    fit.note = "only " + std::to_string(count) + " valid points, need " +
               std::to_string(std::max<size_t>(min_points, 3));
    return fit;
  }
  const double mu = su / count, mv = sv / count, ma = sa / count, mb = sb / count;
  double suu = 0, sua = 0, saa = 0, svv = 0, svb = 0, sbb = 0;
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u) {
      const Eigen::Vector3f& p = cloud.points[size_t(v) * cloud.width + u];
      if (!valid(p)) continue;
      const double du = u - mu, dv = v - mv;
      const double da = double(p.x()) / p.z() - ma, db = double(p.y()) / p.z() - mb;
      suu += du * du;
      sua += du * da;
      saa += da * da;
      svv += dv * dv;
      svb += dv * db;
      sbb += db * db;
    }
  if (!(suu > 0 && svv > 0)) {
    fit.note = "valid points do not span two rows and two columns";
    return fit;
  }
  // x/z = s (u - mu) + ma with s = 1/fx, so cx = mu - ma / s.
  const double s_u = sua / suu, s_v = svb / svv;
  if (!(s_u > 0 && s_v > 0)) {
    fit.note = "x/z does not grow with u (or y/z with v): not a pinhole organized cloud";
    return fit;
  }
  Intrinsics& k = fit.intrinsics;
  k.fx = 1.0 / s_u;
  k.fy = 1.0 / s_v;
  k.cx = mu - ma * k.fx;
  k.cy = mv - mb * k.fy;
  // Residual sums of squares of the two line fits, in pixels.
  const double ssr_u = std::max(0.0, saa - s_u * sua) * k.fx * k.fx;
  const double ssr_v = std::max(0.0, sbb - s_v * svb) * k.fy * k.fy;
  fit.rms_px = std::sqrt((ssr_u + ssr_v) / count);
  std::string why;
  if (!k.Check(&why)) {
    fit.note = "fitted intrinsics are invalid: " + why;
    return fit;
  }
  fit.ok = true;
  return fit;
}

// ---------------------------------------------------------------------------------------------

namespace {

namespace fs = std::filesystem;

constexpr double kDefaultFrameRateHz = 30.0;  // Kinect rate, for names without a timestamp.

class PcdRecording : public Recording {
 public:
  PcdRecording(const std::string& path, const RecordingOptions& options)
      : Recording(path, options) {
    std::vector<std::string> files;
    ForEachDirectoryEntry(path_, [&](const fs::path& p) {
      if (EndsWith(p.filename().string(), ".pcd")) files.push_back(p.string());
    });
    if (files.empty()) ThrowError(path_, "no *.pcd files");
    std::sort(files.begin(), files.end());

    // Timestamps from frame_<ts>.pcd names when every file has one, else the frame index at 30 Hz.
    std::vector<double> stamps(files.size());
    bool all_named = true;
    for (size_t i = 0; i < files.size() && all_named; ++i) {
      const std::string file = fs::path(files[i]).filename().string();
      size_t prefix = 0;
      all_named = ParseFrameTimestamp(file, &stamps[i], &prefix) && prefix == file.size() - 4;
    }
    for (size_t i = 0; i < files.size(); ++i) {
      FrameEntry e;
      e.timestamp_s = all_named ? stamps[i] : static_cast<double>(i) / kDefaultFrameRateHz;
      e.depth_file = files[i];
      e.rgb_file = "";  // Colour, when present, is inside the PCD itself.
      frames_.push_back(std::move(e));
    }

    // Intrinsics: the pinhole model that reproduces the first frame's x, y from z.
    const std::string& first = frames_.front().depth_file;
    const PcdCloud cloud = ReadPcd(first);
    if (!cloud.organized)
      ThrowError(first, 0, "HEIGHT", "not an organized cloud (HEIGHT 1): need WIDTH x HEIGHT pixels");
    const PcdIntrinsicsFit fit = EstimatePcdIntrinsics(cloud);
    if (!fit.ok) ThrowError(first, "cannot estimate intrinsics from the points: " + fit.note);
    intrinsics_ = fit.intrinsics;
    depth_scale_m_ = 0.0;  // Float source.
    sensor_ = "organized PCD; intrinsics fitted to " + fs::path(first).filename().string() +
              " (rms " + FormatDouble(std::round(fit.rms_px * 1e4) / 1e4) + " px)";
    if (!all_named) sensor_ += "; no frame_<ts> names: timestamps = index / 30 Hz";
    ValidateEntries(path_);
  }

  std::string format() const override { return "pcd"; }

 protected:
  void Decode(size_t i, Frame* frame) const override {
    const FrameEntry& e = frames_.at(i);
    frame->index = i;
    frame->timestamp_s = e.timestamp_s;
    frame->depth_file = e.depth_file;
    frame->rgb_file.clear();
    const PcdCloud cloud = ReadPcd(e.depth_file);
    if (cloud.width != intrinsics_.width || cloud.height != intrinsics_.height)
      ThrowError(e.depth_file, 0, "WIDTH/HEIGHT",
                 "cloud is " + std::to_string(cloud.width) + "x" + std::to_string(cloud.height) +
                     ", expected " + std::to_string(intrinsics_.width) + "x" +
                     std::to_string(intrinsics_.height) + " like the first frame");
    // Each frame's own fit when it has enough points (it is what reproduces its x, y).
    const PcdIntrinsicsFit fit = EstimatePcdIntrinsics(cloud);
    frame->intrinsics = fit.ok ? fit.intrinsics : intrinsics_;
    frame->depth_m = PcdDepth(cloud);
    frame->depth_raw = RawDepthImage();
    frame->depth_scale_m = 0.0;
    if (cloud.has_rgb) {
      frame->rgb = PcdRgb(cloud);
      frame->rgb_file = e.depth_file;
    }
  }
};

}  // namespace

std::unique_ptr<Recording> OpenPcdRecording(const std::string& path,
                                            const RecordingOptions& options) {
  return std::make_unique<PcdRecording>(path, options);
}

}  // namespace trailpatch
