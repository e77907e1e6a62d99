#include "trailpatch/saliency/saliency.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "trailpatch/geometry/angles.h"
#include "trailpatch/saliency/downsample.h"
#include "trailpatch/saliency/normal_batch.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {


inline bool ValidPoint(const Eigen::Vector3f& p) { return std::isfinite(p.x() + p.y() + p.z()); }

void CheckInputs(const OrganizedCloud& cloud, const Intrinsics& k, const SaliencyOptions& o) {
  ThrowIfInvalid(o, "SaliencyOptions");
  ThrowIfInvalid(k, "intrinsics");
  if (cloud.width != k.width || cloud.height != k.height ||
      cloud.points.size() != size_t(cloud.width) * size_t(cloud.height))
    ThrowError("", 0, "down_cloud",
               "cloud is " + std::to_string(cloud.width) + "x" + std::to_string(cloud.height) +
                   " but the intrinsics say " + std::to_string(k.width) + "x" +
                   std::to_string(k.height));
}

constexpr int kSeedsPerBatch = internal::kNormalBatch / 2;  // Lanes: N of seed j, then N_s.

// Up to kSeedsPerBatch step-6 seeds waiting for steps 7-9, as a structure of arrays: pixel of D,
// point, squared distance to f.
struct SeedBatch {
  int n = 0;
  int u[kSeedsPerBatch], v[kSeedsPerBatch];
  float x[kSeedsPerBatch], y[kSeedsPerBatch], z[kSeedsPerBatch], d2[kSeedsPerBatch];
  void Add(int pu, int pv, const Eigen::Vector3f& p, float pd2) {
    u[n] = pu;
    v[n] = pv;
    x[n] = p.x();
    y[n] = p.y();
    z[n] = p.z();
    d2[n] = pd2;
    ++n;
  }
};

// What steps 7-9 need besides the batch, from the inputs (checked here: options, intrinsics,
// the cloud's size against them and against the integral images').
struct MeasureContext {
  MeasureContext(const OrganizedCloud& down_cloud, const Intrinsics& k,
                 const IntegralMoments& m, const Eigen::Vector3d& g, const SaliencyOptions& o)
      : moments((CheckInputs(down_cloud, k, o), m)),
        sizer(k, o.normals),
        up((-g).cast<float>()),
        cos_don(static_cast<float>(std::cos(o.don_max_deg / kDegPerRad))),
        cos_dong(static_cast<float>(std::cos(o.dong_max_deg / kDegPerRad))) {
    if (m.width() != down_cloud.width || m.height() != down_cloud.height)
      ThrowError("", 0, "moments", "integral images were built for another cloud size");
  }
  const IntegralMoments& moments;
  const internal::WindowSizer sizer;
  const Eigen::Vector3f up;  // -g
  const float cos_don, cos_dong;  // The thresholds' cosines.
};

