#include "trailpatch/annotation/cvat.h"

#include <algorithm>
#include <cctype>
#include <climits>
#include <map>
#include <numeric>
#include <set>

#include "trailpatch/codec/xml.h"
#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool FootFromLabel(const std::string& label, Foot* foot) {
  const std::string l = Lower(label);
  const bool left = l.find("left") != std::string::npos || l == "l";
  const bool right = l.find("right") != std::string::npos || l == "r";
  if (left == right) return false;
  *foot = left ? Foot::kLeft : Foot::kRight;
  return true;
}

class Importer {
 public:
  Importer(const std::string& source, const CvatImportOptions& o) : source_(source), o_(o) {}

  void Warn(long line, const std::string& what) {
    result_.warnings.push_back(FormatLocation(source_, line, "", what));
  }
  void Skip(long line, const std::string& what) {
    Warn(line, what + "; skipped");
    ++result_.skipped;
  }

  // One clicked point shape. `label` is the track's or the shape's.
  void AddShape(const XmlElement& shape, const std::string& label, long long cvat_frame) {
    const std::string* pts = shape.Attribute("points");
    if (!pts) return Skip(shape.line, "<points> without a points attribute");
    const std::vector<std::string> list = Split(*pts, ';');
    if (list.size() != 1)
      return Skip(shape.line, "points=\"" + *pts + "\" has " + std::to_string(list.size()) +
                                  " points, expected one click");
    const std::vector<std::string> xy = Split(list[0], ',');
    double u = 0, v = 0;
    if (xy.size() != 2 || !ParseDouble(Trim(xy[0]), &u) || !ParseDouble(Trim(xy[1]), &v) ||
        !std::isfinite(u) || !std::isfinite(v))
      return Skip(shape.line, "points=\"" + *pts + "\": expected \"x,y\" with two numbers");
    Footstep f;
    if (cvat_frame > LLONG_MAX - std::max(0LL, o_.frame_offset))
      return Skip(shape.line, "frame number overflows");
    f.frame = cvat_frame + o_.frame_offset;
    // CVAT's points are in image pixels whose top-left corner is (0, 0); ours have pixel centres
    // at integers, so (0.5, 0.5) in CVAT is the centre of our pixel (0, 0).
    f.pixel = Eigen::Vector2d(u - 0.5, v - 0.5);
    f.subject = o_.subject;
    f.trail = o_.trail;
    f.pass = o_.pass;
    bool foot_known = FootFromLabel(label, &f.foot);
    for (const XmlElement* a : shape.Children("attribute")) {
      const std::string* name = a->Attribute("name");
      if (!name) return Skip(a->line, "<attribute> without a name");
      const std::string key = Lower(*name);
      const std::string value(Trim(a->text));
      if (key == "foot") {
        if (value.empty()) continue;
        if (!ParseFoot(value, &f.foot))
          return Skip(a->line, "attribute foot=\"" + value + "\": expected left or right");
        foot_known = true;
      } else if (key == "subject" || key == "person") {
        if (!value.empty()) f.subject = value;
      } else if (key == "trail") {
        if (!value.empty()) f.trail = value;
      } else if (key == "pass") {
        long long p = 0;
        if (!ParseInt(value, &p) || p < 0 || p > INT_MAX)
          return Skip(a->line, "attribute pass=\"" + value + "\": expected an integer >= 0");
        f.pass = static_cast<int>(p);
      } else if (key == "note" || key == "comment") {
        f.note = value;
      } else if (unknown_attributes_.insert(*name).second) {
        Warn(a->line, "attribute \"" + *name + "\" is not used (known: foot, subject, trail, pass, note)");
      }
    }
    if (!foot_known) {
      f.foot = Foot::kUnknown;
      Warn(shape.line, "label \"" + label + "\" and attributes give no foot: foot is unknown");
    }
    result_.footsteps.push_back(std::move(f));
    result_.source_lines.push_back(shape.line);
  }

  long long FrameAttribute(const XmlElement& e, const char* key, bool* ok) {
    const std::string* s = e.Attribute(key);
    long long v = 0;
    *ok = s && ParseInt(*s, &v) && v >= 0;
    if (!*ok) Skip(e.line, std::string("<") + e.name + ">: expected " + key + "=\"N\" (N >= 0)");
    return v;
  }

