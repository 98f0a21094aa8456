#pragma once

// Reading and writing files so that hostile or unlucky input cannot hang, exhaust memory or leave a
// half-written file (docs/robustness.md "Mechanisms"): every reader of an input or cache file
// opens it through readRegularFile, every writer of an output through writeFileAtomically, and
// every export escapes control characters with printableText.

#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <string>

namespace palpate {

// What readRegularFile found.
struct RegularFileRead {
  std::optional<std::string> bytes;  // the first `prefix` bytes (all of them by default)
  std::uint64_t size = 0;            // the file's size (bytes) when it is a regular file
  std::string problem;  // why nothing was read: "is a directory", "is not a regular file (a FIFO,
                        // a device or a socket)", "holds N bytes, more than ...", "cannot be read
                        // (reason)"; "" when bytes were read
};

// Reads a regular file of at most `max_bytes`. A FIFO, a device (/dev/zero), a socket or a
// directory is never read (the FIFO is opened without blocking, so nothing waits for a writer);
// the size is checked before any byte is read. With `prefix`, only the first `prefix` bytes are
// read (a header, to learn the size the file must have).
RegularFileRead readRegularFile(const std::string& path, std::uint64_t max_bytes,
                                std::uint64_t prefix = std::numeric_limits<std::uint64_t>::max());

// readRegularFile that throws palpate::Error "cannot read the WHAT file 'PATH': PROBLEM".
std::string readInputFile(const std::string& path, const std::string& what,
                          std::uint64_t max_bytes);

// The size bound of a JSON input: a parsed JSON document takes up to about 20 times its text in
// memory, so a file may hold at most 1/20 of the memory the machine has available.
std::uint64_t jsonInputBoundBytes();

// Writes `path` so that it is either the complete new file or not there at all (the previous file
// untouched): `write_to` writes a temporary file of the same folder (".tmp.PID.NAME"), which is
// flushed to disk (fsync) and renamed over `path`. On any failure the temporary file is removed
// and palpate::Error names `path` with the reason (the disk full, no permission, ...). `write_to`
// may throw palpate::Error; its message is kept.
void writeFileAtomically(const std::string& path,
                         const std::function<void(const std::string& tmp)>& write_to);
// writeFileAtomically of `bytes`.
void writeTextAtomically(const std::string& path, const std::string& bytes);

// Throws palpate::Error naming `dir` and the reason when a new file could not be created in it:
// a file in the way, a read-only file system, no permission. A missing folder is checked at the
// nearest folder above it that exists, and is not created (nothing is written when a command
// fails later). Commands check their output folder with it before they connect to a device or
// compute anything.
void checkWritableFolder(const std::string& dir, const std::string& what);
// checkWritableFolder, then creates the folder (and its parents) when missing.
void createWritableFolder(const std::string& dir, const std::string& what);

// `text` with every control character (U+0000-U+001F and U+007F, except tab and newline) written
// as "\u00XX", so that no export holds a raw NUL or escape byte (docs/robustness.md).
std::string printableText(const std::string& text);

}  // namespace palpate
