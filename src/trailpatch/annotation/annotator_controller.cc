#include "trailpatch/annotation/annotator_controller.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <utility>

#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

// Screen distance [px] within which a click grabs an existing footstep instead of adding one.
constexpr double kGrabRadiusScreenPx = 8.0;
// Screen distance [px] a grabbed footstep must move before it is a drag, not a click.
constexpr double kDragThresholdScreenPx = 2.0;

// `v` with `digits` decimals, as the status line shows numbers.
std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// Pixels are stored to 0.01 px: the screen gives whole pixels at scale 1 anyway.
Eigen::Vector2d Round(const Eigen::Vector2d& p) {
  return {std::round(p.x() * 100) / 100, std::round(p.y() * 100) / 100};
}

// The wall clock as HH:MM:SS (local time), for "saved at".
std::string LocalTime() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[16];
  std::strftime(buf, sizeof buf, "%H:%M:%S", &tm);
  return buf;
}

std::vector<double> Timestamps(const Recording& recording) {
  std::vector<double> t(recording.size());
  for (size_t k = 0; k < t.size(); ++k) t[k] = recording.entry(k).timestamp_s;
  return t;
}

}  // namespace

bool AnnotatorOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!(scale >= 0.25 && scale <= 8)) return fail("scale must be in [0.25, 8]");
  if (pass < 0) return fail("pass must be >= 0");
  if (!std::isfinite(video_offset_frames)) return fail("video_offset_frames must be finite");
  std::string p;
  if (!patch.Check(&p)) return fail("patch preview: " + p);
  return true;
}

AnnotatorController::AnnotatorController(const Recording& recording, AnnotationSession* session,
                                         const AnnotatorOptions& options,
                                         std::optional<VideoInfo> video)
    : recording_(recording),
      session_(session),
      options_(options),
      depth_view_(options.depth_view),
      previews_(options.patch),
      default_subject_(options.subject),
      default_trail_(options.trail),
      default_pass_(options.pass) {
  // S cycles through --subjects, then the subjects the file already has.
  for (const auto& s : options.subjects)
    if (!s.empty()) subjects_.push_back(s);
  for (const Footstep& f : session_->file().footsteps)
    if (!f.subject.empty() && std::find(subjects_.begin(), subjects_.end(), f.subject) == subjects_.end())
      subjects_.push_back(f.subject);
  if (video)
    video_.emplace(std::move(*video), Timestamps(recording), options.video_offset_frames,
                   options.video_follows);
}

AnnotatorChange AnnotatorController::Start() {
  AnnotatorChange c;
  if (video_) ShowVideo(0, &c);
  long long start = options_.start_frame;
  if (start < 0) start = session_->file().footsteps.empty() ? 0 : session_->file().footsteps.front().frame;
  GoTo(std::clamp<long long>(start, 0, LastFrame()), &c);
  AnnotationValidationOptions o;
  o.check_depth = false;  // Depth is checked per footstep when it is shown; loading stays fast.
  o.hash_mismatch_is_error = false;
  const AnnotationValidationReport r = ValidateAnnotations(session_->file(), recording_, o);
  c.Status(session_->path() + ": " + std::to_string(session_->file().footsteps.size()) +
           " footsteps, " + std::to_string(r.errors) + " errors, " + std::to_string(r.warnings) +
           " warnings (H: help)");
  return c;
}

// ----- Frames ------------------------------------------------------------------------------------

void AnnotatorController::LoadFrame() {
  frame_loaded_ = true;
  frame_error_.clear();
  FrameReadResult r = recording_.TryRead(static_cast<size_t>(current_frame_));
  frame_ok_ = r.ok;
  if (r.ok) {
    frame_ = std::move(r.frame);
  } else {
    frame_ = Frame();
    frame_error_ = r.error;
  }
  previews_.SetFrame(current_frame_, frame_ok_ ? &frame_ : nullptr);
}

void AnnotatorController::GoTo(long long f, AnnotatorChange* c) {
  if (recording_.size() == 0) return;
  f = std::clamp(f, 0LL, LastFrame());
  const bool changed = f != current_frame_;
  current_frame_ = f;
  if (changed || !frame_loaded_) {
    LoadFrame();
    c->image = true;
  }
  // The selection stays only while its footstep is on the frame shown.
  if (selected_id_ != 0) {
    const Footstep* s = session_->editor().Find(selected_id_);
    if (!s || s->frame != current_frame_) selected_id_ = 0;
  }
  if (video_ && video_->follows()) Follow(c);
}

