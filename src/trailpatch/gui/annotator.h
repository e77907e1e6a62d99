// The desktop footstep annotator (`trailpatch annotate`, README "The annotate window"), Qt5
// Widgets. Everything it changes goes through AnnotationSession (annotation/editor.h), which
// saves after every action; this module only shows and dispatches. Nothing below gui/ depends on
// it, and it is the only module that links Qt.
#pragma once

#include <string>
#include <vector>

#include "trailpatch/annotation/editor.h"
#include "trailpatch/annotation/footstep_patch.h"
#include "trailpatch/sensor/recording.h"

namespace trailpatch {

struct AnnotatorOptions {
  std::string video_path;   // Subject video for the second pane (empty: no pane).
  std::string video_ref;    // How footsteps record the video file (default: video_path).
  double video_offset_frames = 0;  // [frames] video frame = offset + (t - t0) * video fps.
  bool video_follows = false;      // Start with the video locked to the recording.
  std::vector<std::string> subjects;  // S cycles through these (plus the file's own).
  std::string subject;      // Defaults for new footsteps.
  std::string trail;
  int pass = 1;
  long long start_frame = -1;  // -1: the first annotated frame, else 0.
  double scale = 1.0;          // Display scale of the recording image (1 = 1:1 pixels).
  bool depth_view = false;     // Start with the colourised depth instead of RGB.
  // Test hook: a JSON file written whenever the window's geometry changes, giving the screen
  // position of image pixel (0, 0)'s top-left corner and the scale:
  //   {"image_x", "image_y", "scale", "width", "height", "frame"}. Screen point (x, y) is image
  //   pixel ((x - image_x + 0.5) / scale - 0.5, ...) (pixel centres at integers). Also the state
  //   (selected, footsteps, revision, saved, video_frame) and the screen centre of the footstep
  //   list's first row (list_first_x, list_first_y; -1 when empty).
  std::string layout_file;
  FootstepPatchOptions patch;  // The live preview's fit.

  // scale in [0.25, 8], pass >= 0, finite offset, valid patch options.
  bool Check(std::string* why = nullptr) const;
};

// Opens the window and runs until it is closed (Q, Ctrl+Q or the window's close button). The
// session must already be open (the command has reported any error of the file before).
// Returns the process exit status. Throws Error when there is no display.
int RunAnnotator(const Recording& recording, AnnotationSession* session,
                 const AnnotatorOptions& options);

}  // namespace trailpatch
