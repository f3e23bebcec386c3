#include "sphero/sweep/sweep_plan.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <utility>

#include "sphero/core/error.hpp"

namespace sphero {
namespace {

constexpr const char* kRealSyntax =
    "comma-separated numbers such as 0.85 or 1e-5 and ranges start:stop:step such as "
    "0.80:0.90:0.01, with step > 0 dividing stop - start exactly; each value once, at most 10000";
constexpr const char* kSeedSyntax =
    "comma-separated integers 0 .. 2^53 and ranges start:stop or start:stop:step such as 1:8, with "
    "step > 0 dividing stop - start exactly; each value once, at most 10000";
constexpr const char* kPairSyntax =
    "comma-separated pairs gdot:strain such as 1e-6:50,1e-7:50, strain > 0, each gdot once";

constexpr std::uint64_t kMaxSeed = 1ULL << 53;
// Scaled integers of a range stay below this (18 decimal digits, far from int64 overflow).
constexpr long long kMaxScaled = 999999999999999999LL;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t from = 0;
  for (;;) {
    const auto at = s.find(sep, from);
    out.push_back(trim(s.substr(from, at == std::string::npos ? std::string::npos : at - from)));
    if (at == std::string::npos) return out;
    from = at + 1;
  }
}

struct ItemError {
  const std::string& option;
  std::size_t index;  // 1-based
  const std::string& item;
  const char* allowed;

  [[noreturn]] void operator()(const std::string& why) const {
    throw Error("option " + option + " item " + std::to_string(index) + " '" + item + "' " + why +
                " (allowed: " + allowed + ")");
  }
};

// An exact decimal: value = mantissa * 10^exponent.
struct Decimal {
  long long mantissa = 0;
  int exponent = 0;
};

// Checks the decimal grammar [+-] digits [. digits] [(e|E) [+-] digits] (at least one mantissa
// digit; no inf, nan or hex, which strtod would take). Fills `d` when the mantissa has at most 18
// significant digits and the exponent is moderate; returns false for malformed text.
bool scan_decimal(const std::string& t, Decimal* d, bool* fits) {
  std::size_t i = 0;
  bool negative = false;
  if (i < t.size() && (t[i] == '+' || t[i] == '-')) negative = t[i++] == '-';
  std::string digits;
  int frac = 0;
  bool dot = false;
  for (; i < t.size(); ++i) {
    const char c = t[i];
    if (c >= '0' && c <= '9') {
      digits += c;
      if (dot) ++frac;
    } else if (c == '.' && !dot) {
      dot = true;
    } else {
      break;
    }
  }
  if (digits.empty()) return false;
  long long exp10 = 0;
  if (i < t.size() && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    bool eneg = false;
    if (i < t.size() && (t[i] == '+' || t[i] == '-')) eneg = t[i++] == '-';
    if (i == t.size()) return false;
    for (; i < t.size(); ++i) {
      if (t[i] < '0' || t[i] > '9') return false;
      if (exp10 < 100000) exp10 = exp10 * 10 + (t[i] - '0');
    }
    if (eneg) exp10 = -exp10;
  }
  if (i != t.size()) return false;
  // Significant digits: no leading zeros, trailing zeros moved into the exponent.
  const auto first = digits.find_first_not_of('0');
  long long e = exp10 - frac;
  *fits = true;
  if (first == std::string::npos) {
    *d = Decimal{0, 0};
    return true;
  }
  digits = digits.substr(first);
  while (digits.size() > 1 && digits.back() == '0') {
    digits.pop_back();
    ++e;
  }
  if (digits.size() > 18 || e < -340 || e > 340) {
    *fits = false;
    return true;
  }
  d->mantissa = std::stoll(digits) * (negative ? -1 : 1);
  d->exponent = int(e);
  return true;
}

// The double nearest to the exact decimal text (strtod rounds correctly); refuses overflow and
// underflow. -0 becomes 0, so that it is one value with 0 (and one key).
double to_double(const std::string& text, const ItemError& refuse) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (errno == ERANGE || !std::isfinite(v) || *end != '\0')
    refuse("is not representable as a double (too large or too small)");
  return v == 0 ? 0.0 : v;
}

std::string value_text(double v) {
  return to_text(v);
}
std::string value_text(std::uint64_t v) {
  return std::to_string(v);
}

