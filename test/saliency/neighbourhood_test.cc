// Step 11: the neighbourhood search. Never across a depth discontinuity, every point within r,
// at most n_f, uniform, deterministic per (seed, stream) whatever the thread count; brute force
// and PCL's OrganizedNeighbor radius search as the oracles for "all points within r".
#include "trailpatch/saliency/neighbourhood.h"

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/search/organized.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "scenes.h"
#include "test_util.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

const Intrinsics kFull;  // 640x480, f 525

std::set<std::pair<int, int>> PixelSet(const Neighbourhood& h) {
  std::set<std::pair<int, int>> s;
  for (const auto& p : h.pixels) s.emplace(p.x(), p.y());
  return s;
}

// All valid pixels within r of c (the ball, ignoring connectivity).
std::set<std::pair<int, int>> BruteForceBall(const OrganizedCloud& cloud, const Eigen::Vector3f& c,
                                             double r) {
  std::set<std::pair<int, int>> s;
  for (int v = 0; v < cloud.height; ++v)
    for (int u = 0; u < cloud.width; ++u)
      if (std::isfinite(cloud.at(u, v).z()) && (cloud.at(u, v) - c).squaredNorm() <= r * r)
        s.emplace(u, v);
  return s;
}

void ExpectWellFormed(const Neighbourhood& h, const OrganizedCloud& cloud, const Eigen::Vector3f& c,
                      const NeighbourhoodOptions& o) {
  ASSERT_EQ(h.points.size(), h.pixels.size());
  EXPECT_LE(h.points.size(), static_cast<size_t>(o.max_points));
  EXPECT_EQ(PixelSet(h).size(), h.pixels.size()) << "duplicates";
  for (size_t i = 0; i < h.points.size(); ++i) {
    EXPECT_EQ(h.points[i], cloud.at(h.pixels[i].x(), h.pixels[i].y()));
    EXPECT_LE((h.points[i] - c).norm(), o.radius_m * (1 + 1e-6));
  }
}

// A fronto-parallel step: z = 1.0 left of column 320, 1.1 (10 cm farther) from it on.
OrganizedCloud StepCloud(double far_z = 1.1) {
  DepthImage d(640, 480, 1.0f);
  for (int v = 0; v < 480; ++v)
    for (int u = 320; u < 640; ++u) d(u, v) = static_cast<float>(far_z);
  return BackProject(d, kFull);
}

TEST(Neighbourhood, NeverCrossesA10CmStep) {
  const OrganizedCloud cloud = StepCloud();
  NeighbourhoodOptions o;
  o.radius_m = 0.15;  // Larger than the step, so the far side is inside the ball.
  o.max_points = 400;
  pcl::search::OrganizedNeighbor<pcl::PointXYZ> pcl_search;
  pcl_search.setInputCloud(test::ToPcl(cloud));
  for (const int u : {316, 318, 319, 320, 321, 324}) {
    const Eigen::Vector3f c = cloud.at(u, 240);
    const bool near_side = u < 320;
    for (uint64_t stream = 0; stream < 20; ++stream) {
      const Neighbourhood h = FindNeighbourhood(cloud, kFull, c, stream, o);
      ExpectWellFormed(h, cloud, c, o);
      ASSERT_EQ(h.points.size(), 400u);
      for (const Eigen::Vector3f& p : h.points)
        ASSERT_EQ(p.z() < 1.05f, near_side) << "jumped, seed u " << u;
    }
    // The other side really is within r: the ball (and PCL's radius search, the paper's step 11)
    // includes it.
    int other = 0;
    for (const auto& [pu, pv] : BruteForceBall(cloud, c, o.radius_m))
      other += (pu < 320) != near_side;
    EXPECT_GT(other, 1000) << u;
    pcl::Indices idx;
    std::vector<float> d2;
    pcl_search.radiusSearch(pcl::PointXYZ(c.x(), c.y(), c.z()), o.radius_m, idx, d2);
    int pcl_other = 0;
    for (const auto i : idx) pcl_other += (cloud.points[i].z() < 1.05f) != near_side;
    EXPECT_GT(pcl_other, 1000) << "PCL's organized radius search jumps the step (documented)";
  }
}

