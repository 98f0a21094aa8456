#pragma once

// The one pad and probe model of Palpate (docs/architecture.md "Libraries and layers"): the pad's
// geometry and what one probe recorded, in the form the metrics need (paper IV). The hardware
// layer fills a ProbeObservation from its devices, the study stores it, the metrics and the GUI
// read it; core knows nothing of devices.

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace palpate {

// Geometry of one tactile pad (docs/method.md "Hardware facts"). The pad frame: origin at the centre of
// the active area, x along the 55 mm side, y along the 30 mm side, z out of the pad towards the
// object (m). The pressure image has `rows` along y and `cols` along x: taxel (r, c) is centred at
// x = -length/2 + (c + 0.5) length/cols, y = -width/2 + (r + 0.5) width/rows.
struct PadGeometry {
  double length = 0.055;                // active area along x (m)
  double width = 0.030;                 // active area along y (m)
  int rows = 10;                        // taxels along y
  int cols = 18;                        // taxels along x (so theta = 0 in the GLCM runs along x)
  double max_pressure_kpa = 34.473786;  // sensor full scale, 5 psi (kPa)

  int taxels() const { return rows * cols; }
  double pitchX() const { return length / cols; }       // m
  double pitchY() const { return width / rows; }        // m
  double taxelArea() const { return pitchX() * pitchY(); }  // m^2
  Eigen::Vector2d taxelCentre(int row, int col) const;  // (x, y) in the pad frame (m)
  // The same centre on the uncompressed sensing surface (z = 0) in the pad frame (m).
  Eigen::Vector3d taxelCentre3d(int row, int col) const;
};

// One pad's observation during a probe (the peak frame of the squeeze).
struct PadObservation {
  // Calibrated pressure (kPa), rows x cols of PadGeometry (10 x 18); all zero until the pad has
  // recorded (a probe that faulted before). NaN marks a taxel without a reading (dead or masked):
  // it takes part in no GLCM pair.
  Eigen::MatrixXd pressure_kpa = Eigen::MatrixXd::Zero(PadGeometry{}.rows, PadGeometry{}.cols);
  // 3D localized contact points in the pad frame (m): taxels in contact, placed by the pad pose and
  // the foam compression. Empty when the pad touched nothing.
  std::vector<Eigen::Vector3d> contact_points;
};

// The steps a probe can fail in, as the store, the probe files and the report name them (the
// hardware's finer steps map onto these: preparing counts as "approach", recording as
// "squeeze"). "pre_grasp" is the move to the pre-grasp pose, before the straight approach.
inline constexpr std::array<const char*, 6> kProbeFaultSteps = {"pre_grasp", "approach", "close",
                                                                "squeeze",   "release",  "retreat"};

// One executed grasp: the two pads' observations (pad 0 and pad 1 in the order the hardware
// reports them; the descriptor concatenates them in that order) and whether the probe ran to its
// end. A faulted probe's pads are no tactile data.
struct ProbeObservation {
  int grasp_id = -1;
  bool ok = true;          // false: a device faulted; `fault` says why, `fault_step` where
  std::string fault;       // e.g. "gripper: object lost", "" when ok
  std::string fault_step;  // one of kProbeFaultSteps, "" when ok
  double width_m = 0.0;    // jaw opening at the peak of the squeeze (m)
  std::array<PadObservation, 2> pads;
};

// Throws palpate::Error naming `what` if the pressure image is not rows x cols, a pressure is
// infinite or negative beyond -1 kPa, or a contact point is not finite.
void checkPadObservation(const PadObservation& pad, const PadGeometry& geometry,
                         const std::string& what);

// A probe file (one executed grasp) is read and written by the file-format module:
// file_formats.h, readProbeFile / writeProbeFile (kProbeFormat).

}  // namespace palpate
