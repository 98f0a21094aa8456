#include "cloud_file_check.h"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "palpate/core/error.h"

namespace fs = std::filesystem;

namespace palpate::detail {
namespace {

constexpr std::size_t kMaxHeaderBytes = 64 * 1024;
// Refuse declared sizes that could not be a real capture (guards memory against corrupt headers).
constexpr std::size_t kMaxPoints = 200'000'000;
// Values per field (PCL's widest descriptors hold a few hundred: VFH 308, ESF 640).
constexpr std::size_t kMaxCount = 1 << 16;

[[noreturn]] void fail(const std::string& path, const std::string& fault) {
  throw Error("cannot read '" + path + "': " + fault);
}

std::string describeStart(const std::string& head) {
  static const struct {
    const char* magic;
    const char* name;
  } kKnown[] = {{"\x89PNG", "a PNG image"},
                {"\xFF\xD8\xFF", "a JPEG image"},
                {"%PDF", "a PDF document"},
                {"PK\x03\x04", "a ZIP archive"},
                {"\x1F\x8B", "a gzip archive"},
                {"\x93NUMPY", "a NumPy array"},
                {"{", "JSON text"},
                {"solid", "an ASCII STL mesh"},
                {"SQLite format", "an SQLite database"}};
  for (const auto& k : kKnown) {
    if (head.compare(0, std::strlen(k.magic), k.magic) == 0) return k.name;
  }
  // Never the bytes themselves: a path to any file (a system file, a key) must not print it.
  const bool text = std::all_of(head.begin(), head.end(), [](char c) {
    return (c >= 32 && c < 127) || c == '\n' || c == '\r' || c == '\t';
  });
  return text ? "text in no format Palpate reads" : "binary data in no format Palpate reads";
}

// A token of an ascii PCD data row: a number as PCL writes them (also nan, inf).
bool isNumber(const std::string& token) {
  if (token.empty()) return false;
  char* end = nullptr;
  std::strtod(token.c_str(), &end);
  return end == token.c_str() + token.size();
}

// std::getline with a cap: a "line" of a binary or sparse file can be gigabytes long (a header
// claiming 100 million points over a 500 GB file of holes). Reads at most `max` characters.
bool boundedLine(std::istream& in, std::string& line, std::size_t max) {
  line.clear();
  std::istream::sentry ok(in, true);
  if (!ok) return false;
  std::streambuf* buf = in.rdbuf();
  for (int c; line.size() < max;) {
    c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      in.setstate(std::ios::eofbit);
      return !line.empty();
    }
    if (c == '\n') return true;
    line += static_cast<char>(c);
  }
  return true;
}

std::vector<std::string> split(const std::string& line) {
  std::istringstream is(line);
  std::vector<std::string> out;
  for (std::string t; is >> t;) out.push_back(t);
  return out;
}

std::size_t toSize(const std::string& path, const std::string& text, const std::string& what) {
  try {
    std::size_t pos = 0;
    const long long v = std::stoll(text, &pos);
    if (pos != text.size() || v < 0) throw std::invalid_argument(text);
    return static_cast<std::size_t>(v);
  } catch (const std::exception&) {
    fail(path, "header field " + what + " is not a non-negative integer ('" + text + "')");
  }
}

// PCL's PCDReader does not stop at the DATA line: it goes on reading lines as header while they
// are empty, comments or start with a keyword, and only the first other line ends the header. Data
// that happens to look like that (binary bytes "#...\nSIZE 4 4 4000000000\n...", found by
// fuzzing) redefines the fields after our checks and makes PCL allocate gigabytes or read out of
// bounds, so refuse any keyword line in that stretch. Leaves `in` anywhere; the caller rewinds.
void checkNothingReadsAsHeaderAfterData(const std::string& path, std::ifstream& in,
                                        std::size_t data_line) {
  static const char* const kKeywords[] = {"VERSION",   "FIELDS", "COLUMNS", "SIZE",
                                          "TYPE",      "COUNT",  "WIDTH",   "HEIGHT",
                                          "VIEWPOINT", "POINTS", "DATA"};
  std::string line;
  std::size_t scanned = 0, line_no = data_line;
  while (scanned < kMaxHeaderBytes && boundedLine(in, line, kMaxHeaderBytes - scanned)) {
    scanned += line.size() + 1;
    ++line_no;
    std::istringstream is(line);
    std::string first;
    if (!(is >> first) || first[0] == '#') continue;  // PCL skips these and reads on
    for (const char* k : kKeywords) {
      if (first.compare(0, std::strlen(k), k) == 0) {
        fail(path, "line " + std::to_string(line_no) + ", after DATA, reads as a header line ('" +
                       std::string(k) +
                       "...') to PCL's parser, which would then misread the "
                       "whole file; the file is corrupt (two headers?): re-export it");
      }
    }
    return;  // the first line that is neither: PCL's header ends here too
  }
}

// What a PCD header declares beyond the summary: each field's SIZE, COUNT and TYPE.
struct PcdHeader {
  std::vector<std::size_t> sizes, counts;
  std::vector<std::string> types;
  bool have_points = false;
  std::size_t data_line = 0;  // the DATA line's number
};

// Reads the header up to its DATA line into `s` and the returned fields; refuses a line that is
// no PCD keyword (PCL's reader crashes on one, found by fuzzing) and a header without DATA.
PcdHeader readPcdHeader(const std::string& path, std::ifstream& in, FileSummary& s) {
  PcdHeader h;
  std::string line;
  std::size_t header_bytes = 0;
  while (boundedLine(in, line, kMaxHeaderBytes + 1)) {
    header_bytes += line.size() + 1;
    ++h.data_line;
    if (header_bytes > kMaxHeaderBytes) fail(path, "PCD header has no DATA line (file corrupt?)");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto tok = split(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    const std::string& key = tok[0];
    if (key == "VERSION" || key == "VIEWPOINT") {
      // Not needed here; PCL reads them.
    } else if (key == "TYPE") {
      h.types.assign(tok.begin() + 1, tok.end());
    } else if (key == "FIELDS") {
      s.fields.assign(tok.begin() + 1, tok.end());
    } else if (key == "SIZE") {
      for (std::size_t i = 1; i < tok.size(); ++i) h.sizes.push_back(toSize(path, tok[i], "SIZE"));
    } else if (key == "COUNT") {
      for (std::size_t i = 1; i < tok.size(); ++i)
        h.counts.push_back(toSize(path, tok[i], "COUNT"));
    } else if (key == "WIDTH" && tok.size() > 1) {
      s.width = toSize(path, tok[1], "WIDTH");
    } else if (key == "HEIGHT" && tok.size() > 1) {
      s.height = toSize(path, tok[1], "HEIGHT");
    } else if (key == "POINTS" && tok.size() > 1) {
      s.points = toSize(path, tok[1], "POINTS");
      h.have_points = true;
    } else if (key == "DATA") {
      if (tok.size() < 2) fail(path, "PCD DATA line names no encoding");
      s.encoding = tok[1];
      break;
    } else {
      std::string shown;
      for (char c : key.substr(0, 24)) shown += (c >= 32 && c < 127) ? c : '.';
      fail(path, "PCD header line " + std::to_string(h.data_line) + " starts with '" + shown +
                     "', not a PCD keyword (VERSION FIELDS SIZE TYPE COUNT WIDTH HEIGHT "
                     "VIEWPOINT POINTS DATA); the header is corrupt: re-export the cloud");
    }
  }
  if (s.encoding.empty()) fail(path, "PCD header ends without a DATA line (truncated file?)");
  return h;
}

// The header's fields agree with one another and with PCD's types, sizes and counts; the point
// count is plausible and WIDTH x HEIGHT = POINTS. Completes s.points, s.height, s.point_bytes.
void checkPcdFields(const std::string& path, PcdHeader& h, FileSummary& s) {
  if (s.encoding != "ascii" && s.encoding != "binary" && s.encoding != "binary_compressed") {
    fail(path, "unknown PCD DATA encoding '" + s.encoding + "'");
  }
  if (s.fields.empty()) fail(path, "PCD header has no FIELDS");
  if (h.sizes.size() != s.fields.size()) fail(path, "PCD SIZE and FIELDS have different lengths");
  if (h.counts.empty()) h.counts.assign(s.fields.size(), 1);
  if (h.counts.size() != s.fields.size()) {
    fail(path, "PCD COUNT and FIELDS have different lengths");
  }
  if (h.types.size() != s.fields.size()) fail(path, "PCD TYPE and FIELDS have different lengths");
  for (std::size_t i = 0; i < s.fields.size(); ++i) {
    const std::string& t = h.types[i];
    const std::size_t size = h.sizes[i];
    const bool size_ok = size == 1 || size == 2 || size == 4 || size == 8;
    const bool type_ok = t == "I" || t == "U" || (t == "F" && (size == 4 || size == 8));
    if (!size_ok || !type_ok) {
      fail(path, "PCD field '" + s.fields[i] + "' has TYPE '" + t + "' and SIZE " +
                     std::to_string(size) +
                     "; PCD allows I/U of 1, 2, 4, 8 bytes and F of "
                     "4 or 8");
    }
    if (h.counts[i] < 1 || h.counts[i] > kMaxCount) {
      fail(path, "PCD field '" + s.fields[i] + "' has COUNT " + std::to_string(h.counts[i]) +
                     ", outside 1.." + std::to_string(kMaxCount) + " (corrupt header?)");
    }
  }
  if (s.width > kMaxPoints || s.height > kMaxPoints) {
    fail(path, "PCD declares an implausible WIDTH " + std::to_string(s.width) + " x HEIGHT " +
                   std::to_string(s.height) + " (corrupt header?)");
  }
  if (!h.have_points) s.points = s.width * std::max<std::size_t>(s.height, 1);
  if (s.height == 0) s.height = 1;
  if (s.width * s.height != s.points) {
    fail(path, "PCD WIDTH x HEIGHT (" + std::to_string(s.width) + " x " + std::to_string(s.height) +
                   ") does not match POINTS " + std::to_string(s.points));
  }
  if (s.points > kMaxPoints)
    fail(path,
         "PCD declares an implausible " + std::to_string(s.points) + " points (corrupt header?)");
  std::size_t point_bytes = 0;
  for (std::size_t i = 0; i < h.sizes.size(); ++i) point_bytes += h.sizes[i] * h.counts[i];
  s.point_bytes = point_bytes;
}

// binary_compressed: the packed sizes' header says the points' bytes and the file holds them.
void checkCompressedData(const std::string& path, std::ifstream& in, std::uintmax_t available,
                         std::uintmax_t expected) {
  std::uint32_t sizes_hdr[2] = {0, 0};
  if (available < sizeof(sizes_hdr)) fail(path, "truncated: compressed data header missing");
  in.read(reinterpret_cast<char*>(sizes_hdr), sizeof(sizes_hdr));
  if (sizes_hdr[1] != expected) {
    fail(path, "compressed data unpacks to " + std::to_string(sizes_hdr[1]) + " bytes, " +
                   std::to_string(expected) + " expected (corrupt file?)");
  }
  if (available < sizes_hdr[0] + sizeof(sizes_hdr)) {
    fail(path, "truncated: compressed data holds " + std::to_string(available - sizeof(sizes_hdr)) +
                   " of " + std::to_string(sizes_hdr[0]) + " bytes");
  }
}

// ascii: each row must be the header's values as numbers: PCL's ascii reader turns any other text
// into points (50 rows of prose became 5000 "finite points").
void checkAsciiRows(const std::string& path, std::ifstream& in, const PcdHeader& h,
                    const FileSummary& s) {
  std::size_t values = 0;
  for (std::size_t c : h.counts) values += c;
  std::size_t rows = 0, row_line = h.data_line;
  // A row longer than this is not a row of numbers (a file of holes has no line breaks).
  constexpr std::size_t kMaxRowBytes = 1 << 20;
  for (std::string line; boundedLine(in, line, kMaxRowBytes);) {
    ++row_line;
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    if (line[first] == '#') continue;  // a comment, as PCL's reader skips it
    if (rows < s.points) {
      const auto tok = split(line);
      const auto bad = std::find_if_not(tok.begin(), tok.end(), isNumber);
      if (tok.size() < values && bad == tok.end() && in.eof()) {
        // The file ends inside this row (no line break after it): a cut-off file.
        fail(path, "truncated: ascii data row " + std::to_string(rows + 1) + " (line " +
                       std::to_string(row_line) + ", the file's last) holds " +
                       std::to_string(tok.size()) + " of " + std::to_string(values) +
                       " values, and POINTS says " + std::to_string(s.points) + " rows");
      }
      if (tok.size() != values || bad != tok.end()) {
        std::string shown;
        for (char c : (bad != tok.end() ? *bad : line).substr(0, 24)) {
          shown += (c >= 32 && c < 127) ? c : '.';
        }
        fail(path, "ascii data row " + std::to_string(rows + 1) + " (line " +
                       std::to_string(row_line) + ") is not " + std::to_string(values) +
                       " numbers, one per FIELDS value (" + std::to_string(tok.size()) +
                       " values; '" + shown +
                       "' ...); the data is not this header's: "
                       "re-export the cloud");
      }
    }
    ++rows;
  }
  if (rows < s.points) {
    fail(path, "truncated: " + std::to_string(rows) + " data rows, POINTS says " +
                   std::to_string(s.points));
  }
  if (rows > s.points) {
    // PCL reads POINTS rows and drops the rest without a word.
    fail(path, std::to_string(rows) + " ascii data rows, but POINTS says " +
                   std::to_string(s.points) +
                   "; the header does not describe the data: set POINTS (and WIDTH x HEIGHT) "
                   "to the number of rows, or re-export the cloud");
  }
}

FileSummary checkPcd(const std::string& path, std::ifstream& in, std::uintmax_t file_size) {
  FileSummary s;
  s.kind = FileKind::kPcd;
  PcdHeader h = readPcdHeader(path, in, s);
  checkPcdFields(path, h, s);
  const std::uintmax_t data_start = static_cast<std::uintmax_t>(in.tellg());
  checkNothingReadsAsHeaderAfterData(path, in, h.data_line);
  in.clear();
  in.seekg(static_cast<std::streamoff>(data_start));
  const std::uintmax_t available = file_size - std::min(file_size, data_start);
  const std::uintmax_t expected = static_cast<std::uintmax_t>(s.point_bytes) * s.points;
  if (s.encoding == "binary") {
    if (available < expected) {
      fail(path, "truncated: binary data holds " + std::to_string(available) + " bytes, " +
                     std::to_string(expected) + " expected for " + std::to_string(s.points) +
                     " points");
    }
  } else if (s.encoding == "binary_compressed") {
    checkCompressedData(path, in, available, expected);
  } else {
    checkAsciiRows(path, in, h, s);
  }
  return s;
}

std::size_t plyTypeSize(const std::string& path, const std::string& type) {
  static const struct {
    const char* name;
    std::size_t size;
  } kTypes[] = {{"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},
                {"short", 2}, {"ushort", 2},  {"int16", 2},  {"uint16", 2},
                {"int", 4},   {"uint", 4},    {"int32", 4},  {"uint32", 4},
                {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  for (const auto& t : kTypes) {
    if (type == t.name) return t.size;
  }
  fail(path, "unknown PLY property type '" + type + "'");
}

// The vertex rows of an ascii PLY whose first element is its vertices: each must be one number per
// vertex property (PCL's reader turns text rows into zeros, then "empty capture?").
void checkAsciiPlyVertices(const std::string& path, std::ifstream& in, const FileSummary& s,
                           std::size_t header_lines) {
  std::string line;
  std::size_t rows = 0, line_no = header_lines;
  constexpr std::size_t kMaxRowBytes = 1 << 20;
  while (rows < s.points && boundedLine(in, line, kMaxRowBytes)) {
    ++line_no;
    const auto tok = split(line);
    if (tok.empty()) continue;
    if (tok.size() != s.fields.size() ||
        std::find_if_not(tok.begin(), tok.end(), isNumber) != tok.end()) {
      fail(path, "ascii PLY vertex row " + std::to_string(rows + 1) + " (line " +
                     std::to_string(line_no) + ") is not " + std::to_string(s.fields.size()) +
                     " numbers, one per vertex property (" + std::to_string(tok.size()) +
                     " values); the data is not this header's: re-export the cloud");
    }
    ++rows;
  }
  if (rows < s.points) {
    fail(path, "truncated: " + std::to_string(rows) + " ascii vertex rows, the header says " +
                   std::to_string(s.points));
  }
}

FileSummary checkPly(const std::string& path, std::ifstream& in, std::uintmax_t file_size) {
  FileSummary s;
  s.kind = FileKind::kPly;
  std::string line, element, first_element;
  std::size_t vertex_bytes = 0, face_min_bytes = 0, header_bytes = 0, header_lines = 0;
  bool ended = false;
  while (boundedLine(in, line, kMaxHeaderBytes + 1)) {
    ++header_lines;
    header_bytes += line.size() + 1;
    if (header_bytes > kMaxHeaderBytes) fail(path, "PLY header has no end_header line");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto tok = split(line);
    if (tok.empty()) continue;
    if (tok[0] == "format" && tok.size() > 1) {
      s.encoding = tok[1];
    } else if (tok[0] == "element") {
      if (tok.size() < 3) fail(path, "PLY element line needs a name and a count: '" + line + "'");
      element = tok[1];
      if (first_element.empty()) first_element = element;
      const std::size_t n = toSize(path, tok[2], "element " + element);
      if (element == "vertex") s.points = n;
      if (element == "face") s.faces = n;
    } else if (tok[0] == "property") {
      if (tok.size() < 3) fail(path, "PLY property line needs a type and a name: '" + line + "'");
      const bool is_list = tok[1] == "list";
      if (is_list && tok.size() < 5) fail(path, "PLY list property is incomplete: '" + line + "'");
      if (element == "vertex") {
        s.fields.push_back(tok.back());
        if (is_list) {
          // PCL sizes a per-vertex list by the first vertex and asserts (aborts) when a later
          // one is longer (found by fuzzing; also seen on real multi-view-stereo clouds).
          fail(path, "PLY vertex property '" + tok.back() +
                         "' is a list, which PCL's reader cannot read reliably; save the cloud "
                         "with scalar vertex properties only (x y z, normals, colours)");
        }
        vertex_bytes += plyTypeSize(path, tok[1]);
      } else if (element == "face" && is_list) {
        // At least the count and three indices per face.
        face_min_bytes += plyTypeSize(path, tok[2]) + 3 * plyTypeSize(path, tok[3]);
      }
    } else if (tok[0] == "end_header") {
      ended = true;
      break;
    } else if (tok[0] != "ply" && tok[0] != "comment" && tok[0] != "obj_info" &&
               tok[0] != "format" && tok[0] != "element" && tok[0] != "property") {
      std::string shown;
      for (char c : tok[0].substr(0, 24)) shown += (c >= 32 && c < 127) ? c : '.';
      fail(path, "PLY header line '" + shown +
                     "...' is not a PLY keyword (ply, format, comment, obj_info, element, "
                     "property, end_header); the header is corrupt: re-export the file");
    }
  }
  if (!ended) fail(path, "PLY header ends without end_header (truncated file?)");
  if (s.encoding != "ascii" && s.encoding != "binary_little_endian" &&
      s.encoding != "binary_big_endian") {
    fail(path, "unknown PLY format '" + s.encoding + "'");
  }
  if (s.points > kMaxPoints || s.faces > kMaxPoints) {
    fail(path, "PLY declares an implausible number of vertices or faces (corrupt header?)");
  }
  s.point_bytes = vertex_bytes;
  if (s.encoding != "ascii") {
    const std::uintmax_t data_start = static_cast<std::uintmax_t>(in.tellg());
    const std::uintmax_t available = file_size - std::min(file_size, data_start);
    const std::uintmax_t expected = static_cast<std::uintmax_t>(vertex_bytes) * s.points +
                                    static_cast<std::uintmax_t>(face_min_bytes) * s.faces;
    if (available < expected) {
      fail(path, "truncated: " + std::to_string(available) + " bytes of data, at least " +
                     std::to_string(expected) + " expected for " + std::to_string(s.points) +
                     " vertices and " + std::to_string(s.faces) + " faces");
    }
  } else if (first_element == "vertex") {
    checkAsciiPlyVertices(path, in, s, header_lines);
  }
  return s;
}

// One index of a face corner ("v", "v/vt", "v//vn", "v/vt/vn"): a non-zero integer, negative
// counting back from the last element defined so far (OBJ's relative indices), which must exist.
void checkObjIndex(const std::string& path, std::size_t line_no, const std::string& corner,
                   const std::string& text, std::size_t defined, const char* what) {
  long long v = 0;
  std::size_t used = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || v == 0) {
    fail(path, "OBJ line " + std::to_string(line_no) + ": face corner '" + corner +
                   "' is not a vertex index (v, v/vt, v//vn or v/vt/vn, counting from 1)");
  }
  const long long n = static_cast<long long>(defined);
  if (v > n || v < -n) {
    fail(path, "OBJ line " + std::to_string(line_no) + ": face corner '" + corner + "' refers to " +
                   what + " " + std::to_string(v) + ", but only " + std::to_string(defined) +
                   " are defined before it (corrupt or cut file?)");
  }
}

FileSummary checkObj(const std::string& path, std::ifstream& in) {
  FileSummary s;
  s.kind = FileKind::kObj;
  s.encoding = "ascii";
  std::string line;
  std::size_t line_no = 0, normals = 0, texcoords = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto tok = split(line);
    if (tok.empty()) continue;
    if (tok[0] == "v") {
      if (tok.size() < 4) {
        fail(path, "OBJ vertex line with fewer than 3 coordinates: '" + line + "'");
      }
      ++s.points;
    } else if (tok[0] == "vn") {
      ++normals;
    } else if (tok[0] == "vt") {
      ++texcoords;
    } else if (tok[0] == "f") {
      // PCL's OBJ reader indexes its per-vertex arrays with these without a range check: an
      // index past the end wrote outside the heap block (found by fuzzing), so check them all.
      if (tok.size() < 4) fail(path, "OBJ face line with fewer than 3 corners: '" + line + "'");
      for (std::size_t i = 1; i < tok.size(); ++i) {
        const std::string& corner = tok[i];
        const std::size_t a = corner.find('/');
        checkObjIndex(path, line_no, corner, corner.substr(0, a), s.points, "vertex");
        if (a == std::string::npos) continue;
        const std::size_t b = corner.find('/', a + 1);
        const std::string vt = corner.substr(a + 1, b == std::string::npos ? b : b - a - 1);
        if (!vt.empty()) checkObjIndex(path, line_no, corner, vt, texcoords, "texture coordinate");
        if (b == std::string::npos) continue;
        const std::string vn = corner.substr(b + 1);
        if (!vn.empty() || b + 1 == corner.size()) {
          checkObjIndex(path, line_no, corner, vn, normals, "normal");
        }
      }
      ++s.faces;
    }
  }
  s.fields = {"x", "y", "z"};
  if (s.points == 0) fail(path, "OBJ file has no vertex ('v x y z') lines");
  return s;
}

}  // namespace

bool hasField(const FileSummary& summary, const std::string& name) {
  return std::find(summary.fields.begin(), summary.fields.end(), name) != summary.fields.end();
}

FileSummary checkCloudFile(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(path, "no such file (check the path)");
  if (fs::is_directory(path, ec)) fail(path, "it is a directory, not a cloud file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) fail(path, "cannot get its size: " + ec.message());
  if (size == 0) fail(path, "the file is empty");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open it for reading (permissions?)");
  std::string head(std::min<std::uintmax_t>(size, 64), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  in.clear();
  in.seekg(0);

  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  const bool looks_pcd =
      head.rfind("# .PCD", 0) == 0 || head.rfind("VERSION", 0) == 0 || head.rfind("FIELDS", 0) == 0;
  const bool looks_ply = head.rfind("ply\n", 0) == 0 || head.rfind("ply\r\n", 0) == 0;
  if (ext == ".pcd") {
    if (!looks_pcd) fail(path, "not a PCD file (" + describeStart(head) + ")");
    return checkPcd(path, in, size);
  }
  if (ext == ".ply") {
    if (!looks_ply) fail(path, "not a PLY file (" + describeStart(head) + ")");
    return checkPly(path, in, size);
  }
  if (ext == ".obj") {
    if (head.find('\0') != std::string::npos) {
      fail(path, "not a text OBJ file (" + describeStart(head) + ")");
    }
    return checkObj(path, in);
  }
  if (looks_pcd) return checkPcd(path, in, size);
  if (looks_ply) return checkPly(path, in, size);
  fail(path, "unsupported format '" + ext + "' (" + describeStart(head) +
                 "); Palpate reads .pcd, .ply and .obj");
}

}  // namespace palpate::detail
