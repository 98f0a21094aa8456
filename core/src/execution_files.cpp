// The external runner's files, declared in file_formats.h (docs/external_runner.md).
#include <optional>

#include "palpate/core/file_formats.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "palpate/core/error.h"
#include "palpate/core/safe_files.h"

namespace palpate {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json poseJson(const Pose& p) {
  json m = json::array();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m.push_back(p.matrix()(r, c));
  }
  return m;
}

const PadGeometry kPad;

// A field error: "FILE: field 'F': problem", with the remedy.
Error fieldError(const std::string& file, const std::string& field, const std::string& problem) {
  return Error("'" + file + "': field '" + field + "': " + problem +
               "; nothing was imported: correct or remove the file (format: "
               "docs/external_runner.md) and import again");
}

const json& need(const json& j, const char* key, const std::string& file,
                 const std::string& prefix) {
  if (!j.is_object() || !j.contains(key)) {
    throw fieldError(file, prefix + key, "missing");
  }
  return j.at(key);
}

double finiteNumber(const json& j, const std::string& file, const std::string& field) {
  if (!j.is_number()) throw fieldError(file, field, "not a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw fieldError(file, field, "not finite");
  return v;
}

Pose poseFrom(const json& j, const std::string& file, const std::string& field) {
  if (!j.is_array() || j.size() != 16) {
    throw fieldError(file, field, "must be 16 numbers (a row-major 4x4 matrix)");
  }
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) {
    m(i / 4, i % 4) = finiteNumber(j[i], file, field + "[" + std::to_string(i) + "]");
  }
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if (!((r.transpose() * r - Eigen::Matrix3d::Identity()).norm() < 1e-6) ||
      !(std::abs(r.determinant() - 1.0) < 1e-6) ||
      !(m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).isZero(1e-9)) {
    throw fieldError(file, field, "not a rigid transform");
  }
  Pose p = Pose::Identity();
  p.matrix() = m;
  return p;
}

// nullopt when the file is not (complete) JSON: `error` says why. Nesting too deep or a key given
// twice is never "not yet complete": it throws (json_files.cpp parseJsonText).
std::optional<json> tryParseFile(const std::string& path, std::string& error) {
  RegularFileRead file = readRegularFile(path, jsonInputBoundBytes());
  if (!file.bytes) throw Error("cannot read '" + path + "': it " + file.problem);
  JsonText parsed = parseJsonText(*file.bytes);
  if (parsed.refused_shape) {
    throw Error("'" + path + "' " + parsed.problem +
                "; nothing was imported: write the file again as docs/external_runner.md says");
  }
  if (!parsed.problem.empty()) {
    error = parsed.problem;
    return std::nullopt;
  }
  return std::move(parsed.value);
}

json parseFile(const std::string& path) {
  std::string error;
  auto j = tryParseFile(path, error);
  if (!j) {
    throw Error("'" + path + "' " + error +
                ", or is cut off; nothing was imported: write the file again in full "
                "(docs/external_runner.md)");
  }
  return *j;
}

// An integer field in [lo, hi]; a float or a value out of range is an error, never cast.
std::int64_t integerField(const json& j, const std::string& file, const std::string& field,
                          std::int64_t lo = 0, std::int64_t hi = 1000000000) {
  if (!j.is_number_integer()) throw fieldError(file, field, "must be an integer");
  const std::optional<std::int64_t> v = jsonInteger(j, lo, hi);
  if (!v) {
    throw fieldError(file, field,
                     "is " + j.dump() + ", out of range [" + std::to_string(lo) + ", " +
                         std::to_string(hi) + "]");
  }
  return *v;
}

int intField(const json& j, const std::string& file, const std::string& field) {
  return static_cast<int>(integerField(j, file, field));
}

// A seed: the decimal digits of an unsigned 64-bit number (JSON numbers lose precision above 2^53).
// from_chars takes digits only (no sign, space or suffix) and reports a value past 2^64 - 1.
std::uint64_t seedField(const json& j, const std::string& file, const std::string& field) {
  if (j.is_string()) {
    const std::string& s = j.get_ref<const std::string&>();
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (!s.empty() && s.size() <= 20 && ec == std::errc() && end == s.data() + s.size()) {
      return v;
    }
  }
  throw fieldError(file, field, "is " + j.dump() + "; must be the decimal digits of a 64-bit seed");
}

void writeAtomically(const std::string& path, const json& j) {
  writeTextAtomically(path, j.dump(2) + "\n");
}

