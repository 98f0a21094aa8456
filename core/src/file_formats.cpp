#include "palpate/core/file_formats.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "palpate/core/error.h"
#include "palpate/core/safe_files.h"
#include "palpate/core/version.h"

namespace palpate {

using nlohmann::json;

// The JSON file helpers (ensureDirectory, writeJsonFile, readJsonFile, vectorJson, matrixJson,
// quaternionJson) are in json_files.cpp.

namespace {

// n finite numbers under `key` of entry `j`.
Eigen::VectorXd numbers(const json& j, const char* key, std::size_t n, const std::string& at) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != n) {
    throw Error(at + ": needs '" + key + "' as " + std::to_string(n) + " numbers");
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    if (!j[key][i].is_number()) throw Error(at + ": '" + key + "' must hold numbers");
    v[static_cast<Eigen::Index>(i)] = j[key][i].get<double>();
  }
  if (!v.allFinite()) throw Error(at + ": '" + key + "' must be finite");
  return v;
}

int entryId(const json& j, const std::string& at) {
  if (!j.is_object() || !j.contains("id") || !j["id"].is_number_integer()) {
    throw Error(at + ": every entry needs an integer 'id'");
  }
  const auto id = jsonInteger(j["id"], -2'000'000'000, 2'000'000'000);
  if (!id) throw Error(at + ": 'id' " + j["id"].dump() + " is out of range (|id| <= 2e9)");
  return static_cast<int>(*id);
}

// position + quaternion_wxyz (non-zero norm; normalized) as a pose.
Pose entryFrame(const json& j, const std::string& at) {
  const Eigen::VectorXd p = numbers(j, "position", 3, at);
  const Eigen::VectorXd q = numbers(j, "quaternion_wxyz", 4, at);
  if (q.norm() < 1e-9) throw Error(at + ": 'quaternion_wxyz' has zero norm");
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  pose.translation() = p.head<3>();
  return pose;
}

}  // namespace

// --- Tactile poses ------------------------------------------------------------------------------

json tactilePosesJson(const std::vector<TactilePose>& poses) {
  json list = json::array();
  for (const TactilePose& p : poses) {
    list.push_back({{"id", p.id},
                    {"origin", toString(p.origin)},
                    {"source_label", p.source_label},
                    {"position", vectorJson(Eigen::Vector3d(p.frame.translation()))},
                    {"quaternion_wxyz", quaternionJson(Eigen::Quaterniond(p.frame.linear()))},
                    {"approach", vectorJson(Eigen::Vector3d(p.frame.linear().col(0)))},
                    {"radius", p.radius}});
  }
  return list;
}

void saveTactilePoses(const std::string& path, const std::vector<TactilePose>& poses) {
  writeJsonFile(path, tactilePosesJson(poses));
}

std::vector<TactilePose> loadTactilePoses(const std::string& path) {
  json j = readJsonFile(path, "tactile poses");
  if (j.is_object() && j.contains("tactile_poses")) j = j["tactile_poses"];
  if (j.is_object() && j.contains("poses")) j = j["poses"];
  if (!j.is_array()) {
    throw Error("tactile poses file '" + path +
                "' is not a list of poses; write it with 'palpate saliency'");
  }
  std::vector<TactilePose> poses;
  for (const json& e : j) {
    TactilePose t;
    t.id = entryId(e, "tactile poses file '" + path + "'");
    const std::string at = "tactile poses file '" + path + "' pose " + std::to_string(t.id);
    t.frame = entryFrame(e, at);
    if (!e.contains("radius") || !e["radius"].is_number()) {
      throw Error(at + ": needs 'radius' (m)");
    }
    t.radius = e["radius"].get<double>();
    if (e.contains("origin")) {
      const std::string origin = e["origin"].is_string() ? e["origin"].get<std::string>() : "";
      if (origin == "region") {
        t.origin = TactileOrigin::kRegion;
      } else if (origin == "supervoxel") {
        t.origin = TactileOrigin::kSupervoxel;
      } else {
        throw Error(at + ": 'origin' is " + e["origin"].dump() +
                    "; use \"region\" or \"supervoxel\"");
      }
    }
    if (e.contains("source_label") && e["source_label"].is_number_integer()) {
      const auto label = jsonInteger(e["source_label"], -2'000'000'000, 2'000'000'000);
      if (!label) {
        throw Error(at + ": 'source_label' " + e["source_label"].dump() +
                    " is out of range (|label| <= 2e9)");
      }
      t.source_label = static_cast<int>(*label);
    }
    poses.push_back(t);
  }
  return poses;
}

// --- Grasps and selections ----------------------------------------------------------------------

json graspJson(const Grasp& g) {
  return {{"id", g.id},
          {"position", vectorJson(g.position())},
          {"quaternion_wxyz", quaternionJson(g.quaternion())},
          {"approach", vectorJson(g.approach())},
          {"closing", vectorJson(g.closing())},
          {"axis", vectorJson(g.axis())},
          {"width", g.width},
          {"score", g.scores.score},
          {"antipodal", g.scores.antipodal},
          {"reachable", g.reachable}};
}

