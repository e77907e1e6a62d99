// The subject video beside a recording (ICRA 2014 Sec. IV-A: the footholds were chosen by
// watching a volunteer walk the trail): which video frame shows recording frame k, and back.
// The two clocks are tied by one offset, set by the annotator ("sync here"):
//   video frame = offset_frames + (t_k - t_0) * video fps
// with t_k the recording's timestamp of frame k. No decoding here (gui/video_source.h decodes),
// so the mapping is tested without a display.
#pragma once

#include <string>
#include <vector>

namespace trailpatch {

// What the annotator needs to know of a video file, as its decoder reports it.
struct VideoInfo {
  std::string path;
  long long frame_count = 0;  // >= 1.
  double fps = 30.0;          // [Hz]
};

class VideoSync {
 public:
  // `recording_times_s`: each recording frame's timestamp [s]; offset as above. The shown video
  // frame starts at 0.
  VideoSync(VideoInfo video, std::vector<double> recording_times_s, double offset_frames,
            bool follows);

  const VideoInfo& video() const { return video_; }
  double offset_frames() const { return offset_frames_; }
  bool follows() const { return follows_; }  // The shown video frame tracks the recording's.
  long long frame() const { return frame_; }  // The video frame shown.

  // The video frame showing recording frame `recording_frame`, rounded to the nearest and
  // clamped to the video.
  long long VideoFrameFor(long long recording_frame) const;
  // The recording frame whose timestamp is nearest to the time video frame `video_frame` shows
  // (the inverse of VideoFrameFor where the video is at least as fast as the recording).
  long long RecordingFrameFor(long long video_frame) const;
  // [s] Recording frame k's time since frame 0 (the "+ s" of the annotator's frame label).
  double RecordingSeconds(long long recording_frame) const;

  // Shows video frame `f` (clamped to the video); returns the frame shown.
  long long Show(long long f);
  void SetOffset(double offset_frames) { offset_frames_ = offset_frames; }
  void SetFollows(bool follows) { follows_ = follows; }
  // Ties the shown video frame to recording frame `recording_frame` (the new offset).
  void SyncHere(long long recording_frame);

 private:
  VideoInfo video_;
  std::vector<double> times_s_;
  double offset_frames_ = 0;
  bool follows_ = false;
  long long frame_ = 0;
};

}  // namespace trailpatch
