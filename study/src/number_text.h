#pragma once

// How the study's exports and report write numbers (private to palpate_study): one place for the
// CSV files' round-trip text and the report's fixed-point text.

#include <cmath>
#include <cstdio>
#include <string>

namespace palpate::study::detail {

// Shortest text that reads back as the same double at `precision` 17 ("" for NaN: a missing
// value in a CSV file).
inline std::string num(double v, int precision = 17) {
  if (!std::isfinite(v)) return "";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", precision, v);
  return buf;
}

// `decimals` after the point for the report's tables ("–" for a missing value).
inline std::string fixed(double v, int decimals) {
  if (!std::isfinite(v)) return "–";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

}  // namespace palpate::study::detail
