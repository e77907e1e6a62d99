// Analytic rocky-trail terrain: a height field whose height, normal and principal curvatures are
// known exactly at every point. It is the ground truth of `trailpatch synth` and of every test
// that checks patch fitting (Kanoulas & Vona, ICRA 2014, Sec. II-III) against known answers.
//
// World frame: x along the trail (forward), y left, z up; gravity in world = (0, 0, -1).
//
// Height field (all terms C2, so the curvature is defined everywhere):
//   h(x, y) = base + gx x + gy y                                       (plane: "slope" kind)
//           + Z(x) + G(x) phi(y)                                       (trail profile: "trail")
//           + sum_i A_i sin(k_i (cos(a_i) x + sin(a_i) y) + phi_i)      (rolling ground: waves)
//           + sum_ij c_ij B((x - x0)/s - i) B((y - y0)/s - j)           (rolling ground: spline)
//           + sum_j R_j / 2 (1 + tanh((x - X_j) / w_j))                 (steps across the trail)
//           + sum_r H_r (1 - q_r)^3  where q_r < 1                      (rocks)
//   with k_i = 2 pi / wavelength_i and, for a rock centred at c_r with semi-axes a_r >= b_r
//   rotated by theta_r, (u, v) = Rot(-theta_r) (p - c_r), q_r = u^2 / a_r^2 + v^2 / b_r^2.
//   B is the uniform cubic B-spline (C2, support 4 s): a smooth-noise ground from a lattice of
//   random control heights c_ij (indices outside the lattice are clamped to its border, which
//   keeps the surface C2 and makes it level out beyond). Per point it is a 4 x 4 polynomial
//   sum, several times cheaper than a sinusoid, which is why the generator prefers it.
//   The rock bump H (1 - q)^3 is a compact, C2 dome (value, slope and curvature all vanish on
//   its rim q = 1); a negative H gives a pit (used by the sign-convention tests).
//   The trail profile gives the trail a grade and a cross-slope that change along it: Z (height)
//   and G (cross-slope, dh/dy on the centre line) are uniform cubic B-splines in x over controls
//   Z_i, G_i spaced s apart (clamped beyond the ends, like the lattice), and phi, with
//   phi' = (1 - (y/Y)^2)^2 for |y| <= Y and 0 beyond, phi(0) = 0, makes the cross-slope fade out
//   by |y| = Y (C2: phi'' = -4 y / Y^2 (1 - (y/Y)^2) vanishes there too), which keeps |grad h|
//   bounded everywhere: phi = y - 2 y^3 / (3 Y^2) + y^5 / (5 Y^4) inside, +-8 Y / 15 beyond,
//   |phi| <= min(|y|, 8 Y / 15), 0 <= phi' <= 1, |phi''| <= 1.5396 / Y (at |y| = Y / sqrt 3).
//
// Derivatives of one rock (d = p - c, R = Rot(theta)^T, D = diag(1/a^2, 1/b^2)):
//   grad q = 2 R^T D R d,  Hess q = 2 R^T D R
//   grad b = -3 H (1 - q)^2 grad q
//   Hess b = 6 H (1 - q) grad q grad q^T - 3 H (1 - q)^2 Hess q
//   Bounds used by the renderer: |grad b| <= 1.7174 |H| / b (max of 6 r (1 - r^2)^2 at
//   r^2 = 1/5) and ||Hess b||_2 <= 8 |H| / b^2 (max of 6 (1 - q)(1 + 3 q) at q = 1/3).
// Spline: sum |B''| <= 4 and sum |B'| <= 1.5 give |grad| <= 2.13 C / s and
//   ||Hess||_2 <= 6.25 C / s^2 (Gershgorin), C = max |c_ij|.
// A step: s = R/2 (1 + tanh(z)), z = (x - X)/w: s' = R/(2w) sech^2 z, s'' = -R/w^2 sech^2 z tanh z,
//   |s''| <= 0.3849 |R| / w^2 (= 2/(3 sqrt 3)).
// Trail profile p = Z(x) + G(x) phi(y): p_x = Z' + G' phi, p_y = G phi', p_xx = Z'' + G'' phi,
//   p_xy = G' phi', p_yy = G phi'' (phi above).
//   The derivative of a uniform cubic B-spline is a quadratic one over the control differences,
//   its second a linear one over the second differences (non-negative bases summing to 1), so
//   |Z'| <= D1(Z) = max |Z_i+1 - Z_i| / s and |Z''| <= D2(Z) = max |Z_i+1 - 2 Z_i + Z_i-1| / s^2
//   (same for G; Gm = max |G_i|). With Phi = min(8 Y / 15, max |y|) over a box:
//   |grad p| <= hypot(D1(Z) + D1(G) Phi, Gm) and, by Gershgorin,
//   ||Hess p||_2 <= max(D2(Z) + D2(G) Phi + D1(G), D1(G) + 1.5396 Gm / Y).
//
// Truth at (x, y), for the graph surface with upward normal (paper convention: concave (bowl)
// curvature positive, convex (rock top) negative):
//   n = (-h_x, -h_y, 1) / W,  W = sqrt(1 + |grad h|^2)
//   shape operator S = (1/W) (I + grad h grad h^T)^-1 Hess h
//                    = (1/W) (I - grad h grad h^T / W^2) Hess h      (Sherman-Morrison)
//   kmin <= kmax are the eigenvalues of S (real: S is self-adjoint in the first fundamental
//   form); a bowl z = k r^2 / 2 gives kmin = kmax = +k.
//
// Evaluation cost: a uniform hash of rocks (cells of `kRockCellM`) means a point touches only the
// rocks whose bounding box overlaps its cell; steps are found by binary search. The sum over
// rocks runs in rock-index order, so the result does not depend on the hash layout.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace trailpatch {