// The format key: this version, or a message saying what the version that is there lacks.
void checkFormat(const json& j, const char* expected, const std::string& file) {
  if (j.is_object() && j.contains("format") && j.at("format") == expected) return;
  const std::string base = std::string(expected).substr(0, std::string(expected).rfind(' '));
  std::string problem = std::string("must be \"") + expected + "\"";
  if (j.is_object() && j.contains("format") && j.at("format") == base + " 1") {
    problem = "is \"" + base +
              " 1\", the format before study_id, pressure_unit and the full-scale check: write "
              "version 2 (docs/external_runner.md \"Format versions\" says what changed)";
  }
  throw fieldError(file, "format", problem);
}

// The factor from a named pressure unit to kPa, 0 when the unit is unknown.
double kpaPerUnit(const std::string& unit) {
  static const std::map<std::string, double> known = {
      {"psi", 6.894757},  {"Pa", 0.001}, {"MPa", 1000.0}, {"bar", 100.0},
      {"mbar", 0.1},      {"hPa", 0.1},  {"N/cm2", 10.0}, {"kgf/cm2", 98.0665},
      {"mmHg", 0.133322}, {"kpa", 1.0},  {"KPa", 1.0}};
  const auto it = known.find(unit);
  return it == known.end() ? 0.0 : it->second;
}

// "pressure_unit": required, exactly "kPa"; another unit is refused with its conversion.
void checkPressureUnit(const json& j, const std::string& file) {
  const json& unit = need(j, "pressure_unit", file, "");
  if (unit == kProbePressureUnit) return;
  std::string problem =
      "is " + unit.dump() + "; the pressures must be in kPa (write \"" + kProbePressureUnit + "\")";
  if (unit.is_string()) {
    const double f = kpaPerUnit(unit.get<std::string>());
    if (f == 1.0) {
      problem = "is " + unit.dump() + "; write it as \"kPa\" exactly";
    } else if (f > 0) {
      std::ostringstream os;
      os << "is " << unit.dump() << "; Palpate reads kPa only: multiply every pressure by " << f
         << " (1 " << unit.get<std::string>() << " = " << f
         << " kPa) and write \"pressure_unit\": \"kPa\"";
      problem = os.str();
    }
  }
  throw fieldError(file, "pressure_unit", problem);
}

// A string field that must equal `expected` when given: the probe's study or trial id.
std::string idField(const json& j, const char* key, const std::optional<std::string>& expected,
                    const std::string& file, const std::string& what) {
  const json& v = need(j, key, file, "");
  if (!v.is_string()) {
    throw fieldError(file, key,
                     "must be text: the plan's " + std::string(key) + ", \"\" outside a study");
  }
  if (expected && v.get<std::string>() != *expected) {
    throw fieldError(file, key,
                     "is " + v.dump() + ", a probe file of another " + what + ": the plan is for " +
                         what + " \"" + *expected + "\"");
  }
  return v.get<std::string>();
}

// One taxel: finite, tared (>= -1 kPa) and within the sensor's range (kPressureOverrangeFactor).
double taxelValue(const json& j, const std::string& file, const std::string& field, int finger,
                  int row, int col) {
  const double v = finiteNumber(j, file, field);
  if (v < -1.0) throw fieldError(file, field, "a tared pressure below -1 kPa");
  const double top = kPad.max_pressure_kpa * kPressureOverrangeFactor;
  if (v > top) {
    std::ostringstream os;
    os << "finger " << finger << "'s pad, row " << row << ", column " << col << ": " << v
       << " kPa is above the sensor's full scale " << kPad.max_pressure_kpa
       << " kPa (accepted up to " << top << " kPa); write calibrated, tared kPa (a psi value "
       << "times 6.894757)";
    throw fieldError(file, field, os.str());
  }
  return v;
}

// One frame's pressure image: kPad.rows rows of kPad.cols taxels, each checked (taxelValue).
Eigen::MatrixXd pressureImage(const json& rows, const std::string& path, const std::string& field,
                              int finger) {
  if (!rows.is_array() || rows.size() != static_cast<std::size_t>(kPad.rows)) {
    throw fieldError(path, field,
                     "has " + std::to_string(rows.is_array() ? rows.size() : 0) +
                         " rows; it must be " + std::to_string(kPad.rows) + " rows of " +
                         std::to_string(kPad.cols) + " taxels (kPa)");
  }
  Eigen::MatrixXd image(kPad.rows, kPad.cols);
  for (int r = 0; r < kPad.rows; ++r) {
    const std::string fr = field + "[" + std::to_string(r) + "]";
    if (!rows[r].is_array() || rows[r].size() != static_cast<std::size_t>(kPad.cols)) {
      throw fieldError(path, fr,
                       "has " + std::to_string(rows[r].is_array() ? rows[r].size() : 0) +
                           " taxels; a row has " + std::to_string(kPad.cols));
    }
    for (int c = 0; c < kPad.cols; ++c) {
      image(r, c) = taxelValue(rows[r][c], path, fr + "[" + std::to_string(c) + "]", finger, r, c);
    }
  }
  return image;
}

}  // namespace

