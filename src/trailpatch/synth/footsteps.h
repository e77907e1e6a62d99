// Simulated human footsteps on the synthetic trail, and how an annotator would mark them.
//
// Walkers (the paper, Sec. IV-A: five volunteers walked the trails several times and all their
// footsteps were mapped onto one RGB-D recording): `subjects` x `passes` independent walkers over
// the same terrain and the same camera walk. Walker (s, p) draws from its own stream
// Rng(seed, WalkerStream(s, p)). Subject s has its own preferred step-length range
// [step_length_min_m + d, step_length_max_m + d], d ~ U[-subject_step_spread_m, +spread], and
// lateral offset lateral_offset_m + U[-subject_lateral_spread_m, +spread]; passes of one subject
// share these and differ in their phase (first planned spot shifted forward by U[0, mean step
// length)) and their per-step draws (step lengths, lateral jitter). Preferences and phases come
// from Rng(seed, SubjectStream(s)), the steps from Rng(seed, WalkerStream(s, p)).
// Walker (1, 1) is the reference walker: d = 0, the nominal offset, phase 0 and the stream of
// the earlier single-walker generator, so --subjects 1 --passes 1 reproduces it exactly.
//
// Walk of one walker: feet alternate left/right (left first); foothold k+1 is
// planned at x = x_k + L, L ~ U[step_length_min, step_length_max] (x_k the actual previous
// foothold), y = +-(lateral_offset + U[-jitter, jitter]) (left +y). Within search_radius_m of
// that nominal spot the foot takes the candidate (grid of search_spacing_m) that is flat enough:
//   slope <= max_slope_deg, max(|kmin|, |kmax|) <= max_abs_curvature_per_m,
//   roughness (max |h - tangent plane| over a foot_radius_m disc) <= max_roughness_m,
// minimising cost = 0.5 dist / R + slope / max_slope + |k|max / max_k + roughness / max_rough;
// when no candidate is flat enough the least costly one is taken and flagged.
//
// On a terrain of kind "trail" the foot judges candidates like a person on a rough trail instead
// (FootstepOptions::trail_walker): people there do not look for flat ground, they step onto
// rock tops, slopes and into the gaps between stones (paper Table I: the human patches' mean
// kmax is positive, so people step into concave gaps; their DoNG averages 12 deg), and they
// judge a spot by what the whole foot would stand on, not by a point. The foot feels the
// least-squares quadric h ~ c + g.d + d^T A d / 2 through 17 samples (the spot, 8 on a circle of
// feel_radius_m, 8 on one of half that, turned by 22.5 deg): its slope (of g), principal
// curvatures kmin <= kmax (of g and A, as Terrain::Truth) and irregularity (the angle between
// the normals of the planes through the outer and through the inner circle: the DoN of the
// foot). A candidate is acceptable when slope <= max_slope_deg, -kmin <= max_convex_per_m and
// irregularity <= max_irregularity_deg, and the foot takes the acceptable one minimising
//   cost = w_d dist / R + c (w_s slope / max_slope + w_i irregularity / max_irregularity
//          + (w_x max(0, -kmin) + w_c max(0, kmax)) / max_convex),
// where each step draws its own care c ~ U[care_min, 1] (a careful step avoids more, a hasty
// one lands nearer the plan) and a negative w_c makes concave spots attractive (a gap between
// stones holds the foot). The truth stored is the terrain's at the chosen spot.
//
// Annotation (the paper's human annotators clicked footholds on frames where they were about
// to be stepped on; humans fixate ~2 steps ahead, ref. [11] of the paper): a foothold is marked
// on the frame whose camera is closest to fixation_distance_m behind it (horizontal distance,
// foothold ahead of the camera, within [min_ahead_m, max_ahead_m]), at the pixel it projects to,
// if it is visible there: projection inside the image by border_px, the first ray hit towards
// it (exact ray cast) within visibility_tolerance_m of it, and the recorded depth at the nearest
// pixel not a dropout, and no other walker's foothold already annotated on that frame within
// duplicate_radius_px (the annotation validation's "duplicate" radius; walkers are annotated in
// (subject, pass, step) order). Otherwise the next-best frame is tried; never visible (or only
// where another foothold is annotated): not annotated.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "trailpatch/sensor/intrinsics.h"
#include "trailpatch/synth/terrain.h"

