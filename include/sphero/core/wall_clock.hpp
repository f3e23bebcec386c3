#pragma once
// Calendar time for records (archive rows, creation stamps): never used for anything a result
// depends on.
#include <string>

namespace sphero {

double unix_seconds();           // seconds since 1970-01-01 UTC
std::string iso_utc_now();       // "2026-12-16T19:05:21Z"
std::string local_clock_text();  // "2026-12-16 19:05:21", for log lines
// A span of seconds as "1h02m03s" (or "3d04h" from a day on); "?" for a negative or NaN one.
std::string format_duration(double seconds);

}  // namespace sphero