TEST(Neighbourhood, AStepAt4mIsStillCut) {
  DepthImage d(640, 480, 4.0f);
  for (int v = 0; v < 480; ++v)
    for (int u = 320; u < 640; ++u) d(u, v) = 4.1f;
  const OrganizedCloud cloud = BackProject(d, kFull);
  NeighbourhoodOptions o;
  o.radius_m = 0.15;
  const Neighbourhood h = FindNeighbourhood(cloud, kFull, cloud.at(318, 100), 3, o);
  ASSERT_EQ(h.points.size(), 50u);
  for (const Eigen::Vector3f& p : h.points) EXPECT_LT(p.z(), 4.05f);
}

TEST(Neighbourhood, OnASmoothSurfaceItIsTheWholeBall) {
  // A paraboloid (continuous, curved, not planar: PCL needs that to estimate its projection).
  const DepthImage d = test::ParaboloidDepth(kFull, 1.3, 1.5, -0.8);
  const OrganizedCloud cloud = BackProject(d, kFull);
  pcl::search::OrganizedNeighbor<pcl::PointXYZ> pcl_search;
  pcl_search.setInputCloud(test::ToPcl(cloud));
  NeighbourhoodOptions all;
  all.max_points = 1000000;
  all.max_trials_per_point = 1;
  for (const auto& uv :
       {Eigen::Vector2i(320, 240), Eigen::Vector2i(100, 400), Eigen::Vector2i(600, 30)}) {
    const Eigen::Vector3f c = cloud.at(uv.x(), uv.y());
    const Neighbourhood h = FindNeighbourhood(cloud, kFull, c, 0, all);
    ExpectWellFormed(h, cloud, c, all);
    EXPECT_TRUE(h.enumerated);
    const auto ball = BruteForceBall(cloud, c, all.radius_m);
    const auto ours = PixelSet(h);
    std::vector<std::pair<int, int>> missing;
    std::set_difference(ball.begin(), ball.end(), ours.begin(), ours.end(),
                        std::back_inserter(missing));
    EXPECT_EQ(ours.size(), ball.size()) << uv.transpose();
    for (size_t i = 0; i < std::min<size_t>(missing.size(), 5); ++i)
      ADD_FAILURE() << "missing " << missing[i].first << "," << missing[i].second << " of ball at "
                    << uv.transpose();
    pcl::Indices idx;
    std::vector<float> d2;
    pcl_search.radiusSearch(pcl::PointXYZ(c.x(), c.y(), c.z()), all.radius_m, idx, d2);
    std::set<std::pair<int, int>> pcl_set;
    for (const auto i : idx) pcl_set.emplace(i % 640, i / 640);
    // PCL estimates its projection from the points, so allow it the odd boundary pixel.
    std::vector<std::pair<int, int>> common;
    std::set_intersection(ball.begin(), ball.end(), pcl_set.begin(), pcl_set.end(),
                          std::back_inserter(common));
    EXPECT_GE(common.size(), 0.995 * ball.size()) << uv.transpose();
    EXPECT_GE(common.size(), 0.995 * pcl_set.size()) << uv.transpose();
  }
}

TEST(Neighbourhood, RealFramesStayInsidePclsRadiusResults) {
  const std::string path = test::RequireShared(
      "pcl-testdata/test/grabber_sequences/pcd/frame_20121214T142256.068683.pcd");
  pcl::PointCloud<pcl::PointXYZ>::Ptr p(new pcl::PointCloud<pcl::PointXYZ>);
  ASSERT_EQ(pcl::io::loadPCDFile(path, *p), 0);
  OrganizedCloud cloud;
  cloud.width = 640;
  cloud.height = 480;
  for (const auto& q : p->points) cloud.points.emplace_back(q.x, q.y, q.z);
  pcl::search::OrganizedNeighbor<pcl::PointXYZ> pcl_search;
  pcl_search.setInputCloud(p);
  Rng rng(test::BaseSeed(), 41);
  const NeighbourhoodOptions o;
  int full = 0, tested = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int u = static_cast<int>(rng.Below(640)), v = static_cast<int>(rng.Below(480));
    const Eigen::Vector3f c = cloud.at(u, v);
    if (!std::isfinite(c.z())) continue;
    ++tested;
    const Neighbourhood h = FindNeighbourhood(cloud, kFull, c, trial, o);
    ExpectWellFormed(h, cloud, c, o);
    full += h.points.size() == 50u;
    pcl::Indices idx;
    std::vector<float> d2;
    pcl_search.radiusSearch(p->points[size_t(v) * 640 + u], o.radius_m, idx, d2);
    std::set<std::pair<int, int>> pcl_set;
    for (const auto i : idx) pcl_set.emplace(i % 640, i / 640);
    int outside = 0;
    for (const auto& px : h.pixels) outside += !pcl_set.count({px.x(), px.y()});
    EXPECT_LE(outside, 1) << "at " << u << "," << v;  // PCL's estimated projection: boundary slack.
  }
  EXPECT_GT(tested, 150);
  EXPECT_GT(full, tested * 9 / 10);  // A real floor: almost every seed gets its n_f points.
}