struct GroundWave {
  double amplitude_m = 0.0;   // [m] A.
  double wavelength_m = 1.0;  // [m] 2 pi / k.
  double direction_rad = 0.0; // [rad] Direction of the wave vector from world x towards y.
  double phase_rad = 0.0;     // [rad]
};

// Rolling ground as a uniform cubic B-spline surface over a lattice of control heights.
struct GroundSpline {
  double x0_m = 0.0, y0_m = 0.0;  // [m] World position of control point (0, 0).
  double spacing_m = 1.0;         // [m] Lattice spacing s.
  int nx = 0, ny = 0;             // Control points along x and y (0: no spline).
  std::vector<double> heights_m;  // [m] nx * ny control heights, row-major (y rows).
};

// Trail profile (kind "trail"): Z(x) + G(x) phi(y), see the header comment.
struct TrailProfile {
  double x0_m = 0.0;            // [m] World x of control 0.
  double spacing_m = 2.0;       // [m] Control spacing s.
  double cross_reach_m = 4.0;   // [m] Y: the cross-slope term fades out by |y| = Y.
  std::vector<double> heights_m;     // [m] Controls Z_i of the height along the trail (empty: none).
  std::vector<double> cross_slopes;  // [m/m] Controls G_i of the cross-slope, as many as heights_m.

  bool empty() const { return heights_m.empty(); }
};

struct StepEdge {
  double x_m = 0.0;      // [m] Where the edge is (tanh centre), along the trail.
  double rise_m = 0.0;   // [m] Height gained crossing the edge forward (negative: a step down).
  double width_m = 0.02; // [m] tanh width w: 76% of the rise happens within +-w of x_m.
};

struct Rock {
  double x_m = 0.0, y_m = 0.0;     // [m] Centre.
  double radius_major_m = 0.1;     // [m] Semi-axis a of the footprint (bump vanishes beyond).
  double radius_minor_m = 0.1;     // [m] Semi-axis b <= a.
  double orientation_rad = 0.0;    // [rad] Angle of the major axis from world x.
  double height_m = 0.05;          // [m] Peak height H above the ground (negative: a pit).
};

// The complete analytic definition (what truth/terrain.json stores).
struct TerrainDefinition {
  std::string kind = "flat";  // "trail", "rocks", "steps", "slope" or "flat" (how it was generated).
  uint64_t seed = 0;          // Seed it was generated from (informative).
  double base_height_m = 0.0; // [m]
  double grade_x = 0.0;       // [m/m] dh/dx of the plane term.
  double grade_y = 0.0;       // [m/m] dh/dy of the plane term.
  std::vector<GroundWave> waves;
  GroundSpline spline;
  TrailProfile profile;         // Written (terrain.json version 2) only when not empty.
  std::vector<StepEdge> steps;  // Sorted by x_m, edges at least 10 widths apart.
  std::vector<Rock> rocks;

