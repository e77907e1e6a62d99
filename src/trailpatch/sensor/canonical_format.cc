#include "trailpatch/sensor/canonical_format.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "trailpatch/codec/image_codec.h"
#include "trailpatch/sensor/organized_cloud.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/csv.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

constexpr const char* kFormatName = "trailpatch-recording";

std::string FrameName(size_t index) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06zu.png", index);
  return buf;
}

class TrailpatchRecording : public Recording {
 public:
  TrailpatchRecording(const std::string& path, const RecordingOptions& options)
      : Recording(path, options) {
    namespace fs = std::filesystem;
    const std::string meta_path = (fs::path(path) / "recording.json").string();
    const Json j = ReadJsonFile(meta_path);
    const JsonReader r(j, meta_path);
    r.RejectUnknownKeys({"format", "format_version", "sensor", "intrinsics", "depth_scale_m",
                         "cam_from_imu_wxyz", "imu_time_offset_s", "frames_file", "imu_file",
                         "source"});
    if (r["format"].String() != kFormatName)
      r["format"].Fail(std::string("expected \"") + kFormatName + "\"");
    const long long version = r["format_version"].Integer();
    if (version != kCanonicalFormatVersion)
      r["format_version"].Fail("unsupported version " + std::to_string(version) +
                               " (this trailpatch reads version " +
                               std::to_string(kCanonicalFormatVersion) + ")");
    sensor_ = r.String("sensor", "unknown");
    intrinsics_ = Intrinsics::FromJson(r["intrinsics"]);
    depth_scale_m_ = r["depth_scale_m"].Number();
    if (!(depth_scale_m_ > 0 && depth_scale_m_ < 1)) r["depth_scale_m"].Fail("expected a value in (0, 1) m");
    if (r.Has("cam_from_imu_wxyz")) {
      const auto q = r["cam_from_imu_wxyz"].Numbers(4);
      cam_from_imu_ = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
      const double n = cam_from_imu_.norm();
      if (!(std::abs(n - 1) < 1e-3)) r["cam_from_imu_wxyz"].Fail("expected a unit quaternion [w, x, y, z]");
      cam_from_imu_.normalize();
    }
    imu_time_offset_s_ = r.Number("imu_time_offset_s", 0.0);

    const std::string frames_path =
        (fs::path(path) / r.String("frames_file", "frames.csv")).string();
    const CsvTable t = CsvTable::Read(frames_path);
    const int c_index = t.RequireColumn("index"), c_t = t.RequireColumn("timestamp_s"),
              c_depth = t.RequireColumn("depth"), c_rgb = t.Column("rgb");
    for (const CsvRow& row : t.rows()) {
      const long long index = t.Integer(row, c_index);
      if (index != static_cast<long long>(frames_.size()))
        ThrowError(frames_path, row.line, "index",
                   "expected " + std::to_string(frames_.size()) + " (rows in order from 0), got " +
                       std::to_string(index));
      FrameEntry e;
      e.timestamp_s = t.Number(row, c_t);
      if (row.cells[c_depth].empty()) ThrowError(frames_path, row.line, "depth", "empty path");
      e.depth_file = (fs::path(path) / row.cells[c_depth]).string();
      if (c_rgb >= 0 && !row.cells[c_rgb].empty())
        e.rgb_file = (fs::path(path) / row.cells[c_rgb]).string();
      frames_.push_back(std::move(e));
    }
    ValidateEntries(frames_path);

    if (r.Has("imu_file")) {
      const std::string imu_path = (fs::path(path) / r["imu_file"].String()).string();
      imu_ = ReadImuCsv(imu_path);
    }
  }

  std::string format() const override { return "trailpatch"; }

  static ImuStream ReadImuCsv(const std::string& imu_path) {
    const CsvTable t = CsvTable::Read(imu_path);
    const int c_t = t.RequireColumn("timestamp_s");
    const int cq[4] = {t.Column("qw"), t.Column("qx"), t.Column("qy"), t.Column("qz")};
    const int ca[3] = {t.Column("ax"), t.Column("ay"), t.Column("az")};
    std::vector<ImuSample> samples;
    samples.reserve(t.rows().size());
    for (const CsvRow& row : t.rows()) {
      ImuSample s;
      s.t_s = t.Number(row, c_t);
      double q[4], a[3];
      int nq = 0, na = 0;
      for (int k = 0; k < 4; ++k) nq += !std::isnan(q[k] = t.OptionalNumber(row, cq[k]));
      for (int k = 0; k < 3; ++k) na += !std::isnan(a[k] = t.OptionalNumber(row, ca[k]));
      if (nq != 0 && nq != 4)
        ThrowError(imu_path, row.line, "qw,qx,qy,qz", "give all four quaternion values or none");
      if (na != 0 && na != 3)
        ThrowError(imu_path, row.line, "ax,ay,az", "give all three accelerometer values or none");
      if (nq == 4) {
        s.has_orientation = true;
        s.world_from_imu = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
      }
      if (na == 3) {
        s.has_accel = true;
        s.accel_mps2 = Eigen::Vector3d(a[0], a[1], a[2]);
      }
      samples.push_back(s);
    }
    return ImuStream(std::move(samples), imu_path);
  }

