#include "trailpatch/study/accuracy.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "trailpatch/sensor/recording.h"
#include "trailpatch/stats/statistics.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/hash.h"

namespace trailpatch {

bool AccuracyOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& w) {
    if (why) *why = w;
    return false;
  };
  if (!(tau_per_m > 0 && std::isfinite(tau_per_m))) return fail("tau_per_m: expected a finite number > 0");
  if (foot_max_iterations < 1) return fail("foot_max_iterations: expected >= 1");
  if (!(foot_tolerance_m > 0)) return fail("foot_tolerance_m: expected > 0");
  if (!(ray_max_range_m > 0 && std::isfinite(ray_max_range_m))) return fail("ray_max_range_m: expected a finite number > 0");
  if (!(ray_tolerance_m > 0)) return fail("ray_tolerance_m: expected > 0");
  return true;
}

Json AccuracyOptions::ToJson() const {
  return Json{{"tau_per_m", tau_per_m},
              {"foot_max_iterations", foot_max_iterations},
              {"foot_tolerance_m", foot_tolerance_m},
              {"ray_max_range_m", ray_max_range_m},
              {"ray_tolerance_m", ray_tolerance_m}};
}

const char* TerrainClassName(TerrainClass c) {
  switch (c) {
    case TerrainClass::kGround: return "ground";
    case TerrainClass::kRockTop: return "rock_top";
    case TerrainClass::kRidge: return "ridge";
    case TerrainClass::kGap: return "gap";
    case TerrainClass::kSaddle: return "saddle";
  }
  return "";
}

TerrainClass ClassifyCurvature(double kmin, double kmax, double tau) {
  if (kmax < -tau) return TerrainClass::kRockTop;
  if (kmax <= tau) return kmin < -tau ? TerrainClass::kRidge : TerrainClass::kGround;
  return kmin < -tau ? TerrainClass::kSaddle : TerrainClass::kGap;
}

const char* AccuracyMetricKey(AccuracyMetric m) {
  switch (m) {
    case AccuracyMetric::kNormalDeg: return "normal_deg";
    case AccuracyMetric::kDongDeg: return "dong_deg";
    case AccuracyMetric::kKminAbs: return "kmin_abs";
    case AccuracyMetric::kKmaxAbs: return "kmax_abs";
    case AccuracyMetric::kVertexMm: return "vertex_mm";
    case AccuracyMetric::kSurfaceMm: return "surface_mm";
  }
  return "";
}

bool FootOfPerpendicular(const Terrain& terrain, const Eigen::Vector3d& p, const AccuracyOptions& o,
                         Eigen::Vector3d* foot) {
  Eigen::Vector2d xy = p.head<2>();
  for (int it = 0; it < o.foot_max_iterations; ++it) {
    const TerrainPoint t = terrain.Evaluate(xy.x(), xy.y(), true);
    const double dz = t.height_m - p.z();
    // grad F and Hess F of F = |(x, y, h) - p|^2 / 2.
    const Eigen::Vector2d g = (xy - p.head<2>()) + dz * t.gradient;
    const Eigen::Matrix2d gauss_newton = Eigen::Matrix2d::Identity() + t.gradient * t.gradient.transpose();
    const Eigen::LLT<Eigen::Matrix2d> newton(gauss_newton + dz * t.hessian);
    const Eigen::Vector2d step =
        newton.info() == Eigen::Success ? Eigen::Vector2d(newton.solve(-g)) : Eigen::Vector2d(gauss_newton.llt().solve(-g));
    if (!step.allFinite()) return false;
    xy += step;
    if (step.norm() < o.foot_tolerance_m) {
      *foot = Eigen::Vector3d(xy.x(), xy.y(), terrain.Height(xy.x(), xy.y()));
      return true;
    }
  }
  return false;
}

