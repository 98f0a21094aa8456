#include "palpate/core/grasp_pool_io.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/safe_files.h"

namespace palpate {
namespace {

using nlohmann::json;

// Everything a row / object may carry, before it becomes a Grasp.
struct GraspFields {
  std::optional<int> id;
  std::optional<Eigen::Vector3d> position, approach, closing, axis;
  std::optional<Eigen::Vector4d> quaternion_wxyz;
  std::optional<double> width, score, antipodal, approach_angle, config_distance, pad_coverage;
  std::optional<bool> reachable;
  std::optional<std::string> source;
};

Grasp buildGrasp(const GraspFields& f, const std::string& where) {
  auto need = [&where](bool ok, const std::string& what) {
    if (!ok) throw Error(where + ": " + what);
  };
  need(f.id.has_value(), "missing 'id'");
  need(f.position.has_value(), "missing 'position'");
  need(f.width.has_value(), "missing 'width' (opening between the pads, m)");
  need(f.position->allFinite(), "'position' is not finite");
  need(std::isfinite(*f.width) && *f.width >= 0.0 && *f.width < 1.0,
       "'width' must be a finite opening in metres in [0, 1)");
  Grasp g;
  g.id = *f.id;
  g.width = *f.width;
  Eigen::Matrix3d r;
  if (f.approach && f.closing) {
    const Eigen::Vector3d& a = *f.approach;
    const Eigen::Vector3d& b = *f.closing;
    need(a.allFinite() && b.allFinite(), "'approach' and 'closing' must be finite");
    need(std::abs(a.norm() - 1.0) < 1e-4 && std::abs(b.norm() - 1.0) < 1e-4,
         "'approach' and 'closing' must be unit vectors");
    need(std::abs(a.dot(b)) < 1e-4, "'approach' and 'closing' must be perpendicular");
    const Eigen::Vector3d c = f.axis ? *f.axis : a.cross(b);
    need(c.allFinite() && (c - a.cross(b)).norm() < 1e-4,
         "'axis' must equal approach x closing (a right-handed frame)");
    // The given numbers are kept as they are, so a file written by Palpate loads back bit-exact.
    r.col(0) = a;
    r.col(1) = b;
    r.col(2) = c;
    if (f.quaternion_wxyz) {
      const Eigen::Vector4d& q = *f.quaternion_wxyz;
      need(q.allFinite() && q.norm() > 1e-9, "'quaternion_wxyz' must be finite and non-zero");
      const Eigen::Quaterniond qq = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized();
      need(qq.angularDistance(Eigen::Quaterniond(r)) < 1e-4,
           "'quaternion_wxyz' disagrees with 'approach'/'closing'");
    }
  } else if (f.quaternion_wxyz) {
    const Eigen::Vector4d& q = *f.quaternion_wxyz;
    need(q.allFinite() && q.norm() > 1e-9, "'quaternion_wxyz' must be finite and non-zero");
    r = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  } else {
    throw Error(where + ": needs an orientation: 'approach' and 'closing', or 'quaternion_wxyz'");
  }
  g.frame.linear() = r;
  g.frame.translation() = *f.position;
  g.scores.score = f.score.value_or(0.0);
  g.scores.antipodal = f.antipodal.value_or(0.0);
  g.scores.approach_angle = f.approach_angle.value_or(0.0);
  g.scores.config_distance = f.config_distance.value_or(0.0);
  g.scores.pad_coverage = f.pad_coverage.value_or(0.0);
  need(std::isfinite(g.scores.score) && std::isfinite(g.scores.approach_angle) &&
           std::isfinite(g.scores.config_distance),
       "scores must be finite numbers");
  need(g.scores.antipodal >= 0.0 && g.scores.antipodal <= 1.0, "'antipodal' must be in [0, 1]");
  need(g.scores.pad_coverage >= 0.0 && g.scores.pad_coverage <= 1.0,
       "'pad_coverage' must be in [0, 1]");
  g.reachable = f.reachable.value_or(true);
  try {
    g.source = f.source ? graspSourceFromString(*f.source) : GraspSource::kImported;
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  return g;
}

void checkIds(const std::vector<Grasp>& grasps, const std::vector<std::string>& where) {
  std::map<int, std::size_t> seen;
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    const auto [it, fresh] = seen.emplace(grasps[i].id, i);
    if (!fresh) {
      throw Error(where[i] + ": id " + std::to_string(grasps[i].id) + " is used twice (also " +
                  where[it->second] + "); every grasp needs its own id");
    }
  }
}

std::string readFile(const std::string& path) {
  return readInputFile(path, "grasp pool", jsonInputBoundBytes());
}

std::string number(double v) {
  std::ostringstream os;
  os.precision(std::numeric_limits<double>::max_digits10);
  os << v;
  return os.str();
}

// ---- JSON ----

Eigen::Vector3d jsonVec3(const json& j, const std::string& key, const std::string& where) {
  const json& v = j[key];
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
      !v[2].is_number()) {
    throw Error(where + ": '" + key + "' must be an array of 3 numbers");
  }
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

}  // namespace

void saveGraspPoolJson(const std::string& path, const GraspPool& pool) {
  json grasps = json::array();
  for (const Grasp& g : pool.grasps) {
    const Eigen::Quaterniond q = g.quaternion();
    const Eigen::Vector3d p = g.position(), a = g.approach(), b = g.closing(), c = g.axis();
    grasps.push_back({{"id", g.id},
                      {"position", {p.x(), p.y(), p.z()}},
                      {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
                      {"approach", {a.x(), a.y(), a.z()}},
                      {"closing", {b.x(), b.y(), b.z()}},
                      {"axis", {c.x(), c.y(), c.z()}},
                      {"width", g.width},
                      {"score", g.scores.score},
                      {"antipodal", g.scores.antipodal},
                      {"reachable", g.reachable},
                      {"approach_angle_rad", g.scores.approach_angle},
                      {"config_distance_rad", g.scores.config_distance},
                      {"pad_coverage", g.scores.pad_coverage},
                      {"source", toString(g.source)}});
  }
  const json j = {{"units", "m"},
                  {"grasps", grasps},
                  {"stats",
                   {{"sampled", pool.stats.sampled},
                    {"feasible", pool.stats.feasible},
                    {"kept", pool.stats.kept},
                    {"time_ms", pool.stats.time_ms}}}};
  writeTextAtomically(path, j.dump(2) + "\n");
}

namespace {

// The optional numbers of a grasp, under the same names in JSON keys and CSV columns; `num` reads
// one by name (std::nullopt when absent) and throws on a value that is not a number.
template <class Num>
void readNumbers(GraspFields& f, const Num& num) {
  f.width = num("width");
  f.score = num("score");
  f.antipodal = num("antipodal");
  f.approach_angle = num("approach_angle_rad");
  f.config_distance = num("config_distance_rad");
  f.pad_coverage = num("pad_coverage");
}

// One entry of the 'grasps' array (`w` names the file and entry in errors), lengths as written.
GraspFields jsonGrasp(const json& o, const std::string& w) {
  GraspFields f;
  auto num = [&](const char* key) -> std::optional<double> {
    if (!o.contains(key)) return std::nullopt;
    if (!o[key].is_number()) throw Error(w + ": '" + key + "' must be a number");
    return o[key].get<double>();
  };
  if (o.contains("id")) {
    if (!o["id"].is_number_integer()) throw Error(w + ": 'id' must be an integer");
    // get<int>() would silently wrap a larger id (4294967297 -> 1) onto another grasp's.
    const auto id = o["id"].get<std::int64_t>();
    if (o["id"].is_number_unsigned() && o["id"].get<std::uint64_t>() > 2'000'000'000u) {
      throw Error(w + ": 'id' " + o["id"].dump() + " is out of range (|id| <= 2e9)");
    }
    if (id > 2'000'000'000 || id < -2'000'000'000) {
      throw Error(w + ": 'id' " + o["id"].dump() + " is out of range (|id| <= 2e9)");
    }
    f.id = static_cast<int>(id);
  }
  if (o.contains("position")) f.position = jsonVec3(o, "position", w);
  if (o.contains("approach")) f.approach = jsonVec3(o, "approach", w);
  if (o.contains("closing")) f.closing = jsonVec3(o, "closing", w);
  if (o.contains("axis")) f.axis = jsonVec3(o, "axis", w);
  if (o.contains("quaternion_wxyz")) {
    const json& q = o["quaternion_wxyz"];
    if (!q.is_array() || q.size() != 4 ||
        !std::all_of(q.begin(), q.end(), [](const json& v) { return v.is_number(); })) {
      throw Error(w + ": 'quaternion_wxyz' must be an array of 4 numbers [w, x, y, z]");
    }
    f.quaternion_wxyz = Eigen::Vector4d(q[0].get<double>(), q[1].get<double>(), q[2].get<double>(),
                                        q[3].get<double>());
  }
  readNumbers(f, num);
  if (o.contains("reachable")) {
    if (!o["reachable"].is_boolean()) throw Error(w + ": 'reachable' must be true or false");
    f.reachable = o["reachable"].get<bool>();
  }
  if (o.contains("source")) {
    if (!o["source"].is_string()) throw Error(w + ": 'source' must be a string");
    f.source = o["source"].get<std::string>();
  }
  return f;
}

// The optional 'stats' object: counts >= 0 and a time.
void readJsonStats(const json& s, const std::string& path, GraspPoolStats& stats) {
  auto count = [&](const char* key, std::size_t& dst) {
    if (!s.contains(key)) return;
    if (!s[key].is_number_unsigned()) {
      throw Error("grasp pool '" + path + "': stats." + key + " must be a count >= 0");
    }
    dst = s[key].get<std::size_t>();
  };
  count("sampled", stats.sampled);
  count("feasible", stats.feasible);
  count("kept", stats.kept);
  if (s.contains("time_ms")) {
    if (!s["time_ms"].is_number()) {
      throw Error("grasp pool '" + path + "': stats.time_ms must be a number");
    }
    stats.time_ms = s["time_ms"].get<double>();
  }
}

}  // namespace

GraspPool loadGraspPoolJson(const std::string& path) {
  const json j = parseJsonOrThrow(readFile(path), "grasp pool", path);
  if (!j.is_object() || !j.contains("grasps") || !j["grasps"].is_array()) {
    throw Error("grasp pool '" + path + "' needs a top-level object with a 'grasps' array");
  }
  // Lengths (position, width) are in `units`: "m" (what Palpate writes; the default) or "mm".
  double to_metres = 1.0;
  if (j.contains("units")) {
    const json& u = j["units"];
    if (u == "mm") {
      to_metres = 1e-3;
    } else if (u != "m") {
      throw Error("grasp pool '" + path + "': units " + u.dump() +
                  " is not a length unit Palpate reads; write \"m\" (or \"mm\")");
    }
  }
  GraspPool pool;
  std::vector<std::string> where;
  for (std::size_t i = 0; i < j["grasps"].size(); ++i) {
    const json& o = j["grasps"][i];
    const std::string w = "grasp pool '" + path + "': grasps[" + std::to_string(i) + "]";
    if (!o.is_object()) throw Error(w + " is not an object");
    GraspFields f = jsonGrasp(o, w);
    if (f.position) *f.position *= to_metres;
    if (f.width) *f.width *= to_metres;
    pool.grasps.push_back(buildGrasp(f, w));
    where.push_back(w);
  }
  checkIds(pool.grasps, where);
  pool.stats.kept = pool.grasps.size();
  if (j.contains("stats") && j["stats"].is_object()) readJsonStats(j["stats"], path, pool.stats);
  return pool;
}

// ---- CSV ----

namespace {

const char* const kColumns[] = {"id",
                                "position_x",
                                "position_y",
                                "position_z",
                                "quaternion_w",
                                "quaternion_x",
                                "quaternion_y",
                                "quaternion_z",
                                "approach_x",
                                "approach_y",
                                "approach_z",
                                "closing_x",
                                "closing_y",
                                "closing_z",
                                "axis_x",
                                "axis_y",
                                "axis_z",
                                "width",
                                "score",
                                "antipodal",
                                "reachable",
                                "approach_angle_rad",
                                "config_distance_rad",
                                "source",
                                "pad_coverage"};

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  std::string t = s.substr(a, b - a);
  if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
  return t;
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

}  // namespace

void saveGraspPoolCsv(const std::string& path, const GraspPool& pool) {
  std::ostringstream out;
  for (std::size_t i = 0; i < std::size(kColumns); ++i) out << (i ? "," : "") << kColumns[i];
  out << "\n";
  for (const Grasp& g : pool.grasps) {
    const Eigen::Quaterniond q = g.quaternion();
    const Eigen::Vector3d p = g.position(), a = g.approach(), b = g.closing(), c = g.axis();
    out << g.id;
    for (double v :
         {p.x(), p.y(), p.z(), q.w(), q.x(), q.y(), q.z(), a.x(), a.y(), a.z(), b.x(), b.y(), b.z(),
          c.x(), c.y(), c.z(), g.width, g.scores.score, g.scores.antipodal}) {
      out << "," << number(v);
    }
    out << "," << (g.reachable ? "true" : "false") << "," << number(g.scores.approach_angle) << ","
        << number(g.scores.config_distance) << "," << toString(g.source) << ","
        << number(g.scores.pad_coverage) << "\n";
  }
  writeTextAtomically(path, out.str());
}

namespace {

// A pool CSV's header: each column's index, and whether the orientation is a quaternion.
struct CsvHeader {
  std::map<std::string, std::size_t> column;
  std::size_t size = 0;
  bool has_q = false;
};

// Reads the first line that is not blank or a comment as the header and checks it names the
// columns a grasp needs; throws palpate::Error naming `file` and the line otherwise.
CsvHeader readCsvHeader(std::istream& in, const std::string& file, std::size_t& line_no) {
  std::string line;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    header = splitCsv(line);
    break;
  }
  if (header.empty()) throw Error(file + " is empty: expected a header line of column names");
  CsvHeader h;
  h.size = header.size();
  std::map<std::string, std::size_t>& column = h.column;
  for (std::size_t i = 0; i < header.size(); ++i) {
    if (!column.emplace(header[i], i).second) {
      throw Error(file + " line " + std::to_string(line_no) + ": column '" + header[i] +
                  "' appears twice in the header");
    }
  }
  for (const char* req : {"id", "position_x", "position_y", "position_z", "width"}) {
    if (!column.count(req)) {
      throw Error(file + ": the header has no '" + req + "' column (needed: id, position_x/y/z, " +
                  "width and approach_*/closing_* or quaternion_w/x/y/z)");
    }
  }
  auto has3 = [&column](const std::string& p) {
    return column.count(p + "_x") && column.count(p + "_y") && column.count(p + "_z");
  };
  h.has_q = column.count("quaternion_w") && column.count("quaternion_x") &&
            column.count("quaternion_y") && column.count("quaternion_z");
  if (!(has3("approach") && has3("closing")) && !h.has_q) {
    throw Error(file +
                ": the header has no orientation: give approach_x/y/z and closing_x/y/z, "
                "or quaternion_w/x/y/z");
  }
  return h;
}

// One data row's fields (`w` names the file and line in errors).
GraspFields csvRow(const std::vector<std::string>& cells, const CsvHeader& h,
                   const std::string& w) {
  auto cell = [&](const std::string& name) -> const std::string* {
    const auto it = h.column.find(name);
    if (it == h.column.end() || cells[it->second].empty()) return nullptr;
    return &cells[it->second];
  };
  auto num = [&](const std::string& name) -> std::optional<double> {
    const std::string* c = cell(name);
    if (!c) return std::nullopt;
    char* end = nullptr;
    const double v = std::strtod(c->c_str(), &end);
    if (end == c->c_str() || *end != '\0') {
      throw Error(w + ": column '" + name + "' has '" + *c + "', not a number");
    }
    return v;
  };
  auto vec = [&](const std::string& p) -> std::optional<Eigen::Vector3d> {
    const auto x = num(p + "_x"), y = num(p + "_y"), z = num(p + "_z");
    if (!x && !y && !z) return std::nullopt;
    if (!x || !y || !z) throw Error(w + ": '" + p + "' needs all of " + p + "_x/y/z");
    return Eigen::Vector3d(*x, *y, *z);
  };
  GraspFields f;
  if (const auto id = num("id")) {
    if (*id != std::floor(*id) || std::abs(*id) > 2e9) {
      throw Error(w + ": column 'id' has '" + *cell("id") + "', not an integer");
    }
    f.id = static_cast<int>(*id);
  }
  f.position = vec("position");
  f.approach = vec("approach");
  f.closing = vec("closing");
  f.axis = vec("axis");
  if (h.has_q) {
    const auto qw = num("quaternion_w"), qx = num("quaternion_x"), qy = num("quaternion_y"),
               qz = num("quaternion_z");
    if (qw && qx && qy && qz) f.quaternion_wxyz = Eigen::Vector4d(*qw, *qx, *qy, *qz);
  }
  readNumbers(f, num);
  if (const std::string* r = cell("reachable")) {
    std::string v = *r;
    std::transform(v.begin(), v.end(), v.begin(), [](unsigned char c) { return std::tolower(c); });
    if (v == "true" || v == "1" || v == "yes") {
      f.reachable = true;
    } else if (v == "false" || v == "0" || v == "no") {
      f.reachable = false;
    } else {
      throw Error(w + ": column 'reachable' has '" + *r + "', not true/false");
    }
  }
  if (const std::string* src = cell("source")) f.source = *src;
  return f;
}

}  // namespace

GraspPool loadGraspPoolCsv(const std::string& path) {
  std::istringstream in(readFile(path));
  std::size_t line_no = 0;
  const std::string file = "grasp pool '" + path + "'";
  const CsvHeader header = readCsvHeader(in, file, line_no);
  GraspPool pool;
  std::vector<std::string> where;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    const std::string w = file + " line " + std::to_string(line_no);
    const std::vector<std::string> cells = splitCsv(line);
    if (cells.size() != header.size) {
      throw Error(w + ": " + std::to_string(cells.size()) + " values for " +
                  std::to_string(header.size) + " columns");
    }
    pool.grasps.push_back(buildGrasp(csvRow(cells, header, w), w));
    where.push_back(w);
  }
  checkIds(pool.grasps, where);
  pool.stats.kept = pool.grasps.size();
  return pool;
}

namespace {
std::string extension(const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  std::string e = dot == std::string::npos ? "" : path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}
}  // namespace

GraspPool loadGraspPool(const std::string& path) {
  const std::string e = extension(path);
  if (e == "json") return loadGraspPoolJson(path);
  if (e == "csv") return loadGraspPoolCsv(path);
  throw Error("grasp pool '" + path + "': unknown extension; use .json or .csv");
}

void saveGraspPool(const std::string& path, const GraspPool& pool) {
  const std::string e = extension(path);
  if (e == "json") return saveGraspPoolJson(path, pool);
  if (e == "csv") return saveGraspPoolCsv(path, pool);
  throw Error("grasp pool '" + path + "': unknown extension; use .json or .csv");
}

}  // namespace palpate