  bool Check(std::string* why = nullptr) const;
};

// What the height field is at one point.
struct TerrainPoint {
  double height_m = 0.0;
  Eigen::Vector2d gradient = Eigen::Vector2d::Zero();  // (dh/dx, dh/dy) [m/m]
  Eigen::Matrix2d hessian = Eigen::Matrix2d::Zero();   // [1/m], only when asked for.
  double rock_height_m = 0.0;                          // [m] Sum of the rock terms (albedo).
};

// Differential-geometric truth at a point of the surface.
struct SurfaceTruth {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // (x, y, h(x, y)) [m], world.
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); // Unit, pointing up out of the terrain.
  double kmin = 0.0;                                 // [1/m] kmin <= kmax, concave positive.
  double kmax = 0.0;                                 // [1/m]
  Eigen::Vector3d dir_kmin = Eigen::Vector3d::UnitX();  // Unit tangent principal directions.
  Eigen::Vector3d dir_kmax = Eigen::Vector3d::UnitY();
  double slope_deg = 0.0;                            // Angle between the normal and world up.
};

// Principal curvatures (paper sign convention) of a graph surface from its gradient and Hessian.
void PrincipalCurvatures(const Eigen::Vector2d& gradient, const Eigen::Matrix2d& hessian,
                         double* kmin, double* kmax, Eigen::Vector3d* dir_kmin = nullptr,
                         Eigen::Vector3d* dir_kmax = nullptr);

class Terrain {
 public:
  static constexpr double kRockCellM = 0.075;  // [m] Rock hash cell size.

  Terrain() : Terrain(TerrainDefinition{}) {}
  // Throws Error when the definition does not pass Check().
  explicit Terrain(TerrainDefinition definition);

  // Reads / writes truth/terrain.json (format "trailpatch-synth-terrain"). The doubles round-trip
  // exactly, so a terrain read back evaluates bit-identically. Version 2 added "profile"; a
  // terrain without one is written as version 1 (the same bytes as before version 2 existed),
  // and both versions are read.
  static Terrain ReadJsonFile(const std::string& path);
  void WriteJsonFile(const std::string& path) const;

  const TerrainDefinition& definition() const { return def_; }

  double Height(double x, double y) const;
  // Height without the rocks (plane + profile + waves + spline + steps): what a walker's body
  // follows.
  double BaseHeight(double x, double y) const;
  // The hot path: height and gradient (and the Hessian when `hessian`).
  void Evaluate(double x, double y, TerrainPoint* out, bool hessian = false) const;
  TerrainPoint Evaluate(double x, double y, bool hessian) const {
    TerrainPoint p;
    Evaluate(x, y, &p, hessian);
    return p;
  }
  SurfaceTruth Truth(double x, double y) const;

  // Global bound on |grad h| (a Lipschitz constant of h).
  double SlopeBound() const { return slope_bound_; }
  // Bounds on |grad h| and on the spectral norm of Hess h over the box [x0, x1] x [y0, y1]
  // (distance-aware: rocks and steps far from the box add little or nothing).
  double SlopeBound(double x0, double x1, double y0, double y1) const;
  double HessianBound(double x0, double x1, double y0, double y1) const;

