#include "study_util.h"

#include <fcntl.h>
#include <unistd.h>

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

namespace {
[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw Error("cannot write '" + path + "' (" + what + "): " + std::strerror(errno) +
              "; free disk space or fix the folder's permissions, then run the command again");
}
}  // namespace

void writeFileDurably(const std::string& path, const std::string& bytes) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  // The process's own temporary name: two processes writing one file at once (the shards of a
  // sweep writing its plan) never write into each other's.
  const fs::path tmp = target.string() + ".tmp" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("open", tmp.string());
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int saved = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      errno = saved;
      fail("write", tmp.string());
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int saved = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    errno = saved;
    fail("fsync", tmp.string());
  }
  ::close(fd);
  if (::rename(tmp.c_str(), target.c_str()) != 0) fail("rename", path);
  const std::string dir = target.parent_path().empty() ? "." : target.parent_path().string();
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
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
