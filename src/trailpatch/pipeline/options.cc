#include "trailpatch/pipeline/options.h"

#include <cmath>

#include "trailpatch/patch/fit_option_tables.h"
#include "trailpatch/util/option_json.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
bool PipelineOptions::IsProfile(const std::string& name) {
  return name == "accurate" || name == "paper";
}

PipelineOptions PipelineOptions::ForProfile(const std::string& name) {
  if (!IsProfile(name))
    throw Error("profile: expected accurate or paper, got '" + name + "'");
  PipelineOptions o;
  if (name == "paper") {
    o.profile = "paper";
    o.patch_cloud = PatchCloud::kFiltered;
    o.patch_smoothing_px = 0;
    o.neighbourhood = NeighbourhoodOptions();  // n_f = 50.
    o.fit = FitOptions();  // Centre kAuto: the centroid line, freed where significantly better.
  }
  return o;
}

// The config's layout: the preprocess and saliency groups sit at the top level ("bilateral",
// "downsample", "fixation", "normals", "don_max_deg", "dong_max_deg").
const OptionTableOf<PipelineOptions>& PipelineOptions::Table() {
  using O = PipelineOptions;
  static const auto t =
      OptionTableOf<O>("")
          .String("profile", &O::profile, {"accurate", "paper"})
          .Enum("patch_cloud", &O::patch_cloud, &PatchCloudName, &ParsePatchCloud,
                {"filtered", "raw"})
          .Int("patch_smoothing_px", &O::patch_smoothing_px, Range::Closed(0, kMaxSmoothingPx),
               "px")
          .Group("", &O::preprocess, PreprocessOptions::Table())
          .Group("", &O::saliency, SaliencyOptions::Table())
          .Int("max_seeds", &O::max_seeds, Range::AtLeast(1), "(n_s)")
          .Group("neighbourhood", &O::neighbourhood, NeighbourhoodOptions::Table())
          .Group("fit", &O::fit, FitOptionsTable())
          .Group("validation", &O::validation, ValidationOptionsTable())
          .UInt64("seed", &O::seed);
  return t;
}

bool PipelineOptions::Check(std::string* why) const {
  return Table().Check(*this, why) && neighbourhood.Check(why) && fit.Check(why) &&
         validation.Check(why);
}

Json PipelineOptions::ToJson() const { return OptionsToJson(*this, Table()); }

void PipelineOptions::UpdateFromJson(const JsonReader& j) {
  // A profile first resets every field to that profile's; the object's other keys then apply.
  if (j.Has("profile")) {
    const std::string name = j["profile"].String();
    if (!IsProfile(name)) j["profile"].Fail("expected accurate or paper, got '" + name + "'");
    *this = ForProfile(name);
  }
  UpdateOptionsFromJson(j, Table(), this);
  std::string why;
  if (!Check(&why)) j.Fail(why);
}

PipelineOptions PipelineOptions::FromJsonFile(const std::string& path) {
  const Json j = ReadJsonFile(path);
  PipelineOptions o;
  o.UpdateFromJson(JsonReader(j, path));
  return o;
}

void ApplyThresholds(const Thresholds& t, PipelineOptions* o) {
  o->saliency.don_max_deg = t.don_max_deg;
  o->saliency.dong_max_deg = t.dong_max_deg;
  o->validation.min_curvature_per_m = t.kmin_min;
  o->validation.max_curvature_per_m = t.kmax_max;
}

Json ThresholdsFile::ToJson() const {
  return Json{{"don_max_deg", values.don_max_deg},
              {"dong_max_deg", values.dong_max_deg},
              {"kmin_min", values.kmin_min},
              {"kmax_max", values.kmax_max},
              {"source", source}};
}

ThresholdsFile ThresholdsFile::Read(const std::string& path) {
  const Json j = ReadJsonFile(path);
  return FromJson(JsonReader(j, path));
}

ThresholdsFile ThresholdsFile::FromJson(const JsonReader& r) {
  r.RejectUnknownKeys({"don_max_deg", "dong_max_deg", "kmin_min", "kmax_max", "source",
                       "statistics"});
  ThresholdsFile f;
  Thresholds& t = f.values;
  t.don_max_deg = r["don_max_deg"].Number();
  t.dong_max_deg = r["dong_max_deg"].Number();
  t.kmin_min = r["kmin_min"].Number();
  t.kmax_max = r["kmax_max"].Number();
  if (r.Has("source")) f.source = r["source"].json();
  if (!(t.don_max_deg > 0 && t.don_max_deg <= 180)) r["don_max_deg"].Fail("expected (0, 180] degrees");
  if (!(t.dong_max_deg > 0 && t.dong_max_deg <= 180)) r["dong_max_deg"].Fail("expected (0, 180] degrees");
  if (!(t.kmin_min < t.kmax_max)) r["kmin_min"].Fail("expected kmin_min < kmax_max");
  return f;
}

}  // namespace trailpatch