  // First intersection t in [t_min, t_max] of the ray origin + t dir (dir unit) with the surface,
  // by conservative sphere tracing on local slope bounds (SlopeBound over 2 cm windows of the
  // ray), then bracketed Newton to `tol_m` in height. Steps are at least 1e-5 m, so only a
  // feature shorter than 10 um along the ray could be missed. Exact but slow (tens to hundreds
  // of evaluations): for single rays, reference renders and the renderer's hard pixels.
  // Returns false when there is no hit (or the origin is below the surface).
  bool IntersectRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir, double t_min,
                    double t_max, double* t_hit, double tol_m = 1e-9) const;

 private:
  struct RockEval {
    double x, y, c, s, inv_a2, inv_b2, h;
  };
  void Rocks(double x, double y, TerrainPoint* out, bool hessian) const;
  void Spline(double x, double y, TerrainPoint* out, bool hessian) const;
  void Profile(double x, double y, TerrainPoint* out, bool hessian) const;
  void BoxBounds(double x0, double x1, double y0, double y1, double* slope, double* hess) const;
  // Construction steps (terrain.cc), run in this order by the constructor.
  void InitWaves();
  void InitSpline();
  void InitProfile();
  void InitSteps();
  void InitRocks();
  void BuildRockHash();
  // The rocks' share of the global slope bound over their bounding box [span_x_m x span_y_m].
  double RockSlopeShare(double span_x_m, double span_y_m) const;
  // Cells [ix0, ix1] x [iy0, iy1] of a grid of `cell_m` from (cell_x0_, cell_y0_), ncx x ncy,
  // that rock i's bounding box meets.
  void RockCells(size_t i, double cell_m, int ncx, int ncy, int* ix0, int* ix1, int* iy0, int* iy1) const;

  TerrainDefinition def_;
  std::vector<RockEval> rocks_;
  std::vector<double> wave_k_, wave_cx_, wave_cy_;
  std::vector<double> spline_cells_;  // Per cell, 16 power-form coefficients (see Spline()).
  double spline_inv_spacing_ = 1;      // 1 / spacing, once (the same quotient every evaluation).
  std::vector<double> profile_cells_;  // Per profile cell, 4 + 4 power-form coefficients (Z, G).
  double profile_inv_spacing_ = 1, profile_inv_reach_ = 1;
  // Profile bounds (header comment): D1(Z), D2(Z), D1(G), D2(G), max |G|.
  double profile_dz1_ = 0, profile_dz2_ = 0, profile_dg1_ = 0, profile_dg2_ = 0, profile_gmax_ = 0;
  std::vector<double> step_rise_before_;  // Sum of rises of steps [0, j).
  double step_max_width_ = 0;
  // Rock hash: cells [cx0, cx0 + ncx) x [cy0, cy0 + ncy) of kRockCellM, CSR lists.
  double cell_x0_ = 0, cell_y0_ = 0;
  int ncx_ = 0, ncy_ = 0;
  std::vector<uint32_t> cell_start_, cell_rocks_;
  std::vector<double> rock_ex_, rock_ey_, rock_hess_;  // Bounding half-extents, Hessian bound.
  double slope_bound_ = 0;
  double slope_base_ = 0;  // Plane + waves + spline.
  double wave_hess_bound_ = 0;
};

// How the "trail" kind is drawn (README "Terrain model"): a rough trail like the paper's (Sec.
// IV-A: rocky trail sections in the Middlesex Fells), on top of the rolling ground of every kind.
struct TrailTerrainOptions {
  // Profile: grade and cross-slope at control points every profile_spacing_m along x, each a
  // random walk (change U[-c, c] per control, reflected at +-max) from U[-max, max].
  double profile_spacing_m = 2.0;           // [m]
  double grade_max_deg = 9.0;               // [deg] |grade| along the trail.
  double grade_change_deg = 4.0;            // [deg] Per control.
  double cross_slope_max_deg = 5.0;         // [deg] |cross-slope|.
  double cross_slope_change_deg = 2.5;      // [deg] Per control.
  double cross_reach_m = 4.0;               // [m] TrailProfile::cross_reach_m.
  // Stones: packed domes (the ground between them is concave), like TerrainOptions' rocks.
  double stone_density_per_m2 = 12.0;       // [1/m^2]
  double stone_radius_min_m = 0.12;         // [m] Major semi-axis, log-uniform in [min, max].
  double stone_radius_max_m = 0.35;         // [m]
  double stone_aspect_min = 0.55;           // Minor / major, uniform in [min, 1].
  double stone_height_ratio_min = 0.1;      // Height / major radius, uniform in [min, max] ...
  double stone_height_ratio_max = 0.4;
  double stone_height_min_m = 0.02;         // [m] ... then clamped to [min, max].
  double stone_height_max_m = 0.16;         // [m]
  // Ridges: elongated domes (cylinder-like across, kmin = -6 H / b^2 on the crest, kmax small).
  double ridge_density_per_m2 = 1.0;        // [1/m^2]
  double ridge_radius_min_m = 0.25;         // [m] Major semi-axis a, log-uniform in [min, max].
  double ridge_radius_max_m = 0.6;          // [m]
  double ridge_aspect_min = 0.15;           // b / a, uniform in [min, max].
  double ridge_aspect_max = 0.3;
  double ridge_height_ratio_min = 0.3;      // H / b, uniform in [min, max], then H clamped to the
  double ridge_height_ratio_max = 0.7;      // stone heights' [min, max].
  // Hollows: shallow pits between the stones (domes with a negative height: bowls, concave both
  // ways, kmin = 6 |H| / a^2 at the bottom), where soil has been washed out or trodden down.
  double hollow_density_per_m2 = 5.0;       // [1/m^2]
  double hollow_radius_min_m = 0.12;        // [m] Major semi-axis, log-uniform in [min, max].
  double hollow_radius_max_m = 0.3;         // [m]
  double hollow_aspect_min = 0.3;           // Minor / major, uniform in [min, max] (troughs
  double hollow_aspect_max = 1.0;           // when elongated: concave across, straight along).
  double hollow_depth_ratio_min = 0.3;      // Depth / minor radius, uniform in [min, max].
  double hollow_depth_ratio_max = 0.7;
  // Ledges: sharp-ish step edges across the trail (StepEdge with a small tanh width).
  double ledge_spacing_min_m = 0.6;         // [m] From first_ledge_x_m on.
  double ledge_spacing_max_m = 1.5;         // [m]
  double ledge_rise_min_m = 0.04;           // [m]
  double ledge_rise_max_m = 0.12;           // [m]
  double ledge_down_fraction = 0.4;         // Fraction of ledges that go down.
  double ledge_width_min_m = 0.01;          // [m] tanh width.
  double ledge_width_max_m = 0.02;          // [m]
  double first_ledge_x_m = 1.0;             // [m]

