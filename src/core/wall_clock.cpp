#include "sphero/core/wall_clock.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>

namespace sphero {

double unix_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

namespace {
std::string stamp(const char* format, bool utc) {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  if (utc)
    gmtime_r(&t, &tm);
  else
    localtime_r(&t, &tm);
  char b[40];
  std::strftime(b, sizeof b, format, &tm);
  return b;
}
}  // namespace

std::string iso_utc_now() {
  return stamp("%Y-%m-%dT%H:%M:%SZ", true);
}
std::string local_clock_text() {
  return stamp("%Y-%m-%d %H:%M:%S", false);
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char b[64];
  const long long t = (long long)std::llround(s);
  if (t >= 86400)
    std::snprintf(b, sizeof b, "%lldd%02lldh", t / 86400, (t / 3600) % 24);
  else
    std::snprintf(b, sizeof b, "%lldh%02lldm%02llds", t / 3600, (t / 60) % 60, t % 60);
  return b;
}

}  // namespace sphero
