// PCD point cloud files (PCL's format, v0.6/v0.7), read without PCL: DATA ascii, binary and
// binary_compressed (LZF, fields stored one after the other). Points need x y z (float32 or
// float64); rgb / rgba (4 bytes, packed 0x00RRGGBB, alpha in the top byte) is optional; other
// fields are skipped. WIDTH x HEIGHT with HEIGHT > 1 is an organized cloud (row-major, NaN where
// the sensor had no return), the depth-camera form the paper's pipeline starts from (Step 1).
//
// Every problem is a trailpatch::Error naming the file, the header line or field, and what was
// expected; sizes are checked against the bytes present before anything is allocated.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "trailpatch/codec/image.h"

namespace trailpatch {

struct PcdField {
  std::string name;
  int size = 4;       // [bytes] per element: 1, 2, 4 or 8.
  char type = 'F';    // 'F' float, 'U' unsigned, 'I' signed.
  int count = 1;      // Elements per point.
  size_t offset = 0;  // [bytes] Offset of the field inside one binary point record.
};

struct PcdHeader {
  std::string version;  // "0.7", "0.6" or "" when the VERSION line is absent.
  std::vector<PcdField> fields;
  int width = 0;         // [points]
  int height = 0;        // [points] 1 for an unorganized cloud.
  uint64_t points = 0;   // width * height.
  Eigen::Vector3d viewpoint_origin = Eigen::Vector3d::Zero();                    // [m]
  Eigen::Quaterniond viewpoint_orientation = Eigen::Quaterniond::Identity();     // VIEWPOINT qw qx qy qz
  std::string data;      // "ascii", "binary" or "binary_compressed".
  size_t point_size = 0;   // [bytes] Sum of size * count over the fields.
  size_t data_offset = 0;  // [bytes] First byte after the DATA line.
  long data_line = 0;      // 1-based line of the DATA line (ascii point i is on data_line + 1 + i).
  // 1-based lines of the FIELDS, SIZE, TYPE and COUNT lines (0 when absent), for errors about
  // what they declared.
  long fields_line = 0, size_line = 0, type_line = 0, count_line = 0;

  int FieldIndex(const std::string& name) const;  // -1 when absent.
};

// Parses the header up to and including the DATA line.
PcdHeader ParsePcdHeader(const uint8_t* data, size_t size, const std::string& name);

struct PcdCloud {
  int width = 0;
  int height = 0;
  bool organized = false;               // height > 1
  std::vector<Eigen::Vector3f> points;  // Row-major, as stored: NaN where invalid. [m]
  bool has_rgb = false;
  std::vector<Rgb8> rgb;                // Same size as points when has_rgb.
  Eigen::Vector3d viewpoint_origin = Eigen::Vector3d::Zero();
  Eigen::Quaterniond viewpoint_orientation = Eigen::Quaterniond::Identity();

  size_t size() const { return points.size(); }
};

// The fuzzable entry point: decodes a whole PCD file held in memory.
PcdCloud DecodePcd(const uint8_t* data, size_t size, const std::string& name);
PcdCloud ReadPcd(const std::string& path);
// The same into an existing cloud, reusing its memory (reading frame after frame). On Error,
// *out is left in an unspecified but valid state.
void DecodePcd(const uint8_t* data, size_t size, const std::string& name, PcdCloud* out);
void ReadPcd(const std::string& path, PcdCloud* out);

// Depth image of an organized cloud: z per pixel, NaN stays NaN (so do z <= 0 and inf).
DepthImage PcdDepth(const PcdCloud& cloud);
// The colours as an image (organized clouds with rgb; empty otherwise).
RgbImage PcdRgb(const PcdCloud& cloud);

}  // namespace trailpatch
