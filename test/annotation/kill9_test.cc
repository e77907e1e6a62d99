// "Killing the program at any moment loses at most the last action": a driver process performs
// seeded random edits through AnnotationSession (the annotator's code path: every action saved
// atomically, previous version kept as .bak) and is killed with SIGKILL at seeded random moments.
// After every kill the file on disk must parse, validate against the recording, and hold exactly
// the state after the K actions the driver reported done, or after K + 1 (the one in flight).
#include <gtest/gtest.h>

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "random_edits.h"
#include "test_scene.h"
#include "test_util.h"
#include "trailpatch/annotation/validation.h"
#include "trailpatch/sensor/recording.h"

extern char** environ;

namespace trailpatch {
namespace {

struct Child {
  pid_t pid = -1;
  int out_fd = -1;
};

Child Spawn(const std::vector<std::string>& args) {
  int fds[2];
  if (::pipe(fds) != 0) ADD_FAILURE() << "pipe failed";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  Child c;
  const int rc = posix_spawn(&c.pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (rc != 0) ADD_FAILURE() << "cannot start " << args[0];
  c.out_fd = fds[0];
  return c;
}

std::string ReadAll(int fd) {
  std::string s;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof(buf))) > 0) s.append(buf, static_cast<size_t>(n));
  ::close(fd);
  return s;
}

TEST(AnnotationKill9, TheFileOnDiskIsAlwaysValidAndLosesAtMostOneAction) {
  const std::string dir = test::ScratchDir("annotation_kill9");
  const std::string rec_dir = dir + "/rec";
  // 20 frames of 320x240: room for 13,200 footsteps at distinct places (random_edits.h).
  test::WriteTestRecording(test::MakeScene(320, 240, 20), rec_dir);
  const auto rec = OpenRecording(rec_dir);
  test::EditWorld w;
  w.width = rec->intrinsics().width;
  w.height = rec->intrinsics().height;
  for (const auto& e : rec->entries()) w.timestamps.push_back(e.timestamp_s);
  const std::string hash = RecordingContentHash(*rec);
  const std::string path = dir + "/a.json";

  Rng timing(test::BaseSeed(), 99);
  int killed_mid_run = 0, lost_one = 0, total_done = 0;
  for (int round = 0; round < 30; ++round) {
    const uint64_t seed = test::BaseSeed() * 1000 + static_cast<uint64_t>(round);
    SCOPED_TRACE("round " + std::to_string(round) + ", seed " + std::to_string(seed));
    // The start of this round: the driver continues the file the previous round left.
    AnnotationFile start;
    const bool existed = std::filesystem::exists(path);
    if (existed) start = LoadAnnotationFile(path);
    const int kActions = 100000;  // More than the driver can do before it is killed.
    Child c = Spawn({ANNOTATION_EDIT_DRIVER, path, rec_dir, std::to_string(seed), std::to_string(kActions)});
    ASSERT_GT(c.pid, 0);
    // Kill at a random moment: after a random number of reported actions (so that work is done
    // whatever the machine's speed; each action is an fsynced save of a few to tens of ms), plus a
    // random delay that lands anywhere inside the next save.
    const int target = static_cast<int>(timing.Below(25));
    std::string out;
    int seen = 0;
    char buf[256];
    while (seen < target) {
      const ssize_t n = ::read(c.out_fd, buf, sizeof(buf));
      if (n <= 0) break;
      out.append(buf, static_cast<size_t>(n));
      seen = 0;
      for (size_t p = out.find("done "); p != std::string::npos; p = out.find("done ", p + 1)) ++seen;
    }
    ::usleep(static_cast<useconds_t>(timing.Uniform(0, 60e3)));
    ::kill(c.pid, SIGKILL);
    int status = 0;
    ::waitpid(c.pid, &status, 0);
    out += ReadAll(c.out_fd);
    const bool was_killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
    ASSERT_TRUE(was_killed || (WIFEXITED(status) && WEXITSTATUS(status) == 0)) << out;
    killed_mid_run += was_killed;
    int done = 0;
    for (size_t p = out.find("done "); p != std::string::npos; p = out.find("done ", p + 1)) ++done;
    total_done += done;

    if (!std::filesystem::exists(path)) {
      ASSERT_EQ(done, 0) << "actions reported done but no file on disk";
      continue;
    }
    AnnotationFile on_disk;
    ASSERT_NO_THROW(on_disk = LoadAnnotationFile(path));
    const AnnotationValidationReport report = ValidateAnnotations(on_disk, *rec);
    ASSERT_TRUE(report.ok()) << (report.messages.empty() ? "" : report.messages[0].ToString(path));
    // Replay the same seeded actions in memory: the state after `done` actions and after one more.
    AnnotationEditor replay = existed ? AnnotationEditor(start) : AnnotationEditor();
    Rng rng(seed);
    for (int k = 0; k < done; ++k) test::RandomAction(&replay, replay, w, &rng);
    const std::vector<Footstep> after_done = replay.footsteps();
    test::RandomAction(&replay, replay, w, &rng);
    const std::vector<Footstep> after_next = replay.footsteps();
    const bool exact = on_disk.footsteps == after_done;
    const bool one_more = on_disk.footsteps == after_next;
    ASSERT_TRUE(exact || one_more) << done << " actions done; the file holds neither that state nor the next";
    lost_one += exact && after_done != after_next;
    if (std::filesystem::exists(path + ".bak")) {
      ASSERT_NO_THROW(LoadAnnotationFile(path + ".bak")) << "the backup is not a valid file";
    }
  }
  std::printf("kill -9: %d of 30 runs killed mid-run, %d actions done in total, %d kills lost the action in flight\n",
              killed_mid_run, total_done, lost_one);
  EXPECT_GE(killed_mid_run, 25);  // The driver really was killed while editing.
  EXPECT_GT(total_done, 100);     // ... after doing a lot of work.
}

}  // namespace
}  // namespace trailpatch
