// Kill -9 test driver: opens an annotation session on FILE for recording REC and performs N
// seeded random actions through the same AnnotationSession code path the annotator uses (each
// action saved before the next), printing "done K" after action K is on disk.
// Usage: annotation_edit_driver FILE REC SEED N [SLEEP_US]
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "random_edits.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/error.h"

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: annotation_edit_driver FILE REC SEED N [SLEEP_US]\n");
    return 2;
  }
  try {
    const auto rec = trailpatch::OpenRecording(argv[2]);
    trailpatch::test::EditWorld w;
    w.width = rec->intrinsics().width;
    w.height = rec->intrinsics().height;
    for (const auto& e : rec->entries()) w.timestamps.push_back(e.timestamp_s);
    trailpatch::SessionOptions so;
    so.annotator = "kill-test-driver";
    auto session = trailpatch::AnnotationSession::Open(argv[1], argv[2], trailpatch::RecordingContentHash(*rec), so);
    trailpatch::Rng rng(std::strtoull(argv[3], nullptr, 10));
    const long n = std::strtol(argv[4], nullptr, 10);
    const long sleep_us = argc > 5 ? std::strtol(argv[5], nullptr, 10) : 0;
    for (long k = 1; k <= n; ++k) {
      trailpatch::test::RandomAction(session.get(), session->editor(), w, &rng);
      std::printf("done %ld\n", k);
      std::fflush(stdout);
      if (sleep_us > 0) ::usleep(static_cast<useconds_t>(sleep_us));
    }
  } catch (const trailpatch::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  return 0;
}
