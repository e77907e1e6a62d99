// trailpatch convert REC --out DIR: any supported format into trailpatch's canonical one
// (or, --to rosbag, into a ROS 1 bag in realsense2_camera's or the RealSense Viewer's layout).
// Integer depth is copied as is (lossless, with the source's scale); float depth (PCD) is stored
// in millimetres and the largest rounding error is reported. Bad frames are skipped and listed.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "commands.h"
#include "recording_options.h"
#include "trailpatch/sensor/canonical_format.h"
#include "trailpatch/sensor/rosbag.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/parallel.h"
#include "trailpatch/util/progress.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

int ConvertToRosbag(const Recording& rec, const ArgParser& args) {
  RosbagWriteOptions o;
  o.layout = args.Get("bag-layout");
  o.depth_encoding = args.Get("bag-depth-encoding");
  o.imu = args.Get("bag-imu");
  o.separate_imu_topics = args.Flag("bag-separate-imu");
  if (args.Get("bag-time-base") == "auto") {
    // A bag has one clock (the depth's): IMU times move by the offset; nothing may fall below 0.
    double earliest = rec.size() ? rec.entry(0).timestamp_s : 0.0;
    for (const ImuSample& s : rec.imu().samples())
      earliest = std::min(earliest, s.t_s - rec.imu_time_offset_s());
    o.time_base_s = earliest < 0 ? std::ceil(-earliest) : 0.0;
  } else {
    o.time_base_s = args.GetDouble("bag-time-base");
  }
  o.compression = args.Get("bag-compression");
  const std::string out = args.Get("out");
  // Written beside and renamed into place, so a .bag that exists is complete.
  const std::string tmp = out + ".tmp" + std::to_string(::getpid());
  std::vector<std::string> skipped;
  RosbagWriteSummary s;
  try {
    s = WriteRosbag(rec, tmp, o, static_cast<int>(args.GetInt("threads")), &skipped);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  for (const std::string& k : skipped) std::fprintf(stderr, "warning: skipping frame %s\n", k.c_str());
  if (s.frames == 0) {
    std::remove(tmp.c_str());
    throw Error(rec.path() + ": no frame could be decoded; nothing written");
  }
  if (std::rename(tmp.c_str(), out.c_str()) != 0) ThrowError(out, "cannot rename the bag into place");
  std::printf("converted %zu of %zu frames from %s (%s) to %s (ROS bag, %s layout, depth %s)\n",
              s.frames, rec.size(), rec.path().c_str(), rec.format().c_str(), out.c_str(),
              o.layout.c_str(), o.depth_encoding.c_str());
  std::printf("time: stamps = recording time + %s s\n", FormatDouble(o.time_base_s).c_str());
  std::printf("imu: %zu messages (%s)", s.imu_messages, o.imu.c_str());
  if (s.imu_samples_dropped)
    std::printf(", %zu samples before ROS time 0 left out (see --bag-time-base)", s.imu_samples_dropped);
  std::printf("\n");
  return 0;
}

}  // namespace

