// Hostile inputs to core's readers (docs/robustness.md): text rows in an ascii PCD, a header that
// claims more points than memory holds, a stray point at 1e30 m, a foreign file's bytes, a pool
// in millimetres.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/grasp_pool_io.h"
#include "palpate/core/system_limits.h"
#include "temp_dir.h"

namespace fs = std::filesystem;

namespace palpate {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

class InputLimits : public ::testing::Test {
 protected:
  std::string write(const std::string& name, const std::string& bytes) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  }
  template <typename F>
  static std::string errorOf(F f) {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  palpate::testing::TempDir tmp_{"palpate-limits"};
  fs::path dir_ = tmp_.fsPath();
};

std::string asciiHeader(int points) {
  return "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
         std::to_string(points) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
         std::to_string(points) + "\nDATA ascii\n";
}

TEST_F(InputLimits, TextRowsInAnAsciiPcdAreNotPoints) {
  std::string pcd = asciiHeader(50);
  for (int i = 0; i < 50; ++i) pcd += "lorem ipsum dolor sit amet consectetur\n";
  const std::string path = write("lorem.pcd", pcd);
  const std::string e = errorOf([&] { loadCloud(path); });
  EXPECT_THAT(e, HasSubstr(path));
  EXPECT_THAT(e, HasSubstr("ascii data row 1 (line 12) is not 3 numbers"));
  // Numbers, nan included, are points.
  std::string good = asciiHeader(3) + "0 0 0\nnan nan nan\n0.1 0.2 0.3\n";
  const LoadedCloud c = loadCloud(write("good.pcd", good));
  EXPECT_EQ(c.cloud->size(), 3u);
  EXPECT_EQ(c.finite_points, 2u);
}

TEST_F(InputLimits, APcdClaimingMorePointsThanMemoryHoldsIsRefusedBeforeReading) {
  // One million points of 12 bytes over a sparse file: the size matches, the memory does not.
  const std::size_t points = 1'000'000;
  const std::string header =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
      "COUNT 1 1 1\nWIDTH " +
      std::to_string(points) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
      std::to_string(points) + "\nDATA binary\n";
  const std::string path = write("sparse.pcd", header);
  fs::resize_file(path, header.size() + 12 * points);
  LoadOptions o;
  o.memory_budget_bytes = 20'000'000;  // 20 MB
  const std::string e = errorOf([&] { loadCloud(path, o); });
  EXPECT_THAT(e, HasSubstr(path));
  EXPECT_THAT(e, HasSubstr("1000000 points need about"));
  EXPECT_THAT(e, HasSubstr("downsample"));
  o.memory_budget_bytes = 2'000'000'000;
  EXPECT_EQ(loadCloud(path, o).cloud->size(), points);
  // The default budget comes from the machine: 100 million points of 4 kB over a 400 GB file of
  // holes fit on no machine, and are refused at once (nothing reads the holes).
  EXPECT_GT(availableMemoryBytes(), 0u);
  const std::string huge_header =
      "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z pad\nSIZE 4 4 4 4\nTYPE F F F F\n"
      "COUNT 1 1 1 1000\nWIDTH 100000000\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
      "POINTS 100000000\nDATA binary\n";
  const std::string huge = write("huge.pcd", huge_header);
  fs::resize_file(huge, huge_header.size() + 4012ull * 100'000'000ull);
  const std::string eh = errorOf([&] { loadCloud(huge); });
  fs::remove(huge);
  EXPECT_THAT(eh, HasSubstr("100000000 points need about"));
}

TEST_F(InputLimits, AStrayPointIsNotBlamedOnMillimetres) {
  const std::string path = write("stray.pcd", asciiHeader(3) + "0 0 0\n0.1 0.1 0.1\n1e30 0 0\n");
  LoadOptions mm;
  mm.units = Units::kMillimetres;
  const std::string as_mm = errorOf([&] { loadCloud(path, mm); });
  EXPECT_THAT(as_mm, HasSubstr("read as millimetres"));
  EXPECT_THAT(as_mm, HasSubstr("stray points"));
  EXPECT_THAT(as_mm, Not(HasSubstr("probably in millimetres")));
  const std::string as_m = errorOf([&] { loadCloud(path); });
  EXPECT_THAT(as_m, HasSubstr("stray points"));
  EXPECT_THAT(as_m, Not(HasSubstr("pass --units mm")));
  // A real millimetre file still gets that advice.
  const std::string mm_file = write("mm.pcd", asciiHeader(2) + "0 0 0\n300 200 100\n");
  EXPECT_THAT(errorOf([&] { loadCloud(mm_file); }), HasSubstr("probably in millimetres"));
}

TEST_F(InputLimits, AForeignFilesBytesAreNeverEchoed) {
  const std::string secret = write("notes.txt", "TOPSECRET-token-1234 and more text\n");
  const std::string e = errorOf([&] { loadMesh(secret); });
  EXPECT_THAT(e, HasSubstr(secret));
  EXPECT_THAT(e, Not(HasSubstr("TOPSECRET")));
  const std::string pcd = write("fake.pcd", "TOPSECRET-token-1234\n");
  EXPECT_THAT(errorOf([&] { loadCloud(pcd); }), Not(HasSubstr("TOPSECRET")));
}

TEST_F(InputLimits, APoolInMillimetresIsReadInMetresAndAnUnknownUnitIsRefused) {
  const std::string grasp =
      R"({"id": 1, "position": [100, 20, 30], "approach": [0, 0, -1], "closing": [1, 0, 0],)"
      R"( "width": 40})";
  const GraspPool mm =
      loadGraspPoolJson(write("mm.json", R"({"units": "mm", "grasps": [)" + grasp + "]}"));
  ASSERT_EQ(mm.grasps.size(), 1u);
  EXPECT_NEAR(mm.grasps[0].position().x(), 0.1, 1e-12);
  EXPECT_NEAR(mm.grasps[0].width, 0.04, 1e-12);
  const std::string inch = write("inch.json", R"({"units": "inch", "grasps": [)" + grasp + "]}");
  const std::string e = errorOf([&] { loadGraspPoolJson(inch); });
  EXPECT_THAT(e, HasSubstr(inch));
  EXPECT_THAT(e, HasSubstr("units \"inch\""));
}

TEST(BytesText, WholeUnitsFromTenOneDecimalBelowNeverExponents) {
  EXPECT_EQ(bytesText(420'000'000), "420 MB");
  EXPECT_EQ(bytesText(25'000'000'000ULL), "25 GB");
  EXPECT_EQ(bytesText(2'500'000'000ULL), "2.5 GB");
  EXPECT_EQ(bytesText(999'999), "1000 kB");
  EXPECT_EQ(bytesText(1'500), "1.5 kB");
}

}  // namespace
}  // namespace palpate
