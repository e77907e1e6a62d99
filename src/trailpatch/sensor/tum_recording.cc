// TUM RGB-D sequences: depth.txt (+ rgb.txt, accelerometer.txt, groundtruth.txt,
// intrinsics.json) in a directory, depth as 16-bit PNG at 5000 units per metre.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>

#include "trailpatch/codec/image_codec.h"
#include "trailpatch/sensor/organized_cloud.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/sensor/tum.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

namespace fs = std::filesystem;

std::string Clip(std::string_view s) {
  std::string out(s.substr(0, 40));
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) >= 127) c = '?';
  return out;
}

// Calls fn(line_no, tokens) for every non-blank, non-comment line.
template <typename Fn>
void ForEachDataLine(std::string_view text, Fn&& fn) {
  long line_no = 0;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view line = Trim(text.substr(pos, nl - pos));
    pos = nl + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    fn(line_no, SplitWhitespace(line));
  }
}

double Number(const std::string& tok, const std::string& name, long line, const char* field) {
  double v = 0;
  if (!ParseDouble(tok, &v) || !std::isfinite(v))
    ThrowError(name, line, field, "expected a number, got '" + Clip(tok) + "'");
  return v;
}

void CheckColumns(const std::vector<std::string>& tok, size_t n, const std::string& name,
                  long line, const char* format) {
  if (tok.size() != n)
    ThrowError(name, line, "",
               "expected '" + std::string(format) + "' (" + std::to_string(n) + " values), got " +
                   std::to_string(tok.size()));
}

// Strictly increasing time, so frames and samples have one order.
void CheckIncreasing(double t, double previous, bool first, const std::string& name, long line) {
  if (!first && !(t > previous))
    ThrowError(name, line, "timestamp",
               "timestamps must increase: " + FormatDouble(t) + " after " + FormatDouble(previous));
}

}  // namespace

std::vector<TumListEntry> ParseTumFileList(std::string_view text, const std::string& name) {
  std::vector<TumListEntry> out;
  ForEachDataLine(text, [&](long line, const std::vector<std::string>& tok) {
    CheckColumns(tok, 2, name, line, "timestamp filename");
    TumListEntry e;
    e.line = line;
    e.timestamp_s = Number(tok[0], name, line, "timestamp");
    CheckIncreasing(e.timestamp_s, out.empty() ? 0.0 : out.back().timestamp_s, out.empty(), name,
                    line);
    e.file = tok[1];
    out.push_back(std::move(e));
  });
  return out;
}

std::vector<ImuSample> ParseTumAccelerometer(std::string_view text, const std::string& name) {
  std::vector<ImuSample> out;
  ForEachDataLine(text, [&](long line, const std::vector<std::string>& tok) {
    CheckColumns(tok, 4, name, line, "timestamp ax ay az");
    ImuSample s;
    s.t_s = Number(tok[0], name, line, "timestamp");
    CheckIncreasing(s.t_s, out.empty() ? 0.0 : out.back().t_s, out.empty(), name, line);
    s.has_accel = true;
    s.accel_mps2 = Eigen::Vector3d(Number(tok[1], name, line, "ax"), Number(tok[2], name, line, "ay"),
                                   Number(tok[3], name, line, "az"));
    if (!(s.accel_mps2.norm() > 0))
      ThrowError(name, line, "ax ay az", "zero accelerometer reading: gravity has no direction");
    out.push_back(s);
  });
  return out;
}

std::vector<TumPose> ParseTumGroundTruth(std::string_view text, const std::string& name) {
  std::vector<TumPose> out;
  ForEachDataLine(text, [&](long line, const std::vector<std::string>& tok) {
    CheckColumns(tok, 8, name, line, "timestamp tx ty tz qx qy qz qw");
    TumPose p;
    p.timestamp_s = Number(tok[0], name, line, "timestamp");
    CheckIncreasing(p.timestamp_s, out.empty() ? 0.0 : out.back().timestamp_s, out.empty(), name,
                    line);
    p.world_from_cam_t = Eigen::Vector3d(Number(tok[1], name, line, "tx"),
                                         Number(tok[2], name, line, "ty"),
                                         Number(tok[3], name, line, "tz"));
    const Eigen::Quaterniond q(Number(tok[7], name, line, "qw"), Number(tok[4], name, line, "qx"),
                               Number(tok[5], name, line, "qy"), Number(tok[6], name, line, "qz"));
    if (!(q.norm() > 1e-9)) ThrowError(name, line, "qx qy qz qw", "zero quaternion");
    p.world_from_cam_q = q.normalized();
    out.push_back(p);
  });
  return out;
}

RawDepthImage ReadTumDepthRaw(const std::string& path, int w, int h) {
  return ReadDepth16(path, w, h);
}

DepthImage ReadTumDepth(const std::string& path, double depth_factor, int w, int h) {
  if (!(depth_factor > 0 && std::isfinite(depth_factor)))
    ThrowError(path, 0, "tum_depth_factor", "must be a positive number of units per metre");
  return RawToMetres(ReadDepth16(path, w, h), 1.0 / depth_factor);
}

