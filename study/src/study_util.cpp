#include "study_util.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "palpate/core/error.h"
#include "palpate/core/safe_files.h"

namespace palpate::study::detail {

std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::uint64_t fnv1a64Sized(const std::string& bytes, std::uint64_t h) {
  const std::uint64_t n = bytes.size();
  h = fnv1a64(&n, sizeof n, h);
  return fnv1a64(bytes.data(), bytes.size(), h);
}

std::uint64_t fnv1a64Real(double value, std::uint64_t h) {
  const double x = std::isfinite(value) ? value : std::numeric_limits<double>::quiet_NaN();
  return fnv1a64(&x, sizeof x, h);
}

std::string hex64(std::uint64_t value) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(value));
  return buf;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read '" + path + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string fileChecksum(const std::string& path) {
  const std::string bytes = readFile(path);
  return hex64(fnv1a64(bytes.data(), bytes.size()));
}

std::string wallClockNow() {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t t = system_clock::to_time_t(now);
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[80];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", tm.tm_year + 1900,
                tm.tm_mon + 1, tm.tm_mday, tm.tm_hour, tm.tm_min, tm.tm_sec, static_cast<int>(ms));
  return buf;
}

std::int64_t monotonicNowNs() {
  using namespace std::chrono;
  return duration_cast<nanoseconds>(steady_clock::now().time_since_epoch()).count();
}

void writeFileDurably(const std::string& path, const std::string& bytes) {
  writeTextAtomically(path, bytes);  // temporary file, fsync, rename, fsync of the folder
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string nearestName(const std::string& text, const std::vector<std::string>& candidates) {
  const std::size_t limit = std::max<std::size_t>(2, text.size() / 3);
  std::string best;
  std::size_t best_distance = limit + 1;
  for (const std::string& c : candidates) {
    const std::size_t d = editDistance(text, c);
    if (d < best_distance) {
      best = c;
      best_distance = d;
    }
  }
  return best;
}

std::vector<ProbeResult> probesOfIds(const std::vector<ProbeResult>& all,
                                     const std::vector<int>& ids) {
  std::vector<ProbeResult> out;
  for (int id : ids) {
    for (const auto& p : all) {
      if (p.grasp_id == id) out.push_back(p);
    }
  }
  return out;
}

}  // namespace palpate::study::detail
