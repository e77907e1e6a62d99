// The 3D frame picture: a synthetic tilted-plane cloud (640x480, like a Kinect looking down a
// trail) with hand-built patches; checks the picture is not blank, each status shows in its
// slide colour and nothing else does, the patches are drawn solid over the cloud, and a missing
// display is an Error. Runs under `xvfb-run -a` (see CMakeLists.txt).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>

#include "report_test_util.h"
#include "test_util.h"
#include "trailpatch/codec/png_codec.h"
#include "trailpatch/report/figures.h"
#include "trailpatch/report/scene.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

using test::ArtefactPath;

// Ground plane in the camera frame (y down): z = kA + kB y, i.e. the depth grows toward the top
// of the image as for a camera pitched down at the ground. Its sensor-side normal is
// -(0, -kB, 1)/|.|, pointing up (-y) and back toward the camera (-z).
constexpr double kA = 1.5, kB = -1.2;
const Intrinsics kIntrinsics;  // 640x480, f = 525.

Eigen::Vector3d PlanePoint(double u, double v) {
  const double xr = (u - kIntrinsics.cx) / kIntrinsics.fx, yr = (v - kIntrinsics.cy) / kIntrinsics.fy;
  const double t = kA / (1.0 - kB * yr);
  return {xr * t, yr * t, t};
}
Eigen::Vector3d PlaneNormal() { return -Eigen::Vector3d(0, -kB, 1).normalized(); }

OrganizedCloud PlaneCloud() {
  OrganizedCloud c;
  c.width = kIntrinsics.width;
  c.height = kIntrinsics.height;
  c.points.resize(size_t(c.width) * c.height);
  for (int v = 0; v < c.height; ++v)
    for (int u = 0; u < c.width; ++u) {
      // A band of invalid depth (NaN), as real frames have: it must simply not be drawn.
      if (u < 20) {
        c.at(u, v) = Eigen::Vector3f::Constant(NAN);
        continue;
      }
      c.at(u, v) = PlanePoint(u, v).cast<float>();
    }
  return c;
}

// A patch lying on the plane at pixel (u, v): local z = the plane's normal.
Patch PatchOnPlane(double u, double v, BoundaryType boundary, Eigen::Vector2d k, Eigen::Vector2d d) {
  Patch p;
  p.boundary = boundary;
  p.surface = boundary == BoundaryType::kRectangle ? SurfaceType::kCylindric
              : boundary == BoundaryType::kCircle  ? SurfaceType::kCircular
                                                   : SurfaceType::kElliptic;
  p.k = k;
  p.d = d;
  p.c = PlanePoint(u, v);
  const Eigen::AngleAxisd aa(Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), PlaneNormal()));
  p.r = aa.angle() * aa.axis();
  return p;
}

enum class Hue { kNone, kRed, kYellow, kGreen, kPurple, kBlue, kOther };

// Hue class of a pixel; kNone for unsaturated (grey, white, black) pixels.
Hue Classify(const Rgb8& p) {
  const int mx = std::max({p.r, p.g, p.b}), mn = std::min({p.r, p.g, p.b});
  if (mx < 60 || (mx - mn) < 0.4 * mx) return Hue::kNone;
  double h;
  const double d = mx - mn;
  if (mx == p.r) h = 60.0 * std::fmod((p.g - p.b) / d + 6.0, 6.0);
  else if (mx == p.g) h = 60.0 * ((p.b - p.r) / d + 2.0);
  else h = 60.0 * ((p.r - p.g) / d + 4.0);
  if (h < 15 || h >= 345) return Hue::kRed;
  if (h >= 40 && h < 65) return Hue::kYellow;
  if (h >= 100 && h < 160) return Hue::kGreen;
  if (h >= 200 && h < 250) return Hue::kBlue;
  if (h >= 260 && h < 300) return Hue::kPurple;
  return Hue::kOther;
}

std::map<Hue, size_t> CountHues(const RgbImage& img) {
  std::map<Hue, size_t> n;
  for (const Rgb8& p : img.data) ++n[Classify(p)];
  return n;
}

PatchSceneSpec BaseSpec() {
  PatchSceneSpec spec;
  spec.cloud = PlaneCloud();
  spec.legend = false;  // The legend shows every colour; colour tests look at the scene alone.
  return spec;
}

