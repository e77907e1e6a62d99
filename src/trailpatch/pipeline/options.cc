#include "trailpatch/pipeline/options.h"

#include <cmath>

#include "trailpatch/patch/serialize.h"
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

bool PipelineOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (!preprocess.Check(why) || !saliency.Check(why) || !neighbourhood.Check(why) ||
      !fit.Check(why) || !validation.Check(why))
    return false;
  if (!IsProfile(profile)) return fail("profile must be accurate or paper, got '" + profile + "'");
  if (max_seeds < 1) return fail("max_seeds (n_s) must be >= 1");
  if (patch_smoothing_px < 0 || patch_smoothing_px > kMaxSmoothingPx)
    return fail("patch_smoothing_px must be in [0, 3]");
  if (saliency.downsample_factor != preprocess.downsample.factor)
    return fail("saliency.downsample_factor must equal downsample.factor");
  return true;
}

Json PipelineOptions::ToJson() const {
  const auto& b = preprocess.bilateral;
  const auto& fx = saliency.fixation;
  const auto& n = saliency.normals;
  const auto& h = neighbourhood;
  const auto& v = validation;
  return Json{
      {"profile", profile},
      {"patch_cloud", PatchCloudName(patch_cloud)},
      {"patch_smoothing_px", patch_smoothing_px},
      {"bilateral", {{"sigma_s_px", b.sigma_s_px}, {"sigma_r_m", b.sigma_r_m}}},
      {"downsample", {{"factor", preprocess.downsample.factor}}},
      {"fixation", {{"l_d_m", fx.l_d_m}, {"l_f_m", fx.l_f_m}, {"roi_radius_m", fx.roi_radius_m}}},
      {"normals",
       {{"radius_m", n.radius_m},
        {"focal_px", n.focal_px},
        {"min_valid_fraction", n.min_valid_fraction},
        {"min_valid_points", n.min_valid_points},
        {"min_half_window_px", n.min_half_window_px}}},
      {"don_max_deg", saliency.don_max_deg},
      {"dong_max_deg", saliency.dong_max_deg},
      {"max_seeds", max_seeds},
      {"neighbourhood",
       {{"radius_m", h.radius_m},
        {"max_points", h.max_points},
        {"min_edge_m", h.min_edge_m},
        {"edge_footprints", h.edge_footprints},
        {"max_gap_px", h.max_gap_px},
        {"max_half_window_px", h.max_half_window_px},
        {"max_trials_per_point", h.max_trials_per_point}}},
      {"fit", FitOptionsToJson(fit)},
      {"validation",
       {{"min_curvature_per_m", v.min_curvature_per_m},
        {"max_curvature_per_m", v.max_curvature_per_m},
        {"max_residual_rms_m", v.max_residual_rms_m},
        {"check_coverage", v.check_coverage},
        {"min_coverage", v.min_coverage}}},
      {"seed", seed}};
}