TEST(Neighbourhood, DeterministicPerStreamAndThreadCountIndependent) {
  Rng rng(test::BaseSeed(), 42);
  DepthImage d = test::PlaneDepth(kFull, Eigen::Vector3d(0, -0.7, -0.7).normalized(), -1.0, 5.0);
  test::AddNoise(&d, 0.003, &rng);
  const OrganizedCloud cloud = BackProject(d, kFull);
  std::vector<Eigen::Vector3f> centres;
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3f c =
        cloud.at(static_cast<int>(rng.Below(640)), static_cast<int>(rng.Below(480)));
    if (std::isfinite(c.z())) centres.push_back(c);
  }
  const NeighbourhoodOptions o;
  const auto one = FindNeighbourhoods(cloud, kFull, centres, o, 1);
  const auto two = FindNeighbourhoods(cloud, kFull, centres, o, 2);
  const auto four = FindNeighbourhoods(cloud, kFull, centres, o, 4);
  ASSERT_EQ(one.size(), centres.size());
  for (size_t i = 0; i < centres.size(); ++i) {
    EXPECT_EQ(one[i].pixels, two[i].pixels);
    EXPECT_EQ(one[i].pixels, four[i].pixels);
    EXPECT_EQ(one[i].pixels, FindNeighbourhood(cloud, kFull, centres[i], i, o).pixels);
    ExpectWellFormed(one[i], cloud, centres[i], o);
  }
  EXPECT_NE(FindNeighbourhood(cloud, kFull, centres[0], 0, o).pixels,
            FindNeighbourhood(cloud, kFull, centres[0], 1, o).pixels);
  NeighbourhoodOptions other_seed = o;
  other_seed.seed = 2;
  EXPECT_NE(FindNeighbourhood(cloud, kFull, centres[0], 0, o).pixels,
            FindNeighbourhood(cloud, kFull, centres[0], 0, other_seed).pixels);
}

// The pipeline reads C from the filtered depth image instead of a back-projected cloud: the same
// points, pixels and draw order bit for bit, on noisy terrain with holes and steps and on an
// island too small for the random draws (enumerated, then a random subset of the rest).
TEST(Neighbourhood, TheDepthImageOverloadIsTheCloudSearchBitForBit) {
  Rng rng(test::BaseSeed(), 43);
  DepthImage d = test::PlaneDepth(kFull, Eigen::Vector3d(0, -0.7, -0.7).normalized(), -1.0, 5.0);
  test::AddNoise(&d, 0.003, &rng);
  for (int v = 100; v < 300; ++v)
    for (int u = 200; u < 330; ++u) d(u, v) -= 0.12f;  // A 12 cm step.
  for (int i = 0; i < 20000; ++i)
    d(static_cast<int>(rng.Below(640)), static_cast<int>(rng.Below(480))) = kInvalidDepth;
  // An island of 12x12 valid pixels 0.5 m away, in a hole: its r ball's window is ~220 px wide.
  for (int v = 400; v < 470; ++v)
    for (int u = 500; u < 630; ++u) d(u, v) = kInvalidDepth;
  for (int v = 430; v < 442; ++v)
    for (int u = 560; u < 572; ++u) d(u, v) = 0.5f;
  const OrganizedCloud cloud = BackProject(d, kFull);
  std::vector<Eigen::Vector3f> centres = {cloud.at(565, 435)};
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3f c =
        cloud.at(static_cast<int>(rng.Below(640)), static_cast<int>(rng.Below(480)));
    if (std::isfinite(c.z())) centres.push_back(c);
  }
  const NeighbourhoodOptions o;
  int enumerated = 0;
  for (size_t i = 0; i < centres.size(); ++i) {
    const Neighbourhood a = FindNeighbourhood(cloud, kFull, centres[i], i, o);
    const Neighbourhood b = FindNeighbourhood(d, kFull, centres[i], i, o);
    ASSERT_EQ(a.pixels, b.pixels) << "centre " << i;
    ASSERT_EQ(a.points, b.points) << "centre " << i;
    EXPECT_EQ(a.start, b.start);
    EXPECT_EQ(a.enumerated, b.enumerated);
    enumerated += a.enumerated;
    ExpectWellFormed(b, cloud, centres[i], o);
  }
  const Neighbourhood island = FindNeighbourhood(d, kFull, centres[0], 0, o);
  EXPECT_TRUE(island.enumerated);
  EXPECT_EQ(island.points.size(), 50u);  // 144 reachable: a random 50 of them.
  EXPECT_GE(enumerated, 1);
  DepthImage wrong(320, 240, 1.0f);
  EXPECT_THROW(FindNeighbourhood(wrong, kFull, centres[1], 0, o), Error);
}