bool PixelRayHit(const Terrain& terrain, const Eigen::Isometry3d& world_from_cam, const Intrinsics& in,
                 const Eigen::Vector2d& pixel, const AccuracyOptions& o, Eigen::Vector3d* hit) {
  const Eigen::Vector3d ray_cam((pixel.x() - in.cx) / in.fx, (pixel.y() - in.cy) / in.fy, 1.0);
  const Eigen::Vector3d dir = (world_from_cam.linear() * ray_cam).normalized();
  const Eigen::Vector3d origin = world_from_cam.translation();
  double t = 0;
  if (!terrain.IntersectRay(origin, dir, 0.0, o.ray_max_range_m, &t, o.ray_tolerance_m)) return false;
  *hit = origin + t * dir;
  return true;
}

namespace {

// Angle between two vectors [deg], accurate also when they are nearly parallel.
double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

// The fields a patch of either file must have, read with the field named on error.
struct PatchFields {
  long frame = 0;
  Eigen::Vector2d pixel;
  Eigen::Vector3d center_cam, normal_cam;
  double kmin = 0, kmax = 0, dong_deg = 0;
};

Eigen::Vector3d Vector3(const JsonReader& r) {
  const std::vector<double> v = r.Numbers(3);
  return {v[0], v[1], v[2]};
}

PatchFields ReadPatch(const JsonReader& p, const char* dong_key, size_t poses) {
  PatchFields f;
  const JsonReader frame = p["frame"];
  const long long fr = frame.Integer();
  if (fr < 0 || static_cast<size_t>(fr) >= poses)
    frame.Fail("frame " + std::to_string(fr) + " is out of range (the truth has " + std::to_string(poses) +
               " poses, frames 0.." + std::to_string(static_cast<long long>(poses) - 1) + ")");
  f.frame = static_cast<long>(fr);
  const std::vector<double> px = p["pixel"].Numbers(2);
  f.pixel = Eigen::Vector2d(px[0], px[1]);
  f.center_cam = Vector3(p["center"]);
  const JsonReader normal = p["normal"];
  f.normal_cam = Vector3(normal);
  if (std::abs(f.normal_cam.norm() - 1.0) > 1e-6)
    normal.Fail("expected a unit vector, got length " + std::to_string(f.normal_cam.norm()));
  f.kmin = p["kmin"].Number();
  f.kmax = p["kmax"].Number();
  if (f.kmin > f.kmax) p["kmin"].Fail("expected kmin <= kmax");
  f.dong_deg = p[dong_key].Number();
  return f;
}

void CheckTool(const JsonReader& r, const std::string& expected) {
  if (r.String("tool", "") != expected)
    r["tool"].Fail("expected \"" + expected + "\" (is this the right file?)");
}

// The errors of a patch against the truth at reference point `ref` (world); `foot` is the foot
// of the perpendicular from its centre (auto: ref itself).
PatchAccuracy Measure(const PatchFields& f, const Eigen::Isometry3d& world_from_cam, const Terrain& terrain,
                      const Eigen::Vector3d& ref, const Eigen::Vector3d& foot, double tau) {
  PatchAccuracy a;
  a.frame = f.frame;
  a.pixel = f.pixel;
  a.truth = terrain.Truth(ref.x(), ref.y());
  a.terrain_class = ClassifyCurvature(a.truth.kmin, a.truth.kmax, tau);
  const Eigen::Vector3d c = world_from_cam * f.center_cam;
  const Eigen::Vector3d n = world_from_cam.linear() * f.normal_cam;
  auto& e = a.error;
  e[static_cast<int>(AccuracyMetric::kNormalDeg)] = AngleDeg(n, a.truth.normal);
  e[static_cast<int>(AccuracyMetric::kDongDeg)] = std::abs(f.dong_deg - a.truth.slope_deg);
  e[static_cast<int>(AccuracyMetric::kKminAbs)] = std::abs(f.kmin - a.truth.kmin);
  e[static_cast<int>(AccuracyMetric::kKmaxAbs)] = std::abs(f.kmax - a.truth.kmax);
  e[static_cast<int>(AccuracyMetric::kVertexMm)] = (c - ref).norm() * 1e3;
  e[static_cast<int>(AccuracyMetric::kSurfaceMm)] = (c - foot).norm() * 1e3;
  a.signed_surface_mm = (c - foot).dot(terrain.Truth(foot.x(), foot.y()).normal) * 1e3;
  return a;
}

bool IsRejection(const std::string& status) {
  return status == "rejected_curvature" || status == "rejected_residual" || status == "rejected_coverage";
}

Json PixelJson(const Eigen::Vector2d& p) { return Json::array({p.x(), p.y()}); }

}  // namespace

