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

// A write that failed after work was done (full disk, quota, file-size limit, I/O error): the
// work is not lost (the previous checkpoint stays), but the program cannot go on. Readers of bad
// files throw plain Error: that is bad input, refused before any work.
class IoError : public Error {
 public:
  explicit IoError(const std::string& what) : Error(what) {}
};

// Work stopped on request (a stop signal, a time budget) at a point where there is nothing to
// save: the caller redoes it from the start, which gives the same bits. Not an Error: nothing
// went wrong.
class Interrupted : public std::exception {
 public:
  explicit Interrupted(const char* where) : where_(where) {}
  const char* what() const noexcept override { return where_; }

 private:
  const char* where_;
};

// Shortest text that reads back as the same double (0.81, not 0.81000000000000005), for messages.
inline std::string to_text(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace sphero
