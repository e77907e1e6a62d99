#include "trailpatch/annotation/annotation.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <cctype>
#include <climits>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <map>

#include "trailpatch/util/atomic_file.h"
#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

// Where things are in the text, so that every schema error names a line: nlohmann::json keeps no
// positions. `keys` holds the 1-based line of each key of the top-level object and of the objects
// directly inside it ("annotator", "recording", "recording.content_hash"), `footsteps` the line on
// which each element of the top-level "footsteps" array starts. `text` must already have parsed as
// JSON (so it is well formed and this scanner can stay simple).
struct SourceLines {
  std::map<std::string, long> keys;
  std::vector<long> footsteps;
};

SourceLines ScanSourceLines(const std::string& text) {
  struct Open {
    bool object;
    bool plain;  // This container and all around it are objects (no array on the way).
    std::string path;
  };
  SourceLines out;
  std::vector<Open> stack;
  std::string pending_key;  // Path of the key whose value comes next.
  bool expect_element = false;
  long line = 1;
  auto in_footsteps = [&] {
    return stack.size() == 2 && !stack.back().object && stack.back().path == "footsteps";
  };
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r') continue;
    if (expect_element && c != ']') {
      out.footsteps.push_back(line);
      expect_element = false;
    }
    if (c == '"') {
      const long string_line = line;
      std::string s;
      size_t j = i + 1;
      for (; j < text.size() && text[j] != '"'; ++j) {
        if (text[j] == '\\') ++j;  // Skip the escaped character (keys we look for have none).
        else s += text[j];
      }
      i = j;
      if (stack.empty() || !stack.back().object) continue;
      size_t k = j + 1;
      long after = line;
      while (k < text.size() && std::isspace(static_cast<unsigned char>(text[k]))) {
        if (text[k] == '\n') ++after;
        ++k;
      }
      if (k < text.size() && text[k] == ':') {  // A key, not a string value.
        pending_key = stack.back().path.empty() ? s : stack.back().path + "." + s;
        if (stack.back().plain && stack.size() <= 2) out.keys.emplace(pending_key, string_line);
        line = after;
        i = k;
      }
      continue;
    }
    if (c == '{' || c == '[') {
      const bool parent_plain = stack.empty() || stack.back().plain;
      const bool parent_object = stack.empty() || stack.back().object;
      stack.push_back({c == '{', parent_plain && parent_object && c == '{',
                       parent_object ? pending_key : std::string()});
      pending_key.clear();
      if (in_footsteps()) expect_element = true;
      continue;
    }
    if (c == '}' || c == ']') {
      if (!stack.empty()) stack.pop_back();
      expect_element = false;
      continue;
    }
    if (c == ',' && in_footsteps()) expect_element = true;
  }
  return out;
}

bool IsSha256Hash(const std::string& s) {
  if (s.size() != 7 + 64 || s.compare(0, 7, "sha256:") != 0) return false;
  for (size_t i = 7; i < s.size(); ++i)
    if (!std::isxdigit(static_cast<unsigned char>(s[i]))) return false;
  return true;
}

Footstep ParseFootstep(const JsonReader& r) {
  static const std::vector<std::string> kKeys = {"id",   "frame", "timestamp", "pixel", "subject",
                                                 "trail", "pass", "foot",      "note",  "video"};
  r.RejectUnknownKeys(kKeys);
  Footstep f;
  const long long frame = r["frame"].Integer();
  if (frame < 0) r["frame"].Fail("expected a frame index >= 0, got " + std::to_string(frame));
  f.frame = frame;
  f.timestamp_s = r["timestamp"].Number();
  const std::vector<double> px = r["pixel"].Numbers(2);
  f.pixel = Eigen::Vector2d(px[0], px[1]);
  f.subject = r["subject"].String();
  f.trail = r["trail"].String();
  const long long pass = r["pass"].Integer();
  if (pass < 0 || pass > INT_MAX) r["pass"].Fail("expected a pass number >= 0");
  f.pass = static_cast<int>(pass);
  const std::string foot = r["foot"].String();
  if (!ParseFoot(foot, &f.foot)) r["foot"].Fail("expected \"left\", \"right\" or \"unknown\", got \"" + foot + "\"");
  f.note = r.String("note", "");
  if (r.Has("video")) {
    const JsonReader v = r["video"];
    v.RejectUnknownKeys({"file", "frame"});
    VideoRef ref;
    ref.file = v["file"].String();
    ref.frame = v["frame"].Integer();
    if (ref.frame < 0) v["frame"].Fail("expected a video frame >= 0");
    f.video = ref;
  }
  return f;
}

}  // namespace

const char* FootName(Foot foot) {
  switch (foot) {
    case Foot::kLeft: return "left";
    case Foot::kRight: return "right";
    case Foot::kUnknown: return "unknown";
  }
  return "unknown";
}

