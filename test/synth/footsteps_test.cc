// Simulated footsteps: alternating feet, 0.6-0.7 m steps, flat-enough footholds near the nominal
// spot, and annotations whose pixels back-project onto the true foothold.
#include <gtest/gtest.h>

#include <cmath>

#include "synth_test_util.h"
#include "test_util.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/synth/footsteps.h"
#include "trailpatch/synth/trail_generator.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"
#include "trailpatch/util/random.h"

namespace trailpatch {
namespace {

Terrain RockyTrail(uint64_t seed) {
  TerrainOptions o;
  o.kind = "rocks";  // The flat-seeking walker's tests (the default kind is "trail").
  o.x_min_m = -2;
  o.x_max_m = 30;
  return Terrain(GenerateTerrain(o, seed));
}

TEST(FootstepsTest, AlternatingFeetStepLengthsAndSearchRadius) {
  const Terrain t = RockyTrail(test::BaseSeed());
  const FootstepOptions o;
  const std::vector<Foothold> f = SimulateFootholds(t, o, 0.0, 25.0, test::BaseSeed());
  ASSERT_GT(f.size(), 35u);
  double prev_x = 0.0 + o.first_ahead_m;
  for (size_t i = 0; i < f.size(); ++i) {
    SCOPED_TRACE("step " + std::to_string(i));
    EXPECT_EQ(f[i].step, static_cast<int>(i));
    EXPECT_EQ(f[i].foot, i % 2 == 0 ? FootSide::kLeft : FootSide::kRight);
    EXPECT_GE(f[i].step_length_m, 0.6);
    EXPECT_LE(f[i].step_length_m, 0.7);
    EXPECT_NEAR(f[i].nominal.x(), prev_x + f[i].step_length_m, 1e-12);
    EXPECT_NEAR(std::abs(f[i].nominal.y()), 0.1, 0.02 + 1e-12);
    EXPECT_EQ(f[i].nominal.y() > 0, f[i].foot == FootSide::kLeft);
    const Eigen::Vector2d chosen = f[i].truth.point.head<2>();
    EXPECT_LE((chosen - f[i].nominal).norm(), o.search_radius_m + 1e-9);
    // The truth stored is the terrain's at the chosen spot.
    const SurfaceTruth s = t.Truth(chosen.x(), chosen.y());
    EXPECT_EQ(s.point, f[i].truth.point);
    EXPECT_EQ(s.kmin, f[i].truth.kmin);
    if (f[i].flat_enough) {
      EXPECT_LE(f[i].truth.slope_deg, o.max_slope_deg);
      EXPECT_LE(std::max(std::abs(s.kmin), std::abs(s.kmax)), o.max_abs_curvature_per_m);
      EXPECT_LE(f[i].roughness_m, o.max_roughness_m);
    }
    prev_x = chosen.x();
  }
  EXPECT_LT(f.back().nominal.x(), 25.0 + o.last_beyond_m + 1e-9);
}

// Footholds are flatter than the ground the foot could have landed on.
TEST(FootstepsTest, FootholdsAreFlatterThanTheSurroundings) {
  const Terrain t = RockyTrail(test::BaseSeed() + 1);
  const FootstepOptions o;
  const std::vector<Foothold> f = SimulateFootholds(t, o, 0.0, 25.0, test::BaseSeed() + 1);
  Rng rng(test::BaseSeed(), 21);
  double slope_f = 0, slope_s = 0, k_f = 0, k_s = 0, r_f = 0, r_s = 0;
  size_t flat = 0, ns = 0;
  for (const Foothold& h : f) {
    flat += h.flat_enough;
    slope_f += h.truth.slope_deg;
    k_f += std::max(std::abs(h.truth.kmin), std::abs(h.truth.kmax));
    r_f += h.roughness_m;
    for (int k = 0; k < 50; ++k) {  // Uniform in the search disc.
      const double r = o.search_radius_m * std::sqrt(rng.Uniform()), a = rng.Uniform(0, 6.283185307179586);
      const double x = h.nominal.x() + r * std::cos(a), y = h.nominal.y() + r * std::sin(a);
      const SurfaceTruth s = t.Truth(x, y);
      slope_s += s.slope_deg;
      k_s += std::max(std::abs(s.kmin), std::abs(s.kmax));
      r_s += FootRoughness(t, x, y, o.foot_radius_m);
      ++ns;
    }
  }
  const double n = static_cast<double>(f.size());
  EXPECT_LT(slope_f / n, 0.7 * slope_s / ns);
  EXPECT_LT(k_f / n, 0.7 * k_s / ns);
  EXPECT_LT(r_f / n, 0.7 * r_s / ns);
  EXPECT_GT(flat, static_cast<size_t>(0.8 * n));
}

TEST(FootstepsTest, CandidateViewsAndOcclusion) {
  TerrainDefinition d;
  d.kind = "rocks";
  d.rocks.push_back({2.0, 0.0, 0.3, 0.3, 0.0, 0.35});
  const Terrain t(d);
  CameraPathOptions po;
  const CameraPath path(t, po, 1);
  std::vector<Eigen::Isometry3d> poses;
  for (int i = 0; i < 60; ++i) poses.push_back(path.WorldFromCam(i / 30.0));
  const Intrinsics k;
  const FootstepOptions o;
  const Eigen::Vector3d open(2.2, 0.9, 0.0);  // Beside the boulder.
  const std::vector<FootstepView> views = CandidateViews(open, poses, k, o);
  ASSERT_FALSE(views.empty());
  for (size_t i = 0; i < views.size(); ++i) {
    EXPECT_GE(views[i].ahead_m, o.min_ahead_m);
    EXPECT_LE(views[i].ahead_m, o.max_ahead_m);
    EXPECT_GE(views[i].u, o.border_px);
    EXPECT_LE(views[i].u, k.width - 1 - o.border_px);
    if (i > 0) {
      EXPECT_LE(std::abs(views[i - 1].ahead_m - o.fixation_distance_m),
                std::abs(views[i].ahead_m - o.fixation_distance_m));
    }
    const Eigen::Vector3d q = poses[views[i].frame].inverse() * open;
    EXPECT_NEAR(views[i].depth_m, q.z(), 1e-12);
  }
  EXPECT_TRUE(PointUnoccluded(t, poses[0], open, 0.003));
  // Right behind the boulder, seen from the start: hidden.
  EXPECT_FALSE(PointUnoccluded(t, poses[0], Eigen::Vector3d(2.45, 0.0, 0.0), 0.003));
}

// A whole recording: every annotation is a visible foothold, and its pixel, back-projected with
// the frame's recorded depth and the truth pose, lands on it (noise-free: within 1 cm; with the
// Kinect noise: within the noise model's 4 sigma + half a disparity step + 1 cm).
void CheckAnnotations(bool noise, const std::string& name, const std::string& kind = "rocks") {
  SynthOptions o;
  o.terrain.kind = kind;
  o.seed = test::BaseSeed();
  o.frames = 90;
  o.render.rgb = false;
  o.noise.enabled = noise;
  const std::string dir = test::ScratchDir(name);
  const SynthSummary sum = GenerateSyntheticTrail(dir, o);
  const SynthTruth truth = ReadSynthTruth(dir);
  const auto rec = OpenRecording(dir);
  const Json ann = ReadJsonFile(dir + "/annotations/footsteps.json");
  ASSERT_EQ(ann["footsteps"].size(), sum.annotated);
  EXPECT_EQ(sum.annotated + sum.not_visible, sum.footholds);
  EXPECT_EQ(truth.footsteps.size(), sum.footholds);
  EXPECT_GE(sum.annotated, 4u);
  const Intrinsics& k = rec->intrinsics();
  size_t checked = 0;
  for (const Json& a : ann["footsteps"]) {
    const int id = a["id"].get<int>();
    const TruthFootstep* ts = nullptr;
    for (const TruthFootstep& s : truth.footsteps)
      if (s.id == id) ts = &s;
    ASSERT_NE(ts, nullptr) << "id " << id;
    const size_t frame = a["frame"].get<size_t>();
    EXPECT_EQ(static_cast<long>(frame), ts->frame);
    EXPECT_EQ(a["foot"].get<std::string>(), FootSideName(ts->foothold.foot));
    EXPECT_DOUBLE_EQ(a["timestamp"].get<double>(), rec->entry(frame).timestamp_s);
    const double u = a["pixel"][0].get<double>(), v = a["pixel"][1].get<double>();
    const Frame f = rec->Read(frame);
    const float z = f.depth_m(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
    ASSERT_TRUE(std::isfinite(z)) << "annotation " << id << " on a dropout";
    const Eigen::Vector3d p = truth.world_from_cam[frame] * k.Backproject(u, v, z).cast<double>();
    const double err = (p - ts->foothold.truth.point).norm();
    const double tol = noise ? 4 * o.noise.AxialSigma(z) + 0.5 * 2.874e-3 * z * z + 0.01 : 0.01;
    EXPECT_LT(err, tol) << "annotation " << id << " frame " << frame << " depth " << z;
    // Roughly at the fixation distance ahead.
    const Eigen::Vector3d c = truth.world_from_cam[frame].translation();
    const double ahead = std::hypot(ts->foothold.truth.point.x() - c.x(), ts->foothold.truth.point.y() - c.y());
    EXPECT_GE(ahead, 1.0);
    EXPECT_LE(ahead, 2.0);
    ++checked;
  }
  EXPECT_EQ(checked, sum.annotated);
  // Not annotated: frame -1 in the truth, and truly never visible in a 1-2 m window frame.
  for (const TruthFootstep& s : truth.footsteps) {
    if (s.id == 0) {
      EXPECT_EQ(s.frame, -1);
    }
  }
}

TEST(FootstepsTest, AnnotationsBackProjectOntoTheFootholdNoiseFree) { CheckAnnotations(false, "synth_ann_exact"); }
TEST(FootstepsTest, AnnotationsBackProjectOntoTheFootholdWithNoise) { CheckAnnotations(true, "synth_ann_noisy"); }
TEST(FootstepsTest, TrailAnnotationsBackProjectOntoTheFoothold) { CheckAnnotations(true, "synth_ann_trail", "trail"); }

// Several walkers: every (subject, pass) appears once, in order, with its own alternating feet
// from step 0; the concatenation is exactly the walkers simulated one by one; walker (1, 1) is
// the single walker of the default options; thread count does not matter.
TEST(FootstepsTest, SubjectsTimesPassesWalkersEachAlternateFeet) {
  const uint64_t seed = test::BaseSeed() + 2;
  SCOPED_TRACE("seed " + std::to_string(seed));
  const Terrain t = RockyTrail(seed);
  FootstepOptions o;
  o.subjects = 3;
  o.passes = 2;
  const std::vector<Walker> walkers = PlanWalkers(o, seed);
  ASSERT_EQ(walkers.size(), 6u);
  const std::vector<Foothold> all = SimulateFootholds(t, o, 0.0, 12.0, seed, 1);
  EXPECT_EQ(SimulateFootholds(t, o, 0.0, 12.0, seed, 2).size(), all.size());
  size_t at = 0;
  for (const Walker& w : walkers) {
    SCOPED_TRACE("walker " + std::to_string(w.subject) + "/" + std::to_string(w.pass));
    EXPECT_EQ(w.subject, static_cast<int>(&w - walkers.data()) / 2 + 1);
    EXPECT_EQ(w.pass, static_cast<int>(&w - walkers.data()) % 2 + 1);
    const std::vector<Foothold> one = SimulateWalker(t, o, w, 0.0, 12.0, seed);
    ASSERT_GT(one.size(), 12u);
    for (size_t i = 0; i < one.size(); ++i, ++at) {
      ASSERT_LT(at, all.size());
      const Foothold& f = all[at];
      EXPECT_EQ(f.subject, w.subject);
      EXPECT_EQ(f.pass, w.pass);
      EXPECT_EQ(f.step, static_cast<int>(i));
      EXPECT_EQ(f.foot, i % 2 == 0 ? FootSide::kLeft : FootSide::kRight);
      EXPECT_EQ(f.nominal.y() > 0, f.foot == FootSide::kLeft);
      EXPECT_GE(f.step_length_m, w.step_length_min_m);
      EXPECT_LE(f.step_length_m, w.step_length_max_m);
      EXPECT_EQ(f.truth.point, one[i].truth.point);
    }
    // Per-subject preferences within the spreads; passes of a subject share them.
    EXPECT_NEAR(w.step_length_max_m - w.step_length_min_m, o.step_length_max_m - o.step_length_min_m, 1e-12);
    EXPECT_LE(std::abs(w.step_length_min_m - o.step_length_min_m), o.subject_step_spread_m);
    EXPECT_LE(std::abs(w.lateral_offset_m - o.lateral_offset_m), o.subject_lateral_spread_m);
    EXPECT_GE(w.phase_m, 0.0);
    EXPECT_LT(w.phase_m, 0.5 * (w.step_length_min_m + w.step_length_max_m));
    const Walker& first_pass = walkers[static_cast<size_t>(2 * (w.subject - 1))];
    EXPECT_EQ(w.step_length_min_m, first_pass.step_length_min_m);
    EXPECT_EQ(w.lateral_offset_m, first_pass.lateral_offset_m);
  }
  EXPECT_EQ(at, all.size());
  // Subjects differ (their own preferences), and walker (1, 1) is the single default walker.
  EXPECT_NE(walkers[2].step_length_min_m, walkers[4].step_length_min_m);
  EXPECT_EQ(walkers[0].phase_m, 0.0);
  const std::vector<Foothold> single = SimulateFootholds(t, FootstepOptions(), 0.0, 12.0, seed);
  ASSERT_GT(single.size(), 0u);
  for (size_t i = 0; i < single.size(); ++i) {
    ASSERT_EQ(all[i].subject, 1);
    ASSERT_EQ(all[i].pass, 1);
    EXPECT_EQ(all[i].truth.point, single[i].truth.point);
    EXPECT_EQ(all[i].step_length_m, single[i].step_length_m);
  }
  // Passes of one walker are not copies of each other.
  EXPECT_NE(SimulateWalker(t, o, walkers[0], 0.0, 12.0, seed)[3].truth.point,
            SimulateWalker(t, o, walkers[1], 0.0, 12.0, seed)[3].truth.point);
}

// What the foot feels is a least-squares quadric through 17 samples: exact on a quadratic
// surface (the trail profile with Z = k/2 (x - x0)^2, see terrain_test) and on a plane, where the
// two circles' planes agree (irregularity 0).
TEST(FootstepsTest, FeelFootKnownAnswers) {
  TerrainDefinition d;
  d.kind = "trail";
  const double k = 1.0, s = 0.5, x0 = 0.0;
  d.profile.x0_m = x0;
  d.profile.spacing_m = s;
  for (int i = 0; i < 12; ++i) {
    d.profile.heights_m.push_back(0.5 * k * s * s * (i * i - 1.0 / 3));
    d.profile.cross_slopes.push_back(0.0);
  }
  const Terrain bowl(d);
  // Cells [1, 10) are exactly quadratic: x in [0.5, 5), and the samples 10 cm around x too.
  for (const double x : {0.65, 0.8, 1.0}) {
    const FootFeel f = FeelFoot(bowl, x, 0.4, 0.1);
    const SurfaceTruth t = bowl.Truth(x, 0.4);
    EXPECT_NEAR(f.slope_deg, t.slope_deg, 1e-9) << x;
    EXPECT_NEAR(f.kmin, t.kmin, 1e-9) << x;
    EXPECT_NEAR(f.kmax, t.kmax, 1e-9) << x;
    EXPECT_NEAR(f.irregularity_deg, 0.0, 1e-5) << x;  // acos near 1: ~1e-6 deg of rounding.
    EXPECT_GT(f.kmax, 0.3);  // Concave along x, straight along y.
  }
  TerrainOptions so;
  so.kind = "slope";
  so.spline_amplitude_m = 0;
  const Terrain plane(GenerateTerrain(so, 1));
  const FootFeel f = FeelFoot(plane, 1.0, 0.2, 0.1);
  EXPECT_NEAR(f.slope_deg, plane.Truth(1.0, 0.2).slope_deg, 1e-9);
  EXPECT_NEAR(f.kmin, 0.0, 1e-9);
  EXPECT_NEAR(f.kmax, 0.0, 1e-9);
  EXPECT_NEAR(f.irregularity_deg, 0.0, 1e-6);
  // A dome's top, felt at foot scale: convex both ways.
  TerrainDefinition r;
  r.kind = "trail";
  r.rocks.push_back({0.0, 0.0, 0.3, 0.25, 0.0, 0.08});
  const FootFeel top = FeelFoot(Terrain(r), 0.0, 0.0, 0.1);
  EXPECT_LT(top.kmax, -1.0);
  EXPECT_NEAR(top.slope_deg, 0.0, 1e-9);
}

// On the trail kind people step onto slopes, rock tops and into gaps: their footholds are far
// rougher than the flat-seeking walker's on the same ground, concave more often than convex,
// and still what a foot can stand on (acceptable).
TEST(FootstepsTest, TrailWalkerStepsLikePeopleOnARoughTrail) {
  const uint64_t seed = test::BaseSeed() + 3;
  SCOPED_TRACE("seed " + std::to_string(seed));
  TerrainOptions to = test::TerrainOver("trail", 30);
  const TerrainDefinition def = GenerateTerrain(to, seed);
  ASSERT_EQ(def.kind, "trail");
  const Terrain trail(def);
  TerrainDefinition as_rocks = def;
  as_rocks.kind = "rocks";  // The same ground, walked by the flat-seeking walker.
  const Terrain same_ground(as_rocks);
  FootstepOptions o;
  o.subjects = 3;
  o.passes = 2;
  const std::vector<Foothold> f = SimulateFootholds(trail, o, 0.0, 25.0, seed, 1);
  const std::vector<Foothold> flat = SimulateFootholds(same_ground, o, 0.0, 25.0, seed, 1);
  ASSERT_GT(f.size(), 200u);
  // Thread-count independent.
  const std::vector<Foothold> f2 = SimulateFootholds(trail, o, 0.0, 25.0, seed, 2);
  ASSERT_EQ(f2.size(), f.size());
  for (size_t i = 0; i < f.size(); ++i) ASSERT_EQ(f2[i].truth.point, f[i].truth.point) << i;
  auto summary = [](const std::vector<Foothold>& v, double* slope, double* concave, double* convex,
                    double* acceptable) {
    *slope = *concave = *convex = *acceptable = 0;
    for (const Foothold& h : v) {
      *slope += h.truth.slope_deg / v.size();
      *concave += (h.truth.kmax >= 5.0) / static_cast<double>(v.size());
      *convex += (h.truth.kmin <= -5.0) / static_cast<double>(v.size());
      *acceptable += h.flat_enough / static_cast<double>(v.size());
    }
  };
  double slope, concave, convex, acceptable, flat_slope, flat_concave, flat_convex, flat_ok;
  summary(f, &slope, &concave, &convex, &acceptable);
  summary(flat, &flat_slope, &flat_concave, &flat_convex, &flat_ok);
  SCOPED_TRACE("trail walker: slope " + std::to_string(slope) + " concave " + std::to_string(concave) + " convex " +
               std::to_string(convex) + "; flat-seeking: slope " + std::to_string(flat_slope) + " concave " +
               std::to_string(flat_concave) + " convex " + std::to_string(flat_convex));
  // The flat-seeking walker cannot find flat ground here either (it takes the least steep,
  // least curved spots it can, often no better on average); the difference is where they go.
  EXPECT_GT(slope, 8.0);                   // Slopes (grade, cross-slope, rock flanks).
  EXPECT_GT(concave, 0.2);                 // Into the gaps and hollows.
  EXPECT_GT(concave, 2 * flat_concave);
  EXPECT_GT(convex, 0.03);                 // Onto rock tops and ridges.
  EXPECT_GT(concave, convex);
  EXPECT_GT(acceptable, 0.9);
  for (size_t i = 0; i < f.size(); ++i) {
    const Eigen::Vector2d chosen = f[i].truth.point.head<2>();
    ASSERT_LE((chosen - f[i].nominal).norm(), o.trail_walker.search_radius_m + 1e-9) << i;
    ASSERT_EQ(f[i].truth.point, trail.Truth(chosen.x(), chosen.y()).point) << i;
    if (f[i].flat_enough) {
      const FootFeel feel = FeelFoot(trail, chosen.x(), chosen.y(), o.trail_walker.feel_radius_m);
      ASSERT_LE(feel.slope_deg, o.trail_walker.max_slope_deg) << i;
      ASSERT_LE(-feel.kmin, o.trail_walker.max_convex_per_m) << i;
      ASSERT_LE(feel.irregularity_deg, o.trail_walker.max_irregularity_deg) << i;
    }
  }
}

TEST(FootstepsTest, TrailWalkerOptionErrorsNameTheField) {
  std::string why;
  FootstepOptions o;
  o.trail_walker.max_slope_deg = 0;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("footsteps.trail_walker.max_slope_deg"), std::string::npos) << why;
  EXPECT_EQ(why.find('\n'), std::string::npos) << why;
  FootstepOptions w;
  w.trail_walker.care_min = 1.5;
  EXPECT_FALSE(w.Check(&why));
  EXPECT_NE(why.find("footsteps.trail_walker.care_min"), std::string::npos) << why;
  EXPECT_THROW(SimulateFootholds(Terrain(), w, 0, 5, 1), Error);
}

TEST(FootstepsTest, ChooseAnnotationViewsMovesOrDropsNearDuplicates) {
  auto view = [](size_t frame, double u, double v) {
    FootstepView w;
    w.frame = frame;
    w.u = u;
    w.v = v;
    return w;
  };
  const std::vector<std::vector<FootstepView>> views = {
      {view(10, 100, 100), view(11, 100, 120)},
      {view(10, 102, 101), view(12, 300, 300)},  // 2.2 px from the first on frame 10: moves.
      {view(10, 100.5, 99), view(12, 301, 301)},  // Both frames taken within 3 px: left out.
      {view(10, 104, 100)},                       // 4 px from the first: kept.
      {view(10, 100, 103), view(11, 100, 123.5)},  // Exactly 3 px counts as a duplicate: moves.
      {}};                                        // Never visible: neither moved nor left out.
  size_t moved = 99, left_out = 99;
  const std::vector<int> c = ChooseAnnotationViews(views, 3.0, &moved, &left_out);
  EXPECT_EQ(c, (std::vector<int>{0, 1, -1, 0, 1, -1}));
  EXPECT_EQ(moved, 2u);
  EXPECT_EQ(left_out, 1u);
}

TEST(FootstepsTest, BadOptions) {
  FootstepOptions o;
  o.step_length_max_m = 0.5;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("step_length"), std::string::npos);
  EXPECT_THROW(SimulateFootholds(Terrain(), o, 0, 5, 1), Error);
  for (const int bad : {0, -1, 101, 1000000}) {
    FootstepOptions subjects, passes;
    subjects.subjects = bad;
    passes.passes = bad;
    EXPECT_FALSE(subjects.Check(&why));
    EXPECT_NE(why.find("footsteps.subjects"), std::string::npos) << why;
    EXPECT_EQ(why.find('\n'), std::string::npos) << why;
    EXPECT_FALSE(passes.Check(&why));
    EXPECT_NE(why.find("footsteps.passes"), std::string::npos) << why;
  }
  FootstepOptions too_many;
  too_many.subjects = 100;
  too_many.passes = 11;
  EXPECT_FALSE(too_many.Check(&why));
  EXPECT_NE(why.find("subjects x passes"), std::string::npos) << why;
  FootstepOptions spread;
  spread.subject_step_spread_m = 0.58;  // A subject's shortest step could be below 5 cm.
  EXPECT_FALSE(spread.Check(&why));
  EXPECT_NE(why.find("subject_step_spread_m"), std::string::npos) << why;
}

}  // namespace
}  // namespace trailpatch