namespace trailpatch {

enum class FootSide { kLeft, kRight };
const char* FootSideName(FootSide foot);

// The rough-trail walker's judgement (kind "trail"; see the header comment).
struct TrailWalkerOptions {
  double search_radius_m = 0.12;        // [m] R.
  double search_spacing_m = 0.01;       // [m] Candidate grid.
  double feel_radius_m = 0.1;           // [m] Outer sample circle (the patch radius of the paper).
  double max_slope_deg = 25.0;          // [deg] Of the felt quadric.
  double max_convex_per_m = 15.0;       // [1/m] -kmin of the felt quadric.
  double max_irregularity_deg = 25.0;   // [deg]
  double distance_weight = 0.5;         // w_d
  double slope_weight = 1.0;            // w_s
  double irregularity_weight = 0.5;     // w_i
  double convex_weight = 0.0;           // w_x (0: only max_convex_per_m keeps the foot off sharp tops)
  double concave_weight = -1.0;         // w_c (negative: concave gaps attract the foot)
  double care_min = 0.3;                // Lowest per-step care c (c ~ U[care_min, 1]).

  bool Check(std::string* why = nullptr) const;  // Messages name "footsteps.trail_walker.*".
};

struct FootstepOptions {
  int subjects = 1;                      // Simulated people, annotated "synth-1".."synth-S".
  int passes = 1;                        // Walks of each subject along the trail (pass 1..P).
  double subject_step_spread_m = 0.05;   // [m] Subject's shift of the step-length range: U[-, +].
  double subject_lateral_spread_m = 0.03;  // [m] Subject's shift of lateral_offset_m: U[-, +].
  double step_length_min_m = 0.6;        // [m]
  double step_length_max_m = 0.7;        // [m]
  double lateral_offset_m = 0.1;         // [m] Nominal |y| of a foot from the centre line.
  double lateral_jitter_m = 0.02;        // [m] Uniform +- on top.
  double search_radius_m = 0.1;          // [m] R: how far from the nominal spot a foot may go.
  double search_spacing_m = 0.01;        // [m] Candidate grid.
  double max_slope_deg = 12.0;           // [deg]
  double max_abs_curvature_per_m = 4.0;  // [1/m]
  double foot_radius_m = 0.05;           // [m] Disc the roughness is measured over.
  double max_roughness_m = 0.008;        // [m]
  double first_ahead_m = 0.5;            // [m] First planned spot: camera start x + this + L.
  double last_beyond_m = 2.0;            // [m] No spot planned beyond the last camera x + this.
  double fixation_distance_m = 1.3;      // [m] Preferred camera-to-foothold distance (annotation).
  double min_ahead_m = 1.0;              // [m]
  double max_ahead_m = 2.0;              // [m]
  double visibility_tolerance_m = 0.003; // [m] Exact first hit vs. the foothold.
  int border_px = 5;                     // [px]
  double duplicate_radius_px = 3.0;      // [px] Annotations on one frame stay farther apart.
  // How a foot judges spots on a terrain of kind "trail" (the fields search_radius_m ..
  // max_roughness_m above are the flat-seeking walker's, used on every other kind).
  TrailWalkerOptions trail_walker;

