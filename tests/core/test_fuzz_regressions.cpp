// Inputs that crashed the fuzz targets (tests/fuzz) before their fix: each must now give a
// palpate::Error naming the file, never a crash. tests/data/fuzz/<target>/ holds the raw fuzzer
// inputs (replayed here exactly as the fuzz target reads them); the tests below also spell the
// faults out inline, with the message the user sees.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/grasp_pool_io.h"
#include "temp_dir.h"

namespace fs = std::filesystem;

namespace palpate {
namespace {

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::string writeTemp(const std::string& name, const std::string& bytes) {
  static const testing::TempDir dir("palpate-fuzz-regression");  // this process's own folder
  const std::string path = dir / name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::vector<fs::path> crashInputs(const std::string& target) {
  std::vector<fs::path> files;
  const fs::path dir = fs::path(PALPATE_TEST_DATA) / "fuzz" / target;
  if (fs::is_directory(dir)) {
    for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Runs `load` and expects a palpate::Error naming `path` and containing `part`.
template <typename Load>
void expectError(const std::string& path, const std::string& part, Load load) {
  try {
    load();
    ADD_FAILURE() << "expected a palpate::Error for " << path;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << what;
  }
}

// fuzz_cloud_io's input layout: byte 0 selects the file name (bits 0-1: .pcd .ply .obj none),
// loadMesh instead of loadCloud (bit 2) and millimetres (bit 3); the rest is the file.
TEST(FuzzRegressions, CloudInputsThatCrashedNowFailCleanly) {
  const auto inputs = crashInputs("fuzz_cloud_io");
  ASSERT_FALSE(inputs.empty());  // the folder moved: fix the path rather than pass vacuously
  static const char* kNames[] = {"in.pcd", "in.ply", "in.obj", "in.dat"};
  for (const fs::path& input : inputs) {
    SCOPED_TRACE(input.filename().string());
    const std::string bytes = readBytes(input);
    ASSERT_FALSE(bytes.empty());
    const auto selector = static_cast<unsigned char>(bytes[0]);
    const std::string path =
        writeTemp(input.filename().string() + "_" + kNames[selector % 4], bytes.substr(1));
    LoadOptions options;
    options.mesh_samples = 64;
    options.units = (selector & 0x08) ? Units::kMillimetres : Units::kMetres;
    if (selector & 0x04) {
      EXPECT_THROW(loadMesh(path, options), Error);
    } else {
      EXPECT_THROW(loadCloud(path, options), Error);
    }
  }
}

const std::string kPcdHead = "# .PCD v0.7 - Point Cloud Data file format\n";
const std::string kPcdFields =
    "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nPOINTS 2\n";

TEST(FuzzRegressions, PcdHeaderWithAnUnknownLineIsRefused) {
  // PCL 1.13's PCDReader dereferenced a null pointer on a header line it does not know
  // (a corrupted VERSION here), in every encoding.
  for (const std::string& data : std::vector<std::string>{
           "DATA ascii\n0 0 0\n1 1 1\n", std::string("DATA binary\n") + std::string(24, '\1')}) {
    const std::string path =
        writeTemp("unknown_keyword.pcd", kPcdHead + "VERS\x05\x05ION 0.7\n" + kPcdFields + data);
    expectError(path, "header line 2 starts with 'VERS..ION', not a PCD keyword",
                [&] { loadCloud(path); });
  }
  const std::string path = writeTemp(
      "unknown_word.pcd", kPcdHead + kPcdFields + "COLOR red\nDATA ascii\n0 0 0\n1 1 1\n");
  expectError(path, "'COLOR', not a PCD keyword", [&] { loadCloud(path); });
  // Well-formed headers still load, comments included.
  const std::string good = writeTemp("good.pcd", kPcdHead + "VERSION 0.7\n# a comment\n" +
                                                     kPcdFields + "DATA ascii\n0 0 0\n1 1 1\n");
  EXPECT_EQ(loadCloud(good).finite_points, 2u);
}

TEST(FuzzRegressions, PcdFieldTypesSizesAndCountsAreChecked) {
  const auto pcd = [](const std::string& size, const std::string& type, const std::string& count) {
    return kPcdHead + "FIELDS x y z\nSIZE " + size + "\nTYPE " + type + "\nCOUNT " + count +
           "\nWIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 0\n";
  };
  std::string path = writeTemp("no_type.pcd", kPcdHead +
                                                  "FIELDS x y z\nSIZE 4 4 4\nWIDTH 1\nHEIGHT 1\n"
                                                  "POINTS 1\nDATA ascii\n0 0 0\n");
  expectError(path, "TYPE and FIELDS have different lengths", [&] { loadCloud(path); });
  path = writeTemp("bad_type.pcd", pcd("4 4 4", "F F Q", "1 1 1"));
  expectError(path, "field 'z' has TYPE 'Q' and SIZE 4", [&] { loadCloud(path); });
  path = writeTemp("bad_size.pcd", pcd("4 4 3", "F F F", "1 1 1"));
  expectError(path, "field 'z' has TYPE 'F' and SIZE 3", [&] { loadCloud(path); });
  path = writeTemp("zero_count.pcd", pcd("4 4 4", "F F F", "1 0 1"));
  expectError(path, "field 'y' has COUNT 0", [&] { loadCloud(path); });
  path = writeTemp("huge_count.pcd", pcd("4 4 4", "F F F", "1 1 99999999999"));
  expectError(path, "COUNT 99999999999", [&] { loadCloud(path); });
  // Width x height that wraps around 2^64 must not pass as a small cloud.
  path = writeTemp("wrap.pcd", kPcdHead +
                                   "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                                   "WIDTH 4611686018427387904\nHEIGHT 4\nPOINTS 0\nDATA ascii\n");
  expectError(path, "implausible WIDTH", [&] { loadCloud(path); });
}

TEST(FuzzRegressions, ObjFaceCornersMustBeVertexIndices) {
  // A face line run into a vertex line ("f 14 5v 0.56 -1.25 -2.68"): PCL read the numbers as
  // indices, -1 and below became huge unsigned ones, and a signed range check let them through
  // to sampleMesh, which read outside the vertex array.
  const std::string verts = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\n";
  std::string path = writeTemp("merged.obj", verts + "f 1 2 3\nf 1 2v 0.5 -1.25 -2.68\n");
  expectError(path, "OBJ line 6: face corner '2v' is not a vertex index", [&] { loadMesh(path); });
  expectError(path, "face corner '2v'", [&] { loadCloud(path); });
  path = writeTemp("zero.obj", verts + "f 0 1 2\n");
  expectError(path, "face corner '0' is not a vertex index", [&] { loadMesh(path); });
  path = writeTemp("two_corners.obj", verts + "f 1 2\n");
  expectError(path, "fewer than 3 corners", [&] { loadMesh(path); });
  // Indices past what is defined: PCL's OBJ reader wrote its per-vertex normal map out of bounds
  // (heap corruption that ASan reported inside a later free).
  path = writeTemp("far.obj", verts + "vn 0 0 1\nf 1//1 2//1 3//1\nf 1//1 2//1 99//1\n");
  expectError(path, "OBJ line 7: face corner '99//1' refers to vertex 99, but only 4 are defined",
              [&] { loadMesh(path); });
  path = writeTemp("far_normal.obj", verts + "vn 0 0 1\nf 1//1 2//1 3//7\n");
  expectError(path, "refers to normal 7, but only 1 are defined", [&] { loadMesh(path); });
  path = writeTemp("far_texture.obj", verts + "f 1/3 2/1 3/1\n");
  expectError(path, "refers to texture coordinate 3, but only 0 are defined",
              [&] { loadMesh(path); });
  path = writeTemp("far_back.obj", verts + "f -1 -2 -5\n");
  expectError(path, "refers to vertex -5, but only 4 are defined", [&] { loadMesh(path); });
  // Corner forms with texture and normal indices still load.
  path =
      writeTemp("corners.obj", verts + "vt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\nf 1//1 2//1 4//1\n");
  EXPECT_EQ(loadMesh(path).triangles.size(), 2u);
}

TEST(FuzzRegressions, AnObjMaterialLineWithoutAFileNameIsRefusedNotACrash) {
  // PCL's OBJ reader takes an 'mtllib' line's second word with vector::at: without one it threw
  // std::out_of_range, which nothing caught (found by CI's fuzz_cloud_io).
  const std::string verts = "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nv 0 0 0.05\n";
  for (const char* line : {"mtllib\n", "mtllibader\n"}) {
    SCOPED_TRACE(line);
    const std::string path = writeTemp("mtllib.obj", verts + line + "f 1 2 3\n");
    expectError(path, "the parser rejected its data", [&] { loadMesh(path); });
    expectError(path, "the parser rejected its data", [&] { loadCloud(path); });
  }
}

TEST(FuzzRegressions, PlyMeshWithoutVertexElementIsRefused) {
  // "element rvetex 4": faces but no vertex element; PCL returned an empty vertex blob with a
  // non-zero size and the conversion bound a reference to a null pointer.
  const std::string path = writeTemp(
      "no_vertex.ply",
      "ply\nformat ascii 1.0\nelement rvetex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n0.05 0 0\n0 0.05 0\n0 0 0.05\n3 0 1 2\n3 0 1 3\n");
  expectError(path, "no x, y, z properties", [&] { loadMesh(path); });
  expectError(path, "no x, y, z properties", [&] { loadCloud(path); });
}

TEST(FuzzRegressions, PcdDataThatReadsAsASecondHeaderIsRefused) {
  // PCL keeps reading header lines after DATA while they are comments or keywords. Binary data
  // starting with '#' followed by a second header ("SIZE 4 4 4000000000", POINTS 1) made PCL
  // allocate 2 GB (and other values, read out of bounds) after our checks had passed.
  const std::string binary = std::string("#\x85\x32\xbb\n", 5) + std::string(300, '\1');
  const std::string second = "SIZE 4 4 4000000000\nPOINTS 1\nDATA binary\n";
  std::string path = writeTemp("two_headers.pcd", kPcdHead + kPcdFields + "DATA binary\n" +
                                                      binary.substr(0, 5) + second + binary);
  expectError(path, "line 11, after DATA, reads as a header line ('SIZE...')",
              [&] { loadCloud(path); });
  // Comments and empty lines there are harmless, as in files PCL itself writes.
  path = writeTemp("comment_after_data.pcd",
                   kPcdHead + kPcdFields + "DATA ascii\n# note\n\n0 0 0\n1 1 1\n");
  EXPECT_EQ(loadCloud(path).finite_points, 2u);
  // Ordinary binary data that does not look like text still loads.
  path = writeTemp("plain_binary.pcd",
                   kPcdHead + kPcdFields + "DATA binary\n" + std::string(24, '\0'));
  EXPECT_EQ(loadCloud(path).finite_points, 2u);
}

TEST(FuzzRegressions, PlyHeadersWithVertexListsOrUnknownLinesAreRefused) {
  // A per-vertex list property: PCL sizes it by the first vertex and aborts on assert(false) in
  // vertexListPropertyContentCallback when a later vertex has a longer list.
  const std::string head =
      "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
      "property float y\nproperty float z\n";
  std::string path =
      writeTemp("vertex_list.ply",
                head + "property list uchar int views\nend_header\n0 0 0 1 5\n1 1 1 3 1 2 3\n");
  expectError(path, "PLY vertex property 'views' is a list", [&] { loadCloud(path); });
  path = writeTemp("garbage_line.ply", head + "en\xe9\xe9\xe9\nend_header\n0 0 0\n1 1 1\n");
  expectError(path, "PLY header line 'en......' is not a PLY keyword", [&] { loadCloud(path); });
  path = writeTemp("short_element.ply", "ply\nformat ascii 1.0\nelement vertex\nend_header\n");
  expectError(path, "PLY element line needs a name and a count", [&] { loadCloud(path); });
  path = writeTemp("ok.ply", head + "comment fine\nobj_info fine\nend_header\n0 0 0\n1 1 1\n");
  EXPECT_EQ(loadCloud(path).finite_points, 2u);
}

TEST(FuzzRegressions, FilesWithoutAnyPointAreRefused) {
  // "element vertex 0" (and POINTS 0): PCL's fromPCLPointCloud2 bound a reference to point 0 of
  // the empty cloud (UBSan: reference binding to null pointer).
  std::string path =
      writeTemp("zero.ply",
                "ply\nformat binary_big_endian 1.0\nelement vertex 0\nproperty double x\n"
                "property double y\nproperty double z\nend_header\n" +
                    std::string(24, '\0'));
  expectError(path, "it declares no points", [&] { loadCloud(path); });
  path = writeTemp("zero.pcd", kPcdHead +
                                   "FIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 0\n"
                                   "HEIGHT 1\nPOINTS 0\nDATA ascii\n");
  expectError(path, "it declares no points", [&] { loadCloud(path); });
}

TEST(FuzzRegressions, IntegersOfTheRunnersFilesAreCheckedNotCast) {
  // CI's fuzz_execution_files: a plan whose "order" (or grasp_id, trial_index, frames_per_pad) was
  // a float such as 1e300 was cast to int, which is undefined behaviour (UBSan stopped the
  // fuzzer); an integer past int's range (4294967297) wrapped onto a small valid one.
  ExecutionPlan plan;
  plan.trial_key = "T7";
  plan.trial = 7;
  plan.participant = "P01";
  plan.object = "mug";
  plan.capture_source = "sim";
  plan.probes_dir = "probes";
  PlannedGrasp g;
  g.grasp_id = 3;
  g.conditions = {"algorithm"};
  g.width_m = 0.05;
  g.seed = 18446744073709551615u;
  plan.grasps = {g};
  const std::string good = writeTemp("plan.json", "");
  writeExecutionPlan(good, plan);
  const ExecutionPlan back = readExecutionPlan(good);
  ASSERT_EQ(back.grasps.size(), 1u);
  EXPECT_EQ(back.grasps[0].seed, 18446744073709551615u);
  EXPECT_EQ(back.trial, 7);
  const nlohmann::json original = readJsonFile(good, "plan");
  struct Case {
    std::string where;  // JSON pointer of the field
    nlohmann::json value;
    std::string says;
  };
  const std::vector<Case> cases = {
      {"/grasps/0/order", 1e300, "field 'grasps[0].order': must be an integer"},
      {"/grasps/0/grasp_id", 4294967297u, "'grasps[0].grasp_id': is 4294967297, out of range"},
      {"/grasps/0/grasp_id", -1, "'grasps[0].grasp_id': is -1, out of range"},
      {"/trial_index", 2.5, "field 'trial_index': must be an integer"},
      {"/frames_per_pad", -1e19, "field 'frames_per_pad': must be an integer"},
      {"/trial", -3, "field 'trial': is -3, out of range"},
      {"/grasps/0/seed", "-1", "'grasps[0].seed': is \"-1\"; must be the decimal digits"},
      {"/grasps/0/seed", "12abc", "must be the decimal digits of a 64-bit seed"},
      {"/grasps/0/seed", "18446744073709551616", "must be the decimal digits"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.where + " = " + c.value.dump());
    nlohmann::json j = original;
    j[nlohmann::json::json_pointer(c.where)] = c.value;
    const std::string path = writeTemp("bad_plan.json", j.dump());
    expectError(path, c.says, [&] { readExecutionPlan(path); });
  }
  // A probe file's grasp id likewise.
  ProbeFile probe;
  probe.observation.grasp_id = 3;
  probe.observation.ok = false;
  probe.observation.fault_step = "approach";
  probe.observation.fault = "no IK solution";
  const std::string probe_path = writeTemp("probe_3.json", "");
  writeProbeFile(probe_path, probe);
  for (const nlohmann::json& id : {nlohmann::json(1e300), nlohmann::json(4294967297u)}) {
    nlohmann::json j = readJsonFile(probe_path, "probe");
    j["grasp_id"] = id;
    const std::string path = writeTemp("bad_probe.json", j.dump());
    expectError(path, "field 'grasp_id'", [&] { readProbeFile(path, std::nullopt); });
  }
}

TEST(FuzzRegressions, ASelectionIdPastIntsRangeIsNotAnotherGraspsId) {
  // {"grasp_ids": [4294967297]} looked up in a pool was cast to int (1) and took grasp 1.
  const std::string pool = writeTemp(
      "pool.json", R"({"grasps": [{"id": 1, "position": [0, 0, 0.1],
                       "quaternion_wxyz": [1, 0, 0, 0], "width": 0.05}]})");
  const std::string ok = writeTemp("ids_ok.json", R"({"grasp_ids": [1]})");
  ASSERT_EQ(loadGraspSet(ok, pool, "selection").size(), 1u);
  const std::string far = writeTemp("ids_far.json", R"({"grasp_ids": [4294967297]})");
  expectError(far, "grasp id 4294967297 is not in", [&] { loadGraspSet(far, pool, "selection"); });
}

}  // namespace
}  // namespace palpate