AnnotatorChange AnnotatorController::GoToFrame(long long f) {
  AnnotatorChange c;
  GoTo(f, &c);
  return c;
}

AnnotatorChange AnnotatorController::StepFrames(long long d) {
  return GoToFrame(std::clamp(current_frame_ + d, 0LL, LastFrame()));
}

AnnotatorChange AnnotatorController::JumpAnnotated(int direction) {
  AnnotatorChange c;
  long long best = -1;
  for (const Footstep& f : session_->file().footsteps) {
    if (direction > 0 && f.frame > current_frame_ && (best < 0 || f.frame < best)) best = f.frame;
    if (direction < 0 && f.frame < current_frame_ && (best < 0 || f.frame > best)) best = f.frame;
  }
  if (best < 0) {
    c.Status(direction > 0 ? "no footsteps after this frame" : "no footsteps before this frame");
    return c;
  }
  GoTo(best, &c);
  const auto here = session_->editor().OnFrame(best);
  if (!here.empty()) {
    selected_id_ = here.front()->id;  // Show its patch and checks at once.
    c.list = true;
  }
  return c;
}

AnnotatorChange AnnotatorController::JumpToFootstep(int id) {
  AnnotatorChange c;
  const Footstep* f = session_->editor().Find(id);
  if (!f) return c;
  GoTo(f->frame, &c);
  selected_id_ = id;
  c.list = true;
  return c;
}

AnnotatorChange AnnotatorController::ToggleDepth() {
  AnnotatorChange c;
  depth_view_ = !depth_view_;
  c.image = true;
  return c;
}

// ----- Selection and mouse gestures ------------------------------------------------------------

const Footstep* AnnotatorController::SelectedFootstep() const {
  return selected_id_ ? session_->editor().Find(selected_id_) : nullptr;
}

AnnotatorChange AnnotatorController::Select(int id) {
  selected_id_ = id;
  AnnotatorChange c;
  c.list = true;
  return c;
}

Eigen::Vector2d AnnotatorController::ClampToImage(const Eigen::Vector2d& p) const {
  const Intrinsics& k = recording_.intrinsics();
  return {std::clamp(p.x(), 0.0, k.width - 1.0), std::clamp(p.y(), 0.0, k.height - 1.0)};
}

AnnotatorChange AnnotatorController::Press(MouseButton button, const Eigen::Vector2d& pixel) {
  AnnotatorChange c;
  const double grab_px = kGrabRadiusScreenPx / options_.scale;
  const int near = session_->editor().NearestOnFrame(current_frame_, pixel, grab_px);
  if (button == MouseButton::kLeft) {
    if (near) {
      drag_id_ = near;
      dragging_ = false;
      drag_pixel_ = pixel;
      selected_id_ = near;
      c.list = true;
    } else {
      pending_add_ = true;
    }
  } else if (button == MouseButton::kRight && near) {
    Apply([&] { return session_->Remove(near); }, "deleted #" + std::to_string(near), &c);
    if (selected_id_ == near) selected_id_ = 0;
  }
  return c;
}

bool AnnotatorController::Drag(const Eigen::Vector2d& pixel) {
  if (!drag_id_) return false;
  const Footstep* f = session_->editor().Find(drag_id_);
  if (!f) return false;
  if (!dragging_ && (pixel - f->pixel).norm() * options_.scale < kDragThresholdScreenPx)
    return false;  // A click, not a drag.
  dragging_ = true;
  drag_pixel_ = ClampToImage(pixel);
  return true;
}

AnnotatorChange AnnotatorController::Release(MouseButton button, const Eigen::Vector2d& pixel) {
  AnnotatorChange c;
  if (button != MouseButton::kLeft) return c;
  if (drag_id_ && dragging_) {
    const int id = drag_id_;
    const Eigen::Vector2d to = Round(ClampToImage(pixel));
    drag_id_ = 0;
    dragging_ = false;
    Apply([&] { return session_->Move(id, to); },
          "moved #" + std::to_string(id) + " to (" + Fixed(to.x(), 1) + ", " + Fixed(to.y(), 1) + ")", &c);
  } else if (pending_add_) {
    const Eigen::Vector2d at = Round(ClampToImage(pixel));
    int id = 0;
    Apply([&] {
      id = session_->Add(NewFootstep(at));
      return true;
    }, "added footstep at (" + Fixed(at.x(), 1) + ", " + Fixed(at.y(), 1) + ")", &c);
    if (id == 0) id = session_->editor().next_id() - 1;  // Added, but the save threw.
    selected_id_ = id;
  }
  drag_id_ = 0;
  dragging_ = false;
  pending_add_ = false;
  return c;
}

