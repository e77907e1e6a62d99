#include "trailpatch/annotation/footstep_csv.h"

#include <climits>

#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

const char* const kColumns[] = {"id",   "frame", "timestamp", "u",    "v",          "foot",
                                "subject", "trail", "pass",   "note", "video_file", "video_frame"};

void CheckCell(const std::string& source, const Footstep& f, const char* field,
               const std::string& value) {
  // The reader splits on commas, lines on newlines, and trims cells.
  const bool bad = value.find_first_of(",\n\r") != std::string::npos || value != std::string(Trim(value));
  if (bad)
    ThrowError(source, 0, "footstep " + std::to_string(f.id) + ": " + field,
               "\"" + value + "\" cannot be written to CSV (no commas, newlines or surrounding spaces); edit it or export JSON");
}

}  // namespace

bool CsvImportOptions::Check(std::string* why) const {
  if (pass < 0) {
    if (why) *why = "pass must be >= 0";
    return false;
  }
  return true;
}

ImportResult ImportFootstepCsv(const CsvTable& t, const CsvImportOptions& o) {
  ThrowIfInvalid(o, "CSV import options", t.source());
  for (const std::string& name : t.header()) {
    bool known = false;
    for (const char* c : kColumns) known |= name == c;
    if (!known)
      ThrowError(t.source(), 1, name,
                 "unknown column (expected frame,u,v and optionally foot, subject, trail, pass, "
                 "note, timestamp, id, video_file, video_frame)");
  }
  const int c_frame = t.RequireColumn("frame");
  const int c_u = t.RequireColumn("u");
  const int c_v = t.RequireColumn("v");
  const int c_foot = t.Column("foot"), c_subject = t.Column("subject"), c_trail = t.Column("trail");
  const int c_pass = t.Column("pass"), c_note = t.Column("note");
  const int c_vfile = t.Column("video_file"), c_vframe = t.Column("video_frame");
  const int c_time = t.Column("timestamp"), c_id = t.Column("id");
  ImportResult r;
  for (const CsvRow& row : t.rows()) {
    Footstep f;
    const long long frame = t.Integer(row, c_frame);
    if (frame < 0) ThrowError(t.source(), row.line, "frame", "expected a frame index >= 0");
    f.frame = frame;
    f.pixel = Eigen::Vector2d(t.Number(row, c_u), t.Number(row, c_v));
    f.subject = c_subject >= 0 && !row.cells[c_subject].empty() ? row.cells[c_subject] : o.subject;
    f.trail = c_trail >= 0 && !row.cells[c_trail].empty() ? row.cells[c_trail] : o.trail;
    f.pass = o.pass;
    if (c_pass >= 0 && !row.cells[c_pass].empty()) {
      const long long p = t.Integer(row, c_pass);
      if (p < 0 || p > INT_MAX) ThrowError(t.source(), row.line, "pass", "expected an integer >= 0");
      f.pass = static_cast<int>(p);
    }
    f.foot = o.foot;
    if (c_foot >= 0 && !row.cells[c_foot].empty() && !ParseFoot(row.cells[c_foot], &f.foot))
      ThrowError(t.source(), row.line, "foot",
                 "expected left, right, L, R or unknown, got '" + row.cells[c_foot] + "'");
    if (c_note >= 0) f.note = row.cells[c_note];
    const bool has_vfile = c_vfile >= 0 && !row.cells[c_vfile].empty();
    const bool has_vframe = c_vframe >= 0 && !row.cells[c_vframe].empty();
    if (has_vfile != has_vframe)
      ThrowError(t.source(), row.line, has_vfile ? "video_frame" : "video_file",
                 "video_file and video_frame go together: both or neither");
    if (has_vfile) {
      const long long vf = t.Integer(row, c_vframe);
      if (vf < 0) ThrowError(t.source(), row.line, "video_frame", "expected a frame >= 0");
      f.video = VideoRef{row.cells[c_vfile], vf};
    }
    // Checked for their syntax only (an export re-imports), not used.
    if (c_time >= 0 && !row.cells[c_time].empty()) t.Number(row, c_time);
    if (c_id >= 0 && !row.cells[c_id].empty()) t.Integer(row, c_id);
    r.footsteps.push_back(std::move(f));
    r.source_lines.push_back(row.line);
  }
  return r;
}

ImportResult ImportFootstepCsvFile(const std::string& path, const CsvImportOptions& options) {
  return ImportFootstepCsv(CsvTable::Read(path), options);
}

std::string ExportFootstepCsv(const AnnotationFile& a, const std::string& source_name) {
  std::string out;
  for (const char* c : kColumns) out += std::string(out.empty() ? "" : ",") + c;
  out += "\n";
  std::vector<const Footstep*> order;
  for (const auto& f : a.footsteps) order.push_back(&f);
  std::stable_sort(order.begin(), order.end(),
                   [](const Footstep* x, const Footstep* y) { return x->id < y->id; });
  for (const Footstep* f : order) {
    CheckCell(source_name, *f, "subject", f->subject);
    CheckCell(source_name, *f, "trail", f->trail);
    CheckCell(source_name, *f, "note", f->note);
    if (f->video) CheckCell(source_name, *f, "video.file", f->video->file);
    out += std::to_string(f->id) + "," + std::to_string(f->frame) + "," +
           FormatDouble(f->timestamp_s) + "," + FormatDouble(f->pixel.x()) + "," +
           FormatDouble(f->pixel.y()) + "," + FootName(f->foot) + "," + f->subject + "," +
           f->trail + "," + std::to_string(f->pass) + "," + f->note + "," +
           (f->video ? f->video->file : "") + "," +
           (f->video ? std::to_string(f->video->frame) : "") + "\n";
  }
  return out;
}

}  // namespace trailpatch
