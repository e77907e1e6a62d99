// trailpatch info REC [--json]: what a recording holds, decoding every frame once (in parallel)
// so bad frames, gravity per frame and the valid-depth fraction are facts, not guesses.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>

#include "commands.h"
#include "recording_options.h"
#include "trailpatch/util/json_io.h"
#include "trailpatch/util/parallel.h"
#include "trailpatch/util/progress.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {

int RunInfo(int argc, char** argv) {
  ArgParser args("info", "REC [--json] [--threads N]");
  args.SetPositionals(1, 1, "REC: a recording directory or a ROS .bag file");
  args.AddFlag("json", "print one JSON object");
  args.AddOption("threads", "decoding threads (0 = all cores)", "0");
  AddRecordingOptions(&args);
  if (!args.Parse(argc, argv)) return 0;
  const auto rec = OpenRecording(args.positionals()[0], RecordingOptionsFrom(args));

  const size_t n = rec->size();
  struct PerFrame {
    bool ok = false;
    std::string error;
    GravitySource gravity = GravitySource::kNone;
    std::string gravity_note;
    double valid = 0;
  };
  std::vector<PerFrame> per(n);
  {
    Progress progress("info", n);
    ParallelFor(n, static_cast<int>(args.GetInt("threads")), [&](size_t i) {
      FrameReadResult r = rec->TryRead(i);
      per[i].ok = r.ok;
      per[i].error = r.error;
      if (r.ok) {
        size_t valid = 0;
        for (float z : r.frame.depth_m.data) valid += std::isfinite(z);
        per[i].valid = static_cast<double>(valid) / std::max<size_t>(1, r.frame.depth_m.size());
        per[i].gravity = r.frame.gravity_source;
        per[i].gravity_note = r.frame.gravity_note;
      }
      progress.Tick();
    });
  }
  std::map<std::string, int> sources;
  double valid_sum = 0;
  int good = 0;
  Json bad = Json::array(), no_gravity = Json::array();
  for (size_t i = 0; i < n; ++i) {
    if (!per[i].ok) {
      bad.push_back({{"frame", i}, {"error", per[i].error}});
      continue;
    }
    ++good;
    valid_sum += per[i].valid;
    sources[ToString(per[i].gravity)]++;
    if (per[i].gravity == GravitySource::kNone)
      no_gravity.push_back({{"frame", i}, {"why", per[i].gravity_note}});
  }
  std::string gravity_source = sources.empty() ? "none" : sources.begin()->first;
  if (sources.size() > 1) gravity_source = "mixed";
  const ImuStream& imu = rec->imu();
  Json gaps = Json::array();
  for (const auto& [t, dt] : imu.Gaps(rec->options().imu.max_gap_s))
    gaps.push_back({{"after_t_s", t}, {"length_s", dt}});
  const Intrinsics& k = rec->intrinsics();
  Json j = {{"path", rec->path()},
            {"format", rec->format()},
            {"sensor", rec->sensor()},
            {"frames", n},
            {"frames_ok", good},
            {"bad_frames", bad},
            {"width", k.width},
            {"height", k.height},
            {"fx", k.fx},
            {"fy", k.fy},
            {"cx", k.cx},
            {"cy", k.cy},
            {"depth_scale_m", rec->depth_scale_m()},
            {"duration_s", rec->duration_s()},
            {"frame_rate_hz", rec->frame_rate_hz()},
            {"gravity_source", gravity_source},
            {"gravity_sources", sources},
            {"frames_without_gravity", no_gravity},
            {"valid_depth_fraction", good ? valid_sum / good : 0.0},
            {"imu",
             {{"samples", imu.size()},
              {"rate_hz", imu.rate_hz()},
              {"has_orientation", imu.has_orientation()},
              {"has_accelerometer", imu.has_accel()},
              {"has_gyro", imu.has_gyro()},
              {"time_offset_s", rec->imu_time_offset_s()},
              {"gaps", gaps}}}};
  const Json details = rec->details();
  for (const auto& [key, value] : details.items()) j[key] = value;
  if (args.Flag("json")) {
    std::cout << DumpJson(j);
    return 0;
  }
  std::printf("recording   %s\n", rec->path().c_str());
  std::printf("format      %s (sensor %s)\n", rec->format().c_str(), rec->sensor().c_str());
  std::printf("frames      %zu (%d decoded, %zu bad)\n", n, good, bad.size());
  std::printf("resolution  %dx%d   fx %.2f fy %.2f cx %.2f cy %.2f\n", k.width, k.height, k.fx,
              k.fy, k.cx, k.cy);
  std::printf("duration    %.3f s at %.2f Hz\n", rec->duration_s(), rec->frame_rate_hz());
  std::printf("valid depth %.1f %%\n", 100.0 * (good ? valid_sum / good : 0.0));
  std::printf("gravity     %s", gravity_source.c_str());
  for (const auto& [s, c] : sources) std::printf("  [%s: %d frames]", s.c_str(), c);
  std::printf("\n");
  if (!imu.empty())
    std::printf("imu         %zu samples at %.1f Hz (%s%s%s), offset %.4f s, %zu gaps > %.3f s\n",
                imu.size(), imu.rate_hz(),
                !imu.has_orientation()             ? ""
                : imu.orientation_from_filter() ? "filtered orientation "
                                                : "orientation ",
                imu.has_accel() ? "accelerometer" : "", imu.has_gyro() ? " gyro" : "", rec->imu_time_offset_s(), gaps.size(),
                rec->options().imu.max_gap_s);
  else
    std::printf("imu         none\n");
  if (rec->format() == "rosbag") {
    std::printf("topics     ");
    for (const auto& t : details["topics"])
      std::printf(" %s (%s, %d)", t["name"].get<std::string>().c_str(),
                  t["type"].get<std::string>().c_str(), t["count"].get<int>());
    std::printf("\n");
    auto name = [&](const char* key) {
      return details[key].is_null() ? std::string("none") : details[key].get<std::string>();
    };
    std::printf("depth topic %s (%s; time from %s), intrinsics from %s\n", name("depth_topic").c_str(),
                name("depth_encoding").c_str(), name("time_source").c_str(),
                name("camera_info_topic").c_str());
    std::printf("rgb topic   %s\n", name("rgb_topic").c_str());
    std::printf("imu topic   %s: %s\n", name("imu_topic").c_str(), name("gravity").c_str());
    for (const char* kind : {"depth", "rgb", "imu"})
      if (details["candidates"][kind].size() > 1)
        std::printf("candidates  %s: %s\n", kind, details["candidates"][kind].dump().c_str());
    if (details["distortion"]["non_zero"].get<bool>())
      std::printf("distortion  %s %s (not corrected)\n",
                  details["distortion"]["model"].get<std::string>().c_str(),
                  details["distortion"]["D"].dump().c_str());
  }
  for (const auto& g : no_gravity)
    std::printf("no gravity  frame %d: %s\n", g["frame"].get<int>(),
                g["why"].get<std::string>().c_str());
  for (const auto& b : bad)
    std::printf("bad frame   %d: %s\n", b["frame"].get<int>(), b["error"].get<std::string>().c_str());
  return 0;
}

}  // namespace trailpatch