// Steps 7-9 for the batch's seeds: writes their records, complete, to out[0, n). The lanes past
// n (a short batch) repeat seed 0 and are dropped.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))  // As SolveNormalBatch: same results.
#endif
void MeasureBatch(const MeasureContext& c, SeedBatch* batch, Seed* out) {
  constexpr int kLanes = internal::kNormalBatch;
  const int n = batch->n;
  for (int j = n; j < kSeedsPerBatch; ++j) {
    batch->u[j] = batch->u[0];
    batch->v[j] = batch->v[0];
    batch->x[j] = batch->x[0];
    batch->y[j] = batch->y[0];
    batch->z[j] = batch->z[0];
    batch->d2[j] = batch->d2[0];
  }
  // Step 7: N (window 2 r f / Z) in lane j, N_s (r f / Z) in lane j + kSeedsPerBatch. Each phase
  // is a loop over the lanes so their dependency chains (divide, round, multiply) overlap.
  float z[kLanes], scale[kLanes];
  int pu[kLanes], pv[kLanes];
  for (int lane = 0; lane < kLanes; ++lane) {
    const int j = lane % kSeedsPerBatch;
    z[lane] = batch->z[j];
    scale[lane] = lane < kSeedsPerBatch ? 1.0f : 0.5f;
    pu[lane] = batch->u[j];
    pv[lane] = batch->v[j];
  }
  int hu[kLanes], hv[kLanes], needed[kLanes], enough[kLanes];
  c.sizer.Halves(z, scale, hu, hv);
  c.sizer.Needed(hu, hv, needed);
  int64_t tl[kLanes], tr[kLanes], bl[kLanes], br[kLanes];
  c.moments.CornerOffsets<kLanes>(pu, pv, hu, hv, tl, tr, bl, br, enough);
  internal::NormalBatch b;
  int count[kLanes];
  for (int g = 0; g < kLanes; g += 4)
    c.moments.Covariances4(tl + g, tr + g, bl + g, br + g, count + g, b.cxx + g, b.cxy + g,
                           b.cxz + g, b.cyy + g, b.cyz + g, b.czz + g);
  for (int lane = 0; lane < kLanes; ++lane) {
    const int j = lane % kSeedsPerBatch;
    enough[lane] = enough[lane] & (count[lane] >= needed[lane]);
    b.px[lane] = batch->x[j];
    b.py[lane] = batch->y[j];
    b.pz[lane] = batch->z[j];
  }
  internal::SolveNormalBatch(&b);
  // Steps 8-9 on all lanes at once (vectorisable), then the records.
  float dot_don[kSeedsPerBatch], dot_dong[kSeedsPerBatch], don[kSeedsPerBatch],
      dong[kSeedsPerBatch], dist[kSeedsPerBatch];
  for (int j = 0; j < kSeedsPerBatch; ++j) {
    const int f = j + kSeedsPerBatch;
    dot_dong[j] = b.nx[j] * c.up.x() + b.ny[j] * c.up.y() + b.nz[j] * c.up.z();  // -N . g
    dot_don[j] = b.nx[j] * b.nx[f] + b.ny[j] * b.ny[f] + b.nz[j] * b.nz[f];      // N . N_s
    dong[j] = internal::AcosFast(dot_dong[j]) * static_cast<float>(kDegPerRad);
    don[j] = internal::AcosFast(dot_don[j]) * static_cast<float>(kDegPerRad);
    dist[j] = std::sqrt(batch->d2[j]);
  }
  const float nan = Seed::kNaN;
  for (int j = 0; j < n; ++j) {
    Seed& s = out[j];
    const int f = j + kSeedsPerBatch;
    const bool has_n = enough[j] && b.ok[j], has_ns = enough[f] && b.ok[f];
    s.pixel = Eigen::Vector2i(batch->u[j], batch->v[j]);
    s.point = Eigen::Vector3f(batch->x[j], batch->y[j], batch->z[j]);
    s.fixation_distance_m = dist[j];
    s.normal = has_n ? Eigen::Vector3f(b.nx[j], b.ny[j], b.nz[j]) : Eigen::Vector3f::Constant(nan);
    s.dong_deg = has_n ? dong[j] : nan;
    s.normal_small =
        has_ns ? Eigen::Vector3f(b.nx[f], b.ny[f], b.nz[f]) : Eigen::Vector3f::Constant(nan);
    s.don_deg = has_n && has_ns ? don[j] : nan;
    if (!has_n || !has_ns)
      s.fate = SeedFate::kNoNormal;  // Step 7.
    else if (dot_don[j] < c.cos_don)
      s.fate = SeedFate::kDon;  // Step 8: N^T N_s < cos(phi_d).
    else if (dot_dong[j] < c.cos_dong)
      s.fate = SeedFate::kDong;  // Step 9: -N^T g < cos(phi_g).
    else
      s.fate = SeedFate::kKept;
  }
  batch->n = 0;
}

}  // namespace

const OptionTableOf<FixationOptions>& FixationOptions::Table() {
  using O = FixationOptions;
  static const auto t = OptionTableOf<O>("fixation")
                            .Real("l_d_m", &O::l_d_m, Range::Closed(-100, 100), "m")
                            .Real("l_f_m", &O::l_f_m, Range::Closed(-100, 100), "m")
                            .Real("roi_radius_m", &O::roi_radius_m, Range::LeftOpen(0, 100), "m");
  return t;
}

bool FixationOptions::Check(std::string* why) const { return Table().Check(*this, why); }

