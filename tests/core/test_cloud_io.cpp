// Cloud and mesh I/O: every format the samples use, and every fault a user can hand us.

#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "temp_dir.h"

namespace fs = std::filesystem;

namespace palpate {
namespace {

const std::string kSamples = PALPATE_SAMPLES;
const std::string kData = PALPATE_TEST_DATA;

// This test process's own folder (tests/common/temp_dir.h), removed when it exits.
std::string tempPath(const std::string& name) {
  static const testing::TempDir dir("palpate-cloud-io");
  return dir / name;
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Expects loadCloud(path) to throw a palpate::Error naming the file and containing `part`.
void expectLoadError(const std::string& path, const std::string& part,
                     const LoadOptions& options = {}) {
  try {
    loadCloud(path, options);
    ADD_FAILURE() << "expected an error for " << path;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << "'" << part << "' not in: " << what;
  }
}

TEST(LoadCloud, ReadsOrganizedBinaryCompressedPcdWithLabels) {
  const auto l = loadCloud(kSamples + "/scenes/mosd/test0.pcd");
  EXPECT_EQ(l.format, "pcd binary_compressed");
  EXPECT_EQ(l.cloud->width, 640u);
  EXPECT_EQ(l.cloud->height, 480u);
  EXPECT_EQ(l.labels.size(), 640u * 480u);
  EXPECT_TRUE(l.has_color);
  EXPECT_FALSE(l.has_normals);
  EXPECT_GT(l.finite_points, 100000u);
  EXPECT_LT(l.finite_points, l.cloud->size());
  const auto it = std::find_if(l.cloud->begin(), l.cloud->end(),
                               [](const PointT& p) { return std::isfinite(p.x); });
  ASSERT_NE(it, l.cloud->end());
  EXPECT_TRUE(std::isnan(it->normal_x));  // no normals in the file: NaN, not zero
}

TEST(LoadCloud, ReadsAsciiPcd) {
  const auto l = loadCloud(kData + "/krylon.pcd");
  EXPECT_EQ(l.format, "pcd ascii");
  EXPECT_EQ(l.cloud->size(), 4467u);
  EXPECT_EQ(l.finite_points, 4467u);
  EXPECT_TRUE(l.labels.empty());
}

TEST(LoadCloud, ReadsBinaryPcdAndPlyCloudsWrittenBySaveCloud) {
  const auto src = loadCloud(kData + "/milk_color.pcd");
  const std::string bin = tempPath("milk_binary.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(bin, *src.cloud), 0);
  const auto b = loadCloud(bin);
  EXPECT_EQ(b.format, "pcd binary");
  ASSERT_EQ(b.cloud->size(), src.cloud->size());
  const std::string ply = tempPath("milk.ply");
  saveCloud(ply, *src.cloud);
  const auto p = loadCloud(ply);
  EXPECT_EQ(p.format, "ply binary_little_endian");
  ASSERT_EQ(p.cloud->size(), src.cloud->size());
  for (std::size_t i = 0; i < src.cloud->size(); i += 997) {
    EXPECT_EQ((*p.cloud)[i].getVector3fMap(), (*src.cloud)[i].getVector3fMap());
    // PLY keeps red, green, blue (no alpha).
    EXPECT_EQ((*p.cloud)[i].r, (*src.cloud)[i].r);
    EXPECT_EQ((*p.cloud)[i].g, (*src.cloud)[i].g);
    EXPECT_EQ((*p.cloud)[i].b, (*src.cloud)[i].b);
  }
  const std::string pcd = tempPath("milk_round_trip.pcd");
  saveCloud(pcd, *src.cloud);
  EXPECT_EQ(loadCloud(pcd).cloud->size(), src.cloud->size());
}

TEST(LoadCloud, SamplesPlyAndObjMeshesByArea) {
  LoadOptions options;
  options.mesh_samples = 5000;
  const auto can = loadCloud(kSamples + "/objects/ycb/005_tomato_soup_can.ply", options);
  EXPECT_TRUE(can.from_mesh);
  EXPECT_EQ(can.format, "ply mesh");
  EXPECT_EQ(can.cloud->size(), 5000u);
  EXPECT_TRUE(can.has_normals);
  EXPECT_TRUE(can.has_color);
  // The soup can is 6.8 cm across and 10 cm tall.
  Eigen::Vector3f lo(1e9, 1e9, 1e9), hi = -lo;
  for (const auto& p : can.cloud->points) {
    lo = lo.cwiseMin(p.getVector3fMap());
    hi = hi.cwiseMax(p.getVector3fMap());
    EXPECT_NEAR(p.getNormalVector3fMap().norm(), 1.0f, 1e-3f);
  }
  const Eigen::Vector3f e = hi - lo;
  std::vector<float> sorted{e.x(), e.y(), e.z()};
  std::sort(sorted.begin(), sorted.end());
  EXPECT_NEAR(sorted[0], 0.068, 0.004);
  EXPECT_NEAR(sorted[2], 0.102, 0.005);

  const auto koala = loadCloud(kSamples + "/objects/koala/koala_low_resolution.obj", options);
  EXPECT_EQ(koala.format, "obj mesh");
  EXPECT_EQ(koala.cloud->size(), 5000u);
}

TEST(SampleMesh, IsSeededAndAreaUniform) {
  // Two triangles of a unit square's area split 3:1.
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {3, 0, 0}, {3, 1, 0}, {4, 0, 0}, {4, 1, 0}};
  mesh.triangles = {{0, 1, 2}, {1, 3, 4}};  // areas 1.5 and 0.5
  const auto a = sampleMesh(mesh, {20000, 42});
  const auto b = sampleMesh(mesh, {20000, 42});
  const auto c = sampleMesh(mesh, {20000, 43});
  int in_first = 0;
  for (std::size_t i = 0; i < a->size(); ++i) {
    EXPECT_EQ((*a)[i].getVector3fMap(), (*b)[i].getVector3fMap());
    if ((*a)[i].x <= 3.0f) ++in_first;
  }
  EXPECT_NE((*a)[0].getVector3fMap(), (*c)[0].getVector3fMap());
  EXPECT_NEAR(in_first / 20000.0, 0.75, 0.015);
  EXPECT_THROW(sampleMesh(Mesh{}, {}), Error);
}

TEST(LoadCloud, MillimetreCloudsAreReportedWithTheRemedy) {
  Cloud mm;
  for (int i = 0; i < 100; ++i) {
    PointT p;
    p.x = 10.0f * i;  // 0 .. 990 "metres": a 1 m object written in millimetres
    p.y = 5.0f * (i % 10);
    p.z = 600.0f;
    mm.push_back(p);
  }
  const std::string path = tempPath("millimetres.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(path, mm), 0);
  expectLoadError(path, "--units mm");
  LoadOptions options;
  options.units = Units::kMillimetres;
  const auto l = loadCloud(path, options);
  EXPECT_NEAR((*l.cloud)[99].x, 0.99f, 1e-6f);
  EXPECT_NEAR((*l.cloud)[0].z, 0.6f, 1e-6f);
}

TEST(LoadCloud, MissingEmptyAndDirectoryInputs) {
  expectLoadError(tempPath("does_not_exist.pcd"), "no such file");
  writeBytes(tempPath("empty.pcd"), "");
  expectLoadError(tempPath("empty.pcd"), "empty");
  fs::create_directories(tempPath("a_folder.pcd"));
  expectLoadError(tempPath("a_folder.pcd"), "directory");
}

TEST(LoadCloud, TruncatedFilesOfEveryEncoding) {
  const std::string compressed = readBytes(kSamples + "/scenes/mosd/test0.pcd");
  writeBytes(tempPath("cut_compressed.pcd"), compressed.substr(0, compressed.size() / 2));
  expectLoadError(tempPath("cut_compressed.pcd"), "truncated");

  const auto src = loadCloud(kData + "/milk_color.pcd");
  ASSERT_EQ(pcl::io::savePCDFileBinary(tempPath("full_binary.pcd"), *src.cloud), 0);
  const std::string binary = readBytes(tempPath("full_binary.pcd"));
  writeBytes(tempPath("cut_binary.pcd"), binary.substr(0, binary.size() - 100));
  expectLoadError(tempPath("cut_binary.pcd"), "truncated");

  const std::string ascii = readBytes(kData + "/krylon.pcd");
  writeBytes(tempPath("cut_ascii.pcd"), ascii.substr(0, ascii.size() / 3));
  expectLoadError(tempPath("cut_ascii.pcd"), "truncated");

  const std::string header_only = ascii.substr(0, ascii.find("DATA"));
  writeBytes(tempPath("no_data.pcd"), header_only);
  expectLoadError(tempPath("no_data.pcd"), "DATA");

  const std::string ply = readBytes(kSamples + "/objects/ycb/013_apple.ply");
  writeBytes(tempPath("cut.ply"), ply.substr(0, ply.size() / 2));
  expectLoadError(tempPath("cut.ply"), "truncated");
  writeBytes(tempPath("cut_header.ply"), ply.substr(0, 120));
  expectLoadError(tempPath("cut_header.ply"), "end_header");
}

TEST(LoadCloud, ForeignFormatsAreNamed) {
  writeBytes(tempPath("image.pcd"), std::string("\x89PNG\r\n\x1a\n", 8) + std::string(64, '\0'));
  expectLoadError(tempPath("image.pcd"), "PNG");
  writeBytes(tempPath("data.ply"), "{\"grasps\": []}");
  expectLoadError(tempPath("data.ply"), "JSON");
  writeBytes(tempPath("cloud.xyz"), "0 0 0\n1 1 1\n");
  expectLoadError(tempPath("cloud.xyz"), "unsupported format");
  writeBytes(tempPath("points.obj"), "v 0 0 0\nv 1 0 0\n");
  expectLoadError(tempPath("points.obj"), "without faces");
}

TEST(LoadCloud, CloudsWithoutCoordinatesOrFinitePoints) {
  writeBytes(tempPath("no_xyz.pcd"),
             "VERSION .7\nFIELDS intensity\nSIZE 4\nTYPE F\nCOUNT 1\nWIDTH 2\nHEIGHT 1\n"
             "POINTS 2\nDATA ascii\n1\n2\n");
  expectLoadError(tempPath("no_xyz.pcd"), "no x, y, z");
  writeBytes(tempPath("all_nan.pcd"),
             "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
             "POINTS 2\nDATA ascii\nnan nan nan\nnan nan nan\n");
  expectLoadError(tempPath("all_nan.pcd"), "finite");
  writeBytes(tempPath("inconsistent.pcd"),
             "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 3\nHEIGHT 1\n"
             "POINTS 2\nDATA ascii\n0 0 0\n1 1 1\n");
  expectLoadError(tempPath("inconsistent.pcd"), "does not match POINTS");
  writeBytes(tempPath("huge.pcd"),
             "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
             "WIDTH 900000000000\nHEIGHT 1\nPOINTS 900000000000\nDATA binary\n");
  expectLoadError(tempPath("huge.pcd"), "implausible");
}

TEST(LoadMesh, RejectsCloudsAndBadFaces) {
  EXPECT_THROW(loadMesh(kData + "/krylon.pcd"), Error);
  writeBytes(tempPath("bad_face.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  EXPECT_THROW(loadMesh(tempPath("bad_face.obj")), Error);
  const Mesh apple = loadMesh(kSamples + "/objects/ycb/013_apple.ply");
  EXPECT_EQ(apple.vertices.size(), 8194u);
  EXPECT_EQ(apple.triangles.size(), 16384u);
  EXPECT_EQ(apple.normals.size(), 8194u);
  EXPECT_EQ(apple.colors.size(), 8194u);
}

TEST(SaveCloud, ReportsUnwritableTargets) {
  Cloud one;
  one.push_back(PointT());
  EXPECT_THROW(saveCloud(tempPath("no_such_folder/x.pcd"), one), Error);
  EXPECT_THROW(saveCloud(tempPath("x.txt"), one), Error);
  EXPECT_THROW(saveCloud(tempPath("empty_out.pcd"), Cloud()), Error);
}

}  // namespace
}  // namespace palpate
