#include "trailpatch/saliency/neighbourhood.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "trailpatch/util/error.h"
#include "trailpatch/util/parallel.h"
#include "trailpatch/util/random.h"

namespace trailpatch {

NeighbourhoodOptions AccurateNeighbourhoodOptions() {
  NeighbourhoodOptions o;
  o.max_points = 100;
  return o;
}
namespace {

constexpr int kMaxHalf = 255;  // Largest window half side the path table covers.

inline bool ValidPoint(const Eigen::Vector3f& p) { return std::isfinite(p.x() + p.y() + p.z()); }

// a / b rounded half away from zero, b > 0.
inline int RoundDiv(int a, int b) {
  return a >= 0 ? (2 * a + b) / (2 * b) : -((-2 * a + b) / (2 * b));
}

// Window half sides up to kSmallHalf (seeds beyond ~0.9 m at Kinect resolution) use a table
// small enough for the L1 cache (16 kB): the path walk is a chain of dependent table loads.
constexpr int kSmallHalf = 63;

// For every offset d = q - s in [-max_half, max_half]^2, the step pred(q) - q as a code
// (sy + 1) * 3 + (sx + 1). Depends on the offset only, so one table serves every search (and the
// small table is the centre of the large one).
std::vector<uint8_t> MakePredecessorTable(int max_half) {
  const int side = 2 * max_half + 1;
  std::vector<uint8_t> t(size_t(side) * side);
  for (int dy = -max_half; dy <= max_half; ++dy)
    for (int dx = -max_half; dx <= max_half; ++dx) {
      const int n = std::max(std::abs(dx), std::abs(dy));
      int sx = 0, sy = 0;
      if (n > 0) {
        sx = RoundDiv(dx * (n - 1), n) - dx;
        sy = RoundDiv(dy * (n - 1), n) - dy;
      }
      t[size_t(dy + max_half) * side + (dx + max_half)] =
          static_cast<uint8_t>((sy + 1) * 3 + (sx + 1));
    }
  return t;
}
// The small or the large table, built once, thread-safe (function-local statics), as a pointer
// to the entry of d = 0: the entry of d is at [dy * (2 max_half + 1) + dx].
const uint8_t* PredecessorTableCentre(bool small) {
  static const std::vector<uint8_t> large = MakePredecessorTable(kMaxHalf);
  static const std::vector<uint8_t> little = MakePredecessorTable(kSmallHalf);
  const int h = small ? kSmallHalf : kMaxHalf;
  return (small ? little : large).data() + size_t(h) * (2 * h + 1) + h;
}
// The step of a code, per axis.
constexpr int8_t kStepX[9] = {-1, 0, 1, -1, 0, 1, -1, 0, 1};
constexpr int8_t kStepY[9] = {-1, -1, -1, 0, 0, 0, 1, 1, 1};

// C's points, read from the cloud itself.
class CloudSource {
 public:
  explicit CloudSource(const OrganizedCloud& cloud) : cloud_(cloud) {}
  int width() const { return cloud_.width; }
  int height() const { return cloud_.height; }
  const Eigen::Vector3f& at(int u, int v) const { return cloud_.at(u, v); }
  void Prefetch(int u, int v) const { __builtin_prefetch(&cloud_.at(u, v)); }

 private:
  const OrganizedCloud& cloud_;
};

// C's points back-projected from its depth image when read, with BackProject's arithmetic (so
// bit-identical to reading BackProject's cloud): the search touches a few hundred pixels, and the
// depth image is a third of the cloud's bytes.
class DepthSource {
 public:
  DepthSource(const DepthImage& depth, const Intrinsics& k) : depth_(depth), project_(k) {}
  int width() const { return depth_.width; }
  int height() const { return depth_.height; }
  Eigen::Vector3f at(int u, int v) const {
    return project_.Point(u, project_.RowFactor(v), depth_(u, v));
  }
  void Prefetch(int u, int v) const { __builtin_prefetch(&depth_(u, v)); }

