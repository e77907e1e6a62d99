// Footstep annotation files from and to other tools (README "Import and export"):
//   trailpatch import-cvat XML --recording REC --out A.json
//   trailpatch import-csv CSV --recording REC --out A.json
//   trailpatch export-csv A.json --out F.csv
//   trailpatch validate-annotations A.json [--recording REC]
// Imports validate against the recording before writing: with errors nothing is written and the
// exit status is 1 (--drop-invalid writes the footsteps without errors). An existing --out is
// never replaced without --overwrite (and then its previous version is kept as .bak).
#include <cstdio>
#include <filesystem>

#include "annotation_args.h"
#include "commands.h"
#include "recording_options.h"
#include "trailpatch/annotation/cvat.h"
#include "trailpatch/annotation/footstep_csv.h"
#include "trailpatch/annotation/import.h"
#include "trailpatch/annotation/validation.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

const char kNoDepthHelp[] = "do not decode frames to check the depth around each footstep";

void AddImportOptions(ArgParser* a) {
  a->AddRequired("recording", "the recording the footsteps were annotated on");
  a->AddRequired("out", "annotation file to write");
  a->AddOption("annotator", "annotator recorded in the file (default $USER)");
  a->AddOption("subject", "subject when the input gives none", "");
  a->AddOption("trail", "trail when the input gives none", "");
  a->AddOption("pass", "pass when the input gives none", "1");
  a->AddFlag("drop-invalid", "write the footsteps that pass validation, drop (and list) the others");
  a->AddFlag("overwrite", "replace an existing --out (its previous version is kept as .bak)");
  AddValidationOptions(a, kNoDepthHelp, "frame decoding threads for validation (0 = all cores)");
  AddRecordingOptions(a);
}

// Timestamps, numbering, validation (annotation/import.h), then writing: the same for every
// importer.
int FinishImportCommand(const ArgParser& a, const std::string& source, ImportResult imported) {
  const std::string out = a.Get("out");
  if (std::filesystem::exists(out) && !a.Flag("overwrite"))
    ThrowError(out, "exists; --overwrite replaces it (keeping " + out + ".bak)");
  const auto rec = OpenRecording(a.Get("recording"), RecordingOptionsFrom(a));
  for (const std::string& w : imported.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  const int skipped = imported.skipped;
  ImportFinishOptions o;
  o.annotator = AnnotatorFrom(a);
  const std::string hash = RecordingContentHash(*rec);
  o.now_utc = NowUtcIso8601();
  o.validation = ValidationOptionsFrom(a);
  o.drop_invalid = a.Flag("drop-invalid");
  const ImportedAnnotations r = FinishImport(*rec, hash, out, source, std::move(imported), o);
  for (const std::string& m : r.messages) std::fprintf(stderr, "%s\n", m.c_str());
  if (!r.writable) {
    std::fprintf(stderr, "%d errors: nothing written (fix the input, or --drop-invalid)\n", r.report.errors);
    return 1;
  }
  SaveAnnotationFile(out, r.file);
  std::printf("wrote %s: %zu footsteps from %s (%d skipped while reading, %d dropped by validation, %d warnings)\n",
              out.c_str(), r.file.footsteps.size(), source.c_str(), skipped, r.dropped,
              r.report.warnings);
  return 0;
}

}  // namespace

int RunImportCvat(int argc, char** argv) {
  ArgParser a("import-cvat", "XML --recording REC --out A.json [options]");
  a.SetPositionals(1, 1, "XML: a CVAT for video 1.1 (or images 1.1) export with point shapes");
  AddImportOptions(&a);
  a.AddOption("frame-offset", "[frames] added to every CVAT frame number", "0");
  if (!a.Parse(argc, argv)) return 0;
  const std::string xml = a.positionals()[0];
  CvatImportOptions o;
  o.subject = a.Get("subject");
  o.trail = a.Get("trail");
  o.pass = PassFrom(a);
  o.frame_offset = a.GetInt("frame-offset");
  {
    // The size check needs the recording's image size; opening it twice is cheap (no decoding).
    const auto rec = OpenRecording(a.Get("recording"), RecordingOptionsFrom(a));
    o.expected_width = rec->intrinsics().width;
    o.expected_height = rec->intrinsics().height;
  }
  return FinishImportCommand(a, xml, ImportCvatFile(xml, o));
}

int RunImportCsv(int argc, char** argv) {
  ArgParser a("import-csv", "CSV --recording REC --out A.json [options]");
  a.SetPositionals(1, 1, "CSV: header frame,u,v[,foot,subject,trail,pass,note,...]");
  AddImportOptions(&a);
  a.AddOption("foot", "foot when the input gives none: left, right or unknown", "unknown");
  if (!a.Parse(argc, argv)) return 0;
  const std::string csv = a.positionals()[0];
  CsvImportOptions o;
  o.subject = a.Get("subject");
  o.trail = a.Get("trail");
  o.pass = PassFrom(a);
  if (!ParseFoot(a.Get("foot"), &o.foot)) ThrowError("", 0, "--foot", "expected left, right or unknown");
  return FinishImportCommand(a, csv, ImportFootstepCsvFile(csv, o));
}

int RunExportCsv(int argc, char** argv) {
  ArgParser a("export-csv", "A.json --out F.csv");
  a.SetPositionals(1, 1, "A.json: an annotation file");
  a.AddRequired("out", "CSV file to write");
  if (!a.Parse(argc, argv)) return 0;
  const std::string in = a.positionals()[0];
  const AnnotationFile file = LoadAnnotationFile(in);
  WriteFileAtomic(a.Get("out"), ExportFootstepCsv(file, in));
  std::printf("wrote %s: %zu footsteps\n", a.Get("out").c_str(), file.footsteps.size());
  return 0;
}

int RunValidateAnnotations(int argc, char** argv) {
  ArgParser a("validate-annotations", "A.json [--recording REC]");
  a.SetPositionals(1, 1, "A.json: an annotation file");
  a.AddOption("recording", "the recording (default: the one the file names)");
  a.AddFlag("force", "a content hash that differs from the recording's is a warning, not an error");
  AddValidationOptions(&a, kNoDepthHelp, "frame decoding threads (0 = all cores)");
  AddRecordingOptions(&a);
  if (!a.Parse(argc, argv)) return 0;
  const std::string in = a.positionals()[0];
  const AnnotationFile file = LoadAnnotationFile(in);  // Schema errors: exit 2 with file:line.
  const std::string rec_path = a.Has("recording") ? a.Get("recording") : ResolveRecordingPath(in, file.recording);
  const auto rec = OpenRecording(rec_path, RecordingOptionsFrom(a));
  AnnotationValidationOptions vo = ValidationOptionsFrom(a);
  vo.hash_mismatch_is_error = !a.Flag("force");
  const AnnotationValidationReport report = ValidateAnnotations(file, *rec, vo);
  for (const ValidationMessage& m : report.messages) std::printf("%s\n", m.ToString(in).c_str());
  std::printf("%s: %zu footsteps on %s: %d errors, %d warnings\n", in.c_str(), file.footsteps.size(),
              rec_path.c_str(), report.errors, report.warnings);
  return report.ok() ? 0 : 1;
}

}  // namespace trailpatch
