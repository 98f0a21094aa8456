#pragma once

// Small private helpers of palpate_study: checksums, clocks, durable file writes.

#include <cstdint>
#include <string>
#include <vector>

#include "palpate/study/trial_backend.h"

namespace palpate::study::detail {

// FNV-1a 64-bit of a byte string / of a file's bytes, as 16 lowercase hex digits. A checksum
// against corruption and mix-ups, not a cryptographic hash.
std::uint64_t fnv1a64(const void* data, std::size_t size, std::uint64_t h = 0xcbf29ce484222325ULL);
std::string hex64(std::uint64_t value);
// Row checksums: a text or blob as its length (uint64) then its bytes, so that adjacent fields
// cannot trade bytes; a real with every non-finite value as the one quiet NaN (the store keeps
// NaN as NULL and reads it back as that NaN).
std::uint64_t fnv1a64Sized(const std::string& bytes, std::uint64_t h);
std::uint64_t fnv1a64Real(double value, std::uint64_t h);
std::string fileChecksum(const std::string& path);  // throws palpate::Error when unreadable

// Wall clock as ISO 8601 UTC with milliseconds ("2026-12-12T07:28:30.123Z").
std::string wallClockNow();
// Monotonic clock (std::chrono::steady_clock) in nanoseconds.
std::int64_t monotonicNowNs();

// Writes `bytes` to `path` durably: temporary file of this process in the same folder, fsync,
// rename, fsync of the folder. A crash leaves either the old file or the new one, never a torn one.
// Throws palpate::Error naming the path and errno's text (e.g. "No space left on device").
void writeFileDurably(const std::string& path, const std::string& bytes);

std::string readFile(const std::string& path);  // throws palpate::Error

// The probes of `ids` among `all`, in the order of `ids` (a grasp without a probe is left out).
std::vector<ProbeResult> probesOfIds(const std::vector<ProbeResult>& all,
                                     const std::vector<int>& ids);
// Levenshtein distance (insertions, deletions, substitutions of bytes).
std::size_t editDistance(const std::string& a, const std::string& b);
// The candidate nearest to `text` by editDistance when it is at most a third of the text's length
// away (at least 2), "" otherwise: the suggestion for a misspelt name.
std::string nearestName(const std::string& text, const std::vector<std::string>& candidates);

}  // namespace palpate::study::detail
