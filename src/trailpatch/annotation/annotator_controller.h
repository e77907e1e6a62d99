// The annotator's state and actions without a GUI toolkit (`trailpatch annotate`, README "The
// annotate window"): the frame shown, the selection, the defaults for new footsteps, the mouse
// gestures on the image, the subject video's sync (video_sync.h) and the live patch preview
// (preview_cache.h). Every edit goes through AnnotationSession (editor.h), which saves after
// every action. Each action returns an AnnotatorChange saying what to redraw and what to tell
// the user; the Qt window (gui/annotator.h) only draws that and forwards events, so everything
// here is tested without a display (test/annotation/annotator_controller_test.cc).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "trailpatch/annotation/editor.h"
#include "trailpatch/annotation/footstep_patch.h"
#include "trailpatch/annotation/preview_cache.h"
#include "trailpatch/annotation/validation.h"
#include "trailpatch/annotation/video_sync.h"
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

// What an action changed: the window redraws from the controller's state after every action;
// these say what else it must do.
struct AnnotatorChange {
  bool image = false;        // Another frame, or RGB / depth switched: redraw the image.
  bool video_frame = false;  // Show the video frame again (decode video_sync()->frame()).
  bool video_sync = false;   // The offset or "follows" changed: update the sync controls.
  bool list = false;         // An edit, or a selection made: rebuild the footstep list.
  std::string status;        // For the status line; empty: leave it as it is.
  bool status_is_error = false;
  // Non-empty: the edit is applied in memory but the save failed (the next edit retries); the
  // window warns with a dialog.
  std::string save_error;

  void Status(std::string s, bool error = false) {
    status = std::move(s);
    status_is_error = error;
  }
};

// The mouse buttons the image reacts to.
enum class MouseButton { kLeft, kRight, kOther };

class AnnotatorController {
 public:
  // The session must stay open while the controller lives. `video`: the subject video's
  // decoder's report, nullopt without a video.
  AnnotatorController(const Recording& recording, AnnotationSession* session,
                      const AnnotatorOptions& options, std::optional<VideoInfo> video);

  // The first frame (options.start_frame, else the first annotated one) and the start-up
  // status (footsteps, errors and warnings of the file).
  AnnotatorChange Start();

  // ----- Frames
  long long frame() const { return current_frame_; }
  long long LastFrame() const { return static_cast<long long>(recording_.size()) - 1; }
  AnnotatorChange GoToFrame(long long f);   // Clamped to the recording.
  AnnotatorChange StepFrames(long long d);  // +-1, 10, 100 (arrow keys, page up / down).
  AnnotatorChange JumpAnnotated(int direction);  // N / Shift+N: next / previous annotated frame.
  AnnotatorChange JumpToFootstep(int id);   // Its frame, selected (a click in the list).
  AnnotatorChange ToggleDepth();
  bool frame_ok() const { return frame_ok_; }
  const std::string& frame_error() const { return frame_error_; }
  const Frame& current() const { return frame_; }
  bool ShowsDepth() const { return depth_view_ || frame_.rgb.empty(); }

  // ----- Selection and mouse gestures on the image ([px] image pixel, centres at integers)
  int selected() const { return selected_id_; }
  const Footstep* SelectedFootstep() const;
  AnnotatorChange Select(int id);  // 0: none.
  // Left press on a footstep grabs it (a drag moves it), elsewhere adds one on release; right
  // press deletes the footstep under the pointer.
  AnnotatorChange Press(MouseButton button, const Eigen::Vector2d& pixel);
  // The pointer moved with the left button down; false when nothing is dragged (no redraw).
  bool Drag(const Eigen::Vector2d& pixel);
  AnnotatorChange Release(MouseButton button, const Eigen::Vector2d& pixel);
  // Footstep `id` is being dragged: it is drawn at drag_pixel(), its patch refitted on release.
  bool IsDragged(int id) const { return dragging_ && drag_id_ == id; }
  const Eigen::Vector2d& drag_pixel() const { return drag_pixel_; }