 private:
  const DepthImage& depth_;
  const PixelBackProjector project_;
};

// A point of C replaced by its smoothed version (see FindNeighbourhood's smoothing_px): the
// connectivity-gated mean depth of its (2 h + 1)^2 window, on its own pixel's ray.
class PointSmoother {
 public:
  PointSmoother(const DepthImage& depth, const Intrinsics& k, int h, const NeighbourhoodOptions& o)
      : depth_(depth),
        project_(k),
        h_(h),
        min_edge_(static_cast<float>(o.min_edge_m)),
        edge_per_z_(static_cast<float>(o.edge_footprints / std::min(k.fx, k.fy))) {}
  Eigen::Vector3f at(int u0, int v0) const {
    const float z0 = depth_(u0, v0);
    const Eigen::Vector3f p0 = project_.Point(u0, project_.RowFactor(v0), z0);
    if (!ValidPoint(p0)) return p0;
    double sum = 0.0;
    int count = 0;
    for (int v = std::max(0, v0 - h_); v <= std::min(depth_.height - 1, v0 + h_); ++v) {
      const float row = project_.RowFactor(v);
      for (int u = std::max(0, u0 - h_); u <= std::min(depth_.width - 1, u0 + h_); ++u) {
        const Eigen::Vector3f p = project_.Point(u, row, depth_(u, v));
        if (!ValidPoint(p)) continue;
        const float span =
            std::sqrt(static_cast<float>((u - u0) * (u - u0) + (v - v0) * (v - v0)));
        const float limit = std::max(min_edge_, edge_per_z_ * std::max(p.z(), z0) * span);
        if ((p - p0).squaredNorm() > limit * limit) continue;
        sum += p.z();
        ++count;
      }
    }
    return project_.Point(u0, project_.RowFactor(v0), static_cast<float>(sum / count));
  }

 private:
  const DepthImage& depth_;
  const PixelBackProjector project_;
  const int h_;
  const float min_edge_, edge_per_z_;
};

// One search: the window around the start pixel and the memo of which pixels are reachable.
template <typename Source>
class Search {
 public:
  enum State : uint8_t { kUnknown = 0, kReachable, kCut, kChosen };

  Search(const Source& cloud, const Intrinsics& k, const Eigen::Vector3f& centre,
         const Eigen::Vector2i& start, const Eigen::Vector2i& half, const NeighbourhoodOptions& o)
      : cloud_(cloud),
        centre_(centre),
        su_(start.x()),
        sv_(start.y()),
        r2_(static_cast<float>(o.radius_m * o.radius_m)),
        min_edge_(static_cast<float>(o.min_edge_m)),
        edge_per_z_(static_cast<float>(o.edge_footprints / std::min(k.fx, k.fy))),
        max_gap_(o.max_gap_px),
        table_side_(2 * (std::max(half.x(), half.y()) <= kSmallHalf ? kSmallHalf : kMaxHalf) + 1),
        table_(PredecessorTableCentre(table_side_ == 2 * kSmallHalf + 1)) {
    u0_ = std::max(0, su_ - half.x());
    u1_ = std::min(cloud.width() - 1, su_ + half.x());
    v0_ = std::max(0, sv_ - half.y());
    v1_ = std::min(cloud.height() - 1, sv_ + half.y());
    ww_ = u1_ - u0_ + 1;
    state_.assign(size_t(ww_) * (v1_ - v0_ + 1), kUnknown);
    state_[Index(su_, sv_)] = kReachable;
    chain_.resize(size_t(std::max(half.x(), half.y())) + 2);
    for (int code = 0; code < 9; ++code) {
      step_state_[code] = std::ptrdiff_t(kStepY[code]) * ww_ + kStepX[code];
      step_table_[code] = std::ptrdiff_t(kStepY[code]) * table_side_ + kStepX[code];
    }
  }

  int u0() const { return u0_; }
  int v0() const { return v0_; }
  int window_width() const { return ww_; }
  size_t window_pixels() const { return state_.size(); }
  State state(size_t i) const { return static_cast<State>(state_[i]); }
  void Choose(size_t i) { state_[i] = kChosen; }

  // Valid and within r of the centre.
  bool InBall(const Eigen::Vector3f& p) const {
    return ValidPoint(p) && (p - centre_).squaredNorm() <= r2_;
  }