TEST(PatchScene, EachStatusShowsInItsSlideColourOnly) {
  const std::pair<FitStatus, Hue> cases[] = {{FitStatus::kOk, Hue::kRed},
                                               {FitStatus::kRejectedCurvature, Hue::kYellow},
                                               {FitStatus::kRejectedResidual, Hue::kPurple},
                                               {FitStatus::kRejectedCoverage, Hue::kGreen}};
  for (const auto& [status, hue] : cases) {
    PatchSceneSpec spec = BaseSpec();
    spec.patches.push_back({PatchOnPlane(330, 300, BoundaryType::kEllipse, {2.0, 3.0}, {0.12, 0.08}), status});
    const std::string path = ArtefactPath(std::string("scene_") + VerdictName(status) + ".png");
    const PatchSceneInfo info = WritePatchScene(path, spec);
    std::printf("artefact: %s\n", path.c_str());
    EXPECT_EQ(info.patches, 1u);
    const RgbImage img = ReadPngRgb8(path);
    ASSERT_EQ(img.width, 1024);
    ASSERT_EQ(img.height, 768);
    const std::map<Hue, size_t> n = CountHues(img);
    const auto count = [&](Hue h) { return n.count(h) ? n.at(h) : size_t(0); };
    EXPECT_GT(count(hue), 2000u) << VerdictName(status);
    for (Hue other : {Hue::kRed, Hue::kYellow, Hue::kGreen, Hue::kPurple, Hue::kBlue, Hue::kOther}) {
      if (other == hue) continue;
      EXPECT_EQ(count(other), 0u) << VerdictName(status) << " shows hue " << int(other);
    }
  }
}

TEST(PatchScene, UnknownStatusIsGreyAndGreyCloudHasNoColour) {
  PatchSceneSpec spec = BaseSpec();
  spec.patches.push_back({PatchOnPlane(330, 300, BoundaryType::kCircle, {3.0, 3.0}, {0.1, 0.1}), FitStatus::kTooFewPoints});
  PatchSceneInfo info;
  const RgbImage img = RenderPatchScene(spec, &info);
  EXPECT_EQ(info.other, 1u);
  const std::map<Hue, size_t> n = CountHues(img);
  EXPECT_EQ(n.size(), 1u) << "only unsaturated pixels expected";
  EXPECT_GT(n.at(Hue::kNone), 0u);
}

// Share of red pixels between the leftmost and rightmost red pixel of each row. A convex patch
// (ellipse, circle) drawn solid gives ~1; cloud points poking through the surface (no offset
// toward the camera) leave grey holes inside the spans. Also returns the red pixel count.
double RedRowSpanShare(const RgbImage& img, size_t* red_pixels = nullptr) {
  size_t red = 0, span = 0;
  for (int v = 0; v < img.height; ++v) {
    int a = -1, b = -1;
    size_t n = 0;
    for (int u = 0; u < img.width; ++u)
      if (Classify(img(u, v)) == Hue::kRed) {
        if (a < 0) a = u;
        b = u;
        ++n;
      }
    if (a < 0) continue;
    red += n;
    span += size_t(b - a + 1);
  }
  if (red_pixels) *red_pixels = red;
  return span ? double(red) / double(span) : 0.0;
}

TEST(PatchScene, PictureIsNotBlankAndPatchesAreSolid) {
  PatchSceneSpec spec = BaseSpec();
  spec.patches.push_back({PatchOnPlane(330, 300, BoundaryType::kEllipse, {2.0, 3.0}, {0.12, 0.08}), FitStatus::kOk});
  PatchSceneInfo info;
  const RgbImage img = RenderPatchScene(spec, &info);
  EXPECT_EQ(info.points, size_t(620) * 480);  // All but the NaN band.
  size_t not_background = 0;
  for (const Rgb8& p : img.data) not_background += !(p == kSceneBackground);
  EXPECT_GT(double(not_background) / img.data.size(), 0.4);
  size_t red = 0;
  EXPECT_GT(RedRowSpanShare(img, &red), 0.98) << "grey holes in the patch";
  EXPECT_GT(red, 2000u);
  // Also from oblique views, where a point sprite spans a larger depth range.
  for (const auto& [azimuth, elevation] : {std::pair{35.0, 10.0}, std::pair{-40.0, -20.0}}) {
    PatchSceneSpec oblique = spec;
    oblique.azimuth_deg = azimuth;
    oblique.elevation_deg = elevation;
    const RgbImage side = RenderPatchScene(oblique);
    WriteFigurePng(ArtefactPath("scene_oblique_" + std::to_string(int(azimuth)) + ".png"), side);
    size_t side_red = 0;
    EXPECT_GT(RedRowSpanShare(side, &side_red), 0.98) << "azimuth " << azimuth << " elevation " << elevation;
    EXPECT_GT(side_red, 500u);
  }
  // Rendering is repeatable: same spec, same pixels.
  const RgbImage again = RenderPatchScene(spec);
  EXPECT_TRUE(again.data == img.data);
}

