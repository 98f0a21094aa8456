// palpate batch DIR --out OUT [--shard i/n]: the paper's per-object pipeline (saliency III-B,
// tactile poses and pool III-C, the algorithm's selection III-C) for every cloud in a folder.
//
// Every *.pcd / *.ply under DIR (recursive, sorted by relative path) gets OUT/<relative path
// without extension>/ with summary.json (saliency), tactile_poses.json, pool.json, selection.json
// and, written last and atomically, done.json. A later run skips a cloud whose done.json matches
// the input's size, mtime, a hash of the parameters and the hashes of the outputs it lists
// (resumable; a changed or truncated output is redone; --force redoes it). Output folders are
// named injectively before any work (docs/robustness.md). --shard i/n
// takes the files whose sorted index % n == i - 1, so that Slurm array jobs or GNU parallel split a
// dataset without overlap and without talking to each other. A cloud that fails gets
// OUT/<stem>/error.json and the batch goes on; the exit code is then 1.

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>

#include "cli_common.h"
#include "command_registry.h"
#include "method_flags.h"
#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/grasp_pool_io.h"
#include "palpate/core/hand_geometry.h"
#include "palpate/core/pipeline.h"
#include "palpate/core/safe_files.h"
#include "palpate/core/version.h"

namespace palpate::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

// Version of the done.json layout; part of the params hash, so a change redoes old outputs.
constexpr int kDoneFormat = 2;  // 2: "outputs" hashes

struct BatchOptions {
  std::string dir;
  std::string out;
  std::string shard = "1/1";  // i/n, 1-based
  bool force = false;
  std::string units = "m";
  std::size_t mesh_samples = LoadOptions{}.mesh_samples;  // points sampled from a mesh file
  // Scene mode: each file is a capture; segment it (prepareScene) and use object `object`.
  bool scene = false;
  int object = 0;
  std::string camera_pose;  // base_from_camera file for every capture ("" = level by the table)
  ScenePrep::Segmentation segmentation = ScenePrep{}.segmentation;
  // Object mode: the pool's table plane (z = 0 in the cloud's frame, unless these say otherwise).
  bool on_table = false;
  bool no_table = false;
  // The method's parameters that the flags set (saliency III-B, pool and selection III-C).
  MethodParams method;
  std::string hand;  // gripper geometry JSON, "" = Robotiq Hand-E
  bool include_unreachable = false;
};

struct Shard {
  std::size_t index = 1, count = 1;  // 1-based index of count
};

