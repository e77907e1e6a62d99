// Frames of a subject video (the feet of a volunteer walking the trail, Sec. IV-A) by index,
// decoded with OpenCV's VideoCapture. OpenCV stays in video_source.cc.
#pragma once

#include <memory>
#include <string>

#include "trailpatch/codec/image.h"

namespace trailpatch {

class VideoSource {
 public:
  // Throws Error naming the file when it cannot be opened or has no frames.
  explicit VideoSource(const std::string& path);
  ~VideoSource();
  VideoSource(const VideoSource&) = delete;
  VideoSource& operator=(const VideoSource&) = delete;

  const std::string& path() const { return path_; }
  long long frame_count() const { return frame_count_; }
  double fps() const { return fps_; }  // [Hz] 30 when the file does not say.

  // Decodes frame `index` (0-based). Sequential reads do not seek. False (with a one-line
  // *error naming the file) for an index out of range or a frame that fails to decode.
  bool Read(long long index, RgbImage* out, std::string* error);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  long long frame_count_ = 0;
  double fps_ = 30.0;
};

}  // namespace trailpatch
