#pragma once
// One exception type for every failure the program reports to its user. The message starts with
// the component's name ("options: ...", "checkpoint 'run.chk': ..."), so a user sees at once
// where to look. Library code throws; only main() prints and exits.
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

}  // namespace sphero
