// trailpatch annotate REC [--video SUBJECT_VIDEO] [--annotations FILE]: the desktop footstep
// annotator (ICRA 2014 Sec. IV-A). Everything that can be wrong with the inputs is reported here,
// as one line with exit status 2, before any window opens: a file that fails to parse is never
// touched, a file made on another recording is refused unless --force.
#include <cstdio>
#include <filesystem>

#include "annotation_args.h"
#include "commands.h"
#include "pipeline_args.h"
#include "recording_options.h"
#include "trailpatch/annotation/validation.h"
#include "trailpatch/gui/annotator.h"
#include "trailpatch/study/human.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {

int RunAnnotate(int argc, char** argv) {
  ArgParser args("annotate", "REC [--video SUBJECT_VIDEO] [--annotations FILE] [options]");
  args.SetPositionals(1, 1, "REC: the recording to annotate");
  args.AddOption("annotations", "annotation file to open or create (default annotations/<REC name>.json)");
  args.AddOption("video", "subject video shown in the second pane (OpenCV VideoCapture)");
  args.AddOption("video-offset", "[frames] sync offset: video frame = offset + t * video fps", "0");
  args.AddFlag("video-follow", "start with the video following the recording (K toggles)");
  args.AddOption("annotator", "your name, for a new file (default $USER)");
  args.AddOption("subject", "subject of new footsteps", "");
  args.AddOption("subjects", "comma-separated subjects that S cycles through", "");
  args.AddOption("trail", "trail of new footsteps", "");
  args.AddOption("pass", "pass of new footsteps", "1");
  args.AddOption("frame", "frame to start on (default: the first annotated one)", "-1");
  args.AddOption("scale", "display scale of the recording image (1 = 1:1 pixels)", "1");
  args.AddFlag("depth", "start with the colourised depth instead of RGB (D toggles)");
  args.AddFlag("force", "open a file whose recording content hash differs from REC's");
  AddValidationOptions(&args, "do not decode the annotated frames to check the depth at start-up",
                       "frame decoding threads for the start-up check (0 = all cores)");
  args.AddOption("layout-out", "test hook: JSON file with the image's screen position and state");
  AddPipelineOptions(&args, "pipeline options JSON for the live patch preview (as human's)");
  AddRecordingOptions(&args);
  if (!args.Parse(argc, argv)) return 0;

  const std::string rec_path = args.positionals()[0];
  const auto rec = OpenRecording(rec_path, RecordingOptionsFrom(args));
  std::string path = args.Get("annotations");
  if (path.empty()) {
    std::string name = std::filesystem::path(rec_path).lexically_normal().filename().string();
    if (name.empty() || name == ".") name = std::filesystem::absolute(rec_path).parent_path().filename().string();
    MakeDirectories("annotations");
    path = "annotations/" + name + ".json";
  }
  const std::string hash = RecordingContentHash(*rec);
  SessionOptions so;
  so.annotator = AnnotatorFrom(args);
  // Throws the parse error (FILE:LINE: field: what) and leaves the file as it is.
  auto session = AnnotationSession::Open(path, rec_path, hash, so);
  if (session->existed() && session->file().recording.content_hash != hash) {
    const std::string what = "was made on another recording: the file says " +
                             session->file().recording.content_hash + ", " + rec_path + " is " + hash;
    if (!args.Flag("force")) ThrowError(path, 0, "recording.content_hash", what + " (--force opens it anyway)");
    std::fprintf(stderr, "warning: %s\n", FormatLocation(path, 0, "recording.content_hash", what).c_str());
  }
  // Issue 5: loading validates against the recording (frame, pixel, duplicates, and the depth
  // around each footstep as warnings), every message naming the footstep.
  AnnotationValidationOptions vo = ValidationOptionsFrom(args);
  vo.hash_mismatch_is_error = false;
  const AnnotationValidationReport report = ValidateAnnotations(session->file(), *rec, vo);
  for (const ValidationMessage& m : report.messages)
    if (m.field != "recording") std::fprintf(stderr, "%s\n", m.ToString(path).c_str());
  std::fprintf(stderr, "%s %s: %zu footsteps (%d errors, %d warnings); every change is saved at once\n",
               session->existed() ? "opened" : "new file", path.c_str(), session->file().footsteps.size(),
               report.errors, report.warnings);

  AnnotatorOptions o;
  // The preview fits the patch exactly as `human` will (same profile and config).
  o.patch.pipeline = PipelineOptionsFrom(args);
  o.video_path = args.Get("video");
  if (!o.video_path.empty()) o.video_ref = RecordingPathForFile(path, o.video_path);
  o.video_offset_frames = args.GetDouble("video-offset");
  o.video_follows = args.Flag("video-follow");
  for (const std::string& s : Split(args.Get("subjects"), ','))
    if (!Trim(s).empty()) o.subjects.emplace_back(Trim(s));
  o.subject = args.Get("subject");
  o.trail = args.Get("trail");
  o.pass = PassFrom(args);
  o.start_frame = args.GetInt("frame");
  o.scale = args.GetDouble("scale");
  o.depth_view = args.Flag("depth");
  o.layout_file = args.Get("layout-out");
  return RunAnnotator(*rec, session.get(), o);
}

}  // namespace trailpatch
