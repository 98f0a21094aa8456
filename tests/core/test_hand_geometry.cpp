// HandGeometry: the Robotiq Hand-E with tactile pads, its boxes, and its JSON file.

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "palpate/core/error.h"
#include "palpate/core/hand_geometry.h"
#include "temp_dir.h"

namespace palpate {
namespace {

std::string shippedHandFile() {
  return std::string(PALPATE_SAMPLES) + "/../hands/robotiq_hand_e.json";
}

std::string writeTemp(const std::string& name, const std::string& text) {
  static const testing::TempDir dir("palpate-hand");  // this process's own folder
  const std::string path = dir / name;
  std::ofstream(path) << text;
  return path;
}

void expectSameHand(const HandGeometry& a, const HandGeometry& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.finger_depth, b.finger_depth);
  EXPECT_EQ(a.finger_width, b.finger_width);
  EXPECT_EQ(a.finger_thickness, b.finger_thickness);
  EXPECT_EQ(a.pad_length, b.pad_length);
  EXPECT_EQ(a.pad_width, b.pad_width);
  EXPECT_EQ(a.pad_tip_inset, b.pad_tip_inset);
  EXPECT_EQ(a.min_width, b.min_width);
  EXPECT_EQ(a.max_width, b.max_width);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (std::size_t i = 0; i < a.boxes.size(); ++i) {
    EXPECT_EQ(a.boxes[i].name, b.boxes[i].name);
    EXPECT_EQ(a.boxes[i].size, b.boxes[i].size);
    EXPECT_EQ(a.boxes[i].centre, b.boxes[i].centre);
  }
}

std::string errorOf(const std::string& json_text) {
  try {
    parseHandGeometry(json_text, "test hand");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(HandGeometry, DefaultsAreTheHandEWithTactilePads) {
  const HandGeometry h = robotiqHandE();
  EXPECT_NO_THROW(h.validate());
  EXPECT_DOUBLE_EQ(h.min_width, 0.0);
  EXPECT_DOUBLE_EQ(h.max_width, 0.050);   // Hand-E stroke
  EXPECT_DOUBLE_EQ(h.pad_length, 0.055);  // paper Sec. IV: 55 x 30 mm active area
  EXPECT_DOUBLE_EQ(h.pad_width, 0.030);
  EXPECT_GE(h.finger_depth, h.pad_length + h.pad_tip_inset);
  EXPECT_GE(h.finger_width, h.pad_width);
  // Grasp origin = pad centre: the fingertip is half a pad (plus the rim) ahead of it.
  EXPECT_DOUBLE_EQ(h.tipOffset(), 0.0025 + 0.0275);
  EXPECT_DOUBLE_EQ(h.palmOffset(), 0.030 - 0.060);
  ASSERT_EQ(h.boxes.size(), 3u);
  EXPECT_EQ(h.boxes[0].name, "palm");
  EXPECT_EQ(h.boxes[1].name, "body");
  EXPECT_EQ(h.boxes[2].name, "wrist_camera");
}

TEST(HandGeometry, PartsPutThePadFacesAtHalfTheWidthAndTheBoxesBehindThePalm) {
  const HandGeometry h;
  const std::vector<HandPart> parts = h.parts(0.04);
  ASSERT_EQ(parts.size(), 5u);
  EXPECT_EQ(parts[0].name, "left_finger");
  EXPECT_EQ(parts[1].name, "right_finger");
  EXPECT_DOUBLE_EQ(parts[0].box.max().y(), -0.02);
  EXPECT_DOUBLE_EQ(parts[0].box.min().y(), -0.02 - h.finger_thickness);
  EXPECT_DOUBLE_EQ(parts[1].box.min().y(), 0.02);
  EXPECT_DOUBLE_EQ(parts[1].box.max().y(), 0.02 + h.finger_thickness);
  for (int f = 0; f < 2; ++f) {
    EXPECT_DOUBLE_EQ(parts[f].box.max().x(), h.tipOffset());
    EXPECT_DOUBLE_EQ(parts[f].box.min().x(), h.tipOffset() - h.finger_depth);
    EXPECT_DOUBLE_EQ(parts[f].box.sizes().z(), h.finger_width);
  }
  for (std::size_t i = 2; i < parts.size(); ++i) {
    EXPECT_LE(parts[i].box.max().x(), h.palmOffset() + 1e-12) << parts[i].name;
  }
  // Palm directly behind the fingers, body behind the palm, camera behind the body, off-axis.
  EXPECT_DOUBLE_EQ(parts[2].box.max().x(), h.palmOffset());
  EXPECT_NEAR(parts[3].box.max().x(), parts[2].box.min().x(), 1e-12);
  EXPECT_GT(parts[4].box.min().z(), 0.0);
}

TEST(HandGeometry, ShippedFileHoldsTheDefaults) {
  expectSameHand(loadHandGeometry(shippedHandFile()), HandGeometry{});
}

TEST(HandGeometry, JsonRoundTripKeepsEveryValue) {
  HandGeometry h;
  h.name = "wide test gripper";
  h.max_width = 0.085;
  h.min_width = 0.01;
  h.finger_depth = 0.0471;
  h.pad_length = 0.04;
  h.boxes = {{"base", {0.05, 0.1, 0.04}, {-0.025, 0.0, 0.001}}};
  const std::string path = writeTemp("palpate_hand_roundtrip.json", "");
  saveHandGeometry(path, h);
  expectSameHand(loadHandGeometry(path), h);
  std::remove(path.c_str());
}

TEST(HandGeometry, MissingKeysKeepTheHandEDefaults) {
  const HandGeometry h = parseHandGeometry(R"({"max_width_m": 0.085})", "test");
  EXPECT_DOUBLE_EQ(h.max_width, 0.085);
  EXPECT_DOUBLE_EQ(h.pad_length, HandGeometry{}.pad_length);
  EXPECT_EQ(h.boxes.size(), HandGeometry{}.boxes.size());
}

TEST(HandGeometry, BadFilesNameTheFieldAndTheRemedy) {
  EXPECT_NE(errorOf(R"({"finger_depth_m": 60})").find("finger_depth_m"), std::string::npos);
  EXPECT_NE(errorOf(R"({"finger_depth_m": 60})").find("millimetres"), std::string::npos);
  EXPECT_NE(errorOf(R"({"fingre_depth_m": 0.06})").find("unknown key 'fingre_depth_m'"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"units": "mm"})").find("metres"), std::string::npos);
  EXPECT_NE(errorOf(R"({"max_width_m": 0.0})").find("max_width_m"), std::string::npos);
  EXPECT_NE(errorOf(R"({"pad_length_m": 0.07})").find("pad_length_m"), std::string::npos);
  EXPECT_NE(errorOf(R"({"finger_width_m": "wide"})").find("must be a number"), std::string::npos);
  EXPECT_NE(errorOf(R"({"boxes": [{"name": "palm", "size_m": [0.01, 0.07], "centre_m": [0,0,0]}]})")
                .find("boxes[0].size_m"),
            std::string::npos);
  EXPECT_NE(
      errorOf(
          R"({"boxes": [{"name": "palm", "size_m": [0.02, 0.07, 0.05], "centre_m": [0.02, 0, 0]}]})")
          .find("in front of the palm"),
      std::string::npos);
  EXPECT_NE(
      errorOf(R"({"boxes": [{"name": "a", "size_m": [0.01, 0.01, 0.01], "centre_m": [-0.01, 0, 0]},
                                  {"name": "a", "size_m": [0.01, 0.01, 0.01], "centre_m": [-0.01, 0, 0]}]})")
          .find("used twice"),
      std::string::npos);
  EXPECT_NE(errorOf("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_THROW(loadHandGeometry("/nonexistent/hand.json"), Error);
}

}  // namespace
}  // namespace palpate