  // ----- Edits (each one action, saved at once)
  AnnotatorChange DeleteSelected();
  AnnotatorChange Undo() { return UndoRedo(true); }
  AnnotatorChange Redo() { return UndoRedo(false); }
  // The selected footstep's field and the default for new ones (note: the selected only).
  AnnotatorChange SetFoot(Foot foot);
  AnnotatorChange SetSubject(const std::string& subject);
  AnnotatorChange SetTrail(const std::string& trail);
  AnnotatorChange SetNote(const std::string& note);
  AnnotatorChange SetPass(int pass);
  AnnotatorChange CycleSubject();  // S: the next of options.subjects and the file's.
  // Saves when the last change is not on disk yet (closing the window); false with *error.
  bool SaveIfNeeded(std::string* error);

  Foot default_foot() const { return default_foot_; }
  const std::string& default_subject() const { return default_subject_; }
  const std::string& default_trail() const { return default_trail_; }
  int default_pass() const { return default_pass_; }

  // ----- The subject video (nullptr without one)
  const VideoSync* video_sync() const { return video_ ? &*video_ : nullptr; }
  AnnotatorChange ShowVideoFrame(long long f);  // The video slider moved by hand: unlocks.
  AnnotatorChange StepVideo(long long d);       // Stepping on its own unlocks it too.
  AnnotatorChange SetVideoOffset(double offset_frames);
  AnnotatorChange SetVideoFollows(bool follows);
  AnnotatorChange ToggleVideoFollows();
  AnnotatorChange SyncHere();  // This video frame = this recording frame.

  // ----- What the window shows
  // Footstep f's patch (steps 11-15), fitted on first use and cached (preview_cache.h); nullptr
  // when f is not on the shown frame, or the fit failed (then *error says why).
  const FootstepPatch* Preview(const Footstep& f, std::string* error) {
    return previews_.Get(f, error);
  }
  const PreviewCache& preview_cache() const { return previews_; }
  // Checks of the selected footstep, with the depth of the shown frame.
  std::vector<ValidationMessage> SelectedChecks() const;
  // Footsteps with a file-level error (no frame decoded), recomputed when the file changes.
  const std::set<int>& FootstepsWithErrors();
  const AnnotationSession& session() const { return *session_; }
  const Recording& recording() const { return recording_; }

 private:
  void LoadFrame();
  void GoTo(long long f, AnnotatorChange* c);
  void Follow(AnnotatorChange* c);
  void ShowVideo(long long f, AnnotatorChange* c);
  void Unfollow(AnnotatorChange* c);
  // Runs an edit through the session: the status says what was done and when it was saved,
  // or that it was not saved.
  bool Apply(const std::function<bool()>& edit, const std::string& what, AnnotatorChange* c);
  AnnotatorChange UndoRedo(bool undo);
  AnnotatorChange SetText(std::string Footstep::*field, const std::string& value,
                          const char* label, std::string* default_value);
  Footstep NewFootstep(const Eigen::Vector2d& pixel) const;
  Eigen::Vector2d ClampToImage(const Eigen::Vector2d& p) const;

  const Recording& recording_;
  AnnotationSession* session_;
  AnnotatorOptions options_;

  long long current_frame_ = -1;
  bool frame_loaded_ = false;
  bool frame_ok_ = false;
  std::string frame_error_;
  Frame frame_;
  bool depth_view_ = false;
  PreviewCache previews_;

  int selected_id_ = 0;
  int drag_id_ = 0;        // Grabbed by a left press.
  bool dragging_ = false;  // ... and moved far enough to be a drag, not a click.
  bool pending_add_ = false;
  Eigen::Vector2d drag_pixel_ = Eigen::Vector2d::Zero();

  std::string default_subject_, default_trail_;
  int default_pass_ = 1;
  Foot default_foot_ = Foot::kUnknown;
  std::vector<std::string> subjects_;

  std::optional<VideoSync> video_;
  std::set<int> errors_;
  uint64_t errors_revision_ = ~0ull;
};

}  // namespace trailpatch
