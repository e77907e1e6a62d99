#include "trailpatch/io/patch_json.h"

#include <cmath>
#include <cstring>

#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

Json Array(const double* v, int n) {
  Json a = Json::array();
  for (int i = 0; i < n; ++i) a.push_back(v[i]);
  return a;
}

void PutFloat(float f, uint8_t* out) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  for (int b = 0; b < 4; ++b) out[b] = static_cast<uint8_t>(u >> (8 * b));
}

float GetFloat(const uint8_t* in) {
  uint32_t u = 0;
  for (int b = 0; b < 4; ++b) u |= static_cast<uint32_t>(in[b]) << (8 * b);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

}  // namespace

Json PatchToJson(const Patch& patch) {
  Json j;
  j["surface"] = SurfaceTypeName(patch.surface);
  j["boundary"] = BoundaryTypeName(patch.boundary);
  j["k"] = Array(patch.k.data(), 2);
  j["kmin"] = patch.kmin();
  j["kmax"] = patch.kmax();
  j["r"] = Array(patch.r.data(), 3);
  j["center"] = Array(patch.c.data(), 3);
  const Eigen::Vector3d n = patch.Normal();
  j["normal"] = Array(n.data(), 3);
  j["d"] = Array(patch.d.data(), 2);
  return j;
}

Patch PatchFromJson(const JsonReader& j) {
  j.RejectUnknownKeys({"surface", "boundary", "k", "kmin", "kmax", "r", "center", "normal", "d"});
  Patch p;
  const JsonReader surface = j["surface"];
  if (!ParseSurfaceType(surface.String(), &p.surface))
    surface.Fail("expected elliptic, hyperbolic, cylindric, circular or plane, got '" +
                 surface.String() + "'");
  const JsonReader boundary = j["boundary"];
  if (!ParseBoundaryType(boundary.String(), &p.boundary))
    boundary.Fail("expected ellipse, circle or rectangle, got '" + boundary.String() + "'");
  const auto k = j["k"].Numbers(2);
  const auto r = j["r"].Numbers(3);
  const auto c = j["center"].Numbers(3);
  const auto d = j["d"].Numbers(2);
  p.k = {k[0], k[1]};
  p.r = {r[0], r[1], r[2]};
  p.c = {c[0], c[1], c[2]};
  p.d = {d[0], d[1]};
  std::string why;
  if (!p.Check(&why)) {
    const auto colon = why.find(':');
    j[why.substr(0, colon)].Fail(why.substr(colon + 2));
  }
  return p;
}

Json PatchFitToJson(const PatchFit& fit, bool with_covariance) {
  Json j = PatchToJson(fit.patch);
  j["status"] = FitStatusName(fit.status);
  j["num_points"] = fit.num_points;
  j["iterations"] = fit.iterations;
  j["solver_exit"] = SolverExitName(fit.solver_exit);
  j["residual_rms_m"] = fit.residual_rms_m;
  j["algebraic_rms_m"] = fit.algebraic_rms_m;
  j["coverage"] = fit.coverage;
  j["coverage_good_cells"] = fit.coverage_good_cells;
  j["coverage_cells"] = fit.coverage_cells;
  j["center_on_centroid_line"] = fit.center_on_centroid_line;
  if (with_covariance) {
    auto rows = [](const auto& m) {
      Json a = Json::array();
      for (int r = 0; r < m.rows(); ++r) {
        Json row = Json::array();
        for (int c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
        a.push_back(row);
      }
      return a;
    };
    j["covariance"] = rows(fit.covariance);
    j["covariance_rank"] = fit.covariance_rank;
    j["normal_covariance"] =
        rows(fit.has_covariance ? fit.NormalCovariance() : Eigen::Matrix3d::Zero().eval());
  }
  return j;
}

PackedPatch PackPatch(const Patch& patch) {
  const double v[8] = {patch.k.x(), patch.k.y(), patch.r.x(), patch.r.y(),
                       patch.r.z(), patch.c.x(), patch.c.y(), patch.c.z()};
  PackedPatch out{};
  for (int i = 0; i < 8; ++i) PutFloat(static_cast<float>(v[i]), out.data() + 4 * i);
  return out;
}

Patch UnpackPatch(const PackedPatch& bytes, const Eigen::Vector2d& d,
                  double curvature_tolerance_per_m, const std::string& source) {
  static const char* kNames[8] = {"kx", "ky", "rx", "ry", "rz", "cx", "cy", "cz"};
  double v[8];
  for (int i = 0; i < 8; ++i) {
    v[i] = GetFloat(bytes.data() + 4 * i);
    if (!std::isfinite(v[i])) ThrowError(source, 0, kNames[i], "not a finite number");
  }
  Patch p;
  p.k = {v[0], v[1]};
  p.r = {v[2], v[3], v[4]};
  p.c = {v[5], v[6], v[7]};
  p.d = d;
  p.surface = ClassifySurface(p.k.x(), p.k.y(), curvature_tolerance_per_m);
  p.boundary = BoundaryForSurface(p.surface);
  if (p.boundary == BoundaryType::kCircle) p.d.y() = p.d.x();
  return p;
}

}  // namespace trailpatch
