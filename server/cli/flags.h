// A small command-line flag parser: --name VALUE or --name=VALUE, boolean
// switches, --help. Unknown flags and bad values are errors that name the flag.
#pragma once

#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "core/status.h"

namespace lakewatch {

class FlagSet {
 public:
  FlagSet(std::string command, std::string summary)
      : command_(std::move(command)), summary_(std::move(summary)) {}

  // A flag that takes a value; `value_name` shows in --help (e.g. "FILE").
  void Add(const std::string& name, const std::string& value_name, const std::string& help,
           const std::string& default_value = "");
  // A flag that may be given several times; GetAll returns the values in order.
  void AddRepeated(const std::string& name, const std::string& value_name, const std::string& help);
  // A switch with no value.
  void AddSwitch(const std::string& name, const std::string& help);

  // Parses argv[first..]; positional arguments are refused.
  Status Parse(int argc, const char* const* argv, int first);

  bool help_requested() const { return help_; }
  // Parses a command's flags (argv from index 2). On a bad flag prints "lakewatch: ..." to
  // `err` and returns 2; on --help prints the usage to `out` and returns 0; else nullopt.
  std::optional<int> ParseOrExit(int argc, const char* const* argv, std::ostream& out,
                                 std::ostream& err);
  // Lets arguments that are not flags through, in order; `synopsis` is what the usage line
  // shows after the command in place of "[flags]" (e.g. "PART... [--json OUT] [--csv OUT]").
  void AllowPositional(std::string synopsis) {
    positional_allowed_ = true;
    synopsis_ = std::move(synopsis);
  }
  const std::vector<std::string>& Positional() const { return positional_; }
  std::string Usage() const;

  bool Has(const std::string& name) const { return given_.count(name) > 0; }
  std::string Get(const std::string& name) const;
  std::vector<std::string> GetAll(const std::string& name) const;
  bool Switch(const std::string& name) const { return given_.count(name) > 0; }

  Result<int64_t> GetInt(const std::string& name, int64_t lo, int64_t hi) const;
  Result<double> GetDouble(const std::string& name, double lo, double hi) const;
  // Comma-separated numbers, each within [lo, hi] (of the flag's value, or of `value`).
  Result<std::vector<double>> GetDoubleList(const std::string& name, double lo, double hi) const;
  Result<std::vector<double>> ParseDoubleList(const std::string& name, const std::string& value,
                                              double lo, double hi) const;

 private:
  struct Spec {
    std::string value_name, help, default_value;
    bool is_switch = false;
    bool repeated = false;
  };
  std::string command_, summary_;
  std::string synopsis_ = "[flags]";
  std::vector<std::string> order_;
  bool positional_allowed_ = false;
  std::vector<std::string> positional_;
  std::map<std::string, Spec> specs_;
  std::map<std::string, std::string> given_;
  std::map<std::string, std::vector<std::string>> repeated_;
  bool help_ = false;
};

}  // namespace lakewatch