TEST(Neighbourhood, PointsAreSpreadUniformlyOverTheBall) {
  const OrganizedCloud cloud = BackProject(DepthImage(640, 480, 1.5f), kFull);
  const Eigen::Vector3f c = cloud.at(320, 240);
  const NeighbourhoodOptions o;
  int left = 0, inner = 0, total = 0;
  for (uint64_t stream = 0; stream < 400; ++stream) {
    const Neighbourhood h = FindNeighbourhood(cloud, kFull, c, stream, o);
    ASSERT_EQ(h.points.size(), 50u);
    for (const Eigen::Vector3f& p : h.points) {
      left += p.x() < c.x();
      inner += (p - c).norm() < o.radius_m / std::sqrt(2.0);  // Half the disc's area.
      ++total;
    }
  }
  EXPECT_NEAR(double(left) / total, 0.5, 0.02);
  EXPECT_NEAR(double(inner) / total, 0.5, 0.02);
}

TEST(Neighbourhood, SmallIslandsReturnAllTheirPoints) {
  DepthImage d(640, 480, kInvalidDepth);
  for (int v = 238; v < 243; ++v)
    for (int u = 318; u < 323; ++u) d(u, v) = 1.2f;  // 5x5 valid pixels in a sea of NaN.
  const OrganizedCloud cloud = BackProject(d, kFull);
  const Neighbourhood h =
      FindNeighbourhood(cloud, kFull, cloud.at(320, 240), 0, NeighbourhoodOptions{});
  EXPECT_EQ(h.points.size(), 25u);
  EXPECT_TRUE(h.enumerated);
  EXPECT_EQ(h.start, Eigen::Vector2i(320, 240));
  // No valid pixel near the centre: empty, with no start.
  const Neighbourhood none =
      FindNeighbourhood(cloud, kFull, Eigen::Vector3f(1, 1, 2), 0, NeighbourhoodOptions{});
  EXPECT_TRUE(none.points.empty());
  EXPECT_EQ(none.start, Eigen::Vector2i(-1, -1));
}

TEST(Neighbourhood, PathsStepOverSmallHolesNotWideOnes) {
  for (const int width : {1, 2, 5}) {
    DepthImage d(640, 480, 1.0f);
    for (int v = 0; v < 480; ++v)
      for (int u = 330; u < 330 + width; ++u) d(u, v) = kInvalidDepth;  // A vertical NaN band.
    const OrganizedCloud cloud = BackProject(d, kFull);
    NeighbourhoodOptions o;
    o.max_points = 100000;
    const Neighbourhood h = FindNeighbourhood(cloud, kFull, cloud.at(320, 240), 0, o);
    int beyond = 0;
    for (const auto& px : h.pixels) beyond += px.x() >= 330 + width;
    if (width <= o.max_gap_px) {
      EXPECT_GT(beyond, 1000) << width;
    } else {
      EXPECT_EQ(beyond, 0) << width;
    }
  }
}

TEST(Neighbourhood, BadInputIsAnError) {
  const OrganizedCloud cloud = StepCloud();
  NeighbourhoodOptions o;
  o.max_points = 0;
  std::string why;
  EXPECT_FALSE(o.Check(&why));
  EXPECT_NE(why.find("max_points"), std::string::npos);
  EXPECT_THROW(FindNeighbourhood(cloud, kFull, cloud.at(1, 1), 0, o), Error);
  o = NeighbourhoodOptions{};
  o.max_half_window_px = 300;
  EXPECT_FALSE(o.Check());
  Intrinsics small = kFull;
  small.width = 320;
  EXPECT_THROW(FindNeighbourhood(cloud, small, cloud.at(1, 1), 0, NeighbourhoodOptions{}), Error);
  // Non-finite centres are not an error, just no neighbourhood.
  EXPECT_TRUE(FindNeighbourhood(cloud, kFull, Eigen::Vector3f::Constant(NAN), 0).points.empty());
}

}  // namespace
}  // namespace trailpatch