json selectionJson(const Selection& selection, const GraspPool& pool, const SelectionParams& params,
                   const json& inputs) {
  json selected = json::array(), grasps = json::array();
  for (const SelectedGrasp& g : selection.grasps) {
    json votes = json::array();
    for (const SelectionVote& v : g.votes) {
      votes.push_back({{"tactile_pose_id", v.tactile_pose_id},
                       {"rank", v.rank},
                       {"distance_m", v.distance},
                       {"phi_rad", v.phi},
                       {"geodesic_rad", v.geodesic},
                       {"jaw_symmetric_rad", v.jaw_symmetric}});
    }
    selected.push_back({{"id", g.grasp_id}, {"chosen_by", votes}});
    grasps.push_back(graspJson(pool.grasps.at(g.pool_index)));
  }
  json per_pose = json::array();
  for (const PoseSelection& p : selection.poses) {
    per_pose.push_back({{"tactile_pose_id", p.tactile_pose_id},
                        {"radius_m", p.radius},
                        {"candidates", p.candidates},
                        {"chosen_ids", p.chosen_ids}});
  }
  return {{"software_version", kVersion},
          {"inputs", inputs},
          {"params",
           {{"per_pose", params.per_pose},
            {"radius_override_m", params.radius_override},
            {"reachable_only", params.reachable_only},
            {"ranking", toString(params.ranking)},
            {"max_grasps", params.max_grasps}}},
          {"n_a", selection.n_a()},
          {"n_a_before_cap", selection.n_a_before_cap},
          {"grasp_ids", selection.graspIds()},
          {"selected", selected},
          {"tactile_poses", per_pose},
          {"grasps", grasps}};
}

void saveSelection(const std::string& path, const Selection& selection, const GraspPool& pool,
                   const SelectionParams& params, const json& inputs) {
  writeJsonFile(path, selectionJson(selection, pool, params, inputs));
}

std::vector<int> loadSelectionIds(const std::string& path) {
  const json j = readJsonFile(path, "selection");
  if (!j.is_object() || !j.contains("grasp_ids") || !j["grasp_ids"].is_array()) {
    throw Error("'" + path + "' has no \"grasp_ids\" list; it is not a selection.json");
  }
  std::vector<int> ids;
  for (const json& id : j["grasp_ids"]) ids.push_back(entryId({{"id", id}}, "'" + path + "'"));
  return ids;
}

namespace {

// The frame-carrying fields of a pool-style grasp: id, position, quaternion_wxyz, width.
Grasp graspFromJson(const json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("id") || !j["id"].is_number_integer()) {
    throw Error(where + ": a grasp needs an integer 'id'");
  }
  Grasp g;
  g.id = entryId(j, where);
  const std::string at = where + " grasp " + std::to_string(g.id);
  if (!j.contains("position") || !j.contains("quaternion_wxyz")) {
    throw Error(at + ": needs 'position' (m) and 'quaternion_wxyz'");
  }
  g.frame = entryFrame(j, at);
  if (j.contains("width") && j["width"].is_number()) g.width = j["width"].get<double>();
  return g;
}

std::vector<Grasp> graspList(const json& list, const std::string& where) {
  std::vector<Grasp> out;
  for (std::size_t i = 0; i < list.size(); ++i) out.push_back(graspFromJson(list[i], where));
  return out;
}

std::vector<Grasp> pickIds(const std::vector<Grasp>& from, const json& ids,
                           const std::string& where, const std::string& source) {
  std::map<int, const Grasp*> by_id;
  for (const Grasp& g : from) by_id[g.id] = &g;
  std::vector<Grasp> out;
  for (const json& id : ids) {
    if (!id.is_number_integer()) throw Error(where + ": 'grasp_ids' must be integers");
    // Out of int's range it cannot be a pool id; never cast it (4294967297 would become 1).
    const auto value = jsonInteger(id, -2'000'000'000, 2'000'000'000);
    auto it = value ? by_id.find(static_cast<int>(*value)) : by_id.end();
    if (it == by_id.end()) {
      throw Error(where + ": grasp id " + id.dump() + " is not in " + source);
    }
    out.push_back(*it->second);
  }
  return out;
}

}  // namespace

