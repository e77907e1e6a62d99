#include "trailpatch/util/option_table.h"

#include <cmath>
#include <cstdint>
#include <sstream>

namespace trailpatch {
namespace {

std::string Num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

bool Range::Contains(double x) const {
  if (!std::isfinite(x)) return false;
  if (lo_open ? !(x > lo) : !(x >= lo)) return false;
  return hi_open ? x < hi : x <= hi;
}

std::string Range::Text(bool integer) const {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi) {
    if (integer && !lo_open && !hi_open) return Num(lo) + ".." + Num(hi);
    return std::string(lo_open ? "(" : "[") + Num(lo) + ", " + Num(hi) + (hi_open ? ")" : "]");
  }
  if (has_lo) return std::string(lo_open ? "> " : ">= ") + Num(lo);
  if (has_hi) return std::string(hi_open ? "< " : "<= ") + Num(hi);
  return "finite";
}

std::string OptionTable::RangeMessage(const Field& f) {
  const bool integer = f.kind != Kind::kReal;
  const std::string text = f.range.Text(integer);
  const bool interval = text[0] == '[' || text[0] == '(' || text.find("..") != std::string::npos;
  return std::string("must be ") + (interval ? "in " : "") + text +
         (f.unit.empty() ? "" : " " + f.unit);
}

std::string OptionTable::ChoicesMessage(const Field& f) {
  std::string s = "expected ";
  for (size_t i = 0; i < f.choices.size(); ++i) {
    if (i > 0) s += i + 1 == f.choices.size() ? " or " : ", ";
    s += f.choices[i];
  }
  return s;
}

bool OptionTable::CheckFields(const void* object, std::string* why) const {
  void* o = const_cast<void*>(object);  // `at` only locates the field; nothing is written.
  for (const Field& f : fields_) {
    const void* p = f.at(o);
    double x = 0;
    switch (f.kind) {
      case Kind::kReal: x = *static_cast<const double*>(p); break;
      case Kind::kInt: x = *static_cast<const int*>(p); break;
      case Kind::kUInt64: x = static_cast<double>(*static_cast<const uint64_t*>(p)); break;
      case Kind::kGroup:
        if (!f.group->CheckFields(p, why)) return false;
        continue;
      case Kind::kString: {
        const auto& s = *static_cast<const std::string*>(p);
        bool ok = f.choices.empty();
        for (const auto& c : f.choices) ok = ok || c == s;
        if (!ok) {
          if (why) *why = prefix_ + (prefix_.empty() ? "" : ".") + f.name + ": " +
                          ChoicesMessage(f) + ", got '" + s + "'";
          return false;
        }
        continue;
      }
      case Kind::kBool:
      case Kind::kEnum:
        continue;
    }
    if (!f.range.Contains(x)) {
      if (why) *why = prefix_ + (prefix_.empty() ? "" : ".") + f.name + " " + RangeMessage(f);
      return false;
    }
  }
  return true;
}

}  // namespace trailpatch