 protected:
  void Decode(size_t i, Frame* f) const override {
    const FrameEntry& e = frames_[i];
    f->depth_raw = ReadDepth16(e.depth_file, intrinsics_.width, intrinsics_.height);
    f->depth_scale_m = depth_scale_m_;
    f->depth_m = RawToMetres(f->depth_raw, depth_scale_m_);
    if (!e.rgb_file.empty()) f->rgb = ReadRgb8(e.rgb_file, intrinsics_.width, intrinsics_.height);
  }
};

}  // namespace

std::unique_ptr<Recording> OpenTrailpatchRecording(const std::string& path,
                                                   const RecordingOptions& options) {
  return std::make_unique<TrailpatchRecording>(path, options);
}

CanonicalWriter::CanonicalWriter(std::string dir, CanonicalRecordingMeta meta)
    : dir_(std::move(dir)), meta_(std::move(meta)) {
  ThrowIfInvalid(meta_.intrinsics, "intrinsics", dir_);
  if (!(meta_.depth_scale_m > 0 && meta_.depth_scale_m < 1))
    ThrowError(dir_, 0, "depth_scale_m", "expected a value in (0, 1) m");
  MakeDirectories(dir_ + "/depth");
  MakeDirectories(dir_ + "/rgb");
  // A stale recording.json would make a half-written directory look complete.
  std::remove((dir_ + "/recording.json").c_str());
}

RawDepthImage CanonicalWriter::Quantize(const DepthImage& depth_m, double depth_scale_m) {
  RawDepthImage raw(depth_m.width, depth_m.height, 0);
  const double inv = 1.0 / depth_scale_m;
  for (size_t i = 0; i < depth_m.size(); ++i) {
    const double z = depth_m.data[i];
    if (!(z > 0)) continue;  // NaN and non-positive: invalid.
    const double q = std::round(z * inv);
    if (q >= 1 && q <= 65535) raw.data[i] = static_cast<uint16_t>(q);
  }
  return raw;
}

void CanonicalWriter::WriteFrame(size_t index, double timestamp_s, const RawDepthImage& depth,
                                 const RgbImage* rgb) {
  if (depth.width != meta_.intrinsics.width || depth.height != meta_.intrinsics.height)
    ThrowError(dir_, 0, "frame " + std::to_string(index), "depth size does not match intrinsics");
  const std::string name = FrameName(index);
  WriteDepth16Png(dir_ + "/depth/" + name, depth);
  if (rgb && !rgb->empty()) WriteRgb8Png(dir_ + "/rgb/" + name, *rgb);
  std::lock_guard<std::mutex> lock(mutex_);
  if (rows_.size() <= index) rows_.resize(index + 1);
  rows_[index] = {true, timestamp_s, rgb && !rgb->empty()};
}

void CanonicalWriter::Finish(const std::vector<ImuSample>& imu) {
  std::ostringstream frames;
  frames << "index,timestamp_s,depth,rgb\n";
  for (size_t i = 0; i < rows_.size(); ++i) {
    if (!rows_[i].written)
      ThrowError(dir_, 0, "frame " + std::to_string(i), "was never written (frames must be 0..N-1)");
    const std::string name = FrameName(i);
    frames << i << "," << FormatDouble(rows_[i].t) << ",depth/" << name << ","
           << (rows_[i].rgb ? "rgb/" + name : "") << "\n";
  }
  WriteFileAtomic(dir_ + "/frames.csv", frames.str());
  Json j = {{"format", kFormatName},
            {"format_version", kCanonicalFormatVersion},
            {"sensor", meta_.sensor},
            {"intrinsics", meta_.intrinsics.ToJson()},
            {"depth_scale_m", meta_.depth_scale_m},
            {"cam_from_imu_wxyz",
             {meta_.cam_from_imu.w(), meta_.cam_from_imu.x(), meta_.cam_from_imu.y(),
              meta_.cam_from_imu.z()}},
            {"imu_time_offset_s", meta_.imu_time_offset_s},
            {"frames_file", "frames.csv"},
            {"source", meta_.source}};
  if (!imu.empty()) {
    ImuStream check(imu, dir_ + "/imu.csv");  // Refuse to write what the reader would reject.
    std::ostringstream out;
    out << "timestamp_s,qw,qx,qy,qz,ax,ay,az\n";
    for (const ImuSample& s : imu) {
      out << FormatDouble(s.t_s);
      if (s.has_orientation) {
        const auto& q = s.world_from_imu;
        out << "," << FormatDouble(q.w()) << "," << FormatDouble(q.x()) << ","
            << FormatDouble(q.y()) << "," << FormatDouble(q.z());
      } else {
        out << ",,,,";
      }
      if (s.has_accel)
        out << "," << FormatDouble(s.accel_mps2.x()) << "," << FormatDouble(s.accel_mps2.y())
            << "," << FormatDouble(s.accel_mps2.z());
      else
        out << ",,,";
      out << "\n";
    }
    WriteFileAtomic(dir_ + "/imu.csv", out.str());
    j["imu_file"] = "imu.csv";
  }
  WriteJsonFile(dir_ + "/recording.json", j);  // Last: its presence means "complete".
}

std::string RecordingContentHash(const std::string& dir) {
  Sha256 h;
  for (const char* name : {"recording.json", "frames.csv", "imu.csv"}) {
    const std::string p = dir + "/" + name;
    if (std::string(name) == "imu.csv" && !std::filesystem::exists(p)) continue;
    const std::string bytes = ReadFileToString(p);
    h.Update(name);
    h.Update(bytes);
  }
  return "sha256:" + h.HexDigest();
}

}  // namespace trailpatch