Shard parseShard(const std::string& text) {
  const auto bad = [&text](const std::string& why) {
    return Error("--shard '" + text + "': " + why +
                 "; write i/n with 1 <= i <= n, e.g. --shard 2/8 (Slurm: --shard "
                 "$((SLURM_ARRAY_TASK_ID))/$SLURM_ARRAY_TASK_COUNT with --array=1-8)");
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) throw bad("no '/'");
  Shard s;
  try {
    std::size_t used_i = 0, used_n = 0;
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    const long long i = std::stoll(a, &used_i), n = std::stoll(b, &used_n);
    if (used_i != a.size() || used_n != b.size()) throw bad("not two whole numbers");
    if (n < 1 || i < 1 || i > n) throw bad("i must be in 1..n (1-based)");
    s.index = static_cast<std::size_t>(i);
    s.count = static_cast<std::size_t>(n);
  } catch (const std::logic_error&) {  // stoll: not a number, or out of range
    throw bad("not two whole numbers");
  }
  return s;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// One input cloud and where its outputs go.
struct Item {
  fs::path input;    // as found under DIR
  std::string rel;   // path relative to DIR, '/'-separated: the sort key and the display name
  fs::path out_dir;  // OUT/<rel without extension> (extension kept when two files would clash)
};

// Every .pcd / .ply under dir, sorted by relative path (byte order: the same on every machine, so
// every shard of an array job sees the same list). OUT is skipped when it lies inside DIR.
std::vector<Item> findClouds(const fs::path& dir, const fs::path& out) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw Error("batch: '" + dir.string() +
                "' is not a folder; pass the folder holding the clouds");
  }
  const fs::path out_abs = fs::weakly_canonical(out, ec);
  std::vector<Item> items;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec);
  if (ec) throw Error("batch: cannot list '" + dir.string() + "': " + ec.message());
  for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) throw Error("batch: cannot list '" + dir.string() + "': " + ec.message());
    if (it->is_directory(ec) && fs::weakly_canonical(it->path(), ec) == out_abs) {
      it.disable_recursion_pending();
      continue;
    }
    const std::string ext = lower(it->path().extension().string());
    if ((ext != ".pcd" && ext != ".ply") || !it->is_regular_file(ec)) continue;
    Item item;
    item.input = it->path();
    item.rel = it->path().lexically_relative(dir).generic_string();
    items.push_back(item);
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.rel < b.rel; });
  // a/x.pcd and a/x.ply would share OUT/a/x: give both their extension (OUT/a/x_pcd, OUT/a/x_ply);
  // if that is another input's name too (a/x_pcd.pcd), the file name itself (OUT/a/x.pcd).
  std::vector<std::string> rels;
  std::vector<std::vector<std::string>> candidates;
  for (const Item& i : items) {
    const std::string stem = fs::path(i.rel).replace_extension().generic_string();
    rels.push_back(i.rel);
    candidates.push_back(
        {stem, stem + "_" + fs::path(i.rel).extension().string().substr(1), i.rel});
  }
  const std::vector<std::string> names = injectiveNames(rels, candidates);
  for (std::size_t k = 0; k < items.size(); ++k) items[k].out_dir = out / fs::path(names[k]);
  return items;
}

// The input's identity for the done marker: size and modification time (ns since the epoch).
struct FileStamp {
  std::uintmax_t size = 0;
  std::int64_t mtime_ns = 0;
};

FileStamp stampOf(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    throw Error("cannot stat '" + path.string() + "': " + std::strerror(errno));
  }
  return {static_cast<std::uintmax_t>(st.st_size),
          static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec};
}

