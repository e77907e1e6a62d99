// JSON files: parse errors name the file and line; typed field access names the field and what
// was expected; writing is atomic and deterministic (keys sorted, fixed number formatting).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "trailpatch/util/atomic_file.h"

namespace trailpatch {

using Json = nlohmann::json;

// Parses `path`; throws Error "path:LINE: invalid JSON: ..." on a syntax error.
Json ReadJsonFile(const std::string& path);
Json ParseJson(const std::string& text, const std::string& source_name);

// Two-space indented, sorted keys (nlohmann::json keeps keys ordered), trailing newline.
std::string DumpJson(const Json& j);
void WriteJsonFile(const std::string& path, const Json& j, const AtomicWriteOptions& options = {});

// A cursor into a JSON document that remembers where it is ("intrinsics.fx") so every error can
// name the file and the field.
class JsonReader {
 public:
  JsonReader(const Json& j, std::string file, std::string field = "")
      : j_(&j), file_(std::move(file)), field_(std::move(field)) {}

  bool Has(const std::string& key) const;
  JsonReader operator[](const std::string& key) const;  // Throws if missing.
  JsonReader At(size_t index) const;
  size_t Size() const;  // Array length; throws if not an array.

  double Number() const;
  long long Integer() const;
  std::string String() const;
  bool Bool() const;
  std::vector<double> Numbers(size_t expected_size) const;  // 0 = any length.

  double Number(const std::string& key, double fallback) const;
  std::string String(const std::string& key, const std::string& fallback) const;

  // Throws naming the first key of this object that is not in `allowed`.
  void RejectUnknownKeys(const std::vector<std::string>& allowed) const;

  [[noreturn]] void Fail(const std::string& what) const;
  const Json& json() const { return *j_; }
  const std::string& field() const { return field_; }
  const std::string& file() const { return file_; }

 private:
  const Json* j_;
  std::string file_;
  std::string field_;
};

// Option readers: set *v from `key` when the object has it (errors name the field); a uint64_t
// must be non-negative.
void GetIfPresent(const JsonReader& j, const char* key, double* v);
void GetIfPresent(const JsonReader& j, const char* key, int* v);
void GetIfPresent(const JsonReader& j, const char* key, uint64_t* v);
void GetIfPresent(const JsonReader& j, const char* key, bool* v);

}  // namespace trailpatch
