// TIFF recordings (PCL ImageGrabber's other output): a directory of frame_<ts>_depth.tif[f]
// (16-bit, raw units: mm unless frame_<ts>.xml says otherwise) and optional
// frame_<ts>_rgb.tif[f]. OpenCV decodes the images (image_codec.h).
#include <memory>

#include "trailpatch/codec/image_codec.h"
#include "trailpatch/sensor/grabber_directory.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

class TiffRecording : public Recording {
 public:
  TiffRecording(const std::string& path, const RecordingOptions& options)
      : Recording(path, options) {
    frames_ = ListGrabberFrames(path_, {".tiff", ".tif"});
    // TIFF has no side header we can read cheaply: the first frame fixes the image size.
    const FrameEntry& first = frames_.front();
    const RawDepthImage d = ReadDepth16(first.depth_file);
    sensor_ = "PCL ImageGrabber (TIFF)";
    ReadGrabberCalibration(first, d.width, d.height, &intrinsics_, &depth_scale_m_, &sensor_);
    ThrowIfInvalid(intrinsics_, "", first.depth_file);
    ValidateEntries(path_);
  }

  std::string format() const override { return "tiff"; }

 protected:
  void Decode(size_t i, Frame* frame) const override {
    const FrameEntry& e = BeginFrame(i, frame);
    frame->depth_scale_m = depth_scale_m_;
    DecodeGrabberFrame(e, i, ReadDepth16, ReadRgb8, frame);
  }
};

}  // namespace

std::unique_ptr<Recording> OpenTiffRecording(const std::string& path,
                                             const RecordingOptions& options) {
  return std::make_unique<TiffRecording>(path, options);
}

}  // namespace trailpatch