std::string probeFileName(int grasp_id) { return "probe_" + std::to_string(grasp_id) + ".json"; }

void writeExecutionPlan(const std::string& path, const ExecutionPlan& plan) {
  json grasps = json::array();
  for (const auto& g : plan.grasps) {
    const bool finite =
        g.base_from_grasp.matrix().allFinite() && g.base_from_pre_grasp.matrix().allFinite() &&
        g.base_from_retreat.matrix().allFinite() && std::isfinite(g.width_m) &&
        std::isfinite(g.open_width_m) && std::isfinite(g.squeeze_m) && std::isfinite(g.force_n);
    if (!finite) {
      throw Error("the plan '" + path + "' of trial " + plan.trial_key + ": grasp " +
                  std::to_string(g.grasp_id) +
                  " has a non-finite pose or width; no plan was written: redo the trial's capture "
                  "(palpate study redo-capture) so that its pool is planned again");
    }
    grasps.push_back({{"order", g.order},
                      {"grasp_id", g.grasp_id},
                      {"conditions", g.conditions},
                      {"base_from_grasp", poseJson(g.base_from_grasp)},
                      {"base_from_pre_grasp", poseJson(g.base_from_pre_grasp)},
                      {"base_from_retreat", poseJson(g.base_from_retreat)},
                      {"width_m", g.width_m},
                      {"open_width_m", g.open_width_m},
                      {"squeeze_m", g.squeeze_m},
                      {"force_n", g.force_n},
                      {"seed", std::to_string(g.seed)},
                      {"probe_file", probeFileName(g.grasp_id)}});
  }
  const json j = {
      {"format", kPlanFormat},
      {"study_id", plan.study_id},
      {"trial_id", plan.trial_key},
      {"trial", plan.trial},
      {"participant", plan.participant},
      {"object", plan.object},
      {"trial_index", plan.trial_index},
      {"capture",
       {{"source", plan.capture_source}, {"base_from_camera", poseJson(plan.base_from_camera)}}},
      {"frames_per_pad", plan.frames},
      {"probes_dir", plan.probes_dir},
      {"pad",
       {{"rows", kPad.rows},
        {"cols", kPad.cols},
        {"unit", kProbePressureUnit},
        {"full_scale_kpa", kPad.max_pressure_kpa},
        {"max_accepted_kpa", kPad.max_pressure_kpa * kPressureOverrangeFactor}}},
      {"grasps", grasps}};
  writeAtomically(path, j);
}

ExecutionPlan readExecutionPlan(const std::string& path) {
  const json j = parseFile(path);
  checkFormat(j, kPlanFormat, path);
  ExecutionPlan p;
  try {
    p.study_id = need(j, "study_id", path, "").get<std::string>();
    p.trial_key = need(j, "trial_id", path, "").get<std::string>();
    p.trial = integerField(need(j, "trial", path, ""), path, "trial", 0,
                           std::numeric_limits<std::int64_t>::max());
    p.participant = need(j, "participant", path, "").get<std::string>();
    p.object = need(j, "object", path, "").get<std::string>();
    p.trial_index = intField(need(j, "trial_index", path, ""), path, "trial_index");
    const json& cap = need(j, "capture", path, "");
    p.capture_source = need(cap, "source", path, "capture.").get<std::string>();
    p.base_from_camera =
        poseFrom(need(cap, "base_from_camera", path, "capture."), path, "capture.base_from_camera");
    p.frames = intField(need(j, "frames_per_pad", path, ""), path, "frames_per_pad");
    p.probes_dir = need(j, "probes_dir", path, "").get<std::string>();
    const json& list = need(j, "grasps", path, "");
    if (!list.is_array()) throw fieldError(path, "grasps", "must be a list");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string f = "grasps[" + std::to_string(i) + "].";
      const json& g = list[i];
      PlannedGrasp pg;
      pg.order = intField(need(g, "order", path, f), path, f + "order");
      pg.grasp_id = intField(need(g, "grasp_id", path, f), path, f + "grasp_id");
      pg.conditions = need(g, "conditions", path, f).get<std::vector<std::string>>();
      pg.base_from_grasp =
          poseFrom(need(g, "base_from_grasp", path, f), path, f + "base_from_grasp");
      pg.base_from_pre_grasp =
          poseFrom(need(g, "base_from_pre_grasp", path, f), path, f + "base_from_pre_grasp");
      pg.base_from_retreat =
          poseFrom(need(g, "base_from_retreat", path, f), path, f + "base_from_retreat");
      pg.width_m = finiteNumber(need(g, "width_m", path, f), path, f + "width_m");
      pg.open_width_m = finiteNumber(need(g, "open_width_m", path, f), path, f + "open_width_m");
      pg.squeeze_m = finiteNumber(need(g, "squeeze_m", path, f), path, f + "squeeze_m");
      pg.force_n = finiteNumber(need(g, "force_n", path, f), path, f + "force_n");
      pg.seed = seedField(need(g, "seed", path, f), path, f + "seed");
      p.grasps.push_back(pg);
    }
  } catch (const json::exception& e) {
    throw Error("'" + path + "': a field has the wrong type (" + std::string(e.what()) +
                "); nothing was imported: write the plan again (docs/external_runner.md)");
  }
  return p;
}

