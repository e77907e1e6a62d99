#include "trailpatch/saliency/saliency.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "trailpatch/saliency/downsample.h"
#include "trailpatch/saliency/normal_batch.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

constexpr double kDegPerRad = 57.29577951308232;

inline bool ValidPoint(const Eigen::Vector3f& p) { return std::isfinite(p.x() + p.y() + p.z()); }

void CheckInputs(const OrganizedCloud& cloud, const Intrinsics& k, const SaliencyOptions& o) {
  std::string why;
  if (!o.Check(&why)) ThrowError("", 0, "SaliencyOptions", why);
  if (!k.Check(&why)) ThrowError("", 0, "intrinsics", why);
  if (cloud.width != k.width || cloud.height != k.height ||
      cloud.points.size() != size_t(cloud.width) * size_t(cloud.height))
    ThrowError("", 0, "down_cloud",
               "cloud is " + std::to_string(cloud.width) + "x" + std::to_string(cloud.height) +
                   " but the intrinsics say " + std::to_string(k.width) + "x" +
                   std::to_string(k.height));
}

constexpr int kSeedsPerBatch = internal::kNormalBatch / 2;  // Lanes: N of seed j, then N_s.

// Steps 7-9 for seeds[0, n), n <= kSeedsPerBatch, whose pixel and point are set: fills their
// measures and fate (kKept if they pass). cos_don / cos_dong are the thresholds' cosines.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))  // As SolveNormalBatch: same results.
#endif
void MeasureBatch(const IntegralMoments& moments, const internal::WindowSizer& sizer,
                  const SaliencyOptions& o, const Eigen::Vector3f& up, float cos_don,
                  float cos_dong, Seed* seeds, int n, SaliencyCounts* counts = nullptr,
                  std::vector<int>* kept = nullptr, int first_index = 0) {
  constexpr int kLanes = internal::kNormalBatch;
  // Step 7: N (window 2 r f / Z) in lane j, N_s (r f / Z) in lane j + 8. Each phase is a loop
  // over the lanes so their dependency chains (divide, round, multiply) overlap.
  float z[kLanes], scale[kLanes];
  for (int lane = 0; lane < kLanes; ++lane) {
    const int j = lane % kSeedsPerBatch;
    z[lane] = j < n ? seeds[j].point.z() : 1.0f;
    scale[lane] = lane < kSeedsPerBatch ? 1.0f : 0.5f;
  }
  int hu[kLanes], hv[kLanes], needed[kLanes], enough[kLanes];
  sizer.Halves(z, scale, hu, hv);
  for (int lane = 0; lane < kLanes; ++lane) needed[lane] = sizer.Needed(hu[lane], hv[lane]);
  int pu[kLanes], pv[kLanes];
  for (int lane = 0; lane < kLanes; ++lane) {
    const int j = lane % kSeedsPerBatch;
    pu[lane] = seeds[j < n ? j : 0].pixel.x();
    pv[lane] = seeds[j < n ? j : 0].pixel.y();
  }
  int64_t tl[kLanes], tr[kLanes], bl[kLanes], br[kLanes];
  moments.CornerOffsets<kLanes>(pu, pv, hu, hv, tl, tr, bl, br, enough);
  for (int lane = n; lane < kSeedsPerBatch; ++lane) enough[lane] = enough[lane + kSeedsPerBatch] = 0;
  internal::NormalBatch b;
  int count[kLanes];
  for (int g = 0; g < kLanes; g += 4)
    moments.Covariances4(tl + g, tr + g, bl + g, br + g, count + g, b.cxx + g, b.cxy + g,
                         b.cxz + g, b.cyy + g, b.cyz + g, b.czz + g);
  for (int lane = 0; lane < kLanes; ++lane) {
    const int j = lane % kSeedsPerBatch;
    enough[lane] = enough[lane] && count[lane] >= needed[lane];
    const Eigen::Vector3f& p = seeds[j < n ? j : 0].point;
    b.px[lane] = j < n ? p.x() : 0.0f;
    b.py[lane] = j < n ? p.y() : 0.0f;
    b.pz[lane] = j < n ? p.z() : 1.0f;
  }
  internal::SolveNormalBatch(&b);
  // Steps 8-9 on all lanes at once (vectorisable), then the records.
  float dot_don[kSeedsPerBatch], dot_dong[kSeedsPerBatch], don[kSeedsPerBatch],
      dong[kSeedsPerBatch];
  for (int j = 0; j < kSeedsPerBatch; ++j) {
    const int f = j + kSeedsPerBatch;
    dot_dong[j] = b.nx[j] * up.x() + b.ny[j] * up.y() + b.nz[j] * up.z();    // -N . g
    dot_don[j] = b.nx[j] * b.nx[f] + b.ny[j] * b.ny[f] + b.nz[j] * b.nz[f];  // N . N_s
    dong[j] = internal::AcosFast(dot_dong[j]) * static_cast<float>(kDegPerRad);
    don[j] = internal::AcosFast(dot_don[j]) * static_cast<float>(kDegPerRad);
  }
  for (int j = 0; j < n; ++j) {
    Seed& s = seeds[j];
    const int f = j + kSeedsPerBatch;
    const bool has_n = enough[j] && b.ok[j], has_ns = enough[f] && b.ok[f];
    if (has_n) {
      s.normal = Eigen::Vector3f(b.nx[j], b.ny[j], b.nz[j]);
      s.dong_deg = dong[j];
    }
    if (has_ns) s.normal_small = Eigen::Vector3f(b.nx[f], b.ny[f], b.nz[f]);
    if (has_n && has_ns) s.don_deg = don[j];
    if (!has_n || !has_ns)
      s.fate = SeedFate::kNoNormal;  // Step 7.
    else if (dot_don[j] < cos_don)
      s.fate = SeedFate::kDon;  // Step 8: N^T N_s < cos(phi_d).
    else if (dot_dong[j] < cos_dong)
      s.fate = SeedFate::kDong;  // Step 9: -N^T g < cos(phi_g).
    else
      s.fate = SeedFate::kKept;
    if (!counts) continue;
    switch (s.fate) {
      case SeedFate::kNoNormal:
        ++counts->no_normal;
        break;
      case SeedFate::kDon:
        ++counts->removed_don;
        break;
      case SeedFate::kDong:
        ++counts->removed_dong;
        break;
      default:
        ++counts->kept;
        kept->push_back(first_index + j);
    }
  }
}

}  // namespace