  // Whether the canonical path from the start to (u, v), a valid pixel, is joined all along.
  bool Reachable(int u, int v) {
    // Walk toward the start until a pixel whose answer is known.
    int n = 0;
    int cu = u, cv = v;
    // Linear state and table indices move by per-code deltas: the chain of dependent loads per
    // step is table -> delta -> next index, with no multiplies.
    std::ptrdiff_t si = Index(cu, cv);
    std::ptrdiff_t ti = std::ptrdiff_t(cv - sv_) * table_side_ + (cu - su_);
    for (;;) {
      const uint8_t st = state_[si];
      if (st == kReachable || st == kChosen) break;
      if (st == kCut) return Cut(n - 1);
      chain_[n++] = Link{cu, cv, si};
      const uint8_t code = table_[ti];
      si += step_state_[code];
      ti += step_table_[code];
      cu += kStepX[code];
      cv += kStepY[code];
    }
    // Walk back out, joining each valid pixel to the last reachable one (the anchor).
    Eigen::Vector3f anchor = cloud_.at(cu, cv);
    int au = cu, av = cv, gap = 0;
    for (int i = n - 1; i >= 0; --i) {
      const int pu = chain_[i].u, pv = chain_[i].v;
      const Eigen::Vector3f p = cloud_.at(pu, pv);
      if (!ValidPoint(p)) {
        if (++gap > max_gap_) return Cut(i);
        continue;
      }
      // The footprint allowance grows with the pixel distance to the anchor (1, sqrt 2, or
      // more across a gap); min_edge_m is a floor.
      const float span =
          std::sqrt(static_cast<float>((pu - au) * (pu - au) + (pv - av) * (pv - av)));
      const float limit = std::max(min_edge_, edge_per_z_ * std::max(p.z(), anchor.z()) * span);
      if ((p - anchor).squaredNorm() > limit * limit) return Cut(i);
      state_[chain_[i].si] = kReachable;
      anchor = p;
      au = pu;
      av = pv;
      gap = 0;
    }
    return true;
  }

 private:
  size_t Index(int u, int v) const { return size_t(v - v0_) * ww_ + (u - u0_); }
  // chain_[0..i] lie beyond a cut: none of them is reachable.
  bool Cut(int i) {
    for (int j = i; j >= 0; --j)
      if (ValidPoint(cloud_.at(chain_[j].u, chain_[j].v))) state_[chain_[j].si] = kCut;
    return false;
  }

