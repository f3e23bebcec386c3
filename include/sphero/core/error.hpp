#pragma once
// One exception type for every failure the program reports to its user. The message starts with
// the component's name ("options: ...", "checkpoint 'run.chk': ..."), so a user sees at once
// where to look. Library code throws; only main() prints and exits.
#include <charconv>
#include <stdexcept>
#include <string>

namespace sphero {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& what) : std::runtime_error(what) {}
};

// A run that cannot go on: crossed spines, a non-finite value. Carries where it happened.
class RunError : public Error {
 public:
  RunError(const std::string& what, long long step, double strain)
      : Error(what), step_(step), strain_(strain) {}
  long long step() const { return step_; }
  double strain() const { return strain_; }

 private:
  long long step_;
  double strain_;
};

// Shortest text that reads back as the same double (0.81, not 0.81000000000000005), for messages.
inline std::string to_text(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace sphero