std::vector<Grasp> loadGraspSet(const std::string& path, const std::string& pool_path,
                                const std::string& what) {
  const json j = readJsonFile(path, what);
  const std::string where = what + " file '" + path + "'";
  std::vector<Grasp> set;
  if (j.is_array()) {
    set = graspList(j, where);
  } else if (j.is_object() && j.contains("grasp_ids") && !pool_path.empty()) {
    const json pool = readJsonFile(pool_path, "pool");
    if (!pool.contains("grasps")) throw Error("pool file '" + pool_path + "' has no 'grasps'");
    set = pickIds(graspList(pool["grasps"], "pool file '" + pool_path + "'"), j["grasp_ids"], where,
                  "the pool '" + pool_path + "'");
  } else if (j.is_object() && j.contains("grasps") && j["grasps"].is_array()) {
    set = graspList(j["grasps"], where);
    if (j.contains("grasp_ids")) set = pickIds(set, j["grasp_ids"], where, "its 'grasps'");
  } else if (j.is_object() && j.contains("grasp_ids")) {
    throw Error(where + " lists only 'grasp_ids'; pass --pool POOL.json to look up their poses");
  } else {
    throw Error(where + ": expected a 'grasps' list (pool.json, selection.json) or 'grasp_ids'");
  }
  if (set.empty()) throw Error(where + " holds no grasps");
  // A grasp picked twice would count twice in the means of Table I.
  std::map<int, int> times;
  for (const Grasp& g : set) ++times[g.id];
  for (const auto& [id, n] : times) {
    if (n > 1) {
      throw Error(where + ": grasp " + std::to_string(id) + " is listed " + std::to_string(n) +
                  " times; a set holds each grasp once");
    }
  }
  if (j.is_object() && j.contains("n_a")) {
    if (!j["n_a"].is_number_unsigned() || j["n_a"].get<std::size_t>() != set.size()) {
      throw Error(where + ": it declares n_a = " + j["n_a"].dump() + " but holds " +
                  std::to_string(set.size()) + " grasps; fix n_a or the grasp list");
    }
  }
  return set;
}

// --- Run summaries ------------------------------------------------------------------------------

json sceneSummaryJson(const Scene& scene, const std::vector<std::string>& object_files) {
  json objects = json::array();
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& obj = scene.objects[i];
    json o = {{"index", obj.index},
              {"points", obj.indices.size()},
              {"centroid", vectorJson(obj.centroid)},
              {"extent", vectorJson(Eigen::Vector3d(obj.extent()))}};
    if (i < object_files.size()) o["file"] = object_files[i];
    objects.push_back(o);
  }
  return {{"base_from_camera", matrixJson(scene.base_from_camera)},
          {"table_plane", vectorJson(scene.table_plane)},
          {"table_inliers", scene.table_inliers},
          {"above_table", scene.above_table},
          {"after_outliers", scene.after_outliers},
          {"floating_clusters", scene.floating_clusters},
          {"clusters", scene.clusters},
          {"objects", objects},
          {"object_of_interest", scene.object_of_interest},
          {"timings_ms",
           {{"plane", scene.timings.plane_ms},
            {"crop", scene.timings.crop_ms},
            {"outliers", scene.timings.outliers_ms},
            {"clustering", scene.timings.clustering_ms},
            {"convexity", scene.timings.convexity_ms}}}};
}

json saliencyRunJson(const SaliencyMap& map, std::size_t tactile_poses, double poses_ms,
                     const SaliencyParams& params) {
  const SaliencyTimings& tm = map.timings;
  json areas = json::array();
  for (const SmoothRegion& r : map.regions.regions) {
    areas.push_back({{"points", r.indices.size()}, {"area", r.area}, {"large", r.large}});
  }
  return {{"points", map.points},
          {"finite_points", map.finite_points},
          {"computed_points", map.computed_points},
          {"regions_large", map.regions.large()},
          {"regions_small", map.regions.small()},
          {"edge_points", map.regions.edge_points},
          {"voxels", map.supervoxels.voxels.size()},
          {"supervoxels", map.supervoxels.supervoxels.size()},
          {"salient_points", map.salient_points},
          {"tactile_poses", tactile_poses},
          {"region_areas_m2", areas},
          {"timings_ms",
           {{"thinning", tm.thinning},
            {"neighbours", tm.neighbours},
            {"normals", tm.normals},
            {"regions", tm.regions},
            {"areas", tm.areas},
            {"voxels", tm.voxels},
            {"fpfh", tm.fpfh},
            {"supervoxels", tm.supervoxels},
            {"saliency", tm.saliency},
            {"carry_back", tm.carry_back},
            {"poses", poses_ms},
            {"total", tm.total + poses_ms}}},
          {"params", saliencySummaryJson(params)}};
}

// --- CSV ---------------------------------------------------------------------------------------

std::string csvField(const std::string& raw) {
  const std::string text = printableText(raw);  // no raw NUL or escape byte in an export
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string q = "\"";
  for (char c : text) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

// --- Grasp-id lists -----------------------------------------------------------------------------

int parseGraspId(const std::string& token, const std::string& what) {
  const std::size_t digits = (!token.empty() && token[0] == '-') ? 1 : 0;
  const bool whole =
      token.size() > digits && token.find_first_not_of("0123456789", digits) == std::string::npos;
  if (whole && token.size() - digits <= 10) {
    const long long v = std::stoll(token);
    if (v >= -2'000'000'000LL && v <= 2'000'000'000LL) return static_cast<int>(v);
  }
  throw Error(what + ": '" + token + "' is not a grasp id; give ids as 3,7,12");
}

std::vector<int> parseGraspIdList(const std::string& text, const std::string& what) {
  std::string s = text;
  for (char& c : s)
    if (c == ',') c = ' ';
  std::istringstream is(s);
  std::vector<int> ids;
  std::string tok;
  while (is >> tok) ids.push_back(parseGraspId(tok, what));
  if (ids.empty()) {
    throw Error(what + ": '" + text + "' lists no grasp id; give ids as 3,7,12");
  }
  return ids;
}

}  // namespace palpate