bool ParseFoot(const std::string& name, Foot* foot) {
  std::string s;
  for (char c : name) s += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (s == "left" || s == "l") *foot = Foot::kLeft;
  else if (s == "right" || s == "r") *foot = Foot::kRight;
  else if (s == "unknown" || s == "?") *foot = Foot::kUnknown;
  else return false;
  return true;
}

bool Footstep::operator==(const Footstep& o) const {
  return id == o.id && frame == o.frame && timestamp_s == o.timestamp_s && pixel == o.pixel &&
         subject == o.subject && trail == o.trail && pass == o.pass && foot == o.foot &&
         note == o.note && video == o.video;
}

const Footstep* AnnotationFile::Find(int id) const {
  for (const auto& f : footsteps)
    if (f.id == id) return &f;
  return nullptr;
}

int AnnotationFile::MaxId() const {
  int m = 0;
  for (const auto& f : footsteps) m = std::max(m, f.id);
  return m;
}

Json FootstepToJson(const Footstep& f) {
  Json j = {{"id", f.id},
            {"frame", f.frame},
            {"timestamp", f.timestamp_s},
            {"pixel", {f.pixel.x(), f.pixel.y()}},
            {"subject", f.subject},
            {"trail", f.trail},
            {"pass", f.pass},
            {"foot", FootName(f.foot)},
            {"note", f.note}};
  if (f.video) j["video"] = {{"file", f.video->file}, {"frame", f.video->frame}};
  return j;
}

Json AnnotationToJson(const AnnotationFile& a) {
  std::vector<const Footstep*> order;
  for (const auto& f : a.footsteps) order.push_back(&f);
  std::stable_sort(order.begin(), order.end(),
                   [](const Footstep* x, const Footstep* y) { return x->id < y->id; });
  Json steps = Json::array();
  for (const Footstep* f : order) steps.push_back(FootstepToJson(*f));
  return {{"schema_version", a.schema_version},
          {"recording", {{"path", a.recording.path}, {"content_hash", a.recording.content_hash}}},
          {"annotator", a.annotator},
          {"created", a.created},
          {"modified", a.modified},
          {"footsteps", steps}};
}

std::string AnnotationToText(const AnnotationFile& a) { return DumpJson(AnnotationToJson(a)); }

AnnotationFile ParseAnnotation(const std::string& text, const std::string& source_name) {
  const Json j = ParseJson(text, source_name);
  const JsonReader r(j, source_name);
  if (!j.is_object()) r.Fail("expected a JSON object (a trailpatch annotation file)");
  const SourceLines lines = ScanSourceLines(text);
  // A reader of the top-level object whose errors name the line of `key` ("recording.path").
  auto at = [&](const std::string& key) {
    const auto it = lines.keys.find(key);
    return JsonReader(j, it == lines.keys.end() ? source_name
                                                : source_name + ":" + std::to_string(it->second));
  };
  // Unknown keys named with their line (the first one, as JsonReader::RejectUnknownKeys would).
  auto reject_unknown = [&](const Json& object, const std::string& prefix,
                            const std::vector<std::string>& allowed) {
    for (auto it = object.begin(); it != object.end(); ++it)
      if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end()) {
        const JsonReader where = at(prefix + it.key());
        (prefix.empty() ? where : where[prefix.substr(0, prefix.size() - 1)])
            .RejectUnknownKeys(allowed);
      }
  };
  AnnotationFile a;
  // The version first: a newer file's other keys are not ours to judge.
  const long long version = at("schema_version")["schema_version"].Integer();
  if (version != kAnnotationSchemaVersion)
    at("schema_version")["schema_version"].Fail("this trailpatch reads schema_version " +
                                                std::to_string(kAnnotationSchemaVersion) +
                                                ", the file has " + std::to_string(version));
  reject_unknown(j, "", {"schema_version", "recording", "annotator", "created", "modified", "footsteps"});
  const JsonReader rec = at("recording")["recording"];
  if (!rec.json().is_object()) rec.Fail("expected an object {\"path\", \"content_hash\"}");
  reject_unknown(rec.json(), "recording.", {"path", "content_hash"});
  const JsonReader path = at("recording.path")["recording"]["path"];
  a.recording.path = path.String();
  if (a.recording.path.empty()) path.Fail("expected the recording folder, got an empty string");
  const JsonReader hash = at("recording.content_hash")["recording"]["content_hash"];
  a.recording.content_hash = hash.String();
  if (!IsSha256Hash(a.recording.content_hash))
    hash.Fail("expected \"sha256:\" and 64 hex digits, got \"" + a.recording.content_hash + "\"");
  a.annotator = at("annotator")["annotator"].String();
  for (auto [key, value] : {std::pair{"created", &a.created}, std::pair{"modified", &a.modified}}) {
    const JsonReader t = at(key)[key];
    *value = t.String();
    if (!IsIso8601Utc(*value))
      t.Fail("expected an ISO-8601 UTC time such as 2014-05-31T12:00:00Z, got \"" + *value + "\"");
  }

  const JsonReader steps = at("footsteps")["footsteps"];
  const size_t n = steps.Size();
  std::map<int, size_t> index_of_id;
  a.footsteps.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const std::string where =
        source_name + (i < lines.footsteps.size() ? ":" + std::to_string(lines.footsteps[i]) : "");
    const std::string base = "footsteps[" + std::to_string(i) + "]";
    const JsonReader plain(steps.At(i).json(), where, base);
    if (!plain.json().is_object()) plain.Fail("expected an object (a footstep)");
    const long long id = plain["id"].Integer();
    if (id < 1 || id > INT_MAX) plain["id"].Fail("expected an id >= 1, got " + std::to_string(id));
    const JsonReader fr(plain.json(), where, base + " (id " + std::to_string(id) + ")");
    Footstep f = ParseFootstep(fr);
    f.id = static_cast<int>(id);
    const auto [it, inserted] = index_of_id.emplace(f.id, i);
    if (!inserted)
      fr["id"].Fail("id " + std::to_string(id) + " is used twice (also footsteps[" +
                    std::to_string(it->second) + "])");
    a.footsteps.push_back(std::move(f));
  }
  std::stable_sort(a.footsteps.begin(), a.footsteps.end(),
                   [](const Footstep& x, const Footstep& y) { return x.id < y.id; });
  return a;
}

