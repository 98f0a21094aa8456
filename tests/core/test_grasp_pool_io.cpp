// Grasp pool files: JSON and CSV round trips (bit-exact), files from other tools, bad files.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include "grasp_test_shapes.h"
#include "palpate/core/error.h"
#include "palpate/core/grasp_pool.h"
#include "palpate/core/grasp_pool_io.h"
#include "temp_dir.h"

namespace palpate {
namespace {

// This test process's own folder (tests/common/temp_dir.h), removed when it exits.
std::string tempPath(const std::string& name) {
  static const testing::TempDir dir("palpate-pool-io");
  return dir / name;
}

std::string writeTemp(const std::string& name, const std::string& text) {
  const std::string path = tempPath(name);
  std::ofstream(path) << text;
  return path;
}

GraspPool samplePool() {
  PoolParams p;
  p.max_grasps = 60;
  GraspPool pool = generateGraspPool(*test::boxOnTable(0.04, 0.04, 0.10), {}, p);
  pool.grasps[1].reachable = false;  // exercise every field
  pool.grasps[2].scores.config_distance = 1.0 / 3.0;
  pool.grasps[3].source = GraspSource::kHuman;
  return pool;
}

void expectIdentical(const GraspPool& a, const GraspPool& b, bool with_stats) {
  ASSERT_EQ(a.grasps.size(), b.grasps.size());
  for (std::size_t i = 0; i < a.grasps.size(); ++i) {
    const Grasp &x = a.grasps[i], &y = b.grasps[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_TRUE((x.frame.matrix().array() == y.frame.matrix().array()).all()) << "grasp " << i;
    EXPECT_EQ(x.width, y.width);
    EXPECT_EQ(x.scores.score, y.scores.score);
    EXPECT_EQ(x.scores.antipodal, y.scores.antipodal);
    EXPECT_EQ(x.scores.approach_angle, y.scores.approach_angle);
    EXPECT_EQ(x.scores.config_distance, y.scores.config_distance);
    EXPECT_EQ(x.reachable, y.reachable);
    EXPECT_EQ(x.source, y.source);
  }
  if (with_stats) {
    EXPECT_EQ(a.stats.sampled, b.stats.sampled);
    EXPECT_EQ(a.stats.feasible, b.stats.feasible);
    EXPECT_EQ(a.stats.kept, b.stats.kept);
    EXPECT_EQ(a.stats.time_ms, b.stats.time_ms);
  }
}

std::string errorOf(const std::string& path) {
  try {
    loadGraspPool(path);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const char* kHeader =
    "id,position_x,position_y,position_z,quaternion_w,quaternion_x,quaternion_y,quaternion_z,"
    "approach_x,approach_y,approach_z,closing_x,closing_y,closing_z,axis_x,axis_y,axis_z,width,"
    "score,antipodal,reachable\n";

TEST(GraspPoolIo, JsonRoundTripIsBitExact) {
  const GraspPool pool = samplePool();
  const std::string path = tempPath("pool.json");
  saveGraspPool(path, pool);
  expectIdentical(pool, loadGraspPool(path), true);
  std::remove(path.c_str());
}

TEST(GraspPoolIo, CsvRoundTripIsBitExact) {
  const GraspPool pool = samplePool();
  const std::string path = tempPath("pool.csv");
  saveGraspPool(path, pool);
  const GraspPool back = loadGraspPool(path);
  expectIdentical(pool, back, false);
  EXPECT_EQ(back.stats.kept, pool.grasps.size());
  std::remove(path.c_str());
}

TEST(GraspPoolIo, JsonHasTheStableKeys) {
  const std::string path = tempPath("keys.json");
  saveGraspPoolJson(path, samplePool());
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const char* key :
       {"\"grasps\"", "\"id\"", "\"position\"", "\"quaternion_wxyz\"", "\"approach\"",
        "\"closing\"", "\"axis\"", "\"width\"", "\"score\"", "\"antipodal\"", "\"reachable\"",
        "\"stats\"", "\"sampled\"", "\"feasible\"", "\"kept\"", "\"time_ms\""}) {
    EXPECT_NE(text.find(key), std::string::npos) << key;
  }
  std::remove(path.c_str());
}

TEST(GraspPoolIo, CsvFromAnotherToolWithOnlyQuaternionsAndOtherColumnOrderLoads) {
  // Columns reordered, an extra column, quaternion only, CRLF line ends, a comment line.
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  std::ostringstream os;
  os.precision(17);
  os << "# exported by a notebook\r\n"
     << "width,quaternion_x,quaternion_y,quaternion_z,quaternion_w,position_z,position_y,"
        "position_x,id,note\r\n"
     << "0.03," << q.x() << "," << q.y() << "," << q.z() << "," << q.w()
     << ",0.1,0.2,0.3,17,hello\r\n";
  const GraspPool pool = loadGraspPool(writeTemp("other.csv", os.str()));
  ASSERT_EQ(pool.grasps.size(), 1u);
  const Grasp& g = pool.grasps[0];
  EXPECT_EQ(g.id, 17);
  EXPECT_EQ(g.position(), Eigen::Vector3d(0.3, 0.2, 0.1));
  EXPECT_DOUBLE_EQ(g.width, 0.03);
  EXPECT_LT(g.quaternion().angularDistance(q), 1e-12);
  EXPECT_TRUE(g.reachable);
  EXPECT_EQ(g.source, GraspSource::kImported);
}

TEST(GraspPoolIo, JsonFromAnotherToolWithAxesOnlyLoads) {
  const std::string path = writeTemp("other.json", R"({"grasps": [
    {"id": 4, "position": [0, 0, 0.1], "approach": [0, 0, -1], "closing": [1, 0, 0],
     "width": 0.02}]})");
  const GraspPool pool = loadGraspPool(path);
  ASSERT_EQ(pool.grasps.size(), 1u);
  EXPECT_EQ(pool.grasps[0].axis(), Eigen::Vector3d(0, 0, -1).cross(Eigen::Vector3d(1, 0, 0)));
  EXPECT_EQ(pool.stats.kept, 1u);
}

TEST(GraspPoolIo, BadCsvRowsNameTheLineAndTheColumn) {
  const std::string good =
      "0,0,0,0.1,0.70710678118654757,0,0.70710678118654757,0,0,0,-1,0,1,0,1,0,0,0.03,0.1,0.5,"
      "true\n";  // approach -z, closing y, axis x: Ry(90 deg)
  std::string e =
      errorOf(writeTemp("bad1.csv", std::string(kHeader) + good +
                                        "1,0,0,0.1,0.70710678118654757,0,0.70710678118654757,"
                                        "0,0,0,-1,0,1,0,1,0,0,wide,0.1,0.5,true\n"));
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
  EXPECT_NE(e.find("'width'"), std::string::npos) << e;
  e = errorOf(writeTemp("bad2.csv", std::string(kHeader) + good + "1,0,0\n"));
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
  EXPECT_NE(e.find("3 values for 21 columns"), std::string::npos) << e;
  e = errorOf(writeTemp("bad3.csv", std::string(kHeader) + good + good));
  EXPECT_NE(e.find("used twice"), std::string::npos) << e;
  e = errorOf(writeTemp(
      "bad4.csv", std::string(kHeader) + "0,0,0,0.1,0.70710678118654757,0,0.70710678118654757,0,0,"
                                         "0,-2,0,1,0,1,0,0,0.03,0.1,0.5,true\n"));
  EXPECT_NE(e.find("line 2"), std::string::npos) << e;
  EXPECT_NE(e.find("unit"), std::string::npos) << e;
  e = errorOf(writeTemp("bad5.csv", "id,position_x,position_y,position_z\n0,0,0,0\n"));
  EXPECT_NE(e.find("'width'"), std::string::npos) << e;
  e = errorOf(writeTemp(
      "bad6.csv", std::string(kHeader) + "0,0,0,0.1,0.70710678118654757,0,0.70710678118654757,0,0,"
                                         "0,-1,0,1,0,1,0,0,0.03,0.1,0.5,maybe\n"));
  EXPECT_NE(e.find("'reachable'"), std::string::npos) << e;
  e = errorOf(writeTemp("bad7.csv", ""));
  EXPECT_NE(e.find("empty"), std::string::npos) << e;
  // Quaternion and axes that disagree.
  e = errorOf(
      writeTemp("bad8.csv",
                std::string(kHeader) + "0,0,0,0.1,1,0,0,0,0,0,-1,0,1,0,1,0,0,0.03,0.1,0.5,true\n"));
  EXPECT_NE(e.find("disagrees"), std::string::npos) << e;
}

TEST(GraspPoolIo, BadJsonNamesTheGrasp) {
  std::string e = errorOf(writeTemp("badj1.json", R"({"grasps": [
    {"id": 0, "position": [0, 0, 0.1], "quaternion_wxyz": [1, 0, 0, 0], "width": 0.02},
    {"id": 1, "position": [0, 0], "quaternion_wxyz": [1, 0, 0, 0], "width": 0.02}]})"));
  EXPECT_NE(e.find("grasps[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("'position'"), std::string::npos) << e;
  e = errorOf(writeTemp("badj2.json", R"({"grasps": [{"id": 0, "position": [0, 0, 0.1],
    "quaternion_wxyz": [1, 0, 0], "width": 0.02}]})"));
  EXPECT_NE(e.find("quaternion_wxyz"), std::string::npos) << e;
  e = errorOf(writeTemp("badj3.json", R"({"grasps": [{"id": 0, "position": [0, 0, 0.1],
    "width": 0.02}]})"));
  EXPECT_NE(e.find("orientation"), std::string::npos) << e;
  e = errorOf(writeTemp("badj4.json", R"({"grasp": []})"));
  EXPECT_NE(e.find("'grasps' array"), std::string::npos) << e;
  e = errorOf(writeTemp("badj5.json", "{\"grasps\": [}"));
  EXPECT_NE(e.find("not valid JSON"), std::string::npos) << e;
  e = errorOf(writeTemp("badj6.json", R"({"grasps": [{"id": 0, "position": [0, 0, 0.1],
    "quaternion_wxyz": [1, 0, 0, 0], "width": 0.02, "source": "robot"}]})"));
  EXPECT_NE(e.find("unknown grasp source"), std::string::npos) << e;
  // Ids past int range are refused (as in CSV), not wrapped onto another grasp's id.
  for (const char* id : {"4294967297", "-3000000000", "18446744073709551615"}) {
    e = errorOf(writeTemp("badj7.json", std::string(R"({"grasps": [{"id": )") + id +
                                            R"(, "position": [0, 0, 0.1],
      "quaternion_wxyz": [1, 0, 0, 0], "width": 0.02}]})"));
    EXPECT_NE(e.find(std::string("'id' ") + id + " is out of range"), std::string::npos) << e;
  }
  EXPECT_NE(errorOf("/nonexistent/pool.json").find("cannot open"), std::string::npos);
  EXPECT_NE(errorOf(writeTemp("pool.txt", "x")).find("extension"), std::string::npos);
}

}  // namespace
}  // namespace palpate