// ----- Edits -------------------------------------------------------------------------------------

bool AnnotatorController::Apply(const std::function<bool()>& edit, const std::string& what,
                                AnnotatorChange* c) {
  bool changed = false;
  c->list = true;
  try {
    changed = edit();
    if (changed) c->Status(what + "; saved " + LocalTime());
  } catch (const Error& e) {
    changed = true;  // Applied in memory, not on disk.
    c->Status("NOT SAVED (" + what + "): " + e.what(), true);
    c->save_error = e.what();
  }
  return changed;
}

Footstep AnnotatorController::NewFootstep(const Eigen::Vector2d& pixel) const {
  Footstep f;
  f.frame = current_frame_;
  f.timestamp_s = recording_.entry(static_cast<size_t>(current_frame_)).timestamp_s;
  f.pixel = pixel;
  f.subject = default_subject_;
  f.trail = default_trail_;
  f.pass = default_pass_;
  f.foot = default_foot_;
  if (video_)
    f.video = VideoRef{options_.video_ref.empty() ? video_->video().path : options_.video_ref,
                       video_->frame()};
  return f;
}

AnnotatorChange AnnotatorController::DeleteSelected() {
  AnnotatorChange c;
  if (!selected_id_) {
    c.Status("nothing selected to delete");
    return c;
  }
  const int id = selected_id_;
  selected_id_ = 0;
  Apply([&] { return session_->Remove(id); }, "deleted #" + std::to_string(id), &c);
  return c;
}

AnnotatorChange AnnotatorController::UndoRedo(bool undo) {
  AnnotatorChange c;
  const Edit* e = undo ? session_->editor().NextUndo() : session_->editor().NextRedo();
  if (!e) {
    c.Status(undo ? "nothing to undo" : "nothing to redo");
    return c;
  }
  const std::string what =
      std::string(undo ? "undid" : "redid") + " " + e->label + " #" + std::to_string(e->id);
  const int id = e->id;
  // Show where the change happened: the footstep's frame after the undo / redo.
  const std::optional<Footstep> target = undo ? e->before : e->after;
  const std::optional<Footstep> other = undo ? e->after : e->before;
  Apply([&] { return undo ? session_->Undo() : session_->Redo(); }, what, &c);
  GoTo(target ? target->frame : other ? other->frame : current_frame_, &c);
  selected_id_ = session_->editor().Find(id) ? id : 0;
  c.list = true;
  return c;
}

AnnotatorChange AnnotatorController::SetFoot(Foot foot) {
  AnnotatorChange c;
  default_foot_ = foot;
  const Footstep* s = SelectedFootstep();
  if (s && s->foot != foot) {
    Footstep f = *s;
    f.foot = foot;
    Apply([&] { return session_->Replace(f, "foot"); },
          "#" + std::to_string(f.id) + " foot " + FootName(foot), &c);
  } else {
    c.Status(std::string("foot for new footsteps: ") + FootName(foot));
  }
  return c;
}

AnnotatorChange AnnotatorController::SetText(std::string Footstep::*field,
                                             const std::string& value, const char* label,
                                             std::string* default_value) {
  AnnotatorChange c;
  if (default_value) {
    *default_value = value;
    }
  const Footstep* s = SelectedFootstep();
  if (!s || (*s).*field == value) return c;
  Footstep f = *s;
  f.*field = value;
  Apply([&] { return session_->Replace(f, label); },
        "#" + std::to_string(f.id) + " " + label + " \"" + value + "\"", &c);
  return c;
}

AnnotatorChange AnnotatorController::SetSubject(const std::string& subject) {
  return SetText(&Footstep::subject, subject, "subject", &default_subject_);
}

AnnotatorChange AnnotatorController::SetTrail(const std::string& trail) {
  return SetText(&Footstep::trail, trail, "trail", &default_trail_);
}

AnnotatorChange AnnotatorController::SetNote(const std::string& note) {
  if (selected_id_ == 0) return {};  // A note belongs to one footstep: no default.
  return SetText(&Footstep::note, note, "note", nullptr);
}