  bool Check(std::string* why = nullptr) const;  // Messages name the field "terrain.trail.*".
};

// How `trailpatch synth` draws a terrain.
struct TerrainOptions {
  std::string kind = "trail";  // trail | rocks | steps | slope | flat
  // Area that gets rocks [m] (world); the ground itself is defined everywhere.
  double x_min_m = -2.0, x_max_m = 20.0;
  double y_half_width_m = 3.5;
  // Rocks (kind "rocks"; "steps" and "slope" use sparse_rock_density_per_m2).
  double rock_density_per_m2 = 2.5;         // [1/m^2]
  double sparse_rock_density_per_m2 = 0.5;  // [1/m^2]
  double rock_radius_min_m = 0.08;          // [m] Major semi-axis, log-uniform in [min, max].
  double rock_radius_max_m = 0.40;          // [m]
  double rock_aspect_min = 0.6;             // Minor / major semi-axis, uniform in [min, 1].
  double rock_height_ratio_min = 0.2;       // Height / major radius, uniform in [min, max] ...
  double rock_height_ratio_max = 0.65;
  double rock_height_min_m = 0.03;          // [m] ... then clamped to [min, max].
  double rock_height_max_m = 0.25;          // [m]
  // Rolling ground (all kinds except "flat"): a B-spline lattice covering the rock area ...
  double spline_spacing_m = 1.0;            // [m] Lattice spacing (bump wavelengths ~2 s).
  double spline_amplitude_m = 0.05;         // [m] Control heights uniform in [-A, A].
  // ... plus sinusoids (each costs about as much per evaluation as the whole spline).
  int wave_count = 0;
  double wave_amplitude_min_m = 0.01;       // [m]
  double wave_amplitude_max_m = 0.03;       // [m]
  double wave_length_min_m = 3.0;           // [m]
  double wave_length_max_m = 8.0;           // [m]
  // "slope": an inclined plane climbing along the trail (and a little across it).
  double slope_deg = 10.0;                  // [deg] Along x.
  double cross_slope_deg = 3.0;             // [deg] Along y.
  // "steps": smoothed steps across the trail.
  double step_rise_min_m = 0.08;            // [m]
  double step_rise_max_m = 0.18;            // [m]
  double step_down_fraction = 0.25;         // Fraction of steps that go down.
  double step_spacing_min_m = 0.8;          // [m]
  double step_spacing_max_m = 1.6;          // [m]
  double step_width_min_m = 0.015;          // [m] tanh width.
  double step_width_max_m = 0.03;           // [m]
  double first_step_x_m = 1.5;              // [m]
  // "trail" (only that kind reads these).
  TrailTerrainOptions trail;

  bool Check(std::string* why = nullptr) const;
};

// Deterministic in (options, seed): draws from Rng(seed, kTerrainStream).
TerrainDefinition GenerateTerrain(const TerrainOptions& options, uint64_t seed);

}  // namespace trailpatch
