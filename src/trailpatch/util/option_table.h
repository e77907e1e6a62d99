// One declaration per option (COLMAP's option manager, as a table): each Options struct keeps its
// fields with their defaults and comments, and one table names every field once with its unit
// and valid range. That table drives the range part of Check(), ToJson, the JSON reader and its
// unknown-key test (util/option_json.h), so a new option is one field plus one row.
//
//   const OptionTableOf<BilateralOptions>& BilateralOptions::Table() {
//     static const auto t = OptionTableOf<BilateralOptions>("bilateral")
//         .Real("sigma_s_px", &BilateralOptions::sigma_s_px, Range::Closed(1, 1000), "px")
//         .Real("sigma_r_m", &BilateralOptions::sigma_r_m, Range::Closed(1e-4, 100), "m");
//     return t;
//   }
//   bool BilateralOptions::Check(std::string* why) const { return Table().Check(*this, why); }
//
// Range messages read "<prefix>.<name> must be in [lo, hi] unit" (integers: "lo..hi").
// No JSON here: options headers include this one and stay free of nlohmann types.
#pragma once

#include <functional>
#include <limits>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace trailpatch {

// The valid values of a number: finite, within [lo, hi], either end open or unbounded.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false, hi_open = false;

  static Range Closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range LeftOpen(double lo, double hi) { return {lo, hi, true, false}; }  // (lo, hi]
  static Range AtLeast(double lo) { return {lo, std::numeric_limits<double>::infinity()}; }
  static Range Above(double lo) { return {lo, std::numeric_limits<double>::infinity(), true}; }
  static Range Any() { return {}; }

  bool Contains(double x) const;
  // "[1, 1000]", "(0, 10]", ">= 0", "> 0", "finite"; integers "1..8", ">= 3".
  std::string Text(bool integer) const;
};

class OptionTable {
 public:
  enum class Kind { kReal, kInt, kUInt64, kBool, kString, kEnum, kGroup };
  struct Field {
    std::string name;  // The JSON key; empty for an inlined group (its fields sit at this level).
    Kind kind = Kind::kReal;
    std::string unit;  // "m", "px", "deg", "1/m"; "" for a pure number.
    Range range;
    std::function<void*(void*)> at;  // The field in an object of the table's type.
    // kString: the allowed values (empty: any). kEnum: value <-> name.
    std::vector<std::string> choices;
    std::function<std::string(const void*)> enum_name;
    std::function<bool(const std::string&, void*)> enum_parse;
    const OptionTable* group = nullptr;  // kGroup.
    // False for a field Check tests but configs and outputs do not carry (Internal()).
    bool in_json = true;
  };

  explicit OptionTable(std::string prefix) : prefix_(std::move(prefix)) {}
  const std::string& prefix() const { return prefix_; }
  const std::vector<Field>& fields() const { return fields_; }

  // Every field of `object` (of this table's type) in its range or choices, groups included;
  // the first failure's message goes to *why.
  bool CheckFields(const void* object, std::string* why) const;
  // The message for a value of `f` out of its range: "must be in [lo, hi] unit".
  static std::string RangeMessage(const Field& f);
  // "expected a, b or c".
  static std::string ChoicesMessage(const Field& f);

 protected:
  std::string prefix_;
  std::vector<Field> fields_;
};

// The typed builder: rows name the member (a pointer to member, or for a field of a member, a
// function from the object to a pointer to the field).
template <class T>
class OptionTableOf : public OptionTable {
 public:
  using OptionTable::OptionTable;

  template <class A>
  OptionTableOf& Real(const char* name, A member, Range r, const char* unit = "") {
    return Add<double>(name, Kind::kReal, member, r, unit);
  }
  template <class A>
  OptionTableOf& Int(const char* name, A member, Range r, const char* unit = "") {
    return Add<int>(name, Kind::kInt, member, r, unit);
  }
  template <class A>
  OptionTableOf& UInt64(const char* name, A member) {
    return Add<uint64_t>(name, Kind::kUInt64, member, Range::AtLeast(0), "");
  }
  template <class A>
  OptionTableOf& Bool(const char* name, A member) {
    return Add<bool>(name, Kind::kBool, member, Range::Any(), "");
  }
  template <class A>
  OptionTableOf& String(const char* name, A member, std::vector<std::string> choices) {
    Add<std::string>(name, Kind::kString, member, Range::Any(), "");
    fields_.back().choices = std::move(choices);
    return *this;
  }
  // An enum written by its name: `to_name(E)` and `parse(name, E*)` as the enum's header has them.
  template <class E, class A>
  OptionTableOf& Enum(const char* name, A member, const char* (*to_name)(E),
                      bool (*parse)(const std::string&, E*), std::vector<std::string> choices) {
    Add<E>(name, Kind::kEnum, member, Range::Any(), "");
    Field& f = fields_.back();
    f.choices = std::move(choices);
    f.enum_name = [to_name](const void* p) { return std::string(to_name(*static_cast<const E*>(p))); };
    f.enum_parse = [parse](const std::string& s, void* p) { return parse(s, static_cast<E*>(p)); };
    return *this;
  }
  // A nested object under `name`; with an empty name its fields sit at this level.
  template <class S, class A>
  OptionTableOf& Group(const char* name, A member, const OptionTableOf<S>& table) {
    Add<S>(name, Kind::kGroup, member, Range::Any(), "");
    fields_.back().group = &table;
    return *this;
  }

  // The last row is checked but not read from or written to JSON: a tuning constant that the
  // outputs' "options" have never carried (adding it would change every output's bytes).
  OptionTableOf& Internal() {
    fields_.back().in_json = false;
    return *this;
  }

  bool Check(const T& object, std::string* why) const { return CheckFields(&object, why); }

 private:
  template <class M, class A>
  OptionTableOf& Add(const char* name, Kind kind, A member, Range r, const char* unit) {
    Field f;
    f.name = name;
    f.kind = kind;
    f.unit = unit;
    f.range = r;
    if constexpr (std::is_member_object_pointer_v<A>) {
      static_assert(std::is_same_v<std::remove_reference_t<decltype(std::declval<T&>().*member)>, M>,
                    "the row's kind does not match the member's type");
      f.at = [member](void* o) -> void* { return &(static_cast<T*>(o)->*member); };
    } else {
      static_assert(std::is_same_v<decltype(member(std::declval<T&>())), M*>,
                    "the row's kind does not match the field's type");
      f.at = [member](void* o) -> void* { return member(*static_cast<T*>(o)); };
    }
    fields_.push_back(std::move(f));
    return *this;
  }
};

}  // namespace trailpatch
