// Command-line options for the subcommands: `--name value`, `--name=value`, `--flag` and
// positionals. Unknown options and missing values are errors naming the option.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace trailpatch {

class ArgParser {
 public:
  ArgParser(std::string command, std::string usage)
      : command_(std::move(command)), usage_(std::move(usage)) {}

  // Declare before Parse(). `help` is one line for --help.
  void AddOption(const std::string& name, const std::string& help, const std::string& fallback = "");
  void AddRequired(const std::string& name, const std::string& help);
  void AddFlag(const std::string& name, const std::string& help);
  // An option that may be given many times; GetAll returns its values in order.
  void AddRepeated(const std::string& name, const std::string& help);
  // Positionals are taken in order; at most `max_positionals` (-1 = any).
  void SetPositionals(int min_count, int max_count, const std::string& help);

  // Returns false when --help was given (help text already printed). Throws Error otherwise on
  // bad arguments: "trailpatch CMD: --opt: expects a value".
  bool Parse(int argc, char** argv);

  bool Has(const std::string& name) const;  // Given on the command line.
  std::string Get(const std::string& name) const;
  double GetDouble(const std::string& name) const;
  long long GetInt(const std::string& name) const;
  bool Flag(const std::string& name) const;
  std::vector<std::string> GetAll(const std::string& name) const;
  const std::vector<std::string>& positionals() const { return positionals_; }
  std::string Help() const;

 private:
  struct Spec {
    std::string help, fallback;
    bool flag = false, required = false, repeated = false;
  };
  [[noreturn]] void Fail(const std::string& what) const;
  std::string command_, usage_, positional_help_;
  std::map<std::string, Spec> specs_;
  std::vector<std::string> order_;
  std::map<std::string, std::string> values_;
  std::map<std::string, std::vector<std::string>> all_values_;
  std::vector<std::string> positionals_;
  int min_pos_ = 0, max_pos_ = 0;
};

}  // namespace trailpatch
