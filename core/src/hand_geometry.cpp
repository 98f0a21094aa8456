#include "palpate/core/hand_geometry.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/safe_files.h"

namespace palpate {
namespace {

using nlohmann::json;

void requireRange(double value, double lo, double hi, const std::string& field, bool open_lo) {
  const bool ok = std::isfinite(value) && (open_lo ? value > lo : value >= lo) && value <= hi;
  if (!ok) {
    std::ostringstream os;
    os << "hand geometry: " << field << " = " << value << " is out of range "
       << (open_lo ? "(" : "[") << lo << ", " << hi << "] (metres; did you give millimetres?)";
    throw Error(os.str());
  }
}

Eigen::Vector3d vec3(const json& j, const std::string& what) {
  if (!j.is_array() || j.size() != 3) throw Error(what + " must be an array of 3 numbers (m)");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw Error(what + " must be an array of 3 numbers (m)");
    v[i] = j[i].get<double>();
  }
  return v;
}

double number(const json& j, const std::string& key, const std::string& what) {
  if (!j[key].is_number()) throw Error(what + ": '" + key + "' must be a number (m)");
  return j[key].get<double>();
}

}  // namespace

std::vector<HandPart> HandGeometry::parts(double width) const {
  std::vector<HandPart> out;
  const double x_tip = tipOffset();
  const double x_base = x_tip - finger_depth;
  const double half_w = 0.5 * width;
  const double half_fz = 0.5 * finger_width;
  out.push_back({"left_finger",
                 Eigen::AlignedBox3d(Eigen::Vector3d(x_base, -half_w - finger_thickness, -half_fz),
                                     Eigen::Vector3d(x_tip, -half_w, half_fz))});
  out.push_back({"right_finger",
                 Eigen::AlignedBox3d(Eigen::Vector3d(x_base, half_w, -half_fz),
                                     Eigen::Vector3d(x_tip, half_w + finger_thickness, half_fz))});
  const Eigen::Vector3d palm(palmOffset(), 0.0, 0.0);
  for (const HandBox& b : boxes) {
    const Eigen::Vector3d c = palm + b.centre;
    out.push_back({b.name, Eigen::AlignedBox3d(c - 0.5 * b.size, c + 0.5 * b.size)});
  }
  return out;
}

void HandGeometry::validate() const {
  requireRange(finger_depth, 0.0, 0.5, "finger_depth_m", true);
  requireRange(finger_width, 0.0, 0.5, "finger_width_m", true);
  requireRange(finger_thickness, 0.0, 0.2, "finger_thickness_m", true);
  requireRange(pad_length, 0.0, finger_depth, "pad_length_m", true);
  requireRange(pad_width, 0.0, finger_width, "pad_width_m", true);
  requireRange(pad_tip_inset, 0.0, finger_depth - pad_length, "pad_tip_inset_m", false);
  requireRange(min_width, 0.0, 0.5, "min_width_m", false);
  requireRange(max_width, min_width, 0.5, "max_width_m", true);
  std::set<std::string> names = {"left_finger", "right_finger"};
  for (const HandBox& b : boxes) {
    if (b.name.empty()) throw Error("hand geometry: every box needs a 'name'");
    if (!names.insert(b.name).second) {
      throw Error("hand geometry: box name '" + b.name + "' is used twice; give each box its own");
    }
    for (int i = 0; i < 3; ++i) {
      requireRange(b.size[i], 0.0, 1.0, "box '" + b.name + "' size_m[" + std::to_string(i) + "]",
                   true);
      requireRange(b.centre[i], -1.0, 1.0,
                   "box '" + b.name + "' centre_m[" + std::to_string(i) + "]", false);
    }
    // A box reaching in front of the palm would sit between the fingers and make every grasp
    // collide: almost always a sign error in centre_m[0].
    if (b.centre.x() + 0.5 * b.size.x() > 1e-9) {
      throw Error("hand geometry: box '" + b.name +
                  "' reaches in front of the palm face (centre_m[0] + size_m[0]/2 > 0); boxes are "
                  "placed relative to the palm face with x < 0 towards the arm");
    }
  }
}

HandGeometry robotiqHandE() { return HandGeometry{}; }