template <class V>
void refuse_duplicates(const std::string& option, const std::vector<V>& values,
                       const std::vector<std::size_t>& item_of,
                       const std::vector<std::string>& items, const char* allowed) {
  std::vector<std::size_t> order(values.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
  for (std::size_t k = 1; k < order.size(); ++k) {
    const std::size_t a = order[k - 1], b = order[k];
    if (values[a] == values[b]) {
      std::ostringstream m;
      m << "option " << option << ": the value " << value_text(values[a]) << " appears twice (item "
        << item_of[a] + 1 << " '" << items[item_of[a]] << "' and item " << item_of[b] + 1 << " '"
        << items[item_of[b]] << "') (allowed: " << allowed << ")";
      throw Error(m.str());
    }
  }
}

void check_count(std::size_t have, unsigned long long more, const ItemError& refuse,
                 const char* what) {
  if (more > kMaxListValues || have + more > kMaxListValues)
    refuse(std::string("makes the list longer than ") + std::to_string(kMaxListValues) + " values" +
           what);
}

// Expands start:stop:step in scaled integers, appending each value's exact decimal as a double.
void expand_real_range(const std::vector<std::string>& parts, const ItemError& refuse,
                       std::vector<double>* out) {
  Decimal d[3];
  for (int k = 0; k < 3; ++k) {
    bool fits = true;
    if (parts[k].empty()) refuse("has an empty field (a range is start:stop:step)");
    if (!scan_decimal(parts[k], &d[k], &fits)) refuse("has '" + parts[k] + "', not a number");
    if (!fits)
      refuse("has '" + parts[k] +
             "', more than 18 significant digits or an extreme exponent for a range");
  }
  // Common exponent: the smallest one of the non-zero numbers.
  int e = 0;
  bool any = false;
  for (const Decimal& x : d) {
    if (x.mantissa == 0) continue;
    e = any ? std::min(e, x.exponent) : x.exponent;
    any = true;
  }
  long long s[3];
  for (int k = 0; k < 3; ++k) {
    long long v = d[k].mantissa;
    for (int shift = d[k].mantissa == 0 ? 0 : d[k].exponent - e; shift > 0; --shift) {
      if (__builtin_mul_overflow(v, 10LL, &v) || v > kMaxScaled || v < -kMaxScaled)
        refuse("spans more than 18 decimal digits between its numbers");
    }
    s[k] = v;
  }
  const long long start = s[0], stop = s[1], step = s[2];
  if (step <= 0) refuse("has step " + parts[2] + "; the step must be > 0");
  if (stop < start) refuse("has stop " + parts[1] + " below start " + parts[0]);
  if ((stop - start) % step != 0) {
    const long long last = start + (stop - start) / step * step;
    refuse("has a step " + parts[2] + " that does not divide stop - start: the grid would end at " +
           to_text(std::strtod((std::to_string(last) + "e" + std::to_string(e)).c_str(), nullptr)) +
           ", not at the stop " + parts[1]);
  }
  const unsigned long long n = (unsigned long long)((stop - start) / step) + 1;
  check_count(out->size(), n, refuse, "");
  for (unsigned long long k = 0; k < n; ++k) {
    const long long v = start + (long long)k * step;
    out->push_back(to_double(std::to_string(v) + "e" + std::to_string(e), refuse));
  }
}

// Decimal digits only; a value with more digits than 2^53 has reads as above 2^53.
bool scan_seed(const std::string& t, std::uint64_t* v) {
  if (t.empty() || t.find_first_not_of("0123456789") != std::string::npos) return false;
  const auto first = t.find_first_not_of('0');
  const std::string digits = first == std::string::npos ? "0" : t.substr(first);
  *v = digits.size() > 16 ? kMaxSeed + 1 : std::stoull(digits);
  return true;
}

bool is_blank(const std::string& text) {
  return trim(text).empty();
}

}  // namespace

