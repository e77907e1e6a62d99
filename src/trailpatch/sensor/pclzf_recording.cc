// The ImageGrabber XML calibration, frame_<ts> names, and the PCLZF recording (a directory of
// frame_<ts>_depth.pclzf [+ frame_<ts>_rgb.pclzf, frame_<ts>.xml]).
#include <algorithm>
#include <cmath>
#include <memory>

#include "trailpatch/codec/xml.h"
#include "trailpatch/sensor/grabber_directory.h"
#include "trailpatch/sensor/pclzf.h"
#include "trailpatch/sensor/recording.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {

// ---------------------------------------------------------------------------------------------
// frame_<ts>.xml: PCL writes it with boost::property_tree, two top-level elements <rgb> and
// <depth>; read with the one XML reader (codec/xml.h).

namespace {

double ReadNumberTag(const XmlElement& section, const std::string& tag, const std::string& name,
                     bool positive) {
  const std::string field = section.name + "." + tag;
  const XmlElement* e = section.Child(tag);
  if (!e)
    ThrowError(name, section.line, field,
               "missing tag <" + tag + "> in <" + section.name + ">");
  double v = 0;
  if (!ParseDouble(e->text, &v) || !std::isfinite(v))
    ThrowError(name, e->line, field,
               "expected a number, got '" + std::string(Trim(e->text).substr(0, 40)) + "'");
  if (positive && !(v > 0))
    ThrowError(name, e->line, field, "expected a positive number, got " + FormatDouble(v));
  return v;
}

PclzfCameraParameters ReadCameraSection(const XmlElement& section, const std::string& name) {
  PclzfCameraParameters p;
  p.focal_length_x = ReadNumberTag(section, "focal_length_x", name, true);
  p.focal_length_y = ReadNumberTag(section, "focal_length_y", name, true);
  p.principal_point_x = ReadNumberTag(section, "principal_point_x", name, false);
  p.principal_point_y = ReadNumberTag(section, "principal_point_y", name, false);
  return p;
}

}  // namespace

Intrinsics PclzfCalibration::DepthIntrinsics(int width, int height) const {
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = depth.focal_length_x;
  k.fy = depth.focal_length_y;
  k.cx = depth.principal_point_x;
  k.cy = depth.principal_point_y;
  return k;
}

PclzfCalibration ParsePclzfCalibration(std::string_view text, const std::string& name) {
  const XmlElement top = ParseXmlElements(std::string(text), name);
  PclzfCalibration c;
  const XmlElement* depth = top.Child("depth");
  if (!depth)
    ThrowError(name, 0, "depth", "missing tag <depth> (expected PCL ImageGrabber calibration)");
  c.depth = ReadCameraSection(*depth, name);
  c.z_multiplication_factor = ReadNumberTag(*depth, "z_multiplication_factor", name, true);
  if (const XmlElement* rgb = top.Child("rgb")) {
    c.has_rgb = true;
    c.rgb = ReadCameraSection(*rgb, name);
  }
  return c;
}

PclzfCalibration ReadPclzfCalibration(const std::string& path) {
  return ParsePclzfCalibration(ReadFileToString(path), path);
}

// ---------------------------------------------------------------------------------------------

namespace {

bool Digits(std::string_view s, size_t pos, size_t n, int* out) {
  if (pos + n > s.size()) return false;
  int v = 0;
  for (size_t i = pos; i < pos + n; ++i) {
    if (s[i] < '0' || s[i] > '9') return false;
    v = v * 10 + (s[i] - '0');
  }
  *out = v;
  return true;
}

// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant's days_from_civil).
long long DaysFromCivil(long long y, unsigned m, unsigned d) {
  y -= m <= 2;
  const long long era = (y >= 0 ? y : y - 399) / 400;
  const unsigned yoe = static_cast<unsigned>(y - era * 400);
  const unsigned doy = (153 * (m > 2 ? m - 3 : m + 9) + 2) / 5 + d - 1;
  const unsigned doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + static_cast<long long>(doe) - 719468;
}

}  // namespace

bool ParseFrameTimestamp(std::string_view s, double* t_s, size_t* prefix_length) {
  if (!StartsWith(s, "frame_")) return false;
  int year, month, day, hour, minute, second;
  if (!Digits(s, 6, 4, &year) || !Digits(s, 10, 2, &month) || !Digits(s, 12, 2, &day) ||
      s.size() < 15 || s[14] != 'T' || !Digits(s, 15, 2, &hour) || !Digits(s, 17, 2, &minute) ||
      !Digits(s, 19, 2, &second))
    return false;
  static const int kDays[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (month < 1 || month > 12 || day < 1 || day > kDays[month - 1] || hour > 23 || minute > 59 ||
      second > 60)
    return false;
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  if (month == 2 && day == 29 && !leap) return false;
  size_t pos = 21;
  double fraction = 0.0;
  if (pos < s.size() && s[pos] == '.' && pos + 1 < s.size() && s[pos + 1] >= '0' &&
      s[pos + 1] <= '9') {
    ++pos;
    double scale = 0.1;
    while (pos < s.size() && s[pos] >= '0' && s[pos] <= '9') {
      fraction += (s[pos] - '0') * scale;
      scale *= 0.1;
      ++pos;
    }
  }
  const long long secs = DaysFromCivil(year, month, day) * 86400LL + hour * 3600LL +
                         minute * 60LL + second;
  *t_s = static_cast<double>(secs) + fraction;
  if (prefix_length) *prefix_length = pos;
  return true;
}

// ---------------------------------------------------------------------------------------------

namespace {

class PclzfRecording : public Recording {
 public:
  PclzfRecording(const std::string& path, const RecordingOptions& options)
      : Recording(path, options) {
    frames_ = ListGrabberFrames(path_, {".pclzf"});
    // The recording's size from the first frame's header; its intrinsics from its XML.
    const FrameEntry& first = frames_.front();
    const std::string bytes = ReadFileToString(first.depth_file);
    const PclzfHeader h = ParsePclzfHeader(reinterpret_cast<const uint8_t*>(bytes.data()),
                                           bytes.size(), first.depth_file);
    if (h.type != "depth16")
      ThrowError(first.depth_file, 0, "type", "expected a depth16 image, got '" + h.type + "'");
    sensor_ = "PCL ImageGrabber (PCLZF)";
    ReadGrabberCalibration(first, static_cast<int>(h.width), static_cast<int>(h.height),
                           &intrinsics_, &depth_scale_m_, &sensor_);
    ThrowIfInvalid(intrinsics_, "depth", first.calib_file);
    ValidateEntries(path_);
  }

  std::string format() const override { return "pclzf"; }

 protected:
  void Decode(size_t i, Frame* frame) const override {
    const FrameEntry& e = BeginFrame(i, frame);
    frame->depth_scale_m = depth_scale_m_;
    DecodeGrabberFrame(e, i, ReadPclzfDepth, ReadPclzfRgb, frame);
  }
};

}  // namespace

std::unique_ptr<Recording> OpenPclzfRecording(const std::string& path,
                                              const RecordingOptions& options) {
  return std::make_unique<PclzfRecording>(path, options);
}

}  // namespace trailpatch