TEST(PatchScene, AllStatusesWithLegendAndThreeQuarterView) {
  PatchSceneSpec spec;
  spec.cloud = PlaneCloud();
  spec.title = "synthetic tilted plane, 4 patches";
  spec.patches = {
      {PatchOnPlane(200, 330, BoundaryType::kEllipse, {2.0, 4.0}, {0.10, 0.07}), FitStatus::kOk},
      {PatchOnPlane(450, 340, BoundaryType::kCircle, {3.0, 3.0}, {0.08, 0.08}), FitStatus::kRejectedCurvature},
      {PatchOnPlane(260, 190, BoundaryType::kRectangle, {0.0, 5.0}, {0.10, 0.06}), FitStatus::kRejectedResidual},
      {PatchOnPlane(430, 180, BoundaryType::kEllipse, {-2.0, 3.0}, {0.09, 0.06}), FitStatus::kRejectedCoverage}};
  const std::string front = ArtefactPath("scene_all_statuses.png");
  const PatchSceneInfo info = WritePatchScene(front, spec);
  std::printf("artefact: %s\n", front.c_str());
  EXPECT_EQ(info.valid, 1u);
  EXPECT_EQ(info.rejected_curvature, 1u);
  EXPECT_EQ(info.rejected_residual, 1u);
  EXPECT_EQ(info.rejected_coverage, 1u);
  const std::map<Hue, size_t> n = CountHues(ReadPngRgb8(front));
  for (Hue h : {Hue::kRed, Hue::kYellow, Hue::kGreen, Hue::kPurple})
    EXPECT_GT(n.count(h) ? n.at(h) : 0, 500u) << int(h);

  spec.azimuth_deg = 35;
  spec.elevation_deg = 10;
  const std::string side = ArtefactPath("scene_three_quarter.png");
  const PatchSceneInfo info2 = WritePatchScene(side, spec);
  std::printf("artefact: %s\n", side.c_str());
  EXPECT_GT((info2.camera_position - info.camera_position).norm(), 0.1);
  const std::map<Hue, size_t> n2 = CountHues(ReadPngRgb8(side));
  for (Hue h : {Hue::kRed, Hue::kYellow, Hue::kGreen, Hue::kPurple})
    EXPECT_GT(n2.count(h) ? n2.at(h) : 0, 300u) << int(h);
}

TEST(PatchScene, PointsTakeTheFrameColourWhenGiven) {
  PatchSceneSpec spec = BaseSpec();
  spec.rgb = RgbImage(640, 480, Rgb8{30, 60, 200});
  const RgbImage img = RenderPatchScene(spec);
  const std::map<Hue, size_t> n = CountHues(img);
  ASSERT_TRUE(n.count(Hue::kBlue));
  EXPECT_GT(double(n.at(Hue::kBlue)) / img.data.size(), 0.3);
  WriteFigurePng(ArtefactPath("scene_rgb.png"), img);
}

TEST(PatchScene, BadSpecIsAClearError) {
  PatchSceneSpec spec = BaseSpec();
  spec.cloud.points.pop_back();
  try {
    RenderPatchScene(spec);
    FAIL() << "inconsistent cloud accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cloud"), std::string::npos) << e.what();
  }
  spec = BaseSpec();
  spec.rgb = RgbImage(320, 240);
  EXPECT_THROW(RenderPatchScene(spec), Error);
  spec = BaseSpec();
  Patch bad = PatchOnPlane(330, 300, BoundaryType::kEllipse, {1, 1}, {0.1, 0.1});
  bad.k.x() = NAN;
  spec.patches.push_back({bad, FitStatus::kOk});
  try {
    RenderPatchScene(spec);
    FAIL() << "NaN patch accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("patches[0]"), std::string::npos) << e.what();
  }
  spec = BaseSpec();
  spec.up_in_cam = Eigen::Vector3d::Zero();
  EXPECT_THROW(RenderPatchScene(spec), Error);
  const std::string dir = test::ScratchDir("report_scene_bad");
  try {
    WritePatchScene(dir + "/scene.tif", BaseSpec());
    FAIL() << "non-PNG name accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.tif"), std::string::npos) << e.what();
  }
}

TEST(PatchScene, MissingDisplayIsAnErrorNotAnAbort) {
  const char* old = std::getenv("DISPLAY");
  const std::string saved = old ? old : "";
  ::unsetenv("DISPLAY");
  std::string why;
  EXPECT_FALSE(SceneRenderingAvailable(&why));
  bool threw = false;
  try {
    WritePatchScene(test::ScratchDir("report_no_display") + "/scene.png", BaseSpec());
  } catch (const Error& e) {
    threw = true;
    const std::string m = e.what();
    EXPECT_NE(m.find("cannot open a display for VTK off-screen rendering"), std::string::npos) << m;
    EXPECT_NE(m.find("xvfb-run"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << "one line";
  }
  EXPECT_TRUE(threw);
  if (old) ::setenv("DISPLAY", saved.c_str(), 1);
  EXPECT_EQ(SceneRenderingAvailable(), old != nullptr) << "display restored";
}

}  // namespace
}  // namespace trailpatch
