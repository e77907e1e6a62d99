#include "trailpatch/sensor/frame.h"

#include "trailpatch/util/error.h"

namespace trailpatch {

const char* ToString(GravitySource s) {
  switch (s) {
    case GravitySource::kNone: return "none";
    case GravitySource::kImuOrientation: return "imu_orientation";
    case GravitySource::kAccelerometer: return "accelerometer";
    case GravitySource::kGroundPlane: return "ground_plane";
    case GravitySource::kImuFilter: return "imu_filter";
  }
  return "none";
}

GravitySource GravitySourceFromString(const std::string& s, const std::string& file,
                                      const std::string& field) {
  for (GravitySource g : {GravitySource::kNone, GravitySource::kImuOrientation,
                          GravitySource::kAccelerometer, GravitySource::kGroundPlane,
                          GravitySource::kImuFilter})
    if (s == ToString(g)) return g;
  ThrowError(file, 0, field,
             "unknown gravity source '" + s +
                 "' (expected none, imu_orientation, accelerometer, ground_plane or imu_filter)");
}

}  // namespace trailpatch
