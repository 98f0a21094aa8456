#include "palpate/core/system_limits.h"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>

namespace palpate {

std::uint64_t availableMemoryBytes() {
  std::uint64_t available = 0;
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  std::uint64_t kb = 0;
  std::string unit;
  while (meminfo >> key >> kb) {
    std::getline(meminfo, unit);
    if (key == "MemAvailable:") {
      available = kb * 1024;
      break;
    }
  }
  if (available == 0) {
    const long pages = ::sysconf(_SC_AVPHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
    if (pages > 0 && page > 0) available = static_cast<std::uint64_t>(pages) * page;
  }
  // A container's limit (cgroup v2) can be far below the host's free memory.
  std::ifstream max_file("/sys/fs/cgroup/memory.max"),
      current_file("/sys/fs/cgroup/memory.current");
  std::uint64_t max = 0, current = 0;
  if ((max_file >> max) && (current_file >> current) && max > current) {
    available = available == 0 ? max - current : std::min(available, max - current);
  }
  return available;
}

std::string bytesText(std::uint64_t bytes) {
  // Whole units from 10 up ("420 MB", "25 GB"), one decimal below ("2.5 GB"); never exponents.
  const double b = static_cast<double>(bytes);
  const double scale = b >= 1e9 ? 1e9 : b >= 1e6 ? 1e6 : 1e3;
  const char* unit = b >= 1e9 ? " GB" : b >= 1e6 ? " MB" : " kB";
  const double v = b / scale;
  std::ostringstream os;
  os << std::fixed << std::setprecision(v < 10 ? 1 : 0) << v << unit;
  return os.str();
}

}  // namespace palpate