HandGeometry parseHandGeometry(const std::string& json_text, const std::string& what) {
  JsonText parsed = parseJsonText(json_text);
  if (!parsed.problem.empty()) throw Error(what + " " + parsed.problem);
  json j = std::move(parsed.value);
  if (!j.is_object()) throw Error(what + ": expected a JSON object of hand dimensions");
  HandGeometry h;
  static const std::set<std::string> kKnown = {"name",
                                               "units",
                                               "sources",
                                               "notes",
                                               "finger_depth_m",
                                               "finger_width_m",
                                               "finger_thickness_m",
                                               "pad_length_m",
                                               "pad_width_m",
                                               "pad_tip_inset_m",
                                               "min_width_m",
                                               "max_width_m",
                                               "boxes"};
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (!kKnown.count(it.key())) {
      throw Error(what + ": unknown key '" + it.key() +
                  "' (known: name, finger_depth_m, finger_width_m, finger_thickness_m, "
                  "pad_length_m, pad_width_m, pad_tip_inset_m, min_width_m, max_width_m, boxes)");
    }
  }
  if (j.contains("units") && j["units"] != "m") {
    throw Error(what + ": 'units' must be \"m\"; give every dimension in metres");
  }
  if (j.contains("name")) {
    if (!j["name"].is_string()) throw Error(what + ": 'name' must be a string");
    h.name = j["name"].get<std::string>();
  }
  const std::pair<const char*, double*> fields[] = {{"finger_depth_m", &h.finger_depth},
                                                    {"finger_width_m", &h.finger_width},
                                                    {"finger_thickness_m", &h.finger_thickness},
                                                    {"pad_length_m", &h.pad_length},
                                                    {"pad_width_m", &h.pad_width},
                                                    {"pad_tip_inset_m", &h.pad_tip_inset},
                                                    {"min_width_m", &h.min_width},
                                                    {"max_width_m", &h.max_width}};
  for (const auto& [key, dst] : fields) {
    if (j.contains(key)) *dst = number(j, key, what);
  }
  if (j.contains("boxes")) {
    if (!j["boxes"].is_array()) throw Error(what + ": 'boxes' must be an array");
    h.boxes.clear();
    for (std::size_t i = 0; i < j["boxes"].size(); ++i) {
      const json& b = j["boxes"][i];
      const std::string bw = what + ": boxes[" + std::to_string(i) + "]";
      if (!b.is_object() || !b.contains("name") || !b["name"].is_string() ||
          !b.contains("size_m") || !b.contains("centre_m")) {
        throw Error(bw + " needs 'name', 'size_m' [x, y, z] and 'centre_m' [x, y, z]");
      }
      h.boxes.push_back({b["name"].get<std::string>(), vec3(b["size_m"], bw + ".size_m"),
                         vec3(b["centre_m"], bw + ".centre_m")});
    }
  }
  try {
    h.validate();
  } catch (const Error& e) {
    throw Error(what + ": " + e.what());
  }
  return h;
}

HandGeometry loadHandGeometry(const std::string& path) {
  return parseHandGeometry(readInputFile(path, "hand geometry", 1u << 20),
                           "hand geometry '" + path + "'");
}

std::string handGeometryJson(const HandGeometry& h) {
  json boxes = json::array();
  for (const HandBox& b : h.boxes) {
    boxes.push_back({{"name", b.name},
                     {"size_m", {b.size.x(), b.size.y(), b.size.z()}},
                     {"centre_m", {b.centre.x(), b.centre.y(), b.centre.z()}}});
  }
  json j = {{"name", h.name},
            {"units", "m"},
            {"finger_depth_m", h.finger_depth},
            {"finger_width_m", h.finger_width},
            {"finger_thickness_m", h.finger_thickness},
            {"pad_length_m", h.pad_length},
            {"pad_width_m", h.pad_width},
            {"pad_tip_inset_m", h.pad_tip_inset},
            {"min_width_m", h.min_width},
            {"max_width_m", h.max_width},
            {"boxes", boxes}};
  return j.dump(2) + "\n";
}

void saveHandGeometry(const std::string& path, const HandGeometry& hand) {
  writeTextAtomically(path, handGeometryJson(hand));
}

}  // namespace palpate