void writeProbeFile(const std::string& path, const ProbeFile& probe) {
  json pads = json::array();
  for (int k = 0; k < 2; ++k) {
    json frames = json::array();
    for (const auto& f : probe.frames[k]) {
      json rows = json::array();
      for (int r = 0; r < f.pressure_kpa.rows(); ++r) {
        json row = json::array();
        for (int c = 0; c < f.pressure_kpa.cols(); ++c) row.push_back(f.pressure_kpa(r, c));
        rows.push_back(row);
      }
      frames.push_back({{"t_s", f.t_s}, {"pressure_kpa", rows}});
    }
    pads.push_back({{"finger", k}, {"frames", frames}});
  }
  const ProbeObservation& o = probe.observation;
  json j = {{"format", kProbeFormat},
            {"study_id", probe.study_id},
            {"trial_id", probe.trial_id},
            {"grasp_id", o.grasp_id},
            {"outcome", o.ok ? "ok" : "fault"},
            {"squeezed_width_m", o.width_m},
            {"pressure_unit", kProbePressureUnit},
            {"pads", pads}};
  if (!o.ok) j["fault"] = {{"step", o.fault_step}, {"message", o.fault}};
  if (!probe.device.is_null()) j["device"] = probe.device;
  writeAtomically(path, j);
}

namespace {

// A fault probe's "fault": the step it stopped at and what failed.
void readFault(const json& fault, const std::string& path, ProbeObservation& o) {
  const json& step = need(fault, "step", path, "fault.");
  const bool known =
      step.is_string() && std::any_of(kProbeFaultSteps.begin(), kProbeFaultSteps.end(),
                                      [&](const char* s) { return step == s; });
  if (!known) {
    throw fieldError(
        path, "fault.step",
        "is " + step.dump() + "; must be pre_grasp, approach, close, squeeze, release or retreat");
  }
  const json& message = need(fault, "message", path, "fault.");
  if (!message.is_string() || message.get<std::string>().empty()) {
    throw fieldError(path, "fault.message", "must say what failed");
  }
  o.fault_step = step.get<std::string>();
  o.fault = message.get<std::string>();
}

// One pad frame `ff` of finger `finger` (errors name it): its time, not before `last_t` (the
// pad's previous frame's), and kPad.rows x kPad.cols tared pressures (kPa, pressureImage).
PadFrame readPadFrame(const json& j, const std::string& path, const std::string& ff, int finger,
                      double last_t) {
  PadFrame frame;
  frame.t_s = finiteNumber(need(j, "t_s", path, ff + "."), path, ff + ".t_s");
  if (frame.t_s < last_t) throw fieldError(path, ff + ".t_s", "timestamps must not decrease");
  frame.pressure_kpa =
      pressureImage(need(j, "pressure_kpa", path, ff + "."), path, ff + ".pressure_kpa", finger);
  return frame;
}

}  // namespace

