#include "palpate/study/analysis_settings.h"

#include <cmath>
#include <set>
#include <string>

#include "palpate/core/error.h"

namespace palpate::study {

namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& key, const std::string& problem) {
  throw Error((key.empty() ? std::string("analysis") : "analysis." + key) + ": " + problem);
}

void onlyKeys(const json& j, const std::string& where, const std::set<std::string>& allowed) {
  if (!j.is_object()) fail(where, "expected a mapping");
  for (const auto& [k, v] : j.items()) {
    if (allowed.count(k)) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail(where.empty() ? k : where + "." + k, "unknown key; the keys allowed here are: " + list);
  }
}

int wholeIn(const json& j, const std::string& key, int lo, int hi, const std::string& what) {
  const bool whole =
      j.is_number_integer() || (j.is_number_float() && std::isfinite(j.get<double>()) &&
                                std::floor(j.get<double>()) == j.get<double>());
  if (!whole) fail(key, "expected a whole number (" + what + "), got " + j.dump());
  const double v = j.get<double>();
  if (v < lo || v > hi) {
    fail(key, j.dump() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (" +
                  what + ")");
  }
  return static_cast<int>(v);
}

double numberIn(const json& j, const std::string& key, double lo, double hi,
                const std::string& what) {
  if (!j.is_number() || !std::isfinite(j.get<double>())) {
    fail(key, "expected a number (" + what + "), got " + j.dump());
  }
  const double v = j.get<double>();
  if (v < lo || v > hi) {
    fail(key, j.dump() + " is outside [" + json(lo).dump() + ", " + json(hi).dump() + "] (" + what +
                  ")");
  }
  return v;
}

bool boolean(const json& j, const std::string& key) {
  if (!j.is_boolean()) fail(key, "expected true or false, got " + j.dump());
  return j.get<bool>();
}

void parseGlcm(const json& g, AnalysisSettings& s) {
  onlyKeys(g, "glcm", {"levels", "distance", "angle_deg", "symmetric"});
  if (g.contains("levels")) {
    s.glcm.levels = wholeIn(g["levels"], "glcm.levels", 2, 256, "grey levels L; Palpate: 8");
  }
  if (g.contains("distance")) {
    s.glcm_distance =
        wholeIn(g["distance"], "glcm.distance", 1, 9, "taxels between a pair; the paper: 1");
  }
  if (g.contains("angle_deg")) {
    s.glcm_angle_deg =
        wholeIn(g["angle_deg"], "glcm.angle_deg", 0, 135, "0, 45, 90 or 135; the paper: 0");
    if (s.glcm_angle_deg % 45 != 0) {
      fail("glcm.angle_deg", std::to_string(s.glcm_angle_deg) +
                                 " is not 0, 45, 90 or 135 (the directions of a taxel grid)");
    }
  }
  if (g.contains("symmetric")) s.glcm.symmetric = boolean(g["symmetric"], "glcm.symmetric");
}

void parseDescriptor(const json& d, AnalysisSettings& s) {
  onlyKeys(
      d, "descriptor",
      {"grid_x", "grid_y", "viewpoint_height_m", "min_contact_points", "sample_contact_bounds"});
  TactileDescriptorParams& p = s.descriptor;
  if (d.contains("grid_x")) {
    p.grid_x = wholeIn(d["grid_x"], "descriptor.grid_x", 2, 200, "surface samples along x");
  }
  if (d.contains("grid_y")) {
    p.grid_y = wholeIn(d["grid_y"], "descriptor.grid_y", 2, 200, "surface samples along y");
  }
  if (d.contains("viewpoint_height_m")) {
    p.viewpoint_height = numberIn(d["viewpoint_height_m"], "descriptor.viewpoint_height_m", 0.001,
                                  10.0, "VFH viewpoint above the pad centre, m");
  }
  if (d.contains("min_contact_points")) {
    p.min_contact_points =
        static_cast<std::size_t>(wholeIn(d["min_contact_points"], "descriptor.min_contact_points",
                                         1, 180, "contact points a pad needs for a descriptor"));
  }
  if (d.contains("sample_contact_bounds")) {
    p.sample_contact_bounds =
        boolean(d["sample_contact_bounds"], "descriptor.sample_contact_bounds");
  }
}

}  // namespace

void setGlcmOffset(GlcmParams& glcm, int distance, int angle_deg) {
  PALPATE_CHECK(distance >= 1 && angle_deg % 45 == 0 && angle_deg >= 0 && angle_deg <= 135,
                "GLCM offset: distance " << distance << ", angle " << angle_deg);
  switch (angle_deg) {
    case 0:
      glcm.dx = distance, glcm.dy = 0;
      break;
    case 45:
      glcm.dx = distance, glcm.dy = -distance;
      break;
    case 90:
      glcm.dx = 0, glcm.dy = -distance;
      break;
    default:
      glcm.dx = -distance, glcm.dy = -distance;
  }
}

AnalysisSettings analysisSettingsFromJson(const json& section) {
  AnalysisSettings s;
  if (section.is_null()) return s;
  onlyKeys(section, "", {"glcm", "descriptor"});
  if (section.contains("glcm")) parseGlcm(section["glcm"], s);
  if (section.contains("descriptor")) parseDescriptor(section["descriptor"], s);
  setGlcmOffset(s.glcm, s.glcm_distance, s.glcm_angle_deg);
  return s;
}

json analysisSettingsJson(const AnalysisSettings& s) {
  const TactileDescriptorParams& d = s.descriptor;
  return {{"glcm",
           {{"levels", s.glcm.levels},
            {"distance", s.glcm_distance},
            {"angle_deg", s.glcm_angle_deg},
            {"symmetric", s.glcm.symmetric}}},
          {"descriptor",
           {{"grid_x", d.grid_x},
            {"grid_y", d.grid_y},
            {"viewpoint_height_m", d.viewpoint_height},
            {"min_contact_points", d.min_contact_points},
            {"sample_contact_bounds", d.sample_contact_bounds}}}};
}

}  // namespace palpate::study
