#include "cli/flags.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace lakewatch {

void FlagSet::Add(const std::string& name, const std::string& value_name, const std::string& help,
                  const std::string& default_value) {
  order_.push_back(name);
  specs_[name] = {value_name, help, default_value, false, false};
}

void FlagSet::AddRepeated(const std::string& name, const std::string& value_name,
                          const std::string& help) {
  order_.push_back(name);
  specs_[name] = {value_name, help + " (may be repeated)", "", false, true};
}

void FlagSet::AddSwitch(const std::string& name, const std::string& help) {
  order_.push_back(name);
  specs_[name] = {"", help, "", true, false};
}

Status FlagSet::Parse(int argc, const char* const* argv, int first) {
  for (int i = first; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      help_ = true;
      continue;
    }
    if (arg.rfind("--", 0) != 0) {
      if (!positional_allowed_)
        return Status::InvalidArgument(command_ + ": unexpected argument \"" + arg +
                                       "\" (see --help)");
      positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2), value;
    bool has_value = false;
    if (const size_t eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    auto it = specs_.find(name);
    if (it == specs_.end())
      return Status::InvalidArgument(command_ + ": unknown flag --" + name + " (see --help)");
    if (it->second.is_switch) {
      if (has_value) return Status::InvalidArgument(command_ + ": --" + name + " takes no value");
      given_[name] = "true";
      continue;
    }
    if (!has_value) {
      if (i + 1 >= argc)
        return Status::InvalidArgument(command_ + ": --" + name + " needs a value");
      value = argv[++i];
    }
    if (it->second.repeated) {
      repeated_[name].push_back(value);
      given_[name] = value;
      continue;
    }
    if (given_.count(name))
      return Status::InvalidArgument(command_ + ": --" + name + " given twice");
    given_[name] = value;
  }
  return Status::Ok();
}

std::optional<int> FlagSet::ParseOrExit(int argc, const char* const* argv, std::ostream& out,
                                        std::ostream& err) {
  const Status st = Parse(argc, argv, 2);
  if (!st.ok()) {
    err << "lakewatch: " << st.message() << "\n";
    return 2;
  }
  if (help_) {
    out << Usage();
    return 0;
  }
  return std::nullopt;
}

std::string FlagSet::Usage() const {
  std::ostringstream out;
  out << "usage: lakewatch " << command_ << " " << synopsis_ << "\n\n"
      << summary_ << "\n\nflags:\n";
  for (const std::string& name : order_) {
    const Spec& s = specs_.at(name);
    std::string left = "  --" + name + (s.is_switch ? "" : " " + s.value_name);
    if (left.size() < 28)
      left.resize(28, ' ');
    else
      left += "\n" + std::string(28, ' ');
    out << left << s.help;
    if (!s.default_value.empty()) out << " (default: " << s.default_value << ")";
    out << "\n";
  }
  out << "  --help                    show this help\n";
  return out.str();
}

std::string FlagSet::Get(const std::string& name) const {
  if (auto it = given_.find(name); it != given_.end()) return it->second;
  return specs_.at(name).default_value;
}

std::vector<std::string> FlagSet::GetAll(const std::string& name) const {
  if (auto it = repeated_.find(name); it != repeated_.end()) return it->second;
  if (auto it = given_.find(name); it != given_.end()) return {it->second};
  return {};
}

Result<int64_t> FlagSet::GetInt(const std::string& name, int64_t lo, int64_t hi) const {
  const std::string v = Get(name);
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno == ERANGE)
    return Status::InvalidArgument(command_ + ": --" + name + ": \"" + v + "\" is not an integer");
  if (x < lo || x > hi)
    return Status::InvalidArgument(command_ + ": --" + name + ": " + v + " is outside [" +
                                   std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int64_t>(x);
}

Result<double> FlagSet::GetDouble(const std::string& name, double lo, double hi) const {
  const std::string v = Get(name);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(x))
    return Status::InvalidArgument(command_ + ": --" + name + ": \"" + v + "\" is not a number");
  if (x < lo || x > hi) {
    std::ostringstream msg;
    msg << command_ << ": --" << name << ": " << v << " is outside [" << lo << ", " << hi << "]";
    return Status::InvalidArgument(msg.str());
  }
  return x;
}

Result<std::vector<double>> FlagSet::GetDoubleList(const std::string& name, double lo,
                                                   double hi) const {
  return ParseDoubleList(name, Get(name), lo, hi);
}

Result<std::vector<double>> FlagSet::ParseDoubleList(const std::string& name, const std::string& v,
                                                     double lo, double hi) const {
  std::vector<double> out;
  std::stringstream ss(v);
  std::string item;
  while (std::getline(ss, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(x))
      return Status::InvalidArgument(command_ + ": --" + name + ": \"" + item +
                                     "\" is not a number");
    if (x < lo || x > hi) {
      std::ostringstream msg;
      msg << command_ << ": --" << name << ": " << x << " is outside [" << lo << ", " << hi << "]";
      return Status::InvalidArgument(msg.str());
    }
    out.push_back(x);
  }
  if (out.empty())
    return Status::InvalidArgument(command_ + ": --" + name + ": expected a list a,b,c");
  return out;
}

}  // namespace lakewatch
