#include "trailpatch/annotation/frame_selection.h"

#include <algorithm>

#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

void SortUnique(std::vector<size_t>* frames) {
  std::sort(frames->begin(), frames->end());
  frames->erase(std::unique(frames->begin(), frames->end()), frames->end());
}

}  // namespace

std::vector<size_t> ParseFrameList(const std::string& spec, size_t n, const std::string& what) {
  std::vector<size_t> out;
  if (spec == "all") {
    for (size_t i = 0; i < n; ++i) out.push_back(i);
    return out;
  }
  for (const std::string& raw : Split(spec, ',')) {
    const std::string tok(Trim(raw));
    long long a = 0, b = 0;
    const auto dash = tok.find('-', 1);
    bool ok = dash == std::string::npos ? ParseInt(tok, &a) && (b = a, true)
                                        : ParseInt(tok.substr(0, dash), &a) &&
                                              ParseInt(tok.substr(dash + 1), &b);
    if (!ok || a < 0 || b < a)
      throw Error(what + ": '" + tok + "' is not a frame index or range A-B (expected e.g. 0,5,10-20 or all)");
    if (static_cast<size_t>(b) >= n)
      throw Error(what + ": frame " + std::to_string(b) + " is out of range (the recording has " +
                  std::to_string(n) + " frames)");
    for (long long i = a; i <= b; ++i) out.push_back(static_cast<size_t>(i));
  }
  SortUnique(&out);
  return out;
}

std::vector<size_t> FramesOfAnnotations(const std::string& path, size_t n) {
  const Json j = ReadJsonFile(path);
  const JsonReader r(j, path);
  const JsonReader steps = r["footsteps"];
  std::vector<size_t> out;
  for (size_t i = 0; i < steps.Size(); ++i) {
    const long long f = steps.At(i)["frame"].Integer();
    if (f < 0 || static_cast<size_t>(f) >= n)
      steps.At(i)["frame"].Fail("frame " + std::to_string(f) + " is out of range (the recording has " +
                                std::to_string(n) + " frames)");
    out.push_back(static_cast<size_t>(f));
  }
  SortUnique(&out);
  return out;
}

std::vector<size_t> FramesOfFootsteps(const std::vector<Footstep>& footsteps) {
  std::vector<size_t> out;
  out.reserve(footsteps.size());
  for (const Footstep& s : footsteps) out.push_back(static_cast<size_t>(s.frame));
  SortUnique(&out);
  return out;
}

}  // namespace trailpatch
