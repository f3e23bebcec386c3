#include "sphero/io/config_text.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <vector>

#include "sphero/core/error.hpp"
#include "sphero/io/atomic_file.hpp"

namespace sphero {
namespace {

constexpr const char* kHeaderSyntax = "'L <box length> gamma <strain> N <particles>'";
constexpr const char* kFieldNames[5] = {"x", "y", "theta", "R", "A"};

std::string where(const std::string& path, long long line) {
  std::ostringstream m;
  m << "configuration '" << path << "', line " << line << ": ";
  return m.str();
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (true) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    if (i == s.size()) return out;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    out.push_back(s.substr(i, j - i));
    i = j;
  }
}

// A whole token as a finite double, or an Error naming the line and the field.
double number(const std::string& tok, const std::string& at, const char* field) {
  char* end = nullptr;
  const double v = std::strtod(tok.c_str(), &end);
  if (end == tok.c_str() || *end != '\0')
    throw Error(at + field + " '" + tok + "' is not a number");
  if (!std::isfinite(v)) throw Error(at + field + " '" + tok + "' is not finite");
  return v;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// Buffered, checked text output through AtomicFile.
class TextOut {
 public:
  TextOut(const std::string& path, const char* what) : f_(path, what) {}
  void print(const char* format, ...) __attribute__((format(printf, 2, 3)));
  void put(const std::string& s) {
    buf_ += s;
    if (buf_.size() > (1u << 16)) flush();
  }
  void commit() {
    flush();
    f_.commit();
  }

 private:
  void flush() {
    f_.write(buf_);
    buf_.clear();
  }
  AtomicFile f_;
  std::string buf_;
};

void TextOut::print(const char* format, ...) {
  char b[512];
  va_list ap;
  va_start(ap, format);
  const int n = std::vsnprintf(b, sizeof b, format, ap);
  va_end(ap);
  if (n < 0 || std::size_t(n) >= sizeof b) throw Error("text output: line too long");
  put(b);
}

void check_finite(const std::string& path, const char* what, std::size_t i, double v) {
  if (std::isfinite(v)) return;
  std::ostringstream m;
  m << what << " '" << path << "': cannot write: particle " << i << " has a non-finite value (" << v
    << ")";
  throw Error(m.str());
}

}  // namespace

Configuration read_configuration(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) {
    const int e = errno;
    throw Error("configuration '" + path + "': cannot open: " + std::strerror(e));
  }
  struct Closer {
    std::FILE* f;
    char* line = nullptr;
    ~Closer() {
      std::free(line);
      std::fclose(f);
    }
  } file{f};

  Configuration c;
  bool have_header = false;
  long long n_expected = 0, lineno = 0, header_line = 0;
  std::size_t cap = 0;
  std::vector<double> theta;
  errno = 0;
  while (true) {
    const ssize_t got = ::getline(&file.line, &cap, f);
    if (got < 0) break;
    ++lineno;
    std::string s(file.line, std::size_t(got));
    while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
    const std::vector<std::string> tok = split(s);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string at = where(path, lineno);

    if (!have_header) {
      if (tok.size() != 6 || tok[0] != "L" || tok[2] != "gamma" || tok[4] != "N")
        throw Error(at + "expected the header " + kHeaderSyntax + ", found '" + s + "'");
      const double L = number(tok[1], at, "L");
      double gamma = number(tok[3], at, "gamma");
      if (!(L > 0)) throw Error(at + "L = " + tok[1] + " must be > 0");
      if (!(gamma >= -0.5 && gamma <= 0.5))
        throw Error(at + "gamma = " + tok[3] + " must lie in [-1/2, 1/2]");
      if (gamma == -0.5) gamma = 0.5;  // the same Lees-Edwards shift; the box keeps (-1/2, 1/2]
      char* end = nullptr;
      errno = 0;
      const long long n = std::strtoll(tok[5].c_str(), &end, 10);
      if (end == tok[5].c_str() || *end != '\0' || errno == ERANGE || n < 1 || n > (1LL << 31) - 1)
        throw Error(at + "N '" + tok[5] + "' must be a whole number, 1 <= N < 2^31");
      c.box.L = L;
      c.box.gamma = gamma;
      n_expected = n;
      header_line = lineno;
      have_header = true;
      const std::size_t reserve = std::size_t(std::min(n, 1LL << 20));  // grows past a lie
      c.x.reserve(reserve), c.y.reserve(reserve), theta.reserve(reserve);
      c.R.reserve(reserve), c.A.reserve(reserve);
      continue;
    }

    if ((long long)c.x.size() == n_expected) {
      std::ostringstream m;
      m << at << "more particle lines than the N = " << n_expected << " of the header (line "
        << header_line << ")";
      throw Error(m.str());
    }
    if (tok.size() != 5) {
      std::ostringstream m;
      m << at << "expected 5 numbers (x y theta R A), found " << tok.size() << " fields";
      throw Error(m.str());
    }
    double v[5];
    for (int k = 0; k < 5; ++k) v[k] = number(tok[k], at, kFieldNames[k]);
    if (!(v[3] > 0)) throw Error(at + "R = " + tok[3] + " must be > 0");
    if (!(v[4] >= 0)) throw Error(at + "A = " + tok[4] + " must be >= 0");
    c.x.push_back(v[0]);
    c.y.push_back(v[1]);
    theta.push_back(v[2]);
    c.R.push_back(v[3]);
    c.A.push_back(v[4]);
  }
  if (std::ferror(f)) {
    const int e = errno;
    throw Error("configuration '" + path + "': cannot read: " + std::strerror(e));
  }
  if (!have_header)
    throw Error("configuration '" + path + "': no header line (expected " + kHeaderSyntax + ")");
  if ((long long)c.x.size() != n_expected) {
    std::ostringstream m;
    m << "configuration '" << path << "': the file ends (line " << lineno << ") after "
      << c.x.size() << " of the N = " << n_expected << " particles of the header";
    throw Error(m.str());
  }
  const std::size_t n = c.x.size();
  c.ux.resize(n), c.uy.resize(n), c.theta.resize(n);
  for (std::size_t i = 0; i < n; ++i) c.set_angle(i, theta[i]);
  c.wrap_all();
  return c;
}