AnnotatorChange AnnotatorController::SetPass(int pass) {
  AnnotatorChange c;
  default_pass_ = pass;
  const Footstep* s = SelectedFootstep();
  if (!s || s->pass == pass) return c;
  Footstep f = *s;
  f.pass = pass;
  Apply([&] { return session_->Replace(f, "pass"); },
        "#" + std::to_string(f.id) + " pass " + std::to_string(pass), &c);
  return c;
}

AnnotatorChange AnnotatorController::CycleSubject() {
  if (subjects_.empty()) {
    AnnotatorChange c;
    c.Status("no subjects known: type one (Shift+S) or pass --subjects");
    return c;
  }
  // The subject shown: the selected footstep's, else the default.
  const Footstep* s = SelectedFootstep();
  const std::string& current = s ? s->subject : default_subject_;
  auto it = std::find(subjects_.begin(), subjects_.end(), current);
  const std::string next =
      (it == subjects_.end() || it + 1 == subjects_.end()) ? subjects_.front() : *(it + 1);
  AnnotatorChange c = SetSubject(next);
  c.Status("subject: " + next);
  return c;
}

bool AnnotatorController::SaveIfNeeded(std::string* error) {
  if (session_->saved()) return true;
  try {
    session_->Save();
    return true;
  } catch (const Error& e) {
    if (error) *error = e.what();
    return false;
  }
}

// ----- The subject video -------------------------------------------------------------------------

void AnnotatorController::ShowVideo(long long f, AnnotatorChange* c) {
  video_->Show(f);
  c->video_frame = true;
}

void AnnotatorController::Follow(AnnotatorChange* c) {
  ShowVideo(video_->VideoFrameFor(current_frame_), c);
}

void AnnotatorController::Unfollow(AnnotatorChange* c) {
  if (!video_->follows()) return;
  video_->SetFollows(false);
  c->video_sync = true;
}

AnnotatorChange AnnotatorController::ShowVideoFrame(long long f) {
  AnnotatorChange c;
  if (!video_ || f == video_->frame()) return c;
  Unfollow(&c);  // Moved by hand: no longer following.
  ShowVideo(f, &c);
  return c;
}

AnnotatorChange AnnotatorController::StepVideo(long long d) {
  AnnotatorChange c;
  if (!video_) return c;
  Unfollow(&c);
  ShowVideo(video_->frame() + d, &c);
  return c;
}

AnnotatorChange AnnotatorController::SetVideoOffset(double offset_frames) {
  AnnotatorChange c;
  if (!video_) return c;
  video_->SetOffset(offset_frames);
  c.video_sync = true;
  if (video_->follows()) Follow(&c);
  return c;
}

AnnotatorChange AnnotatorController::SetVideoFollows(bool follows) {
  AnnotatorChange c;
  if (!video_) return c;
  video_->SetFollows(follows);
  c.video_sync = true;
  if (follows) Follow(&c);
  return c;
}

AnnotatorChange AnnotatorController::ToggleVideoFollows() {
  if (!video_) return {};
  return SetVideoFollows(!video_->follows());
}

AnnotatorChange AnnotatorController::SyncHere() {
  AnnotatorChange c;
  if (!video_) return c;
  video_->SyncHere(current_frame_);
  c.video_sync = true;
  c.Status("video frame " + std::to_string(video_->frame()) + " = recording frame " +
           std::to_string(current_frame_) + " (offset " + Fixed(video_->offset_frames(), 1) + ")");
  return c;
}

// ----- What the window shows ---------------------------------------------------------------------

std::vector<ValidationMessage> AnnotatorController::SelectedChecks() const {
  const Footstep* s = SelectedFootstep();
  if (!s) return {};
  return ValidateFootstep(*s, session_->file().footsteps, recording_,
                          frame_ok_ ? &frame_.depth_m : nullptr);
}

const std::set<int>& AnnotatorController::FootstepsWithErrors() {
  if (errors_revision_ == session_->editor().revision()) return errors_;
  errors_revision_ = session_->editor().revision();
  // File-level checks without decoding frames (cheap): which footsteps carry errors.
  errors_.clear();
  for (const Footstep& f : session_->file().footsteps)
    for (const ValidationMessage& m : ValidateFootstep(f, session_->file().footsteps, recording_, nullptr))
      if (m.severity == ValidationSeverity::kError) errors_.insert(f.id);
  return errors_;
}

}  // namespace trailpatch