AnnotationFile LoadAnnotationFile(const std::string& path) {
  return ParseAnnotation(ReadFileToString(path), path);
}

void SaveAnnotationFile(const std::string& path, const AnnotationFile& a) {
  const std::string text = AnnotationToText(a);
  // The backup is made atomic too: a hard link to the current file renamed onto PATH.bak, so a
  // kill at any moment leaves PATH.bak either the old backup or the complete previous version
  // (WriteFileAtomic's keep_backup copies, and a kill mid-copy would leave a truncated .bak).
  // Where hard links are not possible we fall back to that copy.
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) {
    const std::string tmp = path + ".bak.tmp" + std::to_string(::getpid());
    std::remove(tmp.c_str());
    if (::link(path.c_str(), tmp.c_str()) == 0) {
      if (std::rename(tmp.c_str(), (path + ".bak").c_str()) != 0) {
        std::remove(tmp.c_str());
        ThrowError(path + ".bak", std::string("cannot write backup: ") + std::strerror(errno));
      }
      WriteFileAtomic(path, text);
      return;
    }
  }
  WriteFileAtomic(path, text, {.keep_backup = true});
}

std::string ResolveRecordingPath(const std::string& annotation_path, const RecordingRef& ref) {
  namespace fs = std::filesystem;
  const fs::path p(ref.path);
  if (p.is_absolute()) return p.lexically_normal().string();
  const fs::path base = fs::path(annotation_path).parent_path();
  return (base / p).lexically_normal().string();
}

std::string RecordingPathForFile(const std::string& annotation_path,
                                 const std::string& recording_path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path rec = fs::absolute(recording_path, ec).lexically_normal();
  if (ec) return recording_path;
  const fs::path dir = fs::absolute(annotation_path, ec).parent_path().lexically_normal();
  if (ec) return rec.string();
  const fs::path rel = rec.lexically_relative(dir);
  if (rel.empty()) return rec.string();
  std::string s = rel.string();
  while (!s.empty() && s.back() == '/') s.pop_back();
  return s.empty() ? "." : s;
}

std::string NowUtcIso8601() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

bool IsIso8601Utc(const std::string& s) {
  // YYYY-MM-DDThh:mm:ss[.f+]Z
  static const char kPattern[] = "dddd-dd-ddTdd:dd:dd";
  if (s.size() < 20) return false;
  for (size_t i = 0; i < sizeof(kPattern) - 1; ++i) {
    const char p = kPattern[i];
    if (p == 'd' ? !std::isdigit(static_cast<unsigned char>(s[i])) : s[i] != p) return false;
  }
  size_t i = 19;
  if (s[i] == '.') {
    ++i;
    const size_t start = i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
    if (i == start) return false;
  }
  if (i + 1 != s.size() || s[i] != 'Z') return false;
  const int month = std::stoi(s.substr(5, 2)), day = std::stoi(s.substr(8, 2));
  const int hour = std::stoi(s.substr(11, 2)), minute = std::stoi(s.substr(14, 2));
  const int second = std::stoi(s.substr(17, 2));
  return month >= 1 && month <= 12 && day >= 1 && day <= 31 && hour <= 23 && minute <= 59 &&
         second <= 60;
}

}  // namespace trailpatch
