#pragma once

// Checks a point-cloud or mesh file before a third-party parser sees it, so that a truncated,
// foreign or inconsistent file gives a clear palpate::Error instead of a crash or a silent partial
// read. Internal to palpate_core.

#include <cstddef>
#include <string>
#include <vector>

namespace palpate::detail {

enum class FileKind { kPcd, kPly, kObj };

struct FileSummary {
  FileKind kind = FileKind::kPcd;
  std::string encoding;  // "ascii", "binary", "binary_compressed", "binary_little_endian"...
  std::vector<std::string> fields;    // point fields (PCD FIELDS, PLY vertex properties)
  std::size_t points = 0;             // declared number of points / vertices
  std::size_t faces = 0;              // PLY faces / OBJ faces
  std::size_t width = 0, height = 0;  // PCD organization
  std::size_t point_bytes = 0;        // bytes of one point's (vertex's) fields in the file
};

// Sniffs the content (not only the extension) and validates header, declared sizes and file length.
// Throws palpate::Error naming `path` and the fault.
FileSummary checkCloudFile(const std::string& path);

bool hasField(const FileSummary& summary, const std::string& name);

}  // namespace palpate::detail
