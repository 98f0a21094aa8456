#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "palpate/core/tactile_data.h"
#include "palpate/core/types.h"
#include "palpate/hardware/device.h"

namespace palpate::hw {

constexpr double kPsiToKpa = 6.894757;

// One tactile array (paper IV, docs/method.md "Tactile pads"): 10 x 18 capacitive taxels over an active
// area of 55 mm x 30 mm, 0-5 psi, 14-bit. Its geometry and pad frame are core's PadGeometry
// (palpate/core/tactile_data.h): origin at the centre of the uncompressed sensing surface, z out of
// the pad towards the object, x along the 18 columns (55 mm, the grasp's approach), y along the 10
// rows (30 mm, along the hand axis).

// The compliant foam backing: pressure grows linearly with compression until the foam bottoms out
// on the rigid finger. Shared by the simulator (compression -> pressure) and by the contact
// reconstruction (pressure -> compression), so both agree by construction.
struct FoamModel {
  // Assumed (no published figure: the paper's pads sit on foam "to allow compliance"); see
  // docs/tactile_model.md "Foam" for the reasoning and how to measure them.
  double thickness = 0.003;    // m of foam under the sensing surface, > 0
  double stiffness = 15000.0;  // kPa per metre of compression (15 kPa/mm: 3 mm = 45 kPa), > 0
  // Lateral spread of the load to the neighbouring taxels (Gaussian sigma, m, >= 0; 0 = each
  // taxel from its own compression only). Half the thickness: docs/tactile_model.md "Foam".
  double spread = 0.0015;
  double pressureKpa(double compression) const;      // unsaturated, compression clamped >= 0
  double compressionFor(double pressure_kpa) const;  // clamped to [0, thickness]
};

// Counts -> pressure: p = (counts - offset) * kpa_per_count, clipped to [0, full_scale].
struct TaxelCalibration {
  double kpa_per_count = 5.0 * kPsiToKpa / 14000.0;  // full scale at 14000 counts above the offset
  double full_scale_kpa = 5.0 * kPsiToKpa;           // 5 psi = 34.47 kPa per taxel (paper IV)
  int max_count = 16383;                             // 14-bit
  std::vector<double> offset_counts;                 // per taxel (row-major); empty = all zero
};

// A raw frame as the sensor sends it: 14-bit counts, row-major rows x cols.
struct TactileFrame {
  int pad = 0;  // 0 = finger on the -closing side, 1 = the other
  TimePoint stamp{};
  int rows = 10, cols = 18;
  std::vector<std::uint16_t> counts;
};

struct PressureFrame {
  int pad = 0;
  TimePoint stamp{};
  int rows = 10, cols = 18;
  std::vector<double> kpa;  // row-major
  double at(int row, int col) const { return kpa[static_cast<std::size_t>(row * cols + col)]; }
  double max() const;
  double sum() const;
  int count(double threshold_kpa) const;  // taxels above the threshold
};

PressureFrame toPressure(const TactileFrame& frame, const TaxelCalibration& calibration);
// The element-wise mean of frames of one pad (same size); throws palpate::Error on none.
PressureFrame meanPressure(const std::vector<PressureFrame>& frames);

// A 3D localized contact (paper IV, "similar to [2]"): a taxel over the threshold, its centre
// pushed into the pad by the foam compression the pressure implies.
struct ContactPoint {
  int row = 0, col = 0;
  double pressure_kpa = 0.0;
  double compression = 0.0;                        // m
  Eigen::Vector3d pad = Eigen::Vector3d::Zero();   // pad frame (m)
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  // robot base frame (m)
};

std::vector<ContactPoint> contactPoints(const PressureFrame& pressure, const Pose& base_from_pad,
                                        const PadGeometry& geometry, const FoamModel& foam,
                                        double threshold_kpa);

// Pad frames in the grasp/TCP frame (x approach, y closing, z hand axis) with the pad surfaces
// `width` apart: pad 0 at y = -width/2 facing +y (pad x = TCP x, pad y = -TCP z), pad 1 at
// +width/2 facing -y (pad x = TCP x, pad y = TCP z). Columns run along the approach in both images.
Pose tcpFromPad(int pad, double width);

// A tactile array. read() gives a raw frame; pressure() applies the calibration; tare() measures
// the per-taxel offsets from frames taken without contact.
class TactileSensor : public Device {
 public:
  TactileSensor(std::string name, ClockPtr clock, int pad, PadGeometry geometry,
                TaxelCalibration calibration);
  virtual Status read(TactileFrame& frame) = 0;
  Status tare(int frames, Duration period);
  PressureFrame pressure(const TactileFrame& frame) const {
    return toPressure(frame, calibration_);
  }
  int pad() const { return pad_; }
  const PadGeometry& geometry() const { return geometry_; }
  const TaxelCalibration& calibration() const { return calibration_; }

 private:
  int pad_;
  PadGeometry geometry_;
  TaxelCalibration calibration_;
};

// Writes a pressure frame as a colour PNG (fixed 0..full_scale mapping, `scale` pixels per taxel).
// Throws palpate::Error when the file cannot be written.
void writePressurePng(const std::string& path, const PressureFrame& frame, double full_scale_kpa,
                      int scale = 16);

}  // namespace palpate::hw