// In a config the saliency fields sit at the top level ("fixation", "normals", "don_max_deg").
const OptionTableOf<SaliencyOptions>& SaliencyOptions::Table() {
  using O = SaliencyOptions;
  static const auto t = OptionTableOf<O>("saliency")
                            .Group("fixation", &O::fixation, FixationOptions::Table())
                            .Group("normals", &O::normals, NormalOptions::Table())
                            .Real("don_max_deg", &O::don_max_deg, Range::Closed(0, 180), "deg")
                            .Real("dong_max_deg", &O::dong_max_deg, Range::Closed(0, 180), "deg");
  return t;
}

bool SaliencyOptions::Check(std::string* why) const { return Table().Check(*this, why); }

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
  ThrowIfInvalid(options, "FixationOptions");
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
  const MeasureContext context(down_cloud, k, moments, g, o);
  SaliencyResult& r = *out;
  r.fixation_point = FixationPoint(g, o.fixation);  // Step 5.
  r.seeds.clear();
  r.kept.clear();
  r.counts = SaliencyCounts();
  const Eigen::Vector3f f = r.fixation_point.cast<float>();
  const float roi2 = static_cast<float>(o.fixation.roi_radius_m * o.fixation.roi_radius_m);
  // Step 6: the seeds in raster order, and steps 7-9 on each batch of kSeedsPerBatch while it is
  // in cache. (A reused *out keeps its capacity, so this rarely reallocates.)
  SeedBatch batch;
  int valid = 0;
  auto flush = [&] {
    const size_t first = r.seeds.size();
    r.seeds.resize(first + batch.n);
    MeasureBatch(context, &batch, &r.seeds[first]);
  };
  for (int v = 0; v < down_cloud.height; ++v) {
    const Eigen::Vector3f* row = &down_cloud.points[size_t(v) * down_cloud.width];
    for (int u = 0; u < down_cloud.width; ++u) {
      const Eigen::Vector3f& p = row[u];
      if (!ValidPoint(p)) continue;
      ++valid;
      const float d2 = (p - f).squaredNorm();
      if (d2 > roi2) continue;
      batch.Add(u, v, p, d2);
      if (batch.n == kSeedsPerBatch) flush();
    }
  }
  if (batch.n > 0) flush();
  // The tally, and the kept seeds' indices.
  SaliencyCounts& c = r.counts;
  c.valid_points = valid;
  c.roi_seeds = static_cast<int>(r.seeds.size());
  for (size_t i = 0; i < r.seeds.size(); ++i) {
    switch (r.seeds[i].fate) {
      case SeedFate::kNoNormal:
        ++c.no_normal;
        break;
      case SeedFate::kDon:
        ++c.removed_don;
        break;
      case SeedFate::kDong:
        ++c.removed_dong;
        break;
      default:
        ++c.kept;
        r.kept.push_back(static_cast<int>(i));
    }
  }
}

Seed EvaluatePixel(const OrganizedCloud& down_cloud, const Intrinsics& k,
                   const IntegralMoments& moments, const Eigen::Vector3d& g, int u, int v,
                   const SaliencyOptions& o) {
  const MeasureContext context(down_cloud, k, moments, g, o);
  if (u < 0 || v < 0 || u >= down_cloud.width || v >= down_cloud.height)
    ThrowError("", 0, "pixel",
               "(" + std::to_string(u) + ", " + std::to_string(v) + ") is outside the " +
                   std::to_string(down_cloud.width) + "x" + std::to_string(down_cloud.height) +
                   " downsampled image");
  const Eigen::Vector3f f = FixationPoint(g, o.fixation).cast<float>();
  Seed s;
  s.pixel = Eigen::Vector2i(u, v);
  const Eigen::Vector3f& p = down_cloud.at(u, v);
  if (!ValidPoint(p)) {
    s.fate = SeedFate::kNoPoint;
    return s;
  }
  SeedBatch batch;
  batch.Add(u, v, p, (p - f).squaredNorm());
  MeasureBatch(context, &batch, &s);
  if (s.fixation_distance_m > o.fixation.roi_radius_m) s.fate = SeedFate::kOutsideRoi;
  return s;
}

}  // namespace trailpatch