AccuracyReport EvaluateAutoAccuracy(const Json& automatic, const std::string& file, const SynthTruth& truth,
                                    const AccuracyOptions& o) {
  ThrowIfInvalid(o, "accuracy options");
  const JsonReader r(automatic, file);
  CheckTool(r, "trailpatch auto");
  AccuracyReport rep;
  rep.kind = "auto";
  rep.file = file;
  const JsonReader frames = r["frames"];
  for (size_t i = 0; i < frames.Size(); ++i) {
    const JsonReader fr = frames.At(i);
    if (!fr["processed"].Bool()) continue;
    const JsonReader patches = fr["patches"];
    for (size_t j = 0; j < patches.Size(); ++j) {
      const JsonReader p = patches.At(j);
      const std::string status = p["status"].String();
      if (status != "valid") {
        if (!IsRejection(status) && status != "fit_failed") p["status"].Fail("unknown status '" + status + "'");
        ++rep.not_evaluated;
        continue;
      }
      const PatchFields f = ReadPatch(p, "patch_dong_deg", truth.world_from_cam.size());
      const Eigen::Isometry3d& T = truth.world_from_cam[f.frame];
      Eigen::Vector3d foot;
      if (!FootOfPerpendicular(truth.terrain, T * f.center_cam, o, &foot)) {
        rep.skipped.push_back({f.frame, f.pixel, 0,
                               "the foot of the perpendicular did not converge in " +
                                   std::to_string(o.foot_max_iterations) + " Newton steps"});
        continue;
      }
      rep.patches.push_back(Measure(f, T, truth.terrain, foot, foot, o.tau_per_m));
    }
  }
  rep.Summarize();
  return rep;
}

AccuracyReport EvaluateHumanAccuracy(const Json& human, const std::string& file, const SynthTruth& truth,
                                     const Intrinsics& intrinsics, const AccuracyOptions& o) {
  ThrowIfInvalid(o, "accuracy options");
  const JsonReader r(human, file);
  CheckTool(r, "trailpatch human");
  AccuracyReport rep;
  rep.kind = "human";
  rep.file = file;
  if (r.Has("failed")) rep.not_evaluated += r["failed"].Size();
  const JsonReader patches = r["patches"];
  for (size_t j = 0; j < patches.Size(); ++j) {
    const JsonReader p = patches.At(j);
    const std::string status = p["status"].String();
    if (status == "fit_failed") {
      ++rep.not_evaluated;
      continue;
    }
    if (status != "valid" && !IsRejection(status)) p["status"].Fail("unknown status '" + status + "'");
    const PatchFields f = ReadPatch(p, "dong_deg", truth.world_from_cam.size());
    const long id = static_cast<long>(p["footstep_id"].Integer());
    const Eigen::Isometry3d& T = truth.world_from_cam[f.frame];
    Eigen::Vector3d hit;
    if (!PixelRayHit(truth.terrain, T, intrinsics, f.pixel, o, &hit)) {
      rep.skipped.push_back({f.frame, f.pixel, id,
                             "the pixel's ray does not hit the terrain within " +
                                 std::to_string(o.ray_max_range_m) + " m"});
      continue;
    }
    Eigen::Vector3d foot;
    if (!FootOfPerpendicular(truth.terrain, T * f.center_cam, o, &foot)) {
      rep.skipped.push_back({f.frame, f.pixel, id,
                             "the foot of the perpendicular did not converge in " +
                                 std::to_string(o.foot_max_iterations) + " Newton steps"});
      continue;
    }
    PatchAccuracy a = Measure(f, T, truth.terrain, hit, foot, o.tau_per_m);
    a.footstep_id = id;
    a.valid = status == "valid";
    rep.patches.push_back(a);
  }
  rep.Summarize();
  return rep;
}