bool FixationOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(std::isfinite(l_d_m) && std::abs(l_d_m) <= 100))
    return fail("fixation.l_d_m must be in [-100, 100] m");
  if (!(std::isfinite(l_f_m) && std::abs(l_f_m) <= 100))
    return fail("fixation.l_f_m must be in [-100, 100] m");
  if (!(std::isfinite(roi_radius_m) && roi_radius_m > 0 && roi_radius_m <= 100))
    return fail("fixation.roi_radius_m must be in (0, 100] m");
  return true;
}

bool SaliencyOptions::Check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!fixation.Check(why) || !normals.Check(why)) return false;
  if (!(don_max_deg >= 0 && don_max_deg <= 180))
    return fail("saliency.don_max_deg must be in [0, 180]");
  if (!(dong_max_deg >= 0 && dong_max_deg <= 180))
    return fail("saliency.dong_max_deg must be in [0, 180]");
  if (downsample_factor < 1 || downsample_factor > 8)
    return fail("saliency.downsample_factor must be in 1..8");
  return true;
}

const char* ToString(SeedFate fate) {
  switch (fate) {
    case SeedFate::kKept:
      return "kept";
    case SeedFate::kNoPoint:
      return "no_point";
    case SeedFate::kOutsideRoi:
      return "outside_roi";
    case SeedFate::kNoNormal:
      return "no_normal";
    case SeedFate::kDon:
      return "don";
    case SeedFate::kDong:
      return "dong";
  }
  return "unknown";
}

Eigen::Vector3d FixationPoint(const Eigen::Vector3d& g, const FixationOptions& options) {
  std::string why;
  if (!options.Check(&why)) ThrowError("", 0, "FixationOptions", why);
  if (!(g.allFinite() && std::abs(g.norm() - 1.0) <= 1e-3))
    ThrowError("", 0, "gravity_in_cam",
               "must be a finite unit vector (got norm " + std::to_string(g.norm()) + ")");
  // Step 5: f = l_d g + l_f ([1 0 0]^T x g).
  return options.l_d_m * g + options.l_f_m * Eigen::Vector3d::UnitX().cross(g);
}

SaliencyResult ComputeSaliency(const OrganizedCloud& down_cloud, const Intrinsics& down_intrinsics,
                               const Eigen::Vector3d& gravity_in_cam,
                               const SaliencyOptions& options) {
  CheckInputs(down_cloud, down_intrinsics, options);
  const IntegralMoments moments(down_cloud);
  return ComputeSaliency(down_cloud, down_intrinsics, moments, gravity_in_cam, options);
}

SaliencyResult ComputeSaliency(const OrganizedCloud& down_cloud, const Intrinsics& k,
                               const IntegralMoments& moments, const Eigen::Vector3d& g,
                               const SaliencyOptions& o) {
  SaliencyResult r;
  ComputeSaliency(down_cloud, k, moments, g, o, &r);
  return r;
}