ProbeFile readProbeFile(const std::string& path,
                        const std::optional<std::string>& expected_trial_id,
                        const std::optional<std::string>& expected_study_id) {
  const json j = parseFile(path);
  ProbeFile p;
  p.path = path;
  checkFormat(j, kProbeFormat, path);
  p.study_id = idField(j, "study_id", expected_study_id, path, "study");
  p.trial_id = idField(j, "trial_id", expected_trial_id, path, "trial");
  checkPressureUnit(j, path);
  if (j.contains("device")) p.device = j.at("device");
  ProbeObservation& o = p.observation;
  o.grasp_id = intField(need(j, "grasp_id", path, ""), path, "grasp_id");
  const json& outcome = need(j, "outcome", path, "");
  if (outcome != "ok" && outcome != "fault") {
    throw fieldError(path, "outcome", "is " + outcome.dump() + "; must be \"ok\" or \"fault\"");
  }
  o.ok = outcome == "ok";
  if (!o.ok) readFault(need(j, "fault", path, ""), path, o);
  o.width_m = finiteNumber(need(j, "squeezed_width_m", path, ""), path, "squeezed_width_m");
  if (o.width_m < 0 || o.width_m > 1.0) {
    throw fieldError(path, "squeezed_width_m", "must be in [0, 1] m");
  }
  const json& pads = need(j, "pads", path, "");
  if (!pads.is_array()) throw fieldError(path, "pads", "must be a list of the two fingers' pads");
  std::set<int> seen;
  for (std::size_t i = 0; i < pads.size(); ++i) {
    const std::string f = "pads[" + std::to_string(i) + "]";
    const json& pad = pads[i];
    const json& finger = need(pad, "finger", path, f + ".");
    if (!finger.is_number_integer() || (finger != 0 && finger != 1) ||
        !seen.insert(finger.get<int>()).second) {
      throw fieldError(path, f + ".finger", "must be 0 or 1, each once");
    }
    const int k = finger.get<int>();
    const json& frames = need(pad, "frames", path, f + ".");
    if (!frames.is_array() || (o.ok && frames.empty())) {
      throw fieldError(path, f + ".frames", "must be a list of frames (at least one when ok)");
    }
    double last_t = -1e300;
    for (std::size_t n = 0; n < frames.size(); ++n) {
      const std::string ff = f + ".frames[" + std::to_string(n) + "]";
      const PadFrame frame = readPadFrame(frames[n], path, ff, k, last_t);
      last_t = frame.t_s;
      p.frames[k].push_back(frame);
    }
  }
  for (int k = 0; k < 2; ++k) {
    if (!seen.count(k)) {
      throw fieldError(path, "pads", "the pad of finger " + std::to_string(k) + " is missing");
    }
  }
  return p;
}

ProbeFolder readProbeFolder(const std::string& dir, const ExecutionPlan& plan,
                            const std::vector<int>& stored, bool tolerate_unparsed) {
  ProbeFolder out;
  std::map<int, ProbeFile> by_id;
  std::map<int, std::string> stored_files;
  std::error_code ec;
  if (fs::is_directory(dir, ec)) {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      // A name that starts with a dot is a file being written (the atomic writers' temporary
      // names, docs/external_runner.md): it is read once it is renamed.
      const bool hidden = e.path().filename().string().rfind('.', 0) == 0;
      if (e.is_regular_file() && e.path().extension() == ".json" && !hidden) {
        files.push_back(e.path());
      }
    }
    if (ec) throw Error("cannot list the probe folder '" + dir + "': " + ec.message());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      std::string error;
      if (tolerate_unparsed && !tryParseFile(f.string(), error)) {
        out.unparsed.push_back(f.string());
        continue;
      }
      ProbeFile p = readProbeFile(f.string(), plan.trial_key, plan.study_id);
      const int id = p.observation.grasp_id;
      const bool planned = std::any_of(plan.grasps.begin(), plan.grasps.end(),
                                       [&](const PlannedGrasp& g) { return g.grasp_id == id; });
      const bool was_stored = std::find(stored.begin(), stored.end(), id) != stored.end();
      if (!planned && !was_stored) {
        throw fieldError(f.string(), "grasp_id",
                         std::to_string(id) + " is not a grasp of the plan of trial " +
                             plan.trial_key + " (a probe file of another trial or study?)");
      }
      const auto other = by_id.count(id) ? by_id.at(id).path : stored_files[id];
      if (!other.empty()) {
        throw fieldError(f.string(), "grasp_id",
                         std::to_string(id) + " is also the grasp of '" + other + "'");
      }
      if (was_stored) {
        stored_files[id] = f.string();
        out.already_stored.push_back(id);
      } else {
        by_id.emplace(id, std::move(p));
      }
    }
  } else if (fs::exists(dir, ec)) {
    throw Error("'" + dir + "' is not a folder of probe files; give the folder the runner wrote");
  }
  for (const auto& g : plan.grasps) {
    if (std::find(stored.begin(), stored.end(), g.grasp_id) != stored.end()) continue;
    auto it = by_id.find(g.grasp_id);
    if (it == by_id.end()) {
      out.missing.push_back(g.grasp_id);
    } else {
      out.files.push_back(std::move(it->second));
    }
  }
  return out;
}

}  // namespace palpate