std::vector<double> parse_real_list(const std::string& option, const std::string& text) {
  if (is_blank(text)) throw Error("option " + option + " is empty (allowed: " + kRealSyntax + ")");
  const std::vector<std::string> items = split(text, ',');
  std::vector<double> values;
  std::vector<std::size_t> item_of;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string& item = items[i];
    const ItemError refuse{option, i + 1, item, kRealSyntax};
    if (item.empty()) refuse("is empty");
    const std::vector<std::string> parts = split(item, ':');
    if (parts.size() == 1) {
      Decimal d;
      bool fits = true;
      if (!scan_decimal(item, &d, &fits)) refuse("is not a number");
      check_count(values.size(), 1, refuse, "");
      values.push_back(to_double(item, refuse));
    } else if (parts.size() == 3) {
      expand_real_range(parts, refuse, &values);
    } else {
      refuse("is neither a number nor a range start:stop:step");
    }
    item_of.resize(values.size(), i);
  }
  refuse_duplicates(option, values, item_of, items, kRealSyntax);
  return values;
}

std::vector<std::uint64_t> parse_seed_list(const std::string& option, const std::string& text) {
  if (is_blank(text)) throw Error("option " + option + " is empty (allowed: " + kSeedSyntax + ")");
  const std::vector<std::string> items = split(text, ',');
  std::vector<std::uint64_t> values;
  std::vector<std::size_t> item_of;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string& item = items[i];
    const ItemError refuse{option, i + 1, item, kSeedSyntax};
    if (item.empty()) refuse("is empty");
    const std::vector<std::string> parts = split(item, ':');
    if (parts.size() > 3) refuse("is neither an integer nor a range start:stop[:step]");
    std::uint64_t v[3] = {0, 0, 1};
    for (std::size_t k = 0; k < parts.size(); ++k) {
      if (!scan_seed(parts[k], &v[k]))
        refuse(parts.size() == 1 ? "is not a non-negative integer (decimal digits)"
                                 : "has '" + parts[k] + "', not a non-negative integer");
      if (k < 2 && v[k] > kMaxSeed) refuse("is above 2^53 = 9007199254740992");
    }
    if (parts.size() == 1) {
      check_count(values.size(), 1, refuse, "");
      values.push_back(v[0]);
    } else {
      const std::uint64_t start = v[0], stop = v[1], step = v[2];
      if (step == 0) refuse("has step 0; the step must be > 0");
      if (stop < start) refuse("has stop " + parts[1] + " below start " + parts[0]);
      if ((stop - start) % step != 0)
        refuse("has a step " + parts[2] + " that does not divide stop - start: the grid would " +
               "end at " + std::to_string(start + (stop - start) / step * step) +
               ", not at the stop " + parts[1]);
      const std::uint64_t n = (stop - start) / step + 1;
      check_count(values.size(), n, refuse, "");
      for (std::uint64_t k = 0; k < n; ++k) values.push_back(start + k * step);
    }
    item_of.resize(values.size(), i);
  }
  refuse_duplicates(option, values, item_of, items, kSeedSyntax);
  return values;
}

std::vector<GdotStrain> parse_strain_for_gdot(const std::string& option, const std::string& text) {
  std::vector<GdotStrain> pairs;
  if (is_blank(text)) return pairs;
  const std::vector<std::string> items = split(text, ',');
  std::map<double, std::size_t> seen;
  for (std::size_t i = 0; i < items.size(); ++i) {
    const std::string& item = items[i];
    const ItemError refuse{option, i + 1, item, kPairSyntax};
    if (item.empty()) refuse("is empty");
    const std::vector<std::string> parts = split(item, ':');
    if (parts.size() != 2) refuse("is not a pair gdot:strain");
    double v[2];
    for (int k = 0; k < 2; ++k) {
      Decimal d;
      bool fits = true;
      if (parts[k].empty() || !scan_decimal(parts[k], &d, &fits))
        refuse(std::string("has ") + (k ? "strain" : "gdot") + " '" + parts[k] + "', not a number");
      v[k] = to_double(parts[k], refuse);
    }
    if (!(v[0] > 0)) refuse("has gdot " + parts[0] + "; gdot must be > 0");
    if (!(v[1] > 0)) refuse("has strain " + parts[1] + "; the strain must be > 0");
    const auto [it, fresh] = seen.emplace(v[0], i);
    if (!fresh)
      refuse("names gdot " + to_text(v[0]) + " again (item " + std::to_string(it->second + 1) +
             " '" + items[it->second] + "')");
    pairs.push_back({v[0], v[1]});
    if (pairs.size() > kMaxListValues)
      refuse("makes the list longer than " + std::to_string(kMaxListValues) + " pairs");
  }
  return pairs;
}