void ComputeSaliency(const OrganizedCloud& down_cloud, const Intrinsics& k,
                     const IntegralMoments& moments, const Eigen::Vector3d& g,
                     const SaliencyOptions& o, SaliencyResult* out) {
  CheckInputs(down_cloud, k, o);
  if (moments.width() != down_cloud.width || moments.height() != down_cloud.height)
    ThrowError("", 0, "moments", "integral images were built for another cloud size");
  SaliencyResult& r = *out;
  r.fixation_point = FixationPoint(g, o.fixation);  // Step 5.
  r.seeds.clear();
  r.kept.clear();
  r.counts = SaliencyCounts();
  const Eigen::Vector3f f = r.fixation_point.cast<float>();
  const Eigen::Vector3f up = (-g).cast<float>();
  const float roi2 = static_cast<float>(o.fixation.roi_radius_m * o.fixation.roi_radius_m);
  const float cos_don = static_cast<float>(std::cos(o.don_max_deg / kDegPerRad));
  const float cos_dong = static_cast<float>(std::cos(o.dong_max_deg / kDegPerRad));
  SaliencyCounts& c = r.counts;
  // Step 6: the seeds in raster order, and steps 7-9 on each batch of kSeedsPerBatch while it is
  // in cache. (A reused *out keeps its capacity, so this rarely reallocates.)
  const internal::WindowSizer sizer(k, o.normals);
  size_t measured = 0;
  for (int v = 0; v < down_cloud.height; ++v)
    for (int u = 0; u < down_cloud.width; ++u) {
      const Eigen::Vector3f& p = down_cloud.at(u, v);
      if (!ValidPoint(p)) continue;
      ++c.valid_points;
      const float d2 = (p - f).squaredNorm();
      if (d2 > roi2) continue;
      Seed& s = r.seeds.emplace_back();
      s.pixel = Eigen::Vector2i(u, v);
      s.pixel_full = FullResolutionPixel(u, v, o.downsample_factor);
      s.point = p;
      s.fixation_distance_m = std::sqrt(d2);
      if (r.seeds.size() - measured == kSeedsPerBatch) {
        MeasureBatch(moments, sizer, o, up, cos_don, cos_dong, &r.seeds[measured], kSeedsPerBatch,
                     &c, &r.kept, static_cast<int>(measured));
        measured = r.seeds.size();
      }
    }
  if (measured < r.seeds.size())
    MeasureBatch(moments, sizer, o, up, cos_don, cos_dong, &r.seeds[measured],
                 static_cast<int>(r.seeds.size() - measured), &c, &r.kept,
                 static_cast<int>(measured));
  c.roi_seeds = static_cast<int>(r.seeds.size());
}

Seed EvaluatePixel(const OrganizedCloud& down_cloud, const Intrinsics& k,
                   const IntegralMoments& moments, const Eigen::Vector3d& g, int u, int v,
                   const SaliencyOptions& o) {
  CheckInputs(down_cloud, k, o);
  if (moments.width() != down_cloud.width || moments.height() != down_cloud.height)
    ThrowError("", 0, "moments", "integral images were built for another cloud size");
  if (u < 0 || v < 0 || u >= down_cloud.width || v >= down_cloud.height)
    ThrowError("", 0, "pixel",
               "(" + std::to_string(u) + ", " + std::to_string(v) + ") is outside the " +
                   std::to_string(down_cloud.width) + "x" + std::to_string(down_cloud.height) +
                   " downsampled image");
  const Eigen::Vector3f f = FixationPoint(g, o.fixation).cast<float>();
  Seed s;
  s.pixel = Eigen::Vector2i(u, v);
  s.pixel_full = FullResolutionPixel(u, v, o.downsample_factor);
  const Eigen::Vector3f& p = down_cloud.at(u, v);
  if (!ValidPoint(p)) {
    s.fate = SeedFate::kNoPoint;
    return s;
  }
  s.point = p;
  s.fixation_distance_m = (p - f).norm();
  const float cos_don = static_cast<float>(std::cos(o.don_max_deg / kDegPerRad));
  const float cos_dong = static_cast<float>(std::cos(o.dong_max_deg / kDegPerRad));
  MeasureBatch(moments, internal::WindowSizer(k, o.normals), o, (-g).cast<float>(), cos_don,
               cos_dong, &s, 1);
  if (s.fixation_distance_m > o.fixation.roi_radius_m) s.fate = SeedFate::kOutsideRoi;
  return s;
}

}  // namespace trailpatch
