#include "trailpatch/annotation/video_sync.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace trailpatch {

VideoSync::VideoSync(VideoInfo video, std::vector<double> recording_times_s,
                     double offset_frames, bool follows)
    : video_(std::move(video)),
      times_s_(std::move(recording_times_s)),
      offset_frames_(offset_frames),
      follows_(follows) {}

double VideoSync::RecordingSeconds(long long recording_frame) const {
  if (times_s_.empty()) return 0;
  const size_t k = static_cast<size_t>(std::clamp<long long>(
      recording_frame, 0, static_cast<long long>(times_s_.size()) - 1));
  return times_s_[k] - times_s_[0];
}

long long VideoSync::VideoFrameFor(long long recording_frame) const {
  const long long f =
      std::llround(offset_frames_ + RecordingSeconds(recording_frame) * video_.fps);
  return std::clamp(f, 0LL, video_.frame_count - 1);
}

long long VideoSync::RecordingFrameFor(long long video_frame) const {
  if (times_s_.empty()) return 0;
  const double t_s = times_s_[0] + (video_frame - offset_frames_) / video_.fps;
  // Nearest timestamp by a scan: recordings are short enough, and it holds for any order.
  size_t best = 0;
  for (size_t k = 1; k < times_s_.size(); ++k)
    if (std::abs(times_s_[k] - t_s) < std::abs(times_s_[best] - t_s)) best = k;
  return static_cast<long long>(best);
}

long long VideoSync::Show(long long f) {
  frame_ = std::clamp(f, 0LL, video_.frame_count - 1);
  return frame_;
}

void VideoSync::SyncHere(long long recording_frame) {
  offset_frames_ = frame_ - RecordingSeconds(recording_frame) * video_.fps;
}

}  // namespace trailpatch