  bool Check(std::string* why = nullptr) const;
};

// One simulated walker: who, which pass, and the preferences its steps are drawn with.
struct Walker {
  int subject = 1;                        // 1..subjects.
  int pass = 1;                           // 1..passes.
  double step_length_min_m = 0.6;         // [m] This subject's step-length range.
  double step_length_max_m = 0.7;         // [m]
  double lateral_offset_m = 0.1;          // [m] This subject's nominal |y| of a foot.
  double phase_m = 0;                     // [m] First planned spot shifted forward by this.
  uint64_t stream = 0;                    // Rng(seed, stream) draws its steps.
};

// The subjects x passes walkers, ordered by (subject, pass). Deterministic in (options, seed).
std::vector<Walker> PlanWalkers(const FootstepOptions& options, uint64_t seed);

struct Foothold {
  int subject = 1;                        // Walker::subject.
  int pass = 1;                           // Walker::pass.
  int step = 0;                           // 0-based order along this walker's walk.
  FootSide foot = FootSide::kLeft;
  Eigen::Vector2d nominal = Eigen::Vector2d::Zero();  // [m] Planned spot (world xy).
  double step_length_m = 0;               // [m] nominal.x - previous foothold x.
  SurfaceTruth truth;                     // At the chosen spot.
  double roughness_m = 0;                 // [m]
  bool flat_enough = false;               // Met every threshold.
};

// Max |h - tangent plane at (x, y)| over 16 points on circles of radius r and r/2.
double FootRoughness(const Terrain& terrain, double x, double y, double radius_m);

// What a foot standing on (x, y) feels (the rough-trail walker, header comment).
struct FootFeel {
  double slope_deg = 0;         // [deg] Of the felt quadric's gradient.
  double kmin = 0, kmax = 0;    // [1/m] Its principal curvatures (paper sign: concave positive).
  double irregularity_deg = 0;  // [deg] Angle between the outer and inner circles' plane normals.
  double bumpiness_m = 0;       // [m] RMS residual of the quadric: bumps it does not explain.
};
FootFeel FeelFoot(const Terrain& terrain, double x, double y, double radius_m);

// One walker's footholds whose planned spots lie in (x_start + first_ahead_m + phase,
// x_end + last_beyond_m]. Deterministic: draws from Rng(seed, walker.stream) only. The foot
// judges spots like the rough-trail walker when terrain.definition().kind is "trail", else like
// the flat-seeking one.
std::vector<Foothold> SimulateWalker(const Terrain& terrain, const FootstepOptions& options,
                                     const Walker& walker, double x_start_m, double x_end_m,
                                     uint64_t seed);

// Every walker of PlanWalkers(options, seed), concatenated in (subject, pass, step) order; the
// walkers run on `threads` threads (0 = all cores) with the same result for any count.
std::vector<Foothold> SimulateFootholds(const Terrain& terrain, const FootstepOptions& options,
                                        double x_start_m, double x_end_m, uint64_t seed,
                                        int threads = 1);

struct FootstepView {
  size_t frame = 0;
  double u = 0, v = 0;   // [px] Projection of the foothold (full resolution).
  double depth_m = 0;    // [m] Its optical z.
  double ahead_m = 0;    // [m] Horizontal camera-to-foothold distance.
};

// Frames in which the foothold projects inside the image and lies ahead within
// [min_ahead_m, max_ahead_m], best first (|ahead - fixation| ascending, then frame).
std::vector<FootstepView> CandidateViews(const Eigen::Vector3d& foothold,
                                         const std::vector<Eigen::Isometry3d>& world_from_cam,
                                         const Intrinsics& intrinsics, const FootstepOptions& options);

// The annotation of each foothold: views[k] are foothold k's usable views (visible, valid
// recorded depth), best first. Footholds are taken in order; each gets its first view whose frame
// holds no earlier-chosen annotation within radius_px of its pixel (the annotation validation
// flags pairs within 3 px on one frame as duplicates). Returns the chosen index into views[k],
// -1 when none; *moved counts footholds that took a later view because of such a neighbour,
// *left_out those that had usable views but lost every one of them to neighbours.
std::vector<int> ChooseAnnotationViews(const std::vector<std::vector<FootstepView>>& views, double radius_px,
                                       size_t* moved, size_t* left_out);

// True when the first surface hit from the camera towards `point` is within tol_m of it.
bool PointUnoccluded(const Terrain& terrain, const Eigen::Isometry3d& world_from_cam,
                     const Eigen::Vector3d& point, double tol_m);

}  // namespace trailpatch
