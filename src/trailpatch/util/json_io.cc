#include "trailpatch/util/json_io.h"

#include <algorithm>
#include <cmath>

#include "trailpatch/util/error.h"

namespace trailpatch {
namespace {

long LineOfByte(const std::string& text, size_t byte) {
  byte = std::min(byte, text.size());
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + byte, '\n'));
}

}  // namespace

Json ParseJson(const std::string& text, const std::string& source_name) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte is 1-based and points just past the offending character.
    const size_t byte = e.byte > 0 ? e.byte - 1 : 0;
    std::string what = e.what();
    const auto pos = what.find("parse error");
    if (pos != std::string::npos) what = what.substr(pos);
    ThrowError(source_name, LineOfByte(text, byte), "", "invalid JSON: " + what);
  } catch (const Json::exception& e) {
    // E.g. out_of_range 406 for a number like 1e400 (found by fuzz_json).
    ThrowError(source_name, "invalid JSON: " + std::string(e.what()));
  }
}

Json ReadJsonFile(const std::string& path) { return ParseJson(ReadFileToString(path), path); }

std::string DumpJson(const Json& j) { return j.dump(2) + "\n"; }

void WriteJsonFile(const std::string& path, const Json& j, const AtomicWriteOptions& options) {
  WriteFileAtomic(path, DumpJson(j), options);
}

void JsonReader::Fail(const std::string& what) const {
  ThrowError(file_, 0, field_.empty() ? "(top level)" : field_, what);
}

bool JsonReader::Has(const std::string& key) const {
  return j_->is_object() && j_->contains(key);
}

JsonReader JsonReader::operator[](const std::string& key) const {
  if (!j_->is_object()) Fail("expected an object");
  const auto it = j_->find(key);
  const std::string child = field_.empty() ? key : field_ + "." + key;
  if (it == j_->end()) ThrowError(file_, 0, child, "missing required field");
  return JsonReader(*it, file_, child);
}

JsonReader JsonReader::At(size_t index) const {
  if (!j_->is_array()) Fail("expected an array");
  if (index >= j_->size()) Fail("index " + std::to_string(index) + " out of range");
  return JsonReader((*j_)[index], file_, field_ + "[" + std::to_string(index) + "]");
}

size_t JsonReader::Size() const {
  if (!j_->is_array()) Fail("expected an array");
  return j_->size();
}

double JsonReader::Number() const {
  if (!j_->is_number()) Fail("expected a number, got " + std::string(j_->type_name()));
  const double v = j_->get<double>();
  if (!std::isfinite(v)) Fail("expected a finite number");
  return v;
}

long long JsonReader::Integer() const {
  if (!j_->is_number_integer()) Fail("expected an integer, got " + j_->dump());
  return j_->get<long long>();
}

std::string JsonReader::String() const {
  if (!j_->is_string()) Fail("expected a string, got " + std::string(j_->type_name()));
  return j_->get<std::string>();
}

bool JsonReader::Bool() const {
  if (!j_->is_boolean()) Fail("expected true or false, got " + std::string(j_->type_name()));
  return j_->get<bool>();
}

std::vector<double> JsonReader::Numbers(size_t expected_size) const {
  const size_t n = Size();
  if (expected_size != 0 && n != expected_size)
    Fail("expected an array of " + std::to_string(expected_size) + " numbers, got " +
         std::to_string(n));
  std::vector<double> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = At(i).Number();
  return out;
}

double JsonReader::Number(const std::string& key, double fallback) const {
  return Has(key) ? (*this)[key].Number() : fallback;
}

std::string JsonReader::String(const std::string& key, const std::string& fallback) const {
  return Has(key) ? (*this)[key].String() : fallback;
}

void JsonReader::RejectUnknownKeys(const std::vector<std::string>& allowed) const {
  if (!j_->is_object()) Fail("expected an object");
  for (auto it = j_->begin(); it != j_->end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      ThrowError(file_, 0, field_.empty() ? it.key() : field_ + "." + it.key(),
                 "unknown key (expected one of: " + list + ")");
    }
  }
}

void GetIfPresent(const JsonReader& j, const char* key, double* v) {
  if (j.Has(key)) *v = j[key].Number();
}
void GetIfPresent(const JsonReader& j, const char* key, int* v) {
  if (j.Has(key)) *v = static_cast<int>(j[key].Integer());
}
void GetIfPresent(const JsonReader& j, const char* key, uint64_t* v) {
  if (!j.Has(key)) return;
  const long long x = j[key].Integer();
  if (x < 0) j[key].Fail("expected a non-negative integer");
  *v = static_cast<uint64_t>(x);
}
void GetIfPresent(const JsonReader& j, const char* key, bool* v) {
  if (j.Has(key)) *v = j[key].Bool();
}

}  // namespace trailpatch