Intrinsics TumDefaultIntrinsics(const std::string& directory, std::string* sensor) {
  fs::path p = fs::path(directory).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  if (p.filename() == "." || p.filename() == "..") {
    std::error_code ec;
    const fs::path abs = fs::absolute(p, ec).lexically_normal();
    if (!ec) p = abs.filename().empty() ? abs.parent_path() : abs;
  }
  const std::string dir_name = p.filename().string();
  // Published calibrations of the TUM RGB-D benchmark (depth = registered colour camera).
  struct Known {
    const char* key;
    double fx, fy, cx, cy;
  };
  static const Known kKnown[] = {{"freiburg1", 517.3, 516.5, 318.6, 255.3},
                                 {"freiburg2", 520.9, 521.0, 325.1, 249.7},
                                 {"freiburg3", 535.4, 539.2, 320.1, 247.6}};
  Intrinsics k;
  k.width = 640;
  k.height = 480;
  for (const Known& known : kKnown) {
    if (dir_name.find(known.key) == std::string::npos) continue;
    k.fx = known.fx;
    k.fy = known.fy;
    k.cx = known.cx;
    k.cy = known.cy;
    if (sensor) *sensor = std::string("TUM RGB-D Kinect (") + known.key + " calibration)";
    return k;
  }
  k.fx = 525.0;
  k.fy = 525.0;
  k.cx = 319.5;
  k.cy = 239.5;
  if (sensor) *sensor = "TUM RGB-D (unknown camera: default 525/525/319.5/239.5)";
  return k;
}

// ---------------------------------------------------------------------------------------------

namespace {

class TumRecording : public Recording {
 public:
  TumRecording(const std::string& path, const RecordingOptions& options)
      : Recording(path, options) {
    std::error_code ec;
    if (!fs::is_directory(path_, ec)) ThrowError(path_, "not a directory");
    if (!(options_.tum_depth_factor > 0 && std::isfinite(options_.tum_depth_factor)))
      ThrowError(path_, 0, "tum_depth_factor", "must be a positive number of units per metre");
    if (!(options_.association_tolerance_s >= 0))
      ThrowError(path_, 0, "association_tolerance_s", "must be >= 0");
    const fs::path dir(path_);

    depth_list_ = (dir / "depth.txt").string();
    const std::vector<TumListEntry> depth = ParseTumFileList(ReadFileToString(depth_list_), depth_list_);
    if (depth.empty()) ThrowError(depth_list_, "no depth images listed");

    std::vector<TumListEntry> rgb;
    rgb_list_ = (dir / "rgb.txt").string();
    if (fs::exists(rgb_list_, ec)) rgb = ParseTumFileList(ReadFileToString(rgb_list_), rgb_list_);

    const std::string accel = (dir / "accelerometer.txt").string();
    if (fs::exists(accel, ec)) {
      imu_ = ImuStream(ParseTumAccelerometer(ReadFileToString(accel), accel), accel);
      // The base class turns accelerometer readings into gravity with this rotation.
      cam_from_imu_ = options_.tum_cam_from_accel.normalized();
    }

    const std::string gt = (dir / "groundtruth.txt").string();
    if (fs::exists(gt, ec)) ground_truth_ = ParseTumGroundTruth(ReadFileToString(gt), gt);

    intrinsics_ = TumDefaultIntrinsics(path_, &sensor_);
    const std::string kfile = (dir / "intrinsics.json").string();
    if (fs::exists(kfile, ec)) {
      const Json j = ReadJsonFile(kfile);
      intrinsics_ = Intrinsics::FromJson(JsonReader(j, kfile));
      sensor_ += "; intrinsics from intrinsics.json";
    }
    depth_scale_m_ = 1.0 / options_.tum_depth_factor;

    // Each depth frame gets the nearest colour image within the tolerance (TUM's associate.py
    // pairs the same way), or none.
    for (const TumListEntry& d : depth) {
      FrameEntry e;
      e.timestamp_s = d.timestamp_s;
      e.depth_file = (dir / d.file).string();
      long rgb_line = 0;
      if (!rgb.empty()) {
        auto it = std::lower_bound(rgb.begin(), rgb.end(), d.timestamp_s,
                                   [](const TumListEntry& r, double t) { return r.timestamp_s < t; });
        const TumListEntry* best = nullptr;
        if (it != rgb.end()) best = &*it;
        if (it != rgb.begin()) {
          const TumListEntry* before = &*(it - 1);
          if (!best || d.timestamp_s - before->timestamp_s <= best->timestamp_s - d.timestamp_s)
            best = before;
        }
        if (best && std::abs(best->timestamp_s - d.timestamp_s) <= options_.association_tolerance_s) {
          e.rgb_file = (dir / best->file).string();
          rgb_line = best->line;
        }
      }
      frames_.push_back(std::move(e));
      depth_lines_.push_back(d.line);
      rgb_lines_.push_back(rgb_line);
    }
    ValidateEntries(depth_list_);
  }

  std::string format() const override { return "tum"; }

 protected:
  void Decode(size_t i, Frame* frame) const override {
    const FrameEntry& e = BeginFrame(i, frame);
    std::error_code ec;
    if (!fs::exists(e.depth_file, ec))
      ThrowError(e.depth_file,
                 "missing (listed in depth.txt line " + std::to_string(depth_lines_[i]) + ")");
    frame->depth_raw = ReadDepth16(e.depth_file, intrinsics_.width, intrinsics_.height);
    frame->depth_scale_m = depth_scale_m_;
    frame->depth_m = RawToMetres(frame->depth_raw, depth_scale_m_);
    if (!e.rgb_file.empty()) {
      if (!fs::exists(e.rgb_file, ec))
        ThrowError(e.rgb_file,
                   "missing (listed in rgb.txt line " + std::to_string(rgb_lines_[i]) + ")");
      frame->rgb = ReadRgb8(e.rgb_file, intrinsics_.width, intrinsics_.height);
    }
  }

 private:
  std::string depth_list_, rgb_list_;
  std::vector<long> depth_lines_, rgb_lines_;
  std::vector<TumPose> ground_truth_;  // Parsed and checked; not used for reading frames.
};

}  // namespace

std::unique_ptr<Recording> OpenTumRecording(const std::string& path,
                                            const RecordingOptions& options) {
  return std::make_unique<TumRecording>(path, options);
}

}  // namespace trailpatch
