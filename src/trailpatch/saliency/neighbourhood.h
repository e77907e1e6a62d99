// Step 11 (paper Sec. III, Stage IV): the neighbourhood H(i) of a seed: at most n_f points of the
// full-resolution filtered cloud C, drawn at random within an r ball of the seed, without jumping
// across depth discontinuities (the paper's "organized search" uses PCL's back-projection radius
// search, which does jump; its [10] and the slides recommend a triangle-mesh BFS with the
// triangles along discontinuities suppressed, which we follow in spirit).
//
// Connectivity (a mesh on the pixel grid with long edges removed): two 8-neighbouring valid
// pixels a px apart in the image (a = 1 or sqrt 2) are joined when their 3D distance is at most
//     max_edge = max(min_edge_m, edge_footprints * a * z / f),
// z the larger of the two depths and z / f the pixel footprint (f = min(fx, fy)): with the
// defaults a surface seen up to ~acos(1/5) = 78 deg off its normal stays connected, while a
// 10 cm step is cut at any depth below 0.1 f / (5 sqrt 2) = 7.4 m (Kinect: f = 525 px). A path
// may step over up to max_gap_px invalid pixels, a then being the pixel distance across the gap
// (with the default gap of 1, a 10 cm step behind a one-pixel shadow is still cut below 3.7 m).
//
// A pixel q is reachable when the canonical 8-connected path from the start pixel q0 to q is
// joined all along. The path goes from q to q0 through pred(q) = q0 + round(d (n - 1) / n),
// d = q - q0, n = max(|dx|, |dy|) (rounding half away from zero): a digital straight line that
// moves one ring (Chebyshev distance) toward q0 at each step.
// This is stricter than a BFS (a point reachable only around a hole is left out) and never
// crosses a cut edge; it makes each test O(path) and memoizable, so sampling n_f points costs
// O(n_f r f / z) instead of a BFS over all ~(2 r f / z)^2 pixels of the ball.
//
// Sampling: pixels are drawn uniformly from the search window (a rectangle proven to contain the
// whole r ball's projection) and accepted when valid, within r of the centre, reachable and new.
// That is sequential sampling without replacement from the reachable set: the result is a
// uniformly random subset. After max_trials_per_point * n_f draws (few reachable pixels), the
// window is enumerated and the rest is drawn from the remaining reachable pixels, so a seed with
// fewer than n_f reachable points gets all of them. The random stream is Rng(seed, stream), one
// stream per seed, so results do not depend on the thread count.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "trailpatch/util/option_table.h"
#include <vector>

#include "trailpatch/codec/image.h"
#include "trailpatch/sensor/intrinsics.h"
#include "trailpatch/sensor/organized_cloud.h"

