// The annotator without a display (issue 15): AnnotatorController's key and mouse actions change
// the annotation as the window's user expects, undo / redo go through the editor, the video sync
// maps frames both ways on a known offset and rate, the preview cache refits only a footstep that
// moved, and every action is saved at once, atomically (or said not to be).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "test_scene.h"
#include "test_util.h"
#include "trailpatch/annotation/annotator_controller.h"
#include "trailpatch/sensor/recording.h"

namespace trailpatch {
namespace {

const std::string kHash = "sha256:" + std::string(64, 'c');

// The analytic scene at 320x240 (a fast stage I), 10 frames at 30 Hz.
const Recording& SceneRecording() {
  static const std::unique_ptr<Recording> rec = [] {
    const std::string dir = test::ScratchDir("annotator_controller_scene");
    test::WriteTestRecording(test::MakeScene(320, 240, 10), dir + "/rec");
    return OpenRecording(dir + "/rec");
  }();
  return *rec;
}

struct Fixture {
  std::string dir;
  std::string path;
  std::unique_ptr<AnnotationSession> session;
  std::unique_ptr<AnnotatorController> ctl;
};

SessionOptions FixedClock() {
  SessionOptions o;
  o.annotator = "tester";
  o.clock = [] { return std::string("2014-05-31T12:00:00Z"); };
  o.lock = false;  // The save-failure test removes the folder.
  return o;
}

// A new annotation file in a fresh folder, the controller started on frame 0.
Fixture OpenFixture(const std::string& name, AnnotatorOptions options = {},
             std::optional<VideoInfo> video = std::nullopt) {
  Fixture f;
  f.dir = test::ScratchDir(name);
  f.path = f.dir + "/footsteps.json";
  f.session = AnnotationSession::Open(f.path, SceneRecording().path(), kHash, FixedClock());
  if (options.subject.empty()) options.subject = "s1";
  if (options.trail.empty()) options.trail = "t1";
  f.ctl = std::make_unique<AnnotatorController>(SceneRecording(), f.session.get(), options, video);
  f.ctl->Start();
  return f;
}

// A left click (press and release at the same pixel).
AnnotatorChange Click(AnnotatorController* c, double u, double v) {
  c->Press(MouseButton::kLeft, Eigen::Vector2d(u, v));
  return c->Release(MouseButton::kLeft, Eigen::Vector2d(u, v));
}

TEST(AnnotatorController, StartsOnTheFirstAnnotatedFrameAndSaysWhatItLoaded) {
  Fixture f = OpenFixture("annotator_controller_start");
  EXPECT_EQ(f.ctl->frame(), 0);
  EXPECT_TRUE(f.ctl->frame_ok());
  f.ctl->GoToFrame(4);
  Click(f.ctl.get(), 50, 60);
  f.ctl->GoToFrame(7);
  Click(f.ctl.get(), 70, 80);
  f.ctl.reset();
  f.session.reset();

  // Reopened: the first annotated frame, and the start-up status names the file.
  f.session = AnnotationSession::Open(f.path, SceneRecording().path(), kHash, FixedClock());
  AnnotatorController ctl(SceneRecording(), f.session.get(), AnnotatorOptions(), std::nullopt);
  const AnnotatorChange c = ctl.Start();
  EXPECT_EQ(ctl.frame(), 4);
  EXPECT_TRUE(c.image);
  EXPECT_EQ(c.status.rfind(f.path + ": 2 footsteps, ", 0), 0u) << c.status;
}

TEST(AnnotatorController, ClickAddsDragMovesRightClickDeletes) {
  Fixture f = OpenFixture("annotator_controller_mouse");
  AnnotatorController& c = *f.ctl;
  c.GoToFrame(3);
  c.SetFoot(Foot::kLeft);

  // A click on an empty place adds a footstep there with the defaults, and selects it.
  AnnotatorChange ch = Click(&c, 100, 120);
  ASSERT_EQ(f.session->file().footsteps.size(), 1u);
  const Footstep added = f.session->file().footsteps[0];
  EXPECT_EQ(added.frame, 3);
  EXPECT_EQ(added.pixel, Eigen::Vector2d(100, 120));
  EXPECT_EQ(added.foot, Foot::kLeft);
  EXPECT_EQ(added.subject, "s1");
  EXPECT_EQ(added.trail, "t1");
  EXPECT_EQ(added.pass, 1);
  EXPECT_FALSE(added.video);
  EXPECT_EQ(c.selected(), added.id);
  EXPECT_TRUE(ch.list);
  EXPECT_EQ(ch.status.rfind("added footstep at (100.0, 120.0); saved ", 0), 0u) << ch.status;
  EXPECT_FALSE(ch.status_is_error);

  // Pressing on it grabs it; a move under 2 screen pixels is still a click, then it drags.
  c.Press(MouseButton::kLeft, Eigen::Vector2d(103, 121));  // Within the 8 px grab radius.
  EXPECT_EQ(c.selected(), added.id);
  EXPECT_FALSE(c.Drag(Eigen::Vector2d(101, 120)));
  EXPECT_TRUE(c.Drag(Eigen::Vector2d(110, 125)));
  EXPECT_TRUE(c.IsDragged(added.id));
  EXPECT_EQ(c.drag_pixel(), Eigen::Vector2d(110, 125));
  EXPECT_EQ(f.session->file().footsteps[0].pixel, Eigen::Vector2d(100, 120));  // Not yet moved.
  ch = c.Release(MouseButton::kLeft, Eigen::Vector2d(110.004, 125.006));
  EXPECT_FALSE(c.IsDragged(added.id));
  EXPECT_EQ(f.session->file().footsteps[0].pixel, Eigen::Vector2d(110, 125.01));  // To 0.01 px.
  EXPECT_EQ(ch.status.rfind("moved #1 to (110.0, 125.0); saved ", 0), 0u) << ch.status;
  EXPECT_EQ(f.session->file().footsteps.size(), 1u);

  // A drag off the image stops at its edge.
  c.Press(MouseButton::kLeft, Eigen::Vector2d(110, 125));
  EXPECT_TRUE(c.Drag(Eigen::Vector2d(-40, 500)));
  EXPECT_EQ(c.drag_pixel(), Eigen::Vector2d(0, 239));
  c.Release(MouseButton::kLeft, Eigen::Vector2d(-40, 500));
  EXPECT_EQ(f.session->file().footsteps[0].pixel, Eigen::Vector2d(0, 239));

  // A right click far from it does nothing; on it, deletes it and clears the selection.
  c.Press(MouseButton::kRight, Eigen::Vector2d(200, 100));
  EXPECT_EQ(f.session->file().footsteps.size(), 1u);
  ch = c.Press(MouseButton::kRight, Eigen::Vector2d(2, 236));
  EXPECT_TRUE(f.session->file().footsteps.empty());
  EXPECT_EQ(c.selected(), 0);
  EXPECT_EQ(ch.status.rfind("deleted #1; saved ", 0), 0u) << ch.status;
  EXPECT_EQ(c.DeleteSelected().status, "nothing selected to delete");
}

TEST(AnnotatorController, UndoRedoShowTheFrameWhereTheChangeHappened) {
  Fixture f = OpenFixture("annotator_controller_undo");
  AnnotatorController& c = *f.ctl;
  EXPECT_EQ(c.Undo().status, "nothing to undo");
  c.GoToFrame(2);
  Click(&c, 50, 50);
  c.Press(MouseButton::kLeft, Eigen::Vector2d(50, 50));
  c.Drag(Eigen::Vector2d(60, 55));
  c.Release(MouseButton::kLeft, Eigen::Vector2d(60, 55));
  c.GoToFrame(7);
  EXPECT_EQ(c.selected(), 0);  // The selection stays on its own frame.

  AnnotatorChange ch = c.Undo();  // The move, from another frame: back to frame 2, selected.
  EXPECT_EQ(ch.status.rfind("undid move #1; saved ", 0), 0u) << ch.status;
  EXPECT_EQ(c.frame(), 2);
  EXPECT_TRUE(ch.image);
  EXPECT_EQ(c.selected(), 1);
  EXPECT_EQ(f.session->file().Find(1)->pixel, Eigen::Vector2d(50, 50));
  ch = c.Undo();  // The add: gone, nothing selected.
  EXPECT_TRUE(f.session->file().footsteps.empty());
  EXPECT_EQ(c.selected(), 0);
  ch = c.Redo();
  EXPECT_EQ(c.selected(), 1);
  EXPECT_EQ(f.session->file().Find(1)->pixel, Eigen::Vector2d(50, 50));
  ch = c.Redo();
  EXPECT_EQ(f.session->file().Find(1)->pixel, Eigen::Vector2d(60, 55));
  EXPECT_EQ(c.Redo().status, "nothing to redo");
  EXPECT_TRUE(f.session->saved());
}

TEST(AnnotatorController, FramesStepClampAndJumpToAnnotatedOnes) {
  Fixture f = OpenFixture("annotator_controller_frames");
  AnnotatorController& c = *f.ctl;
  EXPECT_EQ(c.LastFrame(), 9);
  EXPECT_FALSE(c.StepFrames(-1).image);  // Already on frame 0: nothing to redraw.
  EXPECT_TRUE(c.StepFrames(100).image);
  EXPECT_EQ(c.frame(), 9);
  c.GoToFrame(-5);
  EXPECT_EQ(c.frame(), 0);
  c.GoToFrame(3);
  Click(&c, 40, 40);
  c.GoToFrame(6);
  Click(&c, 80, 80);
  c.GoToFrame(0);
  EXPECT_EQ(c.JumpAnnotated(-1).status, "no footsteps before this frame");
  c.JumpAnnotated(+1);
  EXPECT_EQ(c.frame(), 3);
  EXPECT_EQ(c.selected(), 1);  // Its patch and checks are shown at once.
  c.JumpAnnotated(+1);
  EXPECT_EQ(c.frame(), 6);
  EXPECT_EQ(c.selected(), 2);
  EXPECT_EQ(c.JumpAnnotated(+1).status, "no footsteps after this frame");
  c.JumpToFootstep(1);  // A click in the list.
  EXPECT_EQ(c.frame(), 3);
  EXPECT_EQ(c.selected(), 1);
  EXPECT_TRUE(c.Select(0).list);
  EXPECT_EQ(c.SelectedFootstep(), nullptr);
  const bool depth = c.ShowsDepth();
  EXPECT_TRUE(c.ToggleDepth().image);
  EXPECT_NE(c.ShowsDepth(), depth);
}

TEST(AnnotatorController, FieldsChangeTheSelectedFootstepAndTheDefaults) {
  AnnotatorOptions o;
  o.subjects = {"alice", "bob"};
  Fixture f = OpenFixture("annotator_controller_fields", o);
  AnnotatorController& c = *f.ctl;
  // Nothing selected: the defaults for new footsteps change, the file does not.
  EXPECT_EQ(c.SetFoot(Foot::kRight).status, "foot for new footsteps: right");
  c.SetPass(2);
  c.SetTrail("ridge");
  EXPECT_TRUE(c.SetNote("ignored").status.empty());  // A note has no default.
  EXPECT_EQ(f.session->editor().revision(), 0u);
  const test::TestScene scene = test::MakeScene(320, 240, 10);
  Click(&c, scene.ground_pixel.x(), scene.ground_pixel.y());
  const Footstep* s = c.SelectedFootstep();
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->foot, Foot::kRight);
  EXPECT_EQ(s->pass, 2);
  EXPECT_EQ(s->trail, "ridge");
  EXPECT_EQ(s->note, "");

