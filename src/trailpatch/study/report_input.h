// The report's inputs (io/study_json.h ReportInput) from any `human` or `auto` output: H.json,
// P.json or P.sqlite (the table is streamed, never loaded whole), or gathered while an auto run
// streams (AutoReportCollector: what `experiment` uses, so it never reads its P files back).
#pragma once

#include <memory>
#include <string>

#include "trailpatch/io/study_json.h"
#include "trailpatch/pipeline/auto_run.h"

namespace trailpatch {

// By content: an SQLite file is read as an auto table, anything else as JSON. `tool` is what
// it must be the output of ("trailpatch human" or "trailpatch auto"). Errors name the file (and
// the field).
ReportInput ReadReportInput(const std::string& path, const std::string& tool);

// The ReportInput of an auto run as it streams. `path` is the file the run writes (recorded
// by the report, hashed after the run); `scene_frame` is the report's choice (-1: most valid),
// so that the one frame the scene draws is the only one kept.
class AutoReportCollector : public AutoRunSink {
 public:
  AutoReportCollector(std::string path, long long scene_frame);
  void Begin(const AutoRun& run) override;
  void Frame(const FrameResult& frame) override;
  void Bad(const BadFrame&) override {}
  void End(const AutoRun&) override {}
  ReportInput Take();  // Once, after the run.

 private:
  ReportInput in_;
  long long scene_frame_;
  std::shared_ptr<std::vector<InputPatch>> kept_;
  long long kept_frame_ = -1;
  int kept_valid_ = -1;
};

}  // namespace trailpatch
