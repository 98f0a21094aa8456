#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace palpate {

// A rigid box of the gripper other than the fingers (palm, body, wrist camera block). Axes are
// those of the grasp frame (x approach, y closing, z hand axis); the centre is relative to the
// palm-face centre, the point on the hand axis where the fingers leave the gripper (x < 0 is
// behind the palm, towards the arm).
struct HandBox {
  std::string name;
  Eigen::Vector3d size = Eigen::Vector3d::Zero();    // extent along x, y, z (m), each > 0
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // relative to the palm-face centre (m)
};

// A box of the gripper in the grasp frame (docs/method.md "Grasp frame").
struct HandPart {
  std::string name;
  Eigen::AlignedBox3d box;
};

// Geometry of a parallel-jaw gripper for the grasp pool (docs/method.md "Grasp pool", "Hardware
// facts"). Defaults: Robotiq Hand-E with the tactile pads of the paper (Sec. IV, Fig. 4).
// Sources of the defaults (resources/hands/robotiq_hand_e.json repeats them):
// - stroke 0-50 mm: Robotiq Hand-E manual (25 mm per finger), docs/method.md "Hardware facts";
// - body: 99 mm from the coupler face to the finger base plus an 11 mm coupler, inside a
//   37.5 mm-radius envelope (the collision cylinder of the AGH-CEAI robotiq_hande_description
//   URDF); modelled as a 75 x 75 mm box, which contains that cylinder;
// - pads: active area 55 x 30 mm (paper Sec. IV); the 55 mm side runs along the finger (approach),
//   the 30 mm side across it (hand axis). The padded fingers are custom: 60 mm long so that the
//   pad fits with a 2.5 mm rim at the tip, 32 mm wide, 12 mm thick including foam and pad
//   (assumed from Fig. 4; measure the real fingers and edit the file);
// - wrist camera: the Kinova Gen3 vision module sits on the wrist behind the coupler, offset from
//   the tool axis on the side perpendicular to the closing direction (+z here); modelled as a
//   45 x 60 x 35 mm block 40-75 mm off the axis (approximate, from the Gen3 user guide drawings).
struct HandGeometry {
  std::string name = "Robotiq Hand-E with tactile pads";
  double finger_depth = 0.060;      // fingertip to palm face, along the approach (m), > 0
  double finger_width = 0.032;      // finger extent along the hand axis (m), > 0
  double finger_thickness = 0.012;  // finger extent along the closing axis, pad included (m), > 0
  double pad_length = 0.055;        // tactile pad along the approach (m), (0, finger_depth]
  double pad_width = 0.030;         // tactile pad along the hand axis (m), (0, finger_width]
  double pad_tip_inset = 0.0025;    // fingertip to the pad's front edge (m), >= 0
  double min_width = 0.0;           // smallest opening between the pads (m), >= 0
  double max_width = 0.050;         // largest opening between the pads (m), > min_width
  std::vector<HandBox> boxes = {
      {"palm", {0.015, 0.075, 0.050}, {-0.0075, 0.0, 0.0}},
      {"body", {0.095, 0.075, 0.075}, {-0.0625, 0.0, 0.0}},
      {"wrist_camera", {0.045, 0.060, 0.035}, {-0.1325, 0.0, 0.0575}},
  };

  // Grasp origin (midway between the pad centres) to the fingertips, along the approach (m).
  double tipOffset() const { return pad_tip_inset + 0.5 * pad_length; }
  // Grasp origin to the palm face along the approach (m); negative (the palm is behind).
  double palmOffset() const { return tipOffset() - finger_depth; }
  // All boxes in the grasp frame, fingers "left_finger" (y < 0) and "right_finger" first, their
  // inner faces at y = -width/2 and +width/2.
  std::vector<HandPart> parts(double width) const;
  // Throws palpate::Error naming the field when a value is out of range.
  void validate() const;
};

// The default Hand-E geometry (the struct's defaults).
HandGeometry robotiqHandE();

// JSON with unit-named keys (see resources/hands/robotiq_hand_e.json). Missing keys keep the
// Hand-E defaults; unknown keys are refused (they are usually typos). Throws palpate::Error naming
// the file, the key and the remedy.
HandGeometry loadHandGeometry(const std::string& path);
HandGeometry parseHandGeometry(const std::string& json_text, const std::string& what);
std::string handGeometryJson(const HandGeometry& hand);  // pretty JSON text
void saveHandGeometry(const std::string& path, const HandGeometry& hand);

}  // namespace palpate