  const Source& cloud_;
  const Eigen::Vector3f centre_;
  const int su_, sv_;
  const float r2_, min_edge_, edge_per_z_;
  const int max_gap_;
  const int table_side_;  // 2 kSmallHalf + 1 or 2 kMaxHalf + 1.
  const uint8_t* table_;  // Entry of offset 0 (PredecessorTableCentre).
  int u0_ = 0, u1_ = 0, v0_ = 0, v1_ = 0, ww_ = 0;
  std::vector<uint8_t> state_;
  struct Link {
    int u, v;
    std::ptrdiff_t si;  // State index.
  };
  std::vector<Link> chain_;
  std::ptrdiff_t step_state_[9], step_table_[9];  // Index deltas of each step code.
};

void CheckInputs(int width, int height, size_t size, const char* what, const Intrinsics& k,
                 const NeighbourhoodOptions& o) {
  ThrowIfInvalid(o, "NeighbourhoodOptions");
  ThrowIfInvalid(k, "intrinsics");
  if (width != k.width || height != k.height || size != size_t(width) * size_t(height))
    ThrowError("", 0, what,
               std::string(what) + " is " + std::to_string(width) + "x" + std::to_string(height) +
                   " but the intrinsics say " + std::to_string(k.width) + "x" +
                   std::to_string(k.height));
}

template <typename Source>
Eigen::Vector2i StartPixelIn(const Source& cloud, const Intrinsics& k,
                             const Eigen::Vector3f& centre, double radius_m) {
  const Eigen::Vector2i none(-1, -1);
  if (!(ValidPoint(centre) && centre.z() > 0)) return none;
  double pu, pv;
  if (!k.Project(centre.cast<double>(), &pu, &pv)) return none;
  if (!(std::abs(pu) < 1e6 && std::abs(pv) < 1e6)) return none;
  const int iu = static_cast<int>(std::lround(pu)), iv = static_cast<int>(std::lround(pv));
  Eigen::Vector2i best = none;
  float best_d2 = static_cast<float>(radius_m * radius_m);
  for (int v = iv - 1; v <= iv + 1; ++v)
    for (int u = iu - 1; u <= iu + 1; ++u) {
      if (u < 0 || v < 0 || u >= cloud.width() || v >= cloud.height()) continue;
      const Eigen::Vector3f p = cloud.at(u, v);
      if (!ValidPoint(p)) continue;
      const float d2 = (p - centre).squaredNorm();
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = Eigen::Vector2i(u, v);
      }
    }
  return best;
}

// Half-size of the search window containing the projection of the whole r ball: for
// |p - c| <= r, |x_p / z_p - x_c / z_c| <= r sqrt(1 + (x_c / z_c)^2) / (z_c - r); +2 px for the
// start pixel being up to 1.5 px from c's projection.
inline Eigen::Vector2i SearchHalfWindow(const Intrinsics& k, const Eigen::Vector3f& c, const NeighbourhoodOptions& o) {
  const double r = o.radius_m, zc = c.z(), near = zc - r;
  auto half = [&](double f, double t) {
    if (near <= 1e-3) return o.max_half_window_px;
    const double h_px = std::ceil(f * r * std::sqrt(1.0 + t * t) / near) + 2.0;
    return static_cast<int>(std::min<double>(h_px, o.max_half_window_px));
  };
  return Eigen::Vector2i(half(k.fx, c.x() / zc), half(k.fy, c.y() / zc));
}

// Few reachable pixels: enumerate them and draw the rest without replacement, continuing the
// stream after the `trials` draws the sampling loop used (its lookahead drew past them).
template <typename Source>
void TakeTheRest(const Source& cloud, const NeighbourhoodOptions& o, uint64_t stream, long trials,
                 Search<Source>* search, Neighbourhood* h) {
  using S = Search<Source>;
  S& s = *search;
  const size_t want = static_cast<size_t>(o.max_points);
  const uint32_t nw = static_cast<uint32_t>(s.window_pixels());
  const uint32_t ww = static_cast<uint32_t>(s.window_width());
  h->enumerated = true;
  Rng rng(o.seed, stream);
  for (long j = 0; j < trials; ++j) rng.Next();
  std::vector<uint32_t> rest;
  for (uint32_t i = 0; i < nw; ++i) {
    const auto st = s.state(i);
    if (st == S::kChosen || st == S::kCut) continue;
    const int u = s.u0() + static_cast<int>(i % ww);
    const int v = s.v0() + static_cast<int>(i / ww);
    if (s.InBall(cloud.at(u, v)) && s.Reachable(u, v)) rest.push_back(i);
  }
  for (size_t j = 0; j < rest.size() && h->points.size() < want; ++j) {
    std::swap(rest[j], rest[j + rng.Below(rest.size() - j)]);  // Partial Fisher-Yates.
    const uint32_t i = rest[j];
    const int u = s.u0() + static_cast<int>(i % ww), v = s.v0() + static_cast<int>(i / ww);
    s.Choose(i);
    h->points.push_back(cloud.at(u, v));
    h->pixels.emplace_back(u, v);
  }
}

template <typename Source>
Neighbourhood Find(const Source& cloud, const Intrinsics& k, const Eigen::Vector3f& c,
                   uint64_t stream, const NeighbourhoodOptions& o) {
  using S = Search<Source>;
  Neighbourhood h;
  if (!(ValidPoint(c) && c.z() > 0)) return h;
  h.start = StartPixelIn(cloud, k, c, o.radius_m);
  if (h.start.x() < 0) return h;

  S s(cloud, k, c, h.start, SearchHalfWindow(k, c, o), o);

  const size_t want = static_cast<size_t>(o.max_points);
  h.points.reserve(want);
  h.pixels.reserve(want);
  auto take = [&](size_t i, int u, int v) {
    s.Choose(i);
    h.points.push_back(cloud.at(u, v));
    h.pixels.emplace_back(u, v);
  };
  // The window has at most (2 * 255 + 1)^2 pixels: 32-bit index arithmetic.
  const uint32_t nw = static_cast<uint32_t>(s.window_pixels());
  const uint32_t ww = static_cast<uint32_t>(s.window_width());
  const long max_trials = long(o.max_trials_per_point) * o.max_points;
  // Draws are made kAhead trials early and their pixels prefetched: most draws miss the cache
  // (a fresh pixel of a window a few hundred kB wide), and the test of one does not change which
  // pixel the next draw is. The draws and their order are those of one Rng(seed, stream) stream.
  constexpr int kAhead = 8;
  struct Draw {
    uint32_t i;
    int u, v;
  };
  Rng rng(o.seed, stream);
  Draw ring[kAhead];
  auto draw = [&]() {
    Draw d;
    d.i = static_cast<uint32_t>(rng.Below(nw));
    d.u = s.u0() + static_cast<int>(d.i % ww);
    d.v = s.v0() + static_cast<int>(d.i / ww);
    cloud.Prefetch(d.u, d.v);
    return d;
  };
  const long ahead = std::min<long>(kAhead, max_trials);
  for (long t = 0; t < ahead; ++t) ring[t] = draw();
  long t = 0;
  for (; t < max_trials && h.points.size() < want; ++t) {
    const Draw d = ring[t % kAhead];
    if (t + kAhead < max_trials) ring[t % kAhead] = draw();
    const auto st = s.state(d.i);
    if (st == S::kChosen || st == S::kCut) continue;
    if (!s.InBall(cloud.at(d.u, d.v)) || !s.Reachable(d.u, d.v)) continue;
    take(d.i, d.u, d.v);
  }
  if (h.points.size() < want) TakeTheRest(cloud, o, stream, t, &s, &h);
  return h;
}

}  // namespace

