// The annotator's live patch preview (steps 11-15 at each footstep, footstep_patch.h), fitted
// once per footstep and position: stage I of the shown frame is prepared on the first fit and
// reused for every footstep on it; a footstep's patch is reused until the footstep moves to
// another pixel or frame. Patches of other frames are kept, so going back to a frame shows its
// patches without refitting.
#pragma once

#include <Eigen/Core>
#include <map>
#include <string>
#include <utility>

#include "trailpatch/annotation/annotation.h"
#include "trailpatch/annotation/footstep_patch.h"
#include "trailpatch/sensor/frame.h"

namespace trailpatch {

class PreviewCache {
 public:
  explicit PreviewCache(FootstepPatchOptions options) : options_(std::move(options)) {}

  // The frame now shown, `frame` nullptr when it cannot be read (no previews then). The frame
  // must outlive the cache's use of it. Drops the prepared stage I, keeps the fitted patches.
  void SetFrame(long long index, const Frame* frame);

  // The patch at `footstep`, fitted on first use and reused while the footstep keeps its frame
  // and pixel. nullptr when the footstep is not on the shown frame, the frame cannot be read, or
  // the fit throws (then *error says why).
  const FootstepPatch* Get(const Footstep& footstep, std::string* error);

  // Counters for tests: Get() calls answered from the cache, and fits made.
  long long hits() const { return hits_; }
  long long fits() const { return fits_; }

 private:
  struct Entry {
    long long frame = -1;
    Eigen::Vector2d pixel;
    FootstepPatch patch;
  };

  FootstepPatchOptions options_;
  long long frame_index_ = -1;
  const Frame* frame_ = nullptr;
  bool prepared_valid_ = false;
  PreparedFrame prepared_;
  std::map<int, Entry> entries_;  // By footstep id (ids are never reused).
  long long hits_ = 0;
  long long fits_ = 0;
};

}  // namespace trailpatch
