// End-to-end: `trailpatch fit --points FILE` on .csv, .ply (ascii and binary) and .pcd files of a
// known patch, and one-line errors naming the file, the line or field and what was expected.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "patch_test_util.h"
#include "test_util.h"
#include "trailpatch/codec/point_file.h"
#include "trailpatch/patch/patch.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/json_io.h"

namespace trailpatch {
namespace {

// A convex elliptic rock top 1.3 m in front of the sensor, 60 noise-free points.
Patch Truth() {
  Patch p;
  p.surface = SurfaceType::kElliptic;
  p.boundary = BoundaryType::kEllipse;
  p.k = {-5.0, -2.0};
  p.c = {0.05, 0.1, 1.3};
  p.r = {0.2, -0.1, 0.3};
  // Face the sensor: turn the local z toward -c if needed.
  if (p.Normal().dot(-p.c) < 0) p.r = LogSO3(p.Rotation() * ExpSO3({3.14159265358979, 0, 0}));
  p.d = {0.08, 0.07};
  return p;
}

std::vector<Eigen::Vector3d> TruthPoints() {
  Rng rng(test::BaseSeed(), 80);
  return SamplePatch(Truth(), 60, &rng);
}

std::string Fixed(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string WriteCsv(const std::string& dir) {
  std::string text = "# a comment line\nid,x,y,z,intensity\n";
  int id = 0;
  for (const auto& p : TruthPoints())
    text += std::to_string(id++) + "," + Fixed(p.x()) + "," + Fixed(p.y()) + "," + Fixed(p.z()) + ",7\n";
  WriteFileAtomic(dir + "/points.csv", text);
  return dir + "/points.csv";
}

std::string WritePlyAscii(const std::string& dir) {
  const auto pts = TruthPoints();
  std::string text = "ply\nformat ascii 1.0\ncomment made by cli_fit_test\nelement vertex " +
                     std::to_string(pts.size()) +
                     "\nproperty double x\nproperty double y\nproperty double z\nproperty uchar red\n"
                     "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  for (const auto& p : pts) text += Fixed(p.x()) + " " + Fixed(p.y()) + " " + Fixed(p.z()) + " 200\n";
  text += "3 0 1 2\n";
  WriteFileAtomic(dir + "/points_ascii.ply", text);
  return dir + "/points_ascii.ply";
}

// Binary little-endian float32 with an element before the vertices (to be skipped).
std::string WritePlyBinary(const std::string& dir, bool truncate = false) {
  const auto pts = TruthPoints();
  std::string text = "ply\r\nformat binary_little_endian 1.0\r\nelement camera 1\r\n"
                     "property list uchar float k\r\nelement vertex " +
                     std::to_string(pts.size()) +
                     "\r\nproperty float x\r\nproperty float y\r\nproperty short tag\r\n"
                     "property float z\r\nend_header\r\n";
  auto put = [&](const void* v, size_t n) { text.append(static_cast<const char*>(v), n); };
  const unsigned char two = 2;
  const float kk[2] = {525.0f, 525.0f};
  put(&two, 1);
  put(kk, sizeof kk);
  for (const auto& p : pts) {
    const float x = static_cast<float>(p.x()), y = static_cast<float>(p.y()),
                z = static_cast<float>(p.z());
    const short tag = -3;
    put(&x, 4);
    put(&y, 4);
    put(&tag, 2);
    put(&z, 4);
  }
  if (truncate) text.resize(text.size() - 7);
  const std::string path = dir + (truncate ? "/truncated.ply" : "/points_binary.ply");
  WriteFileAtomic(path, text);
  return path;
}

// ASCII PCD, unorganized, with one NaN point (skipped).
std::string WritePcd(const std::string& dir) {
  const auto pts = TruthPoints();
  std::string text = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                     "WIDTH " + std::to_string(pts.size() + 1) + "\nHEIGHT 1\n"
                     "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(pts.size() + 1) +
                     "\nDATA ascii\n";
  for (const auto& p : pts) text += Fixed(p.x()) + " " + Fixed(p.y()) + " " + Fixed(p.z()) + "\n";
  text += "nan nan nan\n";
  WriteFileAtomic(dir + "/points.pcd", text);
  return dir + "/points.pcd";
}

void ExpectTruth(const Json& j, double k_tol) {
  const Patch t = Truth();
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["surface"], "elliptic");
  EXPECT_EQ(j["boundary"], "ellipse");
  EXPECT_NEAR(j["kmin"].get<double>(), t.kmin(), k_tol);
  EXPECT_NEAR(j["kmax"].get<double>(), t.kmax(), k_tol);
  const Eigen::Vector3d n(j["normal"][0].get<double>(), j["normal"][1].get<double>(),
                          j["normal"][2].get<double>());
  EXPECT_LT(test::AngleBetween(n, t.Normal()), 100 * k_tol);
  EXPECT_GT(n.dot(-t.c), 0.0);  // Toward the sensor at the origin.
  for (const char* key : {"k", "r", "center", "d", "residual_rms_m", "coverage", "iterations"})
    EXPECT_TRUE(j.contains(key)) << key;
}

Json RunJson(const std::string& args, int expected_status = 0) {
  std::string out;
  EXPECT_EQ(test::RunCommand(test::CliPath() + " fit " + args, &out), expected_status)
      << out;
  return ParseJson(out, "stdout of trailpatch fit");
}

TEST(CliFit, FitsCsvPlyAndPcdFiles) {
  const std::string dir = test::ScratchDir("cli_fit_formats");
  // Doubles in CSV and ascii PLY: exact; float32 in binary PLY and PCD: ~1e-7 m rounding.
  ExpectTruth(RunJson("--points " + WriteCsv(dir) + " --json"), 1e-6);
  ExpectTruth(RunJson("--points " + WritePlyAscii(dir) + " --json"), 1e-6);
  ExpectTruth(RunJson("--points " + WritePlyBinary(dir) + " --json"), 0.02);
  const Json pcd = RunJson("--points " + WritePcd(dir) + " --json");
  ExpectTruth(pcd, 0.02);
  EXPECT_EQ(pcd["skipped_invalid_points"], 1);
  EXPECT_EQ(pcd["num_points"], 60);
  // With --covariance: the 8x8 matrix and the normal's.
  const Json cov = RunJson("--points " + WriteCsv(dir) + " --json --covariance");
  ASSERT_EQ(cov["covariance"].size(), 8u);
  EXPECT_GT(cov["covariance"][0][0].get<double>(), 0.0);
  EXPECT_EQ(cov["normal_covariance"].size(), 3u);
  // The text form names the status and the curvatures.
  std::string text;
  ASSERT_EQ(test::RunCommand(test::CliPath() + " fit --points " + WriteCsv(dir), &text), 0) << text;
  EXPECT_NE(text.find("status      ok"), std::string::npos) << text;
  EXPECT_NE(text.find("elliptic"), std::string::npos) << text;
}

TEST(CliFit, AFitThatFailsIsAStatusWithExitOne) {
  const std::string dir = test::ScratchDir("cli_fit_status");
  WriteFileAtomic(dir + "/line.csv", "x,y,z\n0,0,1\n0.01,0,1\n0.02,0,1\n0.03,0,1\n0.04,0,1\n0.05,0,1\n0.06,0,1\n");
  const Json j = RunJson("--points " + dir + "/line.csv --json", 1);
  EXPECT_EQ(j["status"], "degenerate");
  WriteFileAtomic(dir + "/few.csv", "x,y,z\n0,0,1\n0.01,0,1\n");
  EXPECT_EQ(RunJson("--points " + dir + "/few.csv --json", 1)["status"], "too_few_points");
}

// Runs a command expected to fail with status 2 and returns its one line of output.
std::string ErrorLine(const std::string& args) {
  std::string out;
  EXPECT_EQ(test::RunCommand(test::CliPath() + " fit " + args, &out), 2) << out;
  EXPECT_EQ(out.find('\n'), out.size() - 1) << "not one line: " << out;
  EXPECT_EQ(out.rfind("error: ", 0), 0u) << out;
  return out;
}

TEST(CliFit, BadInputGivesOneLineNamingFileLineAndField) {
  const std::string dir = test::ScratchDir("cli_fit_errors");
  auto expect_all = [](const std::string& line, std::vector<std::string> parts) {
    for (const auto& p : parts) EXPECT_NE(line.find(p), std::string::npos) << p << " in: " << line;
  };
  WriteFileAtomic(dir + "/no_z.csv", "x,y,depth\n0,0,1\n");
  expect_all(ErrorLine("--points " + dir + "/no_z.csv"), {"no_z.csv", "z", "missing column"});
  WriteFileAtomic(dir + "/bad_number.csv", "x,y,z\n0,0,1\n0,abc,1\n");
  expect_all(ErrorLine("--points " + dir + "/bad_number.csv"),
             {"bad_number.csv:3:", "y", "expected a number", "abc"});
  WriteFileAtomic(dir + "/ragged.csv", "x,y,z\n0,0,1\n0,0\n");
  expect_all(ErrorLine("--points " + dir + "/ragged.csv"), {"ragged.csv:3:", "expected 3"});
  WriteFileAtomic(dir + "/no_z.ply",
                  "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                  "end_header\n0 0\n");
  expect_all(ErrorLine("--points " + dir + "/no_z.ply"), {"no_z.ply:3:", "vertex.z", "missing"});
  WriteFileAtomic(dir + "/short_line.ply",
                  "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
                  "property float z\nend_header\n0 0 1\n0 0\n");
  expect_all(ErrorLine("--points " + dir + "/short_line.ply"), {"short_line.ply:9:", "vertex.z"});
  WriteFileAtomic(dir + "/bad_format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n");
  expect_all(ErrorLine("--points " + dir + "/bad_format.ply"),
             {"bad_format.ply:2:", "format", "binary_little_endian"});
  expect_all(ErrorLine("--points " + WritePlyBinary(dir, true)),
             {"truncated.ply", "vertex 59", "end of file"});
  WriteFileAtomic(dir + "/bad.pcd", "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\n"
                                    "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0\n");
  expect_all(ErrorLine("--points " + dir + "/bad.pcd"), {"bad.pcd"});
  WriteFileAtomic(dir + "/points.xyz", "0 0 1\n");
  expect_all(ErrorLine("--points " + dir + "/points.xyz"), {"points.xyz", ".pcd, .ply or .csv"});
  expect_all(ErrorLine("--points " + dir + "/missing.csv"), {"missing.csv"});
  expect_all(ErrorLine(""), {"--points"});
  expect_all(ErrorLine("--points " + WriteCsv(dir) + " --center middle"), {"--center", "middle"});
  expect_all(ErrorLine("--points " + WriteCsv(dir) + " --center ray --anchor 0,1"),
             {"--anchor", "three finite numbers", "0,1"});
  expect_all(ErrorLine("--points " + WriteCsv(dir) + " --center ray --anchor 0,x,1"), {"--anchor"});
  expect_all(ErrorLine("--points " + WriteCsv(dir) + " --anchor 0,0,1"),
             {"--anchor", "only with --center ray"});
  expect_all(ErrorLine("--points " + WriteCsv(dir) + " --center ray --surface-order 5"),
             {"--surface-order", "2, 3 or 4", "5"});
  expect_all(ErrorLine("--points " + WriteCsv(dir) + " --surface-order 4"),
             {"--surface-order", "only with --center ray"});
  expect_all(ErrorLine("--points " + WriteCsv(dir) + " --center ray --ray-kernel -1"),
             {"ray_kernel_m"});
}

// --center ray --anchor: the vertex on the anchor's viewing ray (the accurate profile's model).
TEST(CliFit, RayCenterPutsTheVertexOnTheAnchorsRay) {
  const std::string dir = test::ScratchDir("cli_fit_ray");
  const Patch t = Truth();
  const Eigen::Vector3d a = 0.7 * t.c;  // On the ray through the true vertex.
  const Json j = RunJson("--points " + WriteCsv(dir) + " --json --center ray --anchor " +
                         Fixed(a.x()) + "," + Fixed(a.y()) + "," + Fixed(a.z()));
  ExpectTruth(j, 1e-6);
  const Eigen::Vector3d c(j["center"][0].get<double>(), j["center"][1].get<double>(),
                          j["center"][2].get<double>());
  EXPECT_LT((c - t.c).norm(), 1e-6);
  // Without an anchor the ray goes through the centroid: the vertex is near where it meets the
  // surface (a paraboloid with its vertex off the true one fits the points only approximately:
  // 12 um off here).
  const Json k = RunJson("--points " + WriteCsv(dir) + " --json --center ray");
  EXPECT_EQ(k["status"], "ok");
  const Eigen::Vector3d c2(k["center"][0].get<double>(), k["center"][1].get<double>(),
                           k["center"][2].get<double>());
  EXPECT_LT(std::abs(t.ImplicitWorld(c2)), 1e-4);
  // The accurate profile's fit: the quartic jet with its 3 cm kernel, also exact here, no LM.
  const Json q = RunJson("--points " + WriteCsv(dir) + " --json --center ray --surface-order 4 "
                         "--ray-kernel 0.03 --anchor " + Fixed(a.x()) + "," + Fixed(a.y()) + "," +
                         Fixed(a.z()));
  ExpectTruth(q, 1e-5);
  EXPECT_EQ(q["iterations"], 0);
}

// The reader on its own: the same points from every format.
TEST(PointFile, EveryFormatGivesTheSamePoints) {
  const std::string dir = test::ScratchDir("point_file_formats");
  const auto truth = TruthPoints();
  for (const std::string& path : {WriteCsv(dir), WritePlyAscii(dir), WritePlyBinary(dir), WritePcd(dir)}) {
    const PointFile f = ReadPointFile(path);
    ASSERT_EQ(f.points.size(), truth.size()) << path;
    const bool single = f.format == "pcd" || path.find("binary") != std::string::npos;
    for (size_t i = 0; i < truth.size(); ++i)
      ASSERT_LT((f.points[i] - truth[i]).norm(), single ? 1e-6 : 1e-15) << path << " " << i;
  }
  // Upper-case extensions and big-endian PLY.
  std::string be = "ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty double x\n"
                   "property double y\nproperty double z\nend_header\n";
  for (double v : {0.25, -0.5, 1.75}) {
    uint64_t u;
    std::memcpy(&u, &v, 8);
    for (int b = 7; b >= 0; --b) be.push_back(static_cast<char>((u >> (8 * b)) & 0xff));
  }
  const PointFile f = DecodePointFile(be, "BIG.PLY");
  ASSERT_EQ(f.points.size(), 1u);
  EXPECT_EQ(f.points[0], Eigen::Vector3d(0.25, -0.5, 1.75));
  // A vertex count the file cannot hold is refused before allocating.
  EXPECT_THROW(DecodePointFile("ply\nformat ascii 1.0\nelement vertex 999999999999\nproperty float x\n"
                               "property float y\nproperty float z\nend_header\n1 2 3\n", "huge.ply"),
               Error);
}

}  // namespace
}  // namespace trailpatch
