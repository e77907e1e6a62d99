#include "trailpatch/sensor/recording_info.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "trailpatch/util/parallel.h"
#include "trailpatch/util/progress.h"

namespace trailpatch {

Json RecordingInfo(const Recording& rec, int threads, bool progress) {
  const size_t n = rec.size();
  struct PerFrame {
    bool ok = false;
    std::string error;
    GravitySource gravity = GravitySource::kNone;
    std::string gravity_note;
    double valid = 0;
  };
  std::vector<PerFrame> per(n);
  {
    Progress bar("info", progress ? n : 0);
    ParallelFor(n, threads, [&](size_t i) {
      FrameReadResult r = rec.TryRead(i);
      per[i].ok = r.ok;
      per[i].error = r.error;
      if (r.ok) {
        size_t valid = 0;
        for (float z : r.frame.depth_m.data) valid += std::isfinite(z);
        per[i].valid = static_cast<double>(valid) / std::max<size_t>(1, r.frame.depth_m.size());
        per[i].gravity = r.frame.gravity_source;
        per[i].gravity_note = r.frame.gravity_note;
      }
      if (progress) bar.Tick();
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
  const ImuStream& imu = rec.imu();
  Json gaps = Json::array();
  for (const auto& [t, dt] : imu.Gaps(rec.options().imu.max_gap_s))
    gaps.push_back({{"after_t_s", t}, {"length_s", dt}});
  const Intrinsics& k = rec.intrinsics();
  Json j = Json{{"path", rec.path()},
              {"format", rec.format()},
              {"sensor", rec.sensor()},
              {"frames", n},
              {"frames_ok", good},
              {"bad_frames", bad},
              {"width", k.width},
              {"height", k.height},
              {"fx", k.fx},
              {"fy", k.fy},
              {"cx", k.cx},
              {"cy", k.cy},
              {"depth_scale_m", rec.depth_scale_m()},
              {"duration_s", rec.duration_s()},
              {"frame_rate_hz", rec.frame_rate_hz()},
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
                {"time_offset_s", rec.imu_time_offset_s()},
                {"gaps", gaps}}}};
  // Format-specific keys (a ROS bag's topics, choices and warnings).
  const Json details = rec.details();  // By value: kept alive for the loop.
  for (const auto& [key, value] : details.items()) j[key] = value;
  return j;
}

}  // namespace trailpatch
