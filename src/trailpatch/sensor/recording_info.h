// What a recording holds (`trailpatch info --json`, and `Recording.info()` in Python): every
// frame is decoded once (in parallel) so bad frames, gravity per frame and the valid-depth
// fraction are facts, not guesses.
#pragma once

#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {

// {path, format, sensor, frames, frames_ok, bad_frames [{frame, error}], width, height, fx, fy,
//  cx, cy, depth_scale_m, duration_s, frame_rate_hz, gravity_source (one source, "none" or
//  "mixed"), gravity_sources {source: frames}, frames_without_gravity [{frame, why}],
//  valid_depth_fraction (mean over decoded frames), imu {samples, rate_hz, has_orientation,
//  has_accelerometer, time_offset_s, gaps [{after_t_s, length_s}]}}.
// `threads`: decoding threads (0 = all cores); `progress`: a bar on a terminal's stderr.
Json RecordingInfo(const Recording& recording, int threads, bool progress = true);

}  // namespace trailpatch
