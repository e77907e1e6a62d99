#include "trailpatch/annotation/preview_cache.h"

#include <cstdint>
#include <utility>

#include "trailpatch/util/error.h"

namespace trailpatch {

void PreviewCache::SetFrame(long long index, const Frame* frame) {
  frame_index_ = index;
  frame_ = frame;
  prepared_valid_ = false;
}

const FootstepPatch* PreviewCache::Get(const Footstep& f, std::string* error) {
  if (!frame_ || f.frame != frame_index_) return nullptr;
  auto it = entries_.find(f.id);
  if (it != entries_.end() && it->second.frame == f.frame && it->second.pixel == f.pixel) {
    ++hits_;
    return &it->second.patch;
  }
  try {
    if (!prepared_valid_) {
      prepared_ = PrepareFrame(*frame_, options_);
      prepared_valid_ = true;
    }
    // The footstep id picks the neighbourhood's random stream: the same patch every time.
    Entry e{f.frame, f.pixel,
            FitFootstepPatch(prepared_, f.pixel, static_cast<uint64_t>(f.id), options_)};
    ++fits_;
    return &(entries_[f.id] = std::move(e)).patch;
  } catch (const Error& e) {
    if (error) *error = e.what();
    return nullptr;
  }
}

}  // namespace trailpatch
