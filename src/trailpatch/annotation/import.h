// What the importers (CVAT XML, CSV) produce, and turning it into an annotation file for a
// recording. Importers know nothing about the recording; the command fills timestamps from it,
// numbers the footsteps and validates (validation.h) before anything is written.
#pragma once

#include <string>
#include <vector>

#include "trailpatch/annotation/annotation.h"
#include "trailpatch/annotation/validation.h"
#include "trailpatch/sensor/recording.h"

namespace trailpatch {

struct ImportResult {
  std::vector<Footstep> footsteps;    // In (frame, source order); ids 0, timestamps 0.
  std::vector<long> source_lines;     // Line of each footstep in the source, for messages.
  std::vector<std::string> warnings;  // "SOURCE:LINE: what" for records skipped or guessed.
  int skipped = 0;                    // Records not imported (each has a warning).
};

// Sets each footstep's timestamp to its recording frame's (frames outside the recording keep 0;
// validation reports them).
void FillTimestamps(const Recording& recording, std::vector<Footstep>* footsteps);

// A new annotation file at `annotation_path` for `recording` holding `footsteps`, numbered 1..n
// in their order; created = modified = `now_utc`.
AnnotationFile MakeAnnotationFile(const std::string& annotation_path, const Recording& recording,
                                  const std::string& recording_hash, const std::string& annotator,
                                  std::vector<Footstep> footsteps, const std::string& now_utc);

struct ImportFinishOptions {
  std::string annotator = "unknown";  // Recorded in the file.
  std::string now_utc;                // ISO-8601 UTC of created / modified (NowUtcIso8601()).
  AnnotationValidationOptions validation;
  // With validation errors: false keeps every footstep (the file is then not to be written),
  // true drops the footsteps that have errors.
  bool drop_invalid = false;
};

struct ImportedAnnotations {
  AnnotationFile file;                  // Ready to save when writable().
  AnnotationValidationReport report;    // Of every imported footstep (before any drop).
  // report.messages as text, each naming the footstep's place in the source ("SOURCE:LINE").
  std::vector<std::string> messages;
  int dropped = 0;                      // Footsteps dropped for their errors (drop_invalid).
  // No validation errors, or drop_invalid: `file` may be written. Otherwise nothing is.
  bool writable = false;
};

// Timestamps, numbering, validation against `recording` and (drop_invalid) dropping: what every
// importer's output goes through before it is written to `annotation_path`. `source` names the
// imported file in the messages.
ImportedAnnotations FinishImport(const Recording& recording, const std::string& recording_hash,
                                 const std::string& annotation_path, const std::string& source,
                                 ImportResult imported, const ImportFinishOptions& options);

}  // namespace trailpatch