  // Selected: each field is one saved action on it (and the default for the next ones).
  EXPECT_EQ(c.SetFoot(Foot::kLeft).status.rfind("#1 foot left; saved ", 0), 0u);
  EXPECT_EQ(c.SetNote("on moss").status.rfind("#1 note \"on moss\"; saved ", 0), 0u);
  EXPECT_EQ(c.SetPass(3).status.rfind("#1 pass 3; saved ", 0), 0u);
  EXPECT_TRUE(c.SetPass(3).status.empty());  // Unchanged: no action.
  EXPECT_EQ(f.session->editor().NextUndo()->label, "pass");
  // S cycles --subjects (then the file's) from the one shown: s1 is not in the list -> alice.
  EXPECT_EQ(c.CycleSubject().status, "subject: alice");
  EXPECT_EQ(c.SelectedFootstep()->subject, "alice");
  EXPECT_EQ(c.CycleSubject().status, "subject: bob");
  EXPECT_EQ(c.CycleSubject().status, "subject: alice");
  EXPECT_EQ(c.default_subject(), "alice");
  EXPECT_EQ(c.default_pass(), 3);
  const Footstep* saved = f.session->file().Find(1);
  EXPECT_EQ(saved->foot, Foot::kLeft);
  EXPECT_EQ(saved->note, "on moss");
  EXPECT_EQ(saved->pass, 3);
  EXPECT_TRUE(c.SelectedChecks().empty());
}

TEST(VideoSync, MapsFramesBothWaysOnAKnownOffsetAndRate) {
  // Recording at 30 Hz from t = 1000 s, video at 60 Hz, offset 12 frames: video = 12 + 2 k.
  std::vector<double> t;
  for (int k = 0; k < 30; ++k) t.push_back(1000.0 + k / 30.0);
  VideoSync sync(VideoInfo{"v.avi", 100, 60.0}, t, 12.0, false);
  for (int k = 0; k < 30; ++k) {
    EXPECT_EQ(sync.VideoFrameFor(k), 12 + 2 * k) << "recording frame " << k;
    EXPECT_EQ(sync.RecordingFrameFor(12 + 2 * k), k) << "recording frame " << k;
  }
  EXPECT_NEAR(sync.RecordingSeconds(6), 0.2, 1e-9);  // Timestamps near 1000 s: not exact.
  // Outside either stream: clamped to it.
  EXPECT_EQ(sync.RecordingFrameFor(0), 0);
  EXPECT_EQ(sync.RecordingFrameFor(99), 29);
  sync.SetOffset(80);
  EXPECT_EQ(sync.VideoFrameFor(29), 99);
  sync.SetOffset(-20);
  EXPECT_EQ(sync.VideoFrameFor(0), 0);
  // Sync here: video frame 40 shows recording frame 5 -> offset 40 - 5 / 30 * 60 = 30.
  EXPECT_EQ(sync.Show(40), 40);
  sync.SyncHere(5);
  EXPECT_NEAR(sync.offset_frames(), 30.0, 1e-9);
  EXPECT_EQ(sync.VideoFrameFor(5), 40);
  EXPECT_EQ(sync.RecordingFrameFor(40), 5);
  EXPECT_EQ(sync.Show(1000), 99);
  EXPECT_EQ(sync.Show(-3), 0);
}

TEST(AnnotatorController, VideoFollowsTheRecordingUntilSteppedByHand) {
  AnnotatorOptions o;
  o.video_offset_frames = 2;
  o.video_follows = true;
  o.video_ref = "subject.avi";
  Fixture f = OpenFixture("annotator_controller_video", o, VideoInfo{"/data/subject.avi", 60, 30.0});
  AnnotatorController& c = *f.ctl;
  ASSERT_NE(c.video_sync(), nullptr);
  EXPECT_EQ(c.video_sync()->frame(), 2);  // Frame 0 + offset 2 (30 Hz both).
  AnnotatorChange ch = c.GoToFrame(3);
  EXPECT_TRUE(ch.video_frame);
  EXPECT_EQ(c.video_sync()->frame(), 5);
  Click(&c, 60, 60);  // A new footstep records the video frame shown, by --video-ref.
  ASSERT_TRUE(c.SelectedFootstep()->video);
  EXPECT_EQ(c.SelectedFootstep()->video->file, "subject.avi");
  EXPECT_EQ(c.SelectedFootstep()->video->frame, 5);

  ch = c.StepVideo(10);  // Stepping on its own unlocks the video.
  EXPECT_TRUE(ch.video_sync);
  EXPECT_FALSE(c.video_sync()->follows());
  EXPECT_EQ(c.video_sync()->frame(), 15);
  EXPECT_FALSE(c.GoToFrame(4).video_frame);
  EXPECT_EQ(c.video_sync()->frame(), 15);
  ch = c.SyncHere();  // Video 15 = recording 4: offset 11.
  EXPECT_EQ(ch.status, "video frame 15 = recording frame 4 (offset 11.0)");
  ch = c.ToggleVideoFollows();
  EXPECT_TRUE(c.video_sync()->follows());
  c.GoToFrame(9);
  EXPECT_EQ(c.video_sync()->frame(), 20);
  c.SetVideoOffset(100);  // Clamped to the video's last frame.
  EXPECT_EQ(c.video_sync()->frame(), 59);
  EXPECT_TRUE(c.ShowVideoFrame(7).video_sync);  // The slider, by hand: unlocked again.
  EXPECT_FALSE(c.video_sync()->follows());
  EXPECT_EQ(c.video_sync()->frame(), 7);
}

TEST(AnnotatorController, PreviewCacheRefitsOnlyAFootstepThatMoved) {
  Fixture f = OpenFixture("annotator_controller_preview");
  AnnotatorController& c = *f.ctl;
  const test::TestScene scene = test::MakeScene(320, 240, 10);
  Click(&c, scene.rock_pixel.x(), scene.rock_pixel.y());
  Click(&c, scene.ground_pixel.x(), scene.ground_pixel.y());
  const Footstep rock = *f.session->file().Find(1);
  const Footstep ground = *f.session->file().Find(2);

  std::string error;
  const FootstepPatch* p = c.Preview(rock, &error);
  ASSERT_NE(p, nullptr) << error;
  EXPECT_TRUE(p->has_seed);
  EXPECT_FALSE(p->boundary_px.empty());
  EXPECT_EQ(c.preview_cache().fits(), 1);
  EXPECT_EQ(c.Preview(rock, &error), p);  // The same patch, not refitted.
  EXPECT_EQ(c.preview_cache().hits(), 1);
  ASSERT_NE(c.Preview(ground, &error), nullptr);
  EXPECT_EQ(c.preview_cache().fits(), 2);

  // Moving the rock's footstep refits it (only it); its seed follows the new pixel.
  c.Press(MouseButton::kLeft, rock.pixel);
  c.Drag(rock.pixel + Eigen::Vector2d(12, 6));
  c.Release(MouseButton::kLeft, rock.pixel + Eigen::Vector2d(12, 6));
  const Footstep moved = *f.session->file().Find(1);
  p = c.Preview(moved, &error);
  ASSERT_NE(p, nullptr) << error;
  EXPECT_EQ(c.preview_cache().fits(), 3);
  EXPECT_LT((p->seed_pixel.cast<double>() - moved.pixel).norm(), 4.5);
  c.Preview(ground, &error);
  EXPECT_EQ(c.preview_cache().fits(), 3);

  // Another frame: no preview of footsteps not on it; back again, the patches are still cached.
  c.GoToFrame(5);
  EXPECT_EQ(c.Preview(moved, &error), nullptr);
  c.GoToFrame(0);
  EXPECT_NE(c.Preview(moved, &error), nullptr);
  EXPECT_EQ(c.preview_cache().fits(), 3);
  EXPECT_TRUE(error.empty()) << error;
}

// The files in the annotation folder, by name.
std::vector<std::string> Files(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

TEST(AnnotatorController, EveryActionIsSavedAtOnceAndAtomically) {
  Fixture f = OpenFixture("annotator_controller_autosave");
  AnnotatorController& c = *f.ctl;
  Click(&c, 20, 30);
  EXPECT_EQ(Files(f.dir), std::vector<std::string>{"footsteps.json"});
  c.SetPass(4);
  // The file on disk is the session's state; the previous version is the .bak; no temporary
  // file is left behind.
  EXPECT_EQ(Files(f.dir), (std::vector<std::string>{"footsteps.json", "footsteps.json.bak"}));
  EXPECT_EQ(LoadAnnotationFile(f.path).footsteps.at(0).pass, 4);
  EXPECT_EQ(LoadAnnotationFile(f.path + ".bak").footsteps.at(0).pass, 1);
  EXPECT_TRUE(f.session->saved());

  // The folder is gone: the action is kept in memory, said NOT SAVED, and the window is told.
  std::filesystem::remove_all(f.dir);
  AnnotatorChange ch = Click(&c, 90, 90);
  EXPECT_EQ(f.session->file().footsteps.size(), 2u);
  EXPECT_EQ(c.selected(), 2);
  EXPECT_FALSE(f.session->saved());
  EXPECT_TRUE(ch.status_is_error);
  EXPECT_EQ(ch.status.rfind("NOT SAVED (added footstep at (90.0, 90.0)): ", 0), 0u) << ch.status;
  EXPECT_FALSE(ch.save_error.empty());
  std::string error;
  EXPECT_FALSE(c.SaveIfNeeded(&error));
  EXPECT_FALSE(error.empty());

  // Back: the next action saves both; closing then has nothing left to save.
  std::filesystem::create_directories(f.dir);
  ch = c.SetNote("retry");
  EXPECT_TRUE(ch.save_error.empty()) << ch.save_error;
  EXPECT_TRUE(f.session->saved());
  EXPECT_EQ(LoadAnnotationFile(f.path).footsteps.size(), 2u);
  EXPECT_TRUE(c.SaveIfNeeded(&error));
  EXPECT_EQ(Files(f.dir), std::vector<std::string>{"footsteps.json"});
}

}  // namespace
}  // namespace trailpatch
