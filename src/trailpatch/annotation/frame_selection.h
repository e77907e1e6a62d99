// Which frames a command processes: --frames all|LIST and --frames-of ANNOTATIONS.json (auto), and
// the frames of the footsteps humans annotated (experiment runs auto on exactly those, so the
// automatic and the human-selected patches of Table I come from the same frames, paper Sec. IV).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "trailpatch/annotation/annotation.h"

namespace trailpatch {

// "all" or a comma list of indices and inclusive ranges ("0,5,10-20"); sorted, unique. Throws
// Error naming `what` for a bad token or an index >= num_frames.
std::vector<size_t> ParseFrameList(const std::string& spec, size_t num_frames,
                                   const std::string& what = "--frames");

// The distinct frames `footsteps` are on, ascending. Frames are not checked against a recording
// (a footstep outside it is the caller's to report: human lists it as failed, auto as a bad frame).
std::vector<size_t> FramesOfFootsteps(const std::vector<Footstep>& footsteps);

// The distinct frames, ascending, that the footsteps of the annotation file at `path` are on.
// Reads only each footstep's "frame" (not the whole schema); throws Error "PATH:
// footsteps[i].frame: ..." for a frame outside 0 .. num_frames - 1.
std::vector<size_t> FramesOfAnnotations(const std::string& path, size_t num_frames);

}  // namespace trailpatch
