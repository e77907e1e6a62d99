// Point files for `trailpatch fit` (codec/point_file.h): CSV rows with a non-finite coordinate
// are skipped and counted, as PCD's NaN points are (the README's "fit skips non-finite points").
#include <gtest/gtest.h>

#include <string>

#include "formats_test_util.h"
#include "trailpatch/codec/point_file.h"

namespace trailpatch {
namespace {

TEST(PointFile, CsvSkipsAndCountsNonFiniteRowsLikePcd) {
  const PointFile csv =
      DecodePointFile("x,y,z\n0,0,1\n0,0,nan\ninf,0,1\n0.5,-0.25,2\n0,-inf,1\n", "p.csv");
  EXPECT_EQ(csv.format, "csv");
  ASSERT_EQ(csv.points.size(), 2u);
  EXPECT_EQ(csv.points[1].x(), 0.5);
  EXPECT_EQ(csv.points[1].y(), -0.25);
  EXPECT_EQ(csv.points[1].z(), 2.0);
  EXPECT_EQ(csv.skipped_invalid, 3u);

  // The same points as an ascii PCD: the same kept points and the same count.
  const PointFile pcd = DecodePointFile(
      "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 5\nHEIGHT 1\n"
      "POINTS 5\nDATA ascii\n0 0 1\n0 0 nan\ninf 0 1\n0.5 -0.25 2\n0 -inf 1\n",
      "p.pcd");
  EXPECT_EQ(pcd.points.size(), csv.points.size());
  EXPECT_EQ(pcd.skipped_invalid, csv.skipped_invalid);

  // A cell that is not a number is still an error naming the line and column, nan or not.
  EXPECT_ERROR_NAMES((void)DecodePointFile("x,y,z\n0,nan,abc\n", "q.csv"), "q.csv:2:",
                     "expected a number, got 'abc'");
}

}  // namespace
}  // namespace trailpatch