  void Track(const XmlElement& track) {
    const std::string* label = track.Attribute("label");
    for (const XmlElement& shape : track.children) {
      if (shape.name == "attribute") continue;
      if (shape.name != "points") {
        ++non_point_[shape.name];
        continue;
      }
      const std::string* keyframe = shape.Attribute("keyframe");
      const std::string* outside = shape.Attribute("outside");
      // Issue 5: keyframe="1" and outside="0" are the clicks; interpolated shapes are not.
      if (!keyframe || *keyframe != "1" || (outside && *outside != "0")) continue;
      bool ok = false;
      const long long frame = FrameAttribute(shape, "frame", &ok);
      if (!ok) continue;
      AddShape(shape, label ? *label : "", frame);
    }
  }

  void Image(const XmlElement& image) {
    bool ok = false;
    const long long frame = FrameAttribute(image, "id", &ok);
    if (!ok) return;
    for (const XmlElement& shape : image.children) {
      if (shape.name != "points") {
        if (shape.name != "tag") ++non_point_[shape.name];
        continue;
      }
      const std::string* label = shape.Attribute("label");
      AddShape(shape, label ? *label : "", frame);
    }
  }

  void CheckSize(const XmlElement& root) {
    if (o_.expected_width <= 0) return;
    const XmlElement* meta = root.Child("meta");
    const XmlElement* task = meta ? meta->Child("task") : nullptr;
    if (!task && meta) task = meta->Child("job");
    const XmlElement* size = task ? task->Child("original_size") : nullptr;
    if (!size) return;
    const XmlElement* w = size->Child("width");
    const XmlElement* h = size->Child("height");
    long long wv = 0, hv = 0;
    if (!w || !h || !ParseInt(Trim(w->text), &wv) || !ParseInt(Trim(h->text), &hv))
      ThrowError(source_, size->line, "original_size", "expected <width>N</width><height>N</height>");
    if (wv != o_.expected_width || hv != o_.expected_height)
      ThrowError(source_, size->line, "original_size",
                 "the CVAT task's images are " + std::to_string(wv) + "x" + std::to_string(hv) +
                     " but the recording's are " + std::to_string(o_.expected_width) + "x" +
                     std::to_string(o_.expected_height) +
                     ": annotate the recording's own RGB frames");
  }

  ImportResult Run(const XmlElement& root) {
    if (root.name != "annotations")
      ThrowError(source_, root.line, "XML",
                 "expected a CVAT export (root element <annotations>), got <" + root.name + ">");
    if (const XmlElement* version = root.Child("version")) {
      const std::string v(Trim(version->text));
      if (v != "1.1") Warn(version->line, "CVAT format version " + v + " (this reader knows 1.1)");
    }
    CheckSize(root);
    int tracks = 0, images = 0;
    for (const XmlElement& e : root.children) {
      if (e.name == "track") {
        ++tracks;
        Track(e);
      } else if (e.name == "image") {
        ++images;
        Image(e);
      }
    }
    if (tracks == 0 && images == 0)
      Warn(root.line, "no <track> or <image> elements: nothing to import");
    for (const auto& [name, count] : non_point_) {
      Warn(0, std::to_string(count) + " <" + name + "> shapes are not points; skipped");
      result_.skipped += count;
    }
    // Deterministic order: by frame, then as in the file.
    std::vector<size_t> order(result_.footsteps.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return result_.footsteps[a].frame < result_.footsteps[b].frame;
    });
    ImportResult sorted;
    sorted.warnings = std::move(result_.warnings);
    sorted.skipped = result_.skipped;
    for (size_t i : order) {
      sorted.footsteps.push_back(std::move(result_.footsteps[i]));
      sorted.source_lines.push_back(result_.source_lines[i]);
    }
    return sorted;
  }

 private:
  const std::string& source_;
  const CvatImportOptions& o_;
  ImportResult result_;
  std::set<std::string> unknown_attributes_;
  std::map<std::string, int> non_point_;
};

}  // namespace

bool CvatImportOptions::Check(std::string* why) const {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  if (pass < 0) return fail("pass must be >= 0");
  if (expected_width < 0 || expected_height < 0) return fail("expected size must be >= 0");
  return true;
}

ImportResult ImportCvatXml(const std::string& text, const std::string& source_name,
                           const CvatImportOptions& options) {
  ThrowIfInvalid(options, "CVAT import options", source_name);
  const XmlElement root = ParseXml(text, source_name);
  return Importer(source_name, options).Run(root);
}

ImportResult ImportCvatFile(const std::string& path, const CvatImportOptions& options) {
  return ImportCvatXml(ReadFileToString(path), path, options);
}

}  // namespace trailpatch