// FNV-1a 64 as 16 hex digits: detects changed parameters, not an adversary.
std::string fnv1a64Hex(const std::string& bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

std::string fileBytes(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("batch: cannot read the " + what + " file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Everything that changes the outputs, as stored in done.json and hashed for the skip test.
json paramsJson(const BatchOptions& o) {
  json p = {{"done_format", kDoneFormat},
            {"software_version", kVersion},
            {"units", o.units},
            {"mesh_samples", o.mesh_samples},
            {"scene", o.scene},
            {"saliency",
             {{"normal_k", o.method.saliency.normals.k},
              {"normal_radius_m", o.method.saliency.normals.radius}}},
            {"pool",
             {{"hand", o.hand},
              {"samples", o.method.pool.samples},
              {"min", o.method.pool.min_grasps},
              {"max", o.method.pool.max_grasps},
              {"seed", o.method.pool.seed},
              {"on_table", o.on_table},
              {"no_table", o.no_table}}},
            {"selection",
             {{"per_pose", o.method.selection.per_pose},
              {"radius_override_m", o.method.selection.radius_override},
              {"include_unreachable", o.include_unreachable}}}};
  if (o.method.selection.max_grasps > 0) {  // absent: old hashes hold
    p["selection"]["max_grasps"] = o.method.selection.max_grasps;
  }
  if (o.scene) {
    p["scene_object"] = o.object;
    // Convexity became the default after Euclidean: a scene run keyed without it is not reused.
    p["scene_segmentation"] = segmentationName(o.segmentation);
  }
  // The contents of referenced files count, not only their names.
  if (!o.hand.empty()) p["pool"]["hand_hash"] = fnv1a64Hex(fileBytes(o.hand, "hand geometry"));
  if (!o.camera_pose.empty()) {
    p["camera_pose"] = o.camera_pose;
    p["camera_pose_hash"] = fnv1a64Hex(fileBytes(o.camera_pose, "camera pose"));
  }
  return p;
}

json readJsonOrNull(const fs::path& path) {
  // A marker is a few hundred bytes; anything but a small regular file is not one.
  RegularFileRead file = readRegularFile(path.string(), 1u << 20);
  if (!file.bytes) return nullptr;
  JsonText parsed = parseJsonText(*file.bytes);
  if (parsed.refused_shape) {
    throw Error("the batch marker '" + path.string() + "' " + parsed.problem +
                "; it is not one Palpate wrote: delete it and run the batch again");
  }
  return parsed.value;  // null for a torn or hand-edited marker: treat as not done
}

// The outputs a done.json vouches for, with their FNV-1a 64 hashes ("" for a missing file).
constexpr const char* kOutputs[] = {"summary.json", "tactile_poses.json", "pool.json",
                                    "selection.json"};

json outputHashes(const fs::path& dir) {
  json h = json::object();
  for (const char* f : kOutputs) {
    std::ifstream in(dir / f, std::ios::binary);
    std::stringstream ss;
    if (in) ss << in.rdbuf();
    h[f] = in ? fnv1a64Hex(ss.str()) : "";
  }
  return h;
}

bool isDone(const Item& item, const FileStamp& stamp, const std::string& params_hash) {
  const json d = readJsonOrNull(item.out_dir / "done.json");
  if (!d.is_object()) return false;
  const auto eq = [&d](const char* key, const json& v) { return d.contains(key) && d[key] == v; };
  if (!eq("input_size", stamp.size) || !eq("input_mtime_ns", stamp.mtime_ns) ||
      !eq("params_hash", params_hash)) {
    return false;
  }
  // Every output as it was written: a deleted, truncated or edited one is redone.
  if (!d.contains("outputs") || d["outputs"] != outputHashes(item.out_dir)) return false;
  return true;
}

// The result of one cloud, for the progress line and the summary table.
struct Outcome {
  enum Status { kDone, kSkipped, kFailed } status = kFailed;
  std::size_t points = 0, poses = 0, pool = 0, n_a = 0;
  double seconds = 0.0;
  std::string error;
  std::string stage;  // where it failed
  std::vector<std::string> warnings;
  double saliency_ms = 0, pool_ms = 0, selection_ms = 0;
};

double msSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// Runs the pipeline on one cloud and writes its outputs (done.json last). Throws palpate::Error
// (or anything a library throws) with `stage` telling where.
void processCloud(const BatchOptions& o, const Item& item, const FileStamp& stamp,
                  const json& params, const std::string& params_hash, Outcome& r,
                  std::string& stage) {
  stage = "load";
  LoadOptions load;
  load.units = unitsFromString(o.units);
  load.mesh_samples = o.mesh_samples;
  const LoadedCloud loaded = loadCloud(item.input.string(), load);
  r.points = loaded.finite_points;

  MethodParams method = o.method;
  method.pool.use_table = !o.no_table;
  method.selection.reachable_only = !o.include_unreachable;
  PipelineOptions run;
  if (o.scene) {
    ScenePrep prep;
    prep.object_index = o.object;
    prep.segmentation = o.segmentation;
    if (!o.camera_pose.empty()) prep.base_from_camera = loadPose(o.camera_pose);
    run.scene = prep;
  }
  run.rest_on_table = o.on_table;
  run.hand = o.hand.empty() ? robotiqHandE() : loadHandGeometry(o.hand);
  run.input_name = "'" + item.rel + "'";
  run.progress = [&stage](const char* name) { stage = name; };

  const PipelineResult result = runTactilePipeline(loaded.cloud, method, run);
  const SaliencyMap& map = *result.saliency;
  const std::vector<TactilePose>& poses = result.tactile_poses;
  const GraspPool& pool = *result.pool;
  json scene_json = nullptr;
  if (result.scene) {
    const Scene& scene = *result.scene;
    r.points = result.object->size();
    scene_json = {{"capture_points", loaded.finite_points},
                  {"objects", scene.objects.size()},
                  {"object", scene.object_of_interest},
                  {"object_points", result.object->size()},
                  {"table_plane", vectorJson(scene.table_plane)}};
  }
  r.saliency_ms = result.timings.saliency + result.timings.poses;
  r.poses = poses.size();
  r.pool_ms = result.timings.pool;
  r.pool = pool.grasps.size();
  if (pool.stats.kept < method.pool.min_grasps) {
    r.warnings.push_back("only " + std::to_string(pool.stats.kept) + " grasps, fewer than --min " +
                         std::to_string(method.pool.min_grasps));
  }
  if (!result.selection) {
    stage = "selection";
    // The saliency map was computed here: say what it found, not that it is missing.
    if (poses.empty()) {
      throw Error("the saliency map of this cloud (" + std::to_string(r.points) +
                  " points) gives no tactile pose, so there is nothing to select; check that it "
                  "is one object's cloud in metres ('palpate saliency' shows the map)");
    }
    checkSelectionInputs(poses, pool, method.selection);  // throws what is missing
  }
  const Selection& sel = *result.selection;
  r.selection_ms = result.timings.selection;
  r.n_a = sel.n_a();
  if (sel.n_a() == 0) r.warnings.push_back("no pool grasp within the radius of any tactile pose");

  stage = "write";
  const std::string rel = item.rel;
  json summary = saliencyRunJson(map, poses.size(), result.timings.poses, method.saliency);
  summary["input"] = rel;
  if (!scene_json.is_null()) summary["scene"] = scene_json;
  writeJsonFile((item.out_dir / "summary.json").string(), summary);
  saveTactilePoses((item.out_dir / "tactile_poses.json").string(), poses);
  saveGraspPool((item.out_dir / "pool.json").string(), pool);
  saveSelection((item.out_dir / "selection.json").string(), sel, pool, method.selection,
                {{"object", rel}, {"pool", "pool.json"}, {"tactile_poses", "tactile_poses.json"}});

  // Last: the marker that makes a later run skip this cloud.
  const json done = {{"input", rel},
                     {"input_size", stamp.size},
                     {"input_mtime_ns", stamp.mtime_ns},
                     {"params_hash", params_hash},
                     {"outputs", outputHashes(item.out_dir)},
                     {"params", params},
                     {"points", r.points},
                     {"tactile_poses", r.poses},
                     {"pool", r.pool},
                     {"n_a", r.n_a},
                     {"warnings", r.warnings},
                     {"timings_ms",
                      {{"saliency_and_poses", r.saliency_ms},
                       {"pool", r.pool_ms},
                       {"selection", r.selection_ms}}}};
  // Atomic (safe_files.h): a later run after a crash sees the old marker or the whole new one.
  writeTextAtomically((item.out_dir / "done.json").string(), done.dump(2) + "\n");
}

std::string clockText(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  std::ostringstream os;
  if (s >= 3600) os << s / 3600 << "h";
  os << std::setw(s >= 3600 ? 2 : 1) << std::setfill('0') << (s / 60) % 60 << ":" << std::setw(2)
     << s % 60;
  return os.str();
}

void printSummary(const std::vector<const Item*>& items, const std::vector<Outcome>& results,
                  const Shard& shard, std::size_t all, double seconds) {
  std::size_t width = 4;
  for (const Item* i : items) width = std::max(width, i->rel.size());
  width = std::min<std::size_t>(width, 60);
  std::cout << std::left << std::setw(static_cast<int>(width)) << "file"
            << "  " << std::setw(7) << "status" << std::right << std::setw(9) << "points"
            << std::setw(7) << "poses" << std::setw(6) << "pool" << std::setw(5) << "n_a"
            << std::setw(9) << "time_s"
            << "\n";
  std::size_t done = 0, skipped = 0, failed = 0;
  for (std::size_t k = 0; k < items.size(); ++k) {
    const Outcome& r = results[k];
    const char* status = r.status == Outcome::kDone      ? "done"
                         : r.status == Outcome::kSkipped ? "skipped"
                                                         : "FAILED";
    (r.status == Outcome::kDone ? done : r.status == Outcome::kSkipped ? skipped : failed)++;
    std::cout << std::left << std::setw(static_cast<int>(width)) << items[k]->rel << "  "
              << std::setw(7) << status << std::right;
    if (r.status == Outcome::kFailed) {
      std::cout << "  " << r.stage << ": " << r.error << "\n";
      continue;
    }
    if (r.status == Outcome::kSkipped) {
      std::cout << std::setw(9) << "-" << std::setw(7) << "-" << std::setw(6) << "-" << std::setw(5)
                << "-" << std::setw(9) << "-"
                << "\n";
      continue;
    }
    std::cout << std::setw(9) << r.points << std::setw(7) << r.poses << std::setw(6) << r.pool
              << std::setw(5) << r.n_a << std::setw(9) << std::fixed << std::setprecision(1)
              << r.seconds << "\n";
  }
  std::cout << "batch: shard " << shard.index << "/" << shard.count << ": " << items.size()
            << " of " << all << " clouds; " << done << " done, " << skipped << " skipped, "
            << failed << " failed in " << clockText(seconds) << "\n";
}

void runBatch(const BatchOptions& o) {
  const Shard shard = parseShard(o.shard);
  unitsFromString(o.units);  // a bad --units fails once, not per file
  if (o.scene && (o.on_table || o.no_table)) {
    throw Error(
        "batch: --on-table / --no-table are for object clouds; with --scene the table "
        "comes from the capture");
  }
  const json params = paramsJson(o);
  const std::string params_hash = fnv1a64Hex(params.dump());
  const std::vector<Item> all = findClouds(o.dir, o.out);
  if (all.empty()) {
    throw Error("batch: no .pcd or .ply file under '" + o.dir + "' (searched recursively)");
  }
  std::vector<const Item*> mine;
  for (std::size_t k = 0; k < all.size(); ++k) {
    if (k % shard.count == shard.index - 1) mine.push_back(&all[k]);
  }
  ensureDirectory(o.out);

  const auto start = Clock::now();
  std::vector<Outcome> results(mine.size());
  double worked = 0.0;  // seconds spent on clouds that were computed, for the ETA
  std::size_t computed = 0;
  for (std::size_t k = 0; k < mine.size(); ++k) {
    const Item& item = *mine[k];
    Outcome& r = results[k];
    std::ostringstream line;
    line << "[" << k + 1 << "/" << mine.size() << "] " << item.rel << ": ";
    const auto t0 = Clock::now();
    std::string stage = "input";
    try {
      const FileStamp stamp = stampOf(item.input);
      if (!o.force && isDone(item, stamp, params_hash)) {
        r.status = Outcome::kSkipped;
        std::cerr << line.str() << "done earlier (done.json matches), skipped\n";
        continue;
      }
      stage = "output";
      ensureDirectory(item.out_dir.string());
      // Outputs being rewritten are not done until the new marker lands.
      fs::remove(item.out_dir / "done.json");
      fs::remove(item.out_dir / "error.json");
      processCloud(o, item, stamp, params, params_hash, r, stage);
      r.status = Outcome::kDone;
    } catch (const std::exception& e) {  // palpate::Error, or a library's own exception
      r.status = Outcome::kFailed;
      r.stage = stage;
      r.error = e.what();
      const json err = {{"input", item.rel},
                        {"stage", stage},
                        {"error", r.error},
                        {"params_hash", params_hash},
                        {"software_version", kVersion}};
      try {
        ensureDirectory(item.out_dir.string());
        writeTextAtomically((item.out_dir / "error.json").string(), err.dump(2) + "\n");
      } catch (const Error& write_error) {
        r.error +=
            std::string(" (and error.json could not be written: ") + write_error.what() + ")";
      }
    }
    r.seconds = msSince(t0) / 1000.0;
    worked += r.seconds;
    ++computed;
    // ETA: the mean time of the clouds computed so far times those left (skips cost nothing).
    const double eta = worked / computed * static_cast<double>(mine.size() - k - 1);
    if (r.status == Outcome::kFailed) {
      line << "FAILED at " << r.stage << ": " << r.error;
    } else {
      line << r.points << " points; saliency+poses " << std::fixed << std::setprecision(0)
           << r.saliency_ms << " ms, pool " << r.pool_ms << " ms, selection " << r.selection_ms
           << " ms; " << r.poses << " poses, " << r.pool << " grasps, n_a " << r.n_a;
      for (const std::string& w : r.warnings) line << "; warning: " << w;
    }
    line << std::fixed << std::setprecision(1) << " (" << r.seconds << " s, ETA " << clockText(eta)
         << ")";
    std::cerr << line.str() << "\n";
  }
  printSummary(mine, results, shard, all.size(),
               std::chrono::duration<double>(Clock::now() - start).count());
  const bool any_failed = std::any_of(results.begin(), results.end(), [](const Outcome& r) {
    return r.status == Outcome::kFailed;
  });
  if (any_failed) throw CLI::RuntimeError(1);  // exit code 1; each failure is in its error.json
}

const RegisterCommand kRegister("batch", [](CLI::App& parent) {
  auto o = std::make_shared<BatchOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "batch",
      "Saliency, tactile poses, grasp pool and algorithm selection for every cloud in a folder "
      "(resumable, shardable)");
  cmd->add_option("dir", o->dir, "Folder of clouds (*.pcd, *.ply, searched recursively)")
      ->required();
  cmd->add_option("--out", o->out, "Output folder: OUT/<relative path without extension>/")
      ->required();
  cmd->add_option("--shard", o->shard,
                  "i/n: only the files whose sorted index % n == i-1 (1-based i), for Slurm "
                  "array jobs or GNU parallel")
      ->capture_default_str();
  cmd->add_flag("--force", o->force, "Redo clouds whose done.json matches");
  cmd->add_option("--units", o->units, "Units of the files: m or mm")->capture_default_str();
  cmd->add_option("--mesh-samples", o->mesh_samples, "Points sampled from a mesh file")
      ->check(wholeNumberIn(1, kMaxMeshSamples, "points sampled from a mesh"))
      ->capture_default_str();
  cmd->add_flag("--scene", o->scene,
                "Each file is a capture: segment it (table, clusters) and use object --object");
  cmd->add_option("--object", o->object, "With --scene: object index (0 = largest)")
      ->check(wholeNumberIn(0, kMaxObjectIndex, "an object index, 0 = the largest"))
      ->capture_default_str();
  cmd->add_option("--camera-pose", o->camera_pose,
                  "With --scene: base_from_camera (4x4 row-major matrix file) for every capture")
      ->check(CLI::ExistingFile);
  addSegmentationFlag(cmd, o->segmentation);
  cmd->add_flag("--on-table", o->on_table,
                "Object clouds: shift each so that its lowest point is on the table z = 0");
  cmd->add_flag("--no-table", o->no_table, "Object clouds: no table check in the pool");
  for (const char* flag : {"--normal-k", "--normal-radius", "--thinning"})
    addMethodFlag(cmd, o->method, flag);
  cmd->add_option("--hand", o->hand, "Gripper geometry JSON (default: Robotiq Hand-E with pads)")
      ->check(CLI::ExistingFile);
  for (const char* flag : {"--samples", "--min", "--max", "--seed", "--threads", "--per-pose",
                           "--radius", "--max-grasps"}) {
    addMethodFlag(cmd, o->method, flag);
  }
  cmd->add_flag("--include-unreachable", o->include_unreachable,
                "Selection: also grasps the arm cannot reach");
  cmd->callback([o] { runBatch(*o); });
});

}  // namespace
}  // namespace palpate::app