int RunConvert(int argc, char** argv) {
  ArgParser args("convert", "REC --out DIR|FILE.bag [--to trailpatch|rosbag] [--threads N]");
  args.SetPositionals(1, 1, "REC: a recording (directory or .bag) in any supported format");
  args.AddRequired("out", "output directory (trailpatch format) or .bag file (--to rosbag)");
  args.AddOption("to", "output format: trailpatch or rosbag", "trailpatch");
  args.AddOption("bag-layout", "--to rosbag: realsense2_camera or realsense_viewer", "realsense2_camera");
  args.AddOption("bag-depth-encoding", "--to rosbag: 16UC1 (mm), 32FC1 (m) or mono16", "16UC1");
  args.AddOption("bag-imu", "--to rosbag: IMU messages carry orientation, accel or accel_gyro", "accel_gyro");
  args.AddFlag("bag-separate-imu", "--to rosbag: accel and gyro on their own topics");
  args.AddOption("bag-time-base",
                 "--to rosbag: added to every stamp [s] (ROS time is >= 0); auto: the smallest whole "
                 "second that keeps every frame and IMU sample", "auto");
  args.AddOption("bag-compression", "--to rosbag: none, lz4 or bz2", "none");
  args.AddOption("threads", "threads (0 = all cores)", "0");
  args.AddOption("float-depth-scale", "metres per unit when the source depth is float", "0.001");
  AddRecordingOptions(&args);
  if (!args.Parse(argc, argv)) return 0;
  const std::string in = args.positionals()[0], out = args.Get("out");
  const auto rec = OpenRecording(in, RecordingOptionsFrom(args));
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::equivalent(in, out, ec)) throw Error("trailpatch convert: --out must differ from the input");
  if (args.Get("to") == "rosbag") return ConvertToRosbag(*rec, args);
  if (args.Get("to") != "trailpatch")
    ThrowError("trailpatch convert", 0, "--to", "expected trailpatch or rosbag, got '" + args.Get("to") + "'");

  CanonicalRecordingMeta meta;
  meta.sensor = rec->sensor();
  meta.intrinsics = rec->intrinsics();
  const bool integer_depth = rec->depth_scale_m() > 0;
  meta.depth_scale_m = integer_depth ? rec->depth_scale_m() : args.GetDouble("float-depth-scale");
  meta.cam_from_imu = rec->cam_from_imu();
  meta.imu_time_offset_s = rec->imu_time_offset_s();
  meta.source = {{"tool", "trailpatch convert"},
                 {"from_format", rec->format()},
                 {"from_path", fs::absolute(in).lexically_normal().string()}};

  const size_t n = rec->size();
  const int threads = static_cast<int>(args.GetInt("threads"));
  CanonicalWriter writer(out, meta);
  Json skipped = Json::array();
  double max_error_m = 0;
  size_t written = 0;
  Progress progress("convert", n);
  // Chunks keep memory bounded; output indices are assigned in order after each chunk so a
  // skipped frame never leaves a hole and the result does not depend on the thread count.
  const size_t chunk = 32;
  for (size_t start = 0; start < n; start += chunk) {
    const size_t end = std::min(n, start + chunk);
    std::vector<FrameReadResult> frames(end - start);
    ParallelFor(end - start, threads, [&](size_t k) { frames[k] = rec->TryRead(start + k); });
    std::vector<size_t> out_index(frames.size());
    for (size_t k = 0; k < frames.size(); ++k) {
      if (frames[k].ok) {
        out_index[k] = written++;
      } else {
        skipped.push_back({{"frame", start + k}, {"error", frames[k].error}});
        std::fprintf(stderr, "warning: skipping frame %zu: %s\n", start + k, frames[k].error.c_str());
      }
    }
    std::vector<double> errors(frames.size(), 0.0);
    ParallelFor(frames.size(), threads, [&](size_t k) {
      if (!frames[k].ok) return;
      const Frame& f = frames[k].frame;
      RawDepthImage raw;
      if (integer_depth && !f.depth_raw.empty() && f.depth_scale_m == meta.depth_scale_m) {
        raw = f.depth_raw;
      } else {
        raw = CanonicalWriter::Quantize(f.depth_m, meta.depth_scale_m);
        for (size_t p = 0; p < raw.size(); ++p)
          if (std::isfinite(f.depth_m.data[p]) && raw.data[p] != 0)
            errors[k] = std::max(errors[k], std::abs(raw.data[p] * meta.depth_scale_m -
                                                     static_cast<double>(f.depth_m.data[p])));
      }
      writer.WriteFrame(out_index[k], f.timestamp_s, raw, f.rgb.empty() ? nullptr : &f.rgb);
      progress.Tick();
    });
    for (double e : errors) max_error_m = std::max(max_error_m, e);
  }
  if (written == 0) throw Error(in + ": no frame could be decoded; nothing written");
  writer.mutable_source()["skipped_frames"] = skipped;
  writer.Finish(rec->imu().samples());
  std::printf("converted %zu of %zu frames from %s (%s) to %s\n", written, n, in.c_str(),
              rec->format().c_str(), out.c_str());
  std::printf("depth: %s, scale %.6g m/unit", integer_depth ? "lossless copy" : "quantised",
              meta.depth_scale_m);
  if (!integer_depth) std::printf(", max rounding error %.3g m", max_error_m);
  std::printf("\n");
  if (!skipped.empty()) std::printf("skipped %zu bad frames (listed above)\n", skipped.size());
  return 0;
}

}  // namespace trailpatch
