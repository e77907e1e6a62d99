#include "trailpatch/util/arg_parser.h"

#include <iostream>

#include "trailpatch/util/error.h"
#include "trailpatch/util/strings.h"

namespace trailpatch {

void ArgParser::AddOption(const std::string& name, const std::string& help,
                          const std::string& fallback) {
  specs_[name] = {help, fallback, false, false};
  order_.push_back(name);
}

void ArgParser::AddRequired(const std::string& name, const std::string& help) {
  specs_[name] = {help, "", false, true};
  order_.push_back(name);
}

void ArgParser::AddFlag(const std::string& name, const std::string& help) {
  specs_[name] = {help, "", true, false};
  order_.push_back(name);
}

void ArgParser::AddRepeated(const std::string& name, const std::string& help) {
  specs_[name] = {help, "", false, false, true};
  order_.push_back(name);
}

void ArgParser::SetPositionals(int min_count, int max_count, const std::string& help) {
  min_pos_ = min_count;
  max_pos_ = max_count;
  positional_help_ = help;
}

void ArgParser::Fail(const std::string& what) const {
  throw Error("trailpatch " + command_ + ": " + what + " (see trailpatch " + command_ + " --help)");
}

bool ArgParser::Parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << Help();
      return false;
    }
    if (StartsWith(arg, "--")) {
      std::string name = arg.substr(2), value;
      bool has_inline = false;
      const auto eq = name.find('=');
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_inline = true;
      }
      const auto it = specs_.find(name);
      if (it == specs_.end()) Fail("unknown option --" + name);
      if (it->second.flag) {
        if (has_inline) Fail("--" + name + " takes no value");
        values_[name] = "1";
        continue;
      }
      if (!has_inline) {
        if (i + 1 >= argc) Fail("--" + name + " expects a value");
        value = argv[++i];
      }
      values_[name] = value;
      all_values_[name].push_back(value);
    } else {
      positionals_.push_back(arg);
    }
  }
  for (const auto& [name, spec] : specs_)
    if (spec.required && !values_.count(name)) Fail("missing required option --" + name);
  const int n = static_cast<int>(positionals_.size());
  if (n < min_pos_) Fail("expects " + positional_help_);
  if (max_pos_ >= 0 && n > max_pos_)
    Fail("unexpected argument '" + positionals_[max_pos_] + "'");
  return true;
}

bool ArgParser::Has(const std::string& name) const { return values_.count(name) > 0; }

std::string ArgParser::Get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it != values_.end()) return it->second;
  const auto spec = specs_.find(name);
  return spec == specs_.end() ? "" : spec->second.fallback;
}

double ArgParser::GetDouble(const std::string& name) const {
  double v = 0;
  if (!ParseDouble(Get(name), &v)) Fail("--" + name + " expects a number, got '" + Get(name) + "'");
  return v;
}

long long ArgParser::GetInt(const std::string& name) const {
  long long v = 0;
  if (!ParseInt(Get(name), &v)) Fail("--" + name + " expects an integer, got '" + Get(name) + "'");
  return v;
}

bool ArgParser::Flag(const std::string& name) const { return Has(name); }

std::vector<std::string> ArgParser::GetAll(const std::string& name) const {
  const auto it = all_values_.find(name);
  return it == all_values_.end() ? std::vector<std::string>{} : it->second;
}

std::string ArgParser::Help() const {
  std::string out = "usage: trailpatch " + command_ + " " + usage_ + "\n";
  if (!positional_help_.empty()) out += "  " + positional_help_ + "\n";
  for (const auto& name : order_) {
    const Spec& s = specs_.at(name);
    out += "  --" + name + (s.flag ? "" : " VALUE") + "\t" + s.help;
    if (s.repeated) out += " (repeatable)";
    if (!s.fallback.empty()) out += " (default " + s.fallback + ")";
    if (s.required) out += " (required)";
    out += "\n";
  }
  return out;
}

}  // namespace trailpatch
