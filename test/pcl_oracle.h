// Our clouds as PCL clouds, for the tests and benchmarks that run PCL beside our code (PCL is
// the oracle in tests and the baseline in benchmarks; the library itself never converts).
#pragma once

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "trailpatch/sensor/organized_cloud.h"

namespace trailpatch::test {

// Organized (width x height), NaN points kept as NaN, is_dense false.
inline pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const OrganizedCloud& c) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr p(new pcl::PointCloud<pcl::PointXYZ>);
  p->width = c.width;
  p->height = c.height;
  p->is_dense = false;
  p->points.resize(c.points.size());
  for (size_t i = 0; i < c.points.size(); ++i)
    p->points[i] = pcl::PointXYZ(c.points[i].x(), c.points[i].y(), c.points[i].z());
  return p;
}

}  // namespace trailpatch::test
