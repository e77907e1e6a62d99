#include "trailpatch/annotation/import.h"

#include <map>
#include <set>

namespace trailpatch {

void FillTimestamps(const Recording& recording, std::vector<Footstep>* footsteps) {
  for (Footstep& f : *footsteps)
    if (f.frame >= 0 && f.frame < static_cast<long long>(recording.size()))
      f.timestamp_s = recording.entry(static_cast<size_t>(f.frame)).timestamp_s;
}

AnnotationFile MakeAnnotationFile(const std::string& annotation_path, const Recording& recording,
                                  const std::string& recording_hash, const std::string& annotator,
                                  std::vector<Footstep> footsteps, const std::string& now_utc) {
  AnnotationFile a;
  a.recording.path = RecordingPathForFile(annotation_path, recording.path());
  a.recording.content_hash = recording_hash;
  a.annotator = annotator;
  a.created = a.modified = now_utc;
  int id = 0;
  for (Footstep& f : footsteps) f.id = ++id;
  a.footsteps = std::move(footsteps);
  return a;
}

ImportedAnnotations FinishImport(const Recording& recording, const std::string& recording_hash,
                                 const std::string& annotation_path, const std::string& source,
                                 ImportResult imported, const ImportFinishOptions& o) {
  FillTimestamps(recording, &imported.footsteps);
  ImportedAnnotations out;
  out.file = MakeAnnotationFile(annotation_path, recording, recording_hash, o.annotator,
                                std::move(imported.footsteps), o.now_utc);
  out.report = ValidateAnnotations(out.file, recording, o.validation);
  // Messages name the footstep and where it came from in the input.
  std::map<int, long> line_of;
  for (size_t i = 0; i < out.file.footsteps.size(); ++i)
    line_of[out.file.footsteps[i].id] = i < imported.source_lines.size() ? imported.source_lines[i] : 0;
  for (const ValidationMessage& m : out.report.messages) {
    const long line = m.footstep_id > 0 ? line_of[m.footstep_id] : 0;
    out.messages.push_back(m.ToString(line > 0 ? source + ":" + std::to_string(line) : source));
  }
  out.writable = out.report.ok() || o.drop_invalid;
  if (out.report.ok() || !o.drop_invalid) return out;
  const std::vector<int> bad = out.report.FootstepsWithErrors();
  const std::set<int> bad_set(bad.begin(), bad.end());
  std::vector<Footstep> kept;
  for (Footstep& f : out.file.footsteps)
    if (!bad_set.count(f.id)) kept.push_back(std::move(f));
  out.dropped = static_cast<int>(out.file.footsteps.size() - kept.size());
  out.file.footsteps = std::move(kept);
  return out;
}

}  // namespace trailpatch