// `seed` is not a config key: the pipeline derives each search's stream from its own seed.
const OptionTableOf<NeighbourhoodOptions>& NeighbourhoodOptions::Table() {
  using O = NeighbourhoodOptions;
  static const auto t =
      OptionTableOf<O>("neighbourhood")
          .Real("radius_m", &O::radius_m, Range::LeftOpen(0, 10), "m")
          .Int("max_points", &O::max_points, Range::Closed(1, 1000000))
          .Real("min_edge_m", &O::min_edge_m, Range::AtLeast(0), "m")
          .Real("edge_footprints", &O::edge_footprints, Range::AtLeast(0))
          .Int("max_gap_px", &O::max_gap_px, Range::Closed(0, 16), "px")
          .Int("max_half_window_px", &O::max_half_window_px, Range::Closed(1, kMaxHalf), "px")
          .Int("max_trials_per_point", &O::max_trials_per_point, Range::Closed(1, 1000));
  return t;
}

bool NeighbourhoodOptions::Check(std::string* why) const {
  if (!Table().Check(*this, why)) return false;
  if (min_edge_m > 0 || edge_footprints > 0) return true;
  if (why) *why = "neighbourhood.min_edge_m or edge_footprints must be > 0";
  return false;
}

Eigen::Vector2i StartPixel(const OrganizedCloud& cloud, const Intrinsics& k,
                           const Eigen::Vector3f& centre, double radius_m) {
  return StartPixelIn(CloudSource(cloud), k, centre, radius_m);
}

Neighbourhood FindNeighbourhood(const OrganizedCloud& cloud, const Intrinsics& intrinsics,
                                const Eigen::Vector3f& centre, uint64_t stream,
                                const NeighbourhoodOptions& options) {
  CheckInputs(cloud.width, cloud.height, cloud.points.size(), "cloud", intrinsics, options);
  return Find(CloudSource(cloud), intrinsics, centre, stream, options);
}

Neighbourhood FindNeighbourhood(const DepthImage& depth, const Intrinsics& intrinsics,
                                const Eigen::Vector3f& centre, uint64_t stream,
                                const NeighbourhoodOptions& options, int smoothing_px) {
  CheckInputs(depth.width, depth.height, depth.data.size(), "depth image", intrinsics, options);
  if (smoothing_px < 0 || smoothing_px > kMaxSmoothingPx)
    ThrowError("", 0, "smoothing_px", "expected 0.." + std::to_string(kMaxSmoothingPx));
  Neighbourhood h = Find(DepthSource(depth, intrinsics), intrinsics, centre, stream, options);
  if (smoothing_px > 0) {
    const PointSmoother smooth(depth, intrinsics, smoothing_px, options);
    for (size_t i = 0; i < h.pixels.size(); ++i)
      h.points[i] = smooth.at(h.pixels[i].x(), h.pixels[i].y());
  }
  return h;
}

Eigen::Vector3f SmoothedPoint(const DepthImage& depth, const Intrinsics& intrinsics, int u, int v,
                              int smoothing_px, const NeighbourhoodOptions& options) {
  if (smoothing_px <= 0) {
    const PixelBackProjector bp(intrinsics);
    return bp.Point(u, bp.RowFactor(v), depth(u, v));
  }
  return PointSmoother(depth, intrinsics, smoothing_px, options).at(u, v);
}

std::vector<Neighbourhood> FindNeighbourhoods(const OrganizedCloud& cloud,
                                              const Intrinsics& intrinsics,
                                              const std::vector<Eigen::Vector3f>& centres,
                                              const NeighbourhoodOptions& options, int threads) {
  CheckInputs(cloud.width, cloud.height, cloud.points.size(), "cloud", intrinsics, options);
  std::vector<Neighbourhood> out(centres.size());
  const CloudSource source(cloud);
  ParallelFor(centres.size(), threads,
              [&](size_t i) { out[i] = Find(source, intrinsics, centres[i], i, options); });
  return out;
}

}  // namespace trailpatch