namespace trailpatch {

struct NeighbourhoodOptions {
  double radius_m = 0.10;        // [m] r (paper: 10 cm).
  int max_points = 50;           // n_f (paper: 50).
  uint64_t seed = 1;             // Rng seed (each search adds its own stream).
  double min_edge_m = 0.02;      // [m] Neighbouring pixels closer than this are always joined.
  double edge_footprints = 5.0;  // Or closer than this many pixel footprints z / f.
  int max_gap_px = 1;            // [px] Invalid pixels a path may step over (0..16).
  int max_half_window_px = 160;  // [px] Search window half side cap, 1..255 (near seeds).
  int max_trials_per_point = 8;  // Random draws per wanted point before enumerating the window.
  bool Check(std::string* why = nullptr) const;
  static const OptionTableOf<NeighbourhoodOptions>& Table();  // Names, units, ranges (util/option_table.h).
};

struct Neighbourhood {
  std::vector<Eigen::Vector3f> points;  // [m] At most max_points, all within radius_m of c.
  std::vector<Eigen::Vector2i> pixels;  // [px] Their pixels in C, same order (the draw order).
  Eigen::Vector2i start = Eigen::Vector2i(-1, -1);  // [px] Start pixel s; (-1, -1) when none.
  bool enumerated = false;  // The window was enumerated (few reachable points).
};

// The valid pixel of `cloud` nearest in 3D to `centre` among the 3x3 around centre's projection;
// (-1, -1) when there is none or it is farther than radius_m.
Eigen::Vector2i StartPixel(const OrganizedCloud& cloud, const Intrinsics& intrinsics,
                           const Eigen::Vector3f& centre, double radius_m);

// H for a seed at `centre` (camera frame [m], e.g. Seed::point), searched in C = `cloud`
// (full resolution, with its intrinsics). Empty when no valid pixel of C is near the centre.
// Throws Error for bad options or a cloud whose size differs from the intrinsics'.
Neighbourhood FindNeighbourhood(const OrganizedCloud& cloud, const Intrinsics& intrinsics,
                                const Eigen::Vector3f& centre, uint64_t stream,
                                const NeighbourhoodOptions& options = {});

// The same search with C given as its depth image (C = BackProject(depth, intrinsics)): the same
// result bit for bit, without building C (points are back-projected as the search reads them).
//
// smoothing_px = h > 0 (the accurate profile's light denoising of the unfiltered depth,
// kAccurateSmoothingPx there): the search runs on C as above, then each chosen point is replaced,
// on its own pixel's ray, by the back-projection of the mean depth of the valid pixels of its
// (2 h + 1)^2 window that the connectivity rule above joins to it directly (3D distance <=
// max(min_edge_m, edge_footprints a z / f), a their pixel distance): a box filter that does not
// average across depth discontinuities, computed only for the n_f points the fit reads. It shifts
// depth by ~h (h + 1) / 3 of the depth's second difference per pixel: micrometres on a plane
// (whose depth is 1 / (linear in the pixel)), 0.3 mm for a 5 cm radius of curvature at 1.6 m
// (h = 2), nearly the same offset for all the points of a patch; where the 15 px
// bilateral filter flattens rock tops; it divides the pixel-independent noise by up to 2 h + 1.
// (Searching the smoothed cloud instead measured the same on the curved-spot truth test at four
// times stage IV's cost.)
constexpr int kMaxSmoothingPx = 3;
constexpr int kAccurateSmoothingPx = 2;  // The accurate profile's (pipeline/options.h).

// The accurate profile's neighbourhood (pipeline/options.h): the paper's r, 100 points instead
// of 50. Its jet fit (FitOptions::surface_order 4, a 2.5 cm kernel) weighs mostly the points near
// the vertex, about a sixth of a uniform sample of the 10 cm ball: 50 leave ~8 effective points
// for 15 unknowns. On the default trail (README "Accuracy") the median normal error is 1.06 deg
// with 50, 0.88 with 100 and 0.79 with 200, the last at 1.5 times the frame time (11.5 ms).
NeighbourhoodOptions AccurateNeighbourhoodOptions();
Neighbourhood FindNeighbourhood(const DepthImage& depth, const Intrinsics& intrinsics,
                                const Eigen::Vector3f& centre, uint64_t stream,
                                const NeighbourhoodOptions& options = {}, int smoothing_px = 0);
// One point of C' (above); C's own point for smoothing_px 0. NaN where the depth is invalid.
Eigen::Vector3f SmoothedPoint(const DepthImage& depth, const Intrinsics& intrinsics, int u, int v,
                              int smoothing_px, const NeighbourhoodOptions& options);

// One per centre, centre i on stream i, on `threads` threads (<= 0: all cores). The output does
// not depend on `threads`.
std::vector<Neighbourhood> FindNeighbourhoods(const OrganizedCloud& cloud,
                                              const Intrinsics& intrinsics,
                                              const std::vector<Eigen::Vector3f>& centres,
                                              const NeighbourhoodOptions& options = {},
                                              int threads = 1);

}  // namespace trailpatch
