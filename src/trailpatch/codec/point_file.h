// Unorganized point files for `trailpatch fit` (and anything else that takes a bag of points in
// the sensor's frame), read without PCL:
//   .pcd  any PCD our reader decodes (codec/pcd_codec.h: ascii, binary, binary_compressed, organized
//         or not); NaN / inf points (an organized cloud's "no return") are skipped and counted.
//   .ply  PLY 1.0, format ascii, binary_little_endian or binary_big_endian; the x, y, z
//         properties of the `vertex` element (any scalar type), every other property and element
//         (faces, colours, lists) skipped.
//   .csv  a header naming columns x, y and z (any order, extra columns ignored), one point a row;
//         '#' lines and blank lines are skipped.
// The format comes from the extension (case-insensitive). In .ply every coordinate must be a
// finite number; .csv rows with a NaN / inf coordinate are skipped and counted, like PCD points. Every problem is a trailpatch::Error "FILE:LINE: FIELD: what was expected"
// (binary PLY names the vertex index instead of a line).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

namespace trailpatch {

struct PointFile {
  std::string format;                   // "pcd", "ply" or "csv".
  std::vector<Eigen::Vector3d> points;  // [m] In file order, finite.
  size_t skipped_invalid = 0;           // PCD points and CSV rows with a NaN / inf coordinate.
};

PointFile ReadPointFile(const std::string& path);
// The same on a file held in memory; `name` (with its extension) says the format and appears in
// errors.
PointFile DecodePointFile(const std::string& bytes, const std::string& name);

}  // namespace trailpatch