std::string task_key(double alpha, double phi, double gdot, std::uint64_t seed) {
  // + 0.0 turns -0 into 0: one value, one key.
  return "a" + to_text(alpha + 0.0) + "_p" + to_text(phi + 0.0) + "_g" + to_text(gdot + 0.0) +
         "_s" + std::to_string(seed);
}

void SweepSpec::check() const {
  auto check_list = [](const char* option, const auto& values) {
    if (values.empty()) throw Error(std::string("option ") + option + " has no values");
    if (values.size() > kMaxListValues)
      throw Error(std::string("option ") + option + " has " + std::to_string(values.size()) +
                  " values; allowed at most " + std::to_string(kMaxListValues));
    auto sorted = values;
    for (const auto v : sorted)
      if (!std::isfinite(double(v)))  // would also break the sort below
        throw Error(std::string("option ") + option + " has a value that is not a finite number");
    std::sort(sorted.begin(), sorted.end());
    const auto dup = std::adjacent_find(sorted.begin(), sorted.end());
    if (dup != sorted.end())
      throw Error(std::string("option ") + option + ": the value " + value_text(*dup) +
                  " appears twice (allowed: each value once)");
  };
  check_list("-alpha", alpha);
  check_list("-phi", phi);
  check_list("-gdot", gdot);
  check_list("-seed", seed);
  // The four sizes are each <= kMaxListValues, so their product cannot overflow 64 bits.
  const unsigned long long n =
      (unsigned long long)alpha.size() * phi.size() * gdot.size() * seed.size();
  if (n > kMaxSweepTasks)
    throw Error("sweep: " + std::to_string(alpha.size()) + " alpha x " +
                std::to_string(phi.size()) + " phi x " + std::to_string(gdot.size()) + " gdot x " +
                std::to_string(seed.size()) + " seeds = " + std::to_string(n) +
                " tasks; allowed at most " + std::to_string(kMaxSweepTasks));

  std::map<double, double> strain_of;  // each gdot once
  for (const GdotStrain& g : strain_for_gdot) {
    if (std::find(gdot.begin(), gdot.end(), g.gdot) == gdot.end()) {
      std::string rates;
      for (std::size_t k = 0; k < gdot.size() && k < 12; ++k)
        rates += (k ? "," : "") + to_text(gdot[k]);
      if (gdot.size() > 12) rates += ",...";
      throw Error("option -strain_for_gdot names gdot " + to_text(g.gdot) +
                  ", which is not one of the sweep's rates (allowed: a value of -gdot " + rates +
                  ")");
    }
    if (!(g.strain > 0 && std::isfinite(g.strain)))
      throw Error("option -strain_for_gdot " + to_text(g.gdot) + ":" + to_text(g.strain) +
                  " is out of range: allowed a strain > 0");
    if (!strain_of.emplace(g.gdot, g.strain).second)
      throw Error("option -strain_for_gdot names gdot " + to_text(g.gdot) +
                  " twice (allowed: each gdot once)");
  }
}

std::vector<PlannedTask> plan_tasks(const SweepSpec& spec) {
  spec.check();
  std::map<double, double> strain_of;
  for (const GdotStrain& g : spec.strain_for_gdot) strain_of.emplace(g.gdot, g.strain);
  const std::size_t n = spec.task_count();
  std::vector<PlannedTask> tasks;
  tasks.reserve(n);
  for (const double alpha : spec.alpha) {
    for (const double phi : spec.phi) {
      bool box_checked = false;  // the box depends on N, alpha, phi, size_ratio and skin only
      for (const double gdot : spec.gdot) {
        const auto own = strain_of.find(gdot);
        for (const std::uint64_t seed : spec.seed) {
          PlannedTask t;
          t.params = spec.base;
          t.params.alpha = alpha;
          t.params.phi = phi;
          t.params.gdot = gdot;
          t.params.seed = seed;
          if (own != strain_of.end()) t.params.strain = own->second;
          t.key = task_key(t.params);
          try {
            t.params.validate();
            if (!box_checked) t.params.validate_box();
            box_checked = true;
          } catch (const Error& e) {
            std::string from;
            if (own != strain_of.end())
              from = " (its strain " + to_text(own->second) + " is from -strain_for_gdot)";
            throw Error("sweep task " + t.key + from + ": " + e.what());
          }
          tasks.push_back(std::move(t));
        }
      }
    }
  }
  return tasks;
}

}  // namespace sphero
