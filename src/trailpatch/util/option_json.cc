#include "trailpatch/util/option_json.h"

#include <cstdint>

namespace trailpatch {
namespace {

using Kind = OptionTable::Kind;

// The keys of an object: its fields', an inlined group's at the same level.
void CollectKeys(const OptionTable& table, std::vector<std::string>* keys) {
  for (const auto& f : table.fields()) {
    if (!f.in_json) continue;
    if (f.kind == Kind::kGroup && f.name.empty())
      CollectKeys(*f.group, keys);
    else
      keys->push_back(f.name);
  }
}

void WriteFields(const void* object, const OptionTable& table, Json* j) {
  void* o = const_cast<void*>(object);  // `at` only locates the field.
  for (const auto& f : table.fields()) {
    if (!f.in_json) continue;
    const void* p = f.at(o);
    switch (f.kind) {
      case Kind::kReal: (*j)[f.name] = *static_cast<const double*>(p); break;
      case Kind::kInt: (*j)[f.name] = *static_cast<const int*>(p); break;
      case Kind::kUInt64: (*j)[f.name] = *static_cast<const uint64_t*>(p); break;
      case Kind::kBool: (*j)[f.name] = *static_cast<const bool*>(p); break;
      case Kind::kString: (*j)[f.name] = *static_cast<const std::string*>(p); break;
      case Kind::kEnum: (*j)[f.name] = f.enum_name(p); break;
      case Kind::kGroup:
        if (f.name.empty()) {
          WriteFields(p, *f.group, j);
        } else {
          Json sub = Json::object();
          WriteFields(p, *f.group, &sub);
          (*j)[f.name] = std::move(sub);
        }
        break;
    }
  }
}

void ReadNumber(const JsonReader& v, const OptionTable::Field& f, void* p) {
  const bool integer = f.kind != Kind::kReal;
  double x = 0;
  if (integer) {
    const long long i = v.Integer();
    x = static_cast<double>(i);
    if (!f.range.Contains(x)) v.Fail(OptionTable::RangeMessage(f) + ", got " + std::to_string(i));
    if (f.kind == Kind::kInt) *static_cast<int*>(p) = static_cast<int>(i);
    if (f.kind == Kind::kUInt64) *static_cast<uint64_t*>(p) = static_cast<uint64_t>(i);
    return;
  }
  x = v.Number();
  if (!f.range.Contains(x)) v.Fail(OptionTable::RangeMessage(f) + ", got " + v.json().dump());
  *static_cast<double*>(p) = x;
}

void ReadFields(const JsonReader& j, const OptionTable& table, void* object) {
  for (const auto& f : table.fields()) {
    if (!f.in_json) continue;
    void* p = f.at(object);
    if (f.kind == Kind::kGroup && f.name.empty()) {
      ReadFields(j, *f.group, p);
      continue;
    }
    if (!j.Has(f.name)) continue;
    const JsonReader v = j[f.name];
    switch (f.kind) {
      case Kind::kReal:
      case Kind::kInt:
      case Kind::kUInt64: ReadNumber(v, f, p); break;
      case Kind::kBool: *static_cast<bool*>(p) = v.Bool(); break;
      case Kind::kString: {
        const std::string s = v.String();
        bool ok = f.choices.empty();
        for (const auto& c : f.choices) ok = ok || c == s;
        if (!ok) v.Fail(OptionTable::ChoicesMessage(f) + ", got '" + s + "'");
        *static_cast<std::string*>(p) = s;
        break;
      }
      case Kind::kEnum:
        if (!f.enum_parse(v.String(), p)) v.Fail(OptionTable::ChoicesMessage(f));
        break;
      case Kind::kGroup: UpdateOptionFieldsFromJson(v, *f.group, p); break;
    }
  }
}

}  // namespace

Json OptionFieldsToJson(const void* object, const OptionTable& table) {
  Json j = Json::object();
  WriteFields(object, table, &j);
  return j;
}

void UpdateOptionFieldsFromJson(const JsonReader& j, const OptionTable& table, void* object) {
  std::vector<std::string> keys;
  CollectKeys(table, &keys);
  j.RejectUnknownKeys(keys);
  ReadFields(j, table, object);
}

}  // namespace trailpatch
