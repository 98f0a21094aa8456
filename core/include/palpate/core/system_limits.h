#pragma once

// What the machine can give a command, for limits derived from it rather than fixed guesses
// (docs/robustness.md).

#include <cstdint>
#include <string>

namespace palpate {

// Memory a new allocation can use now (bytes): MemAvailable of /proc/meminfo, capped by the
// cgroup's memory.max when one is set; the free physical pages when neither can be read.
std::uint64_t availableMemoryBytes();

// Bytes in decimal units for messages: "420 MB", "25 GB", "2.5 GB" (one decimal below 10).
std::string bytesText(std::uint64_t bytes);

}  // namespace palpate