void AccuracyReport::Summarize() {
  for (int c = 0; c <= kTerrainClasses; ++c) {
    ClassAccuracy& ca = classes[c];
    ca = ClassAccuracy{};
    std::array<std::vector<double>, kAccuracyMetrics> values;
    for (const PatchAccuracy& p : patches) {
      if (c < kTerrainClasses && static_cast<int>(p.terrain_class) != c) continue;
      ++ca.n;
      ca.n_valid += p.valid;
      for (int m = 0; m < kAccuracyMetrics; ++m) values[m].push_back(p.error[m]);
    }
    if (ca.n == 0) continue;
    for (int m = 0; m < kAccuracyMetrics; ++m) {
      const std::string what = AccuracyMetricKey(static_cast<AccuracyMetric>(m));
      ca.metrics[m].median = Quantile(values[m], 0.5, what);
      ca.metrics[m].p90 = Quantile(values[m], 0.9, what);
      ca.metrics[m].max = Quantile(values[m], 1.0, what);
    }
  }
}

namespace {

const char* ClassKey(int c) { return c == kTerrainClasses ? "all" : TerrainClassName(static_cast<TerrainClass>(c)); }

}  // namespace

Json AccuracyReport::ToJson() const {
  Json cls = Json::object();
  for (int c = 0; c <= kTerrainClasses; ++c) {
    const ClassAccuracy& ca = classes[c];
    Json j = {{"n", ca.n}, {"n_valid", ca.n_valid}};
    for (int m = 0; m < kAccuracyMetrics; ++m) {
      const ErrorStats& s = ca.metrics[m];
      j[AccuracyMetricKey(static_cast<AccuracyMetric>(m))] =
          ca.n ? Json{{"median", s.median}, {"p90", s.p90}, {"max", s.max}} : Json(nullptr);
    }
    cls[ClassKey(c)] = std::move(j);
  }
  Json skipped_json = Json::array();
  for (const SkippedPatch& s : skipped) {
    Json j = {{"frame", s.frame}, {"pixel", PixelJson(s.pixel)}, {"reason", s.reason}};
    if (kind == "human") j["footstep_id"] = s.footstep_id;
    skipped_json.push_back(std::move(j));
  }
  size_t valid = 0;
  for (const PatchAccuracy& p : patches) valid += p.valid;
  return Json{{"evaluated", patches.size()},
              {"evaluated_valid", valid},
              {"not_evaluated", not_evaluated},
              {"skipped", std::move(skipped_json)},
              {"classes", std::move(cls)}};
}

std::string AccuracyReport::Markdown() const {
  std::string s;
  char line[512];
  size_t valid = 0;
  for (const PatchAccuracy& p : patches) valid += p.valid;
  if (kind == "auto")
    std::snprintf(line, sizeof line, "auto (%s): %zu valid patches evaluated, %zu skipped, %zu not valid (not evaluated)\n",
                  file.c_str(), patches.size(), skipped.size(), not_evaluated);
  else
    std::snprintf(line, sizeof line,
                  "human (%s): %zu footstep patches evaluated (%zu valid), %zu skipped, %zu without a fit (not evaluated)\n",
                  file.c_str(), patches.size(), valid, skipped.size(), not_evaluated);
  s += line;
  const bool human = kind == "human";
  const int metrics = human ? kAccuracyMetrics : kAccuracyMetrics - 1;  // Auto: surface = vertex.
  s += "\n| class | n" + std::string(human ? " (valid)" : "") +
       " | normal [deg] | DoNG [deg] | dkmin [1/m] | dkmax [1/m] | vertex [mm] |" +
       (human ? " surface [mm] |\n" : "\n");
  s += std::string("|---|--:|--:|--:|--:|--:|--:|") + (human ? "--:|\n" : "\n");
  for (int c = 0; c <= kTerrainClasses; ++c) {
    const ClassAccuracy& ca = classes[c];
    if (human)
      std::snprintf(line, sizeof line, "| %s | %zu (%zu) |", ClassKey(c), ca.n, ca.n_valid);
    else
      std::snprintf(line, sizeof line, "| %s | %zu |", ClassKey(c), ca.n);
    s += line;
    for (int m = 0; m < metrics; ++m) {
      if (ca.n == 0) {
        s += " - |";
        continue;
      }
      std::snprintf(line, sizeof line, " %.2f / %.2f |", ca.metrics[m].median, ca.metrics[m].p90);
      s += line;
    }
    s += "\n";
  }
  s += human ? "\ncells: median / p90; vertex = distance to the footstep's true point (its pixel's ray hit), "
               "surface = distance off the true surface; classes by the true curvatures there\n"
             : "\ncells: median / p90; vertex = distance off the true surface; classes by the true curvatures "
               "at the foot of the perpendicular\n";
  return s;
}