void write_configuration(const std::string& path, const Configuration& c) {
  const char* what = "configuration";
  if (!(c.box.L > 0 && std::isfinite(c.box.L) && c.box.gamma >= -0.5 && c.box.gamma <= 0.5))
    throw Error(std::string(what) + " '" + path + "': cannot write: box L = " + fmt(c.box.L) +
                ", gamma = " + fmt(c.box.gamma) + " out of range");
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (const double v : {c.x[i], c.y[i], c.theta[i], c.R[i], c.A[i]})
      check_finite(path, what, i, v);
  }
  TextOut out(path, what);
  out.put(
      "# sphero configuration v1: header \"L <box length> gamma <Lees-Edwards strain> N "
      "<particles>\", then one particle per line\n");
  out.print("L %.17g gamma %.17g N %zu\n", c.box.L, c.box.gamma, c.size());
  out.put("# x y theta R A\n");
  for (std::size_t i = 0; i < c.size(); ++i)
    out.print("%.17g %.17g %.17g %.17g %.17g\n", c.x[i], c.y[i], c.theta[i], c.R[i], c.A[i]);
  out.commit();
}

void write_force_dump(const std::string& path, const Configuration& c, const ForceResult& f,
                      const StressSample& s, double gdot, double skin) {
  if (f.fx.size() != c.size() || f.fy.size() != c.size() || f.tau.size() != c.size())
    throw Error("force dump '" + path + "': forces for " + std::to_string(f.fx.size()) +
                " particles, configuration of " + std::to_string(c.size()));
  TextOut out(path, "force dump");
  out.put("# sphero force dump v1\n");
  out.print("# L %.17g gamma %.17g N %zu gdot %.17g skin %.17g\n", c.box.L, c.box.gamma, c.size(),
            gdot, skin);
  out.print("# energy %.17g contacts %lld\n", f.energy, f.contacts);
  out.print("# p_el xx xy yx yy: %.17g %.17g %.17g %.17g\n", s.el.xx, s.el.xy, s.el.yx, s.el.yy);
  out.print("# p_dis xx xy yx yy: %.17g %.17g %.17g %.17g\n", s.dis.xx, s.dis.xy, s.dis.yx,
            s.dis.yy);
  out.put("# columns: i x y theta fx fy tau\n");
  for (std::size_t i = 0; i < c.size(); ++i)
    out.print("%zu %.17g %.17g %.17g %.17g %.17g %.17g\n", i, c.x[i], c.y[i], c.theta[i], f.fx[i],
              f.fy[i], f.tau[i]);
  out.commit();
}

}  // namespace sphero
