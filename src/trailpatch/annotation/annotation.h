// Footstep annotations (ICRA 2014 Sec. IV-A: "We visually matched all footsteps (total 867) ... to
// corresponding (pixel, frame) pairs in the RGB-D+IMU data"). One JSON file per recording
// (README "Annotation files"), schema_version 1:
//
//   {"schema_version": 1,
//    "recording": {"path": "<relative to the annotation file's folder, or absolute>",
//                  "content_hash": "sha256:..."},
//    "annotator": "...", "created": "2014-05-31T12:00:00Z", "modified": "...",
//    "footsteps": [{"id": 1, "frame": 37, "timestamp": 1.2333, "pixel": [u, v],
//                   "subject": "s1", "trail": "fells-1", "pass": 1, "foot": "left",
//                   "note": "", "video": {"file": "s1_pass1.mp4", "frame": 12}}]}
//
// `note` (default "") and `video` are optional; every other key is required and unknown keys are
// rejected (a typo must not silently drop a field of hours of human work). Pixels are full-resolution depth-image
// coordinates with pixel centres at integers (sensor/intrinsics.h). Footsteps are written in id
// order; ids are unique positive integers; an editing session never reuses
// one (annotation/editor.h).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "trailpatch/util/json_io.h"

namespace trailpatch {

constexpr int kAnnotationSchemaVersion = 1;

enum class Foot { kLeft, kRight, kUnknown };
const char* FootName(Foot foot);                      // "left", "right", "unknown"
bool ParseFoot(const std::string& name, Foot* foot);  // Also accepts L/R/l/r.

struct VideoRef {
  std::string file;  // The subject video the footstep was seen in (as given to the annotator).
  long long frame = 0;  // 0-based frame of that video.
  bool operator==(const VideoRef& o) const { return file == o.file && frame == o.frame; }
};

struct Footstep {
  int id = 0;                  // Unique in the file, >= 1.
  long long frame = 0;         // 0-based index into the recording.
  double timestamp_s = 0.0;    // [s] The recording frame's timestamp (key "timestamp").
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // [px] (u, v), full resolution.
  std::string subject;         // Who stepped (Sec. IV-A: five volunteers).
  std::string trail;           // Which trail section.
  int pass = 1;                // Which walk along the trail (>= 0; the paper: twice each way).
  Foot foot = Foot::kUnknown;
  std::string note;
  std::optional<VideoRef> video;

  bool operator==(const Footstep& o) const;
  bool operator!=(const Footstep& o) const { return !(*this == o); }
};

struct RecordingRef {
  std::string path;          // As stored: relative to the annotation file's folder, or absolute.
  std::string content_hash;  // "sha256:..." (sensor/recording.h: RecordingContentHash).
};

struct AnnotationFile {
  int schema_version = kAnnotationSchemaVersion;
  RecordingRef recording;
  std::string annotator;
  std::string created;   // ISO-8601 UTC, "YYYY-MM-DDThh:mm:ssZ".
  std::string modified;  // ISO-8601 UTC, updated on every save.
  std::vector<Footstep> footsteps;  // Sorted by id.

  const Footstep* Find(int id) const;
  int MaxId() const;  // 0 when empty.
};

// Serialisation. ToJson writes footsteps sorted by id (the stored order does not matter).
Json FootstepToJson(const Footstep& f);
Json AnnotationToJson(const AnnotationFile& a);
std::string AnnotationToText(const AnnotationFile& a);  // DumpJson(AnnotationToJson(a)).

// Parses and checks the schema (types, required and unknown keys, schema_version, unique ids,
// pixel / frame / pass ranges). Throws Error "SOURCE:LINE: footsteps[3] (id 7).pixel: ..." naming
// the line of the footstep, its id and the field. Never checks against a recording (validation.h).
AnnotationFile ParseAnnotation(const std::string& text, const std::string& source_name);
AnnotationFile LoadAnnotationFile(const std::string& path);

// Writes atomically (temp file, fsync, rename), keeping the previous version as PATH.bak. The
// file on disk is therefore always either the previous or the new complete version.
void SaveAnnotationFile(const std::string& path, const AnnotationFile& a);

// The recording folder `a` refers to, resolved against the annotation file's folder.
std::string ResolveRecordingPath(const std::string& annotation_path, const RecordingRef& ref);
// How to store `recording_path` in a file at `annotation_path`: relative to its folder when both
// are on the same tree, else absolute.
std::string RecordingPathForFile(const std::string& annotation_path,
                                 const std::string& recording_path);

// Wall clock as ISO-8601 UTC, second resolution ("2014-05-31T12:00:00Z").
std::string NowUtcIso8601();
// True for "YYYY-MM-DDThh:mm:ss[.fff]Z".
bool IsIso8601Utc(const std::string& s);

}  // namespace trailpatch