Json AccuracyResult::ToJson(const std::string& version) const {
  auto file_json = [](const std::optional<AccuracyReport>& r, const std::string& hash) {
    return r ? Json{{"file", r->file}, {"content_hash", hash}} : Json(nullptr);
  };
  return Json{{"tool", "trailpatch accuracy"},
              {"version", version},
              {"input",
               {{"recording", recording},
                {"content_hash", content_hash},
                {"auto", file_json(automatic, auto_hash)},
                {"human", file_json(human, human_hash)}}},
              {"options", options.ToJson()},
              {"auto", automatic ? automatic->ToJson() : Json(nullptr)},
              {"human", human ? human->ToJson() : Json(nullptr)}};
}

std::string AccuracyResult::Markdown() const {
  std::string s;
  char line[160];
  std::snprintf(line, sizeof line, " (tau %g 1/m)\n\n", options.tau_per_m);
  s += "accuracy against the analytic truth of " + recording + line;
  if (automatic) s += automatic->Markdown();
  if (automatic && human) s += "\n";
  if (human) s += human->Markdown();
  return s;
}

namespace {

// Reads a patch file and checks it was made from this recording.
Json ReadPatchFile(const std::string& path, const std::string& content_hash) {
  const Json j = ReadJsonFile(path);
  const JsonReader hash = JsonReader(j, path)["input"]["content_hash"];
  if (hash.String() != content_hash)
    hash.Fail("made from another recording (" + hash.String() + "; the recording has " + content_hash + ")");
  return j;
}

}  // namespace

AccuracyResult RunAccuracy(const std::string& dir, const std::string& auto_path, const std::string& human_path,
                           const AccuracyOptions& options) {
  namespace fs = std::filesystem;
  ThrowIfInvalid(options, "accuracy options");
  if (auto_path.empty() && human_path.empty())
    throw Error("trailpatch accuracy: nothing to evaluate: give --auto P.json and/or --human H.json");
  const auto rec = OpenRecording(dir);
  if (!fs::is_directory(fs::path(dir) / "truth"))
    ThrowError(dir, "the recording has no truth/ folder (the analytic truth comes from `trailpatch synth`)");
  AccuracyResult res;
  res.options = options;
  res.recording = fs::absolute(dir).lexically_normal().string();
  res.content_hash = RecordingContentHash(*rec);
  const SynthTruth truth = ReadSynthTruth(dir);
  if (truth.world_from_cam.size() != rec->size())
    ThrowError(dir + "/truth/poses.csv", "has " + std::to_string(truth.world_from_cam.size()) +
                                             " poses, expected one per frame of the recording (" +
                                             std::to_string(rec->size()) + ")");
  if (!auto_path.empty()) {
    res.automatic = EvaluateAutoAccuracy(ReadPatchFile(auto_path, res.content_hash), auto_path, truth, options);
    res.auto_hash = FileContentHash(auto_path);
  }
  if (!human_path.empty()) {
    res.human = EvaluateHumanAccuracy(ReadPatchFile(human_path, res.content_hash), human_path, truth,
                                      rec->intrinsics(), options);
    res.human_hash = FileContentHash(human_path);
  }
  return res;
}

}  // namespace trailpatch