void PipelineOptions::UpdateFromJson(const JsonReader& j) {
  j.RejectUnknownKeys({"profile", "patch_cloud", "patch_smoothing_px", "bilateral", "downsample", "fixation",
                       "normals", "don_max_deg", "dong_max_deg", "max_seeds", "neighbourhood",
                       "fit", "validation", "seed"});
  if (j.Has("profile")) {
    const std::string name = j["profile"].String();
    if (!IsProfile(name)) j["profile"].Fail("expected accurate or paper, got '" + name + "'");
    *this = ForProfile(name);
  }
  if (j.Has("patch_cloud") && !ParsePatchCloud(j["patch_cloud"].String(), &patch_cloud))
    j["patch_cloud"].Fail("expected filtered or raw");
  GetIfPresent(j, "patch_smoothing_px", &patch_smoothing_px);
  if (j.Has("bilateral")) {
    const JsonReader b = j["bilateral"];
    b.RejectUnknownKeys({"sigma_s_px", "sigma_r_m"});
    GetIfPresent(b, "sigma_s_px", &preprocess.bilateral.sigma_s_px);
    GetIfPresent(b, "sigma_r_m", &preprocess.bilateral.sigma_r_m);
  }
  if (j.Has("downsample")) {
    const JsonReader d = j["downsample"];
    d.RejectUnknownKeys({"factor"});
    GetIfPresent(d, "factor", &preprocess.downsample.factor);
    saliency.downsample_factor = preprocess.downsample.factor;
  }
  if (j.Has("fixation")) {
    const JsonReader f = j["fixation"];
    f.RejectUnknownKeys({"l_d_m", "l_f_m", "roi_radius_m"});
    GetIfPresent(f, "l_d_m", &saliency.fixation.l_d_m);
    GetIfPresent(f, "l_f_m", &saliency.fixation.l_f_m);
    GetIfPresent(f, "roi_radius_m", &saliency.fixation.roi_radius_m);
  }
  if (j.Has("normals")) {
    const JsonReader n = j["normals"];
    n.RejectUnknownKeys({"radius_m", "focal_px", "min_valid_fraction", "min_valid_points",
                         "min_half_window_px"});
    auto& o = saliency.normals;
    GetIfPresent(n, "radius_m", &o.radius_m);
    GetIfPresent(n, "focal_px", &o.focal_px);
    GetIfPresent(n, "min_valid_fraction", &o.min_valid_fraction);
    GetIfPresent(n, "min_valid_points", &o.min_valid_points);
    GetIfPresent(n, "min_half_window_px", &o.min_half_window_px);
  }
  GetIfPresent(j, "don_max_deg", &saliency.don_max_deg);
  GetIfPresent(j, "dong_max_deg", &saliency.dong_max_deg);
  GetIfPresent(j, "max_seeds", &max_seeds);
  if (j.Has("neighbourhood")) {
    const JsonReader h = j["neighbourhood"];
    h.RejectUnknownKeys({"radius_m", "max_points", "min_edge_m", "edge_footprints", "max_gap_px",
                         "max_half_window_px", "max_trials_per_point"});
    auto& o = neighbourhood;
    GetIfPresent(h, "radius_m", &o.radius_m);
    GetIfPresent(h, "max_points", &o.max_points);
    GetIfPresent(h, "min_edge_m", &o.min_edge_m);
    GetIfPresent(h, "edge_footprints", &o.edge_footprints);
    GetIfPresent(h, "max_gap_px", &o.max_gap_px);
    GetIfPresent(h, "max_half_window_px", &o.max_half_window_px);
    GetIfPresent(h, "max_trials_per_point", &o.max_trials_per_point);
  }
  if (j.Has("fit")) UpdateFitOptionsFromJson(j["fit"], &fit);
  if (j.Has("validation")) {
    const JsonReader v = j["validation"];
    v.RejectUnknownKeys({"min_curvature_per_m", "max_curvature_per_m", "max_residual_rms_m",
                         "check_coverage", "min_coverage"});
    auto& o = validation;
    GetIfPresent(v, "min_curvature_per_m", &o.min_curvature_per_m);
    GetIfPresent(v, "max_curvature_per_m", &o.max_curvature_per_m);
    GetIfPresent(v, "max_residual_rms_m", &o.max_residual_rms_m);
    GetIfPresent(v, "check_coverage", &o.check_coverage);
    GetIfPresent(v, "min_coverage", &o.min_coverage);
  }
  GetIfPresent(j, "seed", &seed);
  std::string why;
  if (!Check(&why)) j.Fail(why);
}

PipelineOptions PipelineOptions::FromJsonFile(const std::string& path) {
  const Json j = ReadJsonFile(path);
  PipelineOptions o;
  o.UpdateFromJson(JsonReader(j, path));
  return o;
}

Json Thresholds::ToJson() const {
  return Json{{"don_max_deg", don_max_deg},
              {"dong_max_deg", dong_max_deg},
              {"kmin_min", kmin_min},
              {"kmax_max", kmax_max},
              {"source", source}};
}

Thresholds Thresholds::FromJsonFile(const std::string& path) {
  const Json j = ReadJsonFile(path);
  const JsonReader r(j, path);
  r.RejectUnknownKeys({"don_max_deg", "dong_max_deg", "kmin_min", "kmax_max", "source",
                       "statistics"});
  Thresholds t;
  t.don_max_deg = r["don_max_deg"].Number();
  t.dong_max_deg = r["dong_max_deg"].Number();
  t.kmin_min = r["kmin_min"].Number();
  t.kmax_max = r["kmax_max"].Number();
  if (r.Has("source")) t.source = r["source"].json();
  if (!(t.don_max_deg > 0 && t.don_max_deg <= 180)) r["don_max_deg"].Fail("expected (0, 180] degrees");
  if (!(t.dong_max_deg > 0 && t.dong_max_deg <= 180)) r["dong_max_deg"].Fail("expected (0, 180] degrees");
  if (!(t.kmin_min < t.kmax_max)) r["kmin_min"].Fail("expected kmin_min < kmax_max");
  return t;
}

void Thresholds::ApplyTo(PipelineOptions* o) const {
  o->saliency.don_max_deg = don_max_deg;
  o->saliency.dong_max_deg = dong_max_deg;
  o->validation.min_curvature_per_m = kmin_min;
  o->validation.max_curvature_per_m = kmax_max;
}

}  // namespace trailpatch
