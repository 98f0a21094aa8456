#include "palpate/core/tactile_data.h"

#include <cmath>
#include <sstream>

#include "palpate/core/error.h"

namespace palpate {

Eigen::Vector2d PadGeometry::taxelCentre(int row, int col) const {
  return {-0.5 * length + (col + 0.5) * pitchX(), -0.5 * width + (row + 0.5) * pitchY()};
}

Eigen::Vector3d PadGeometry::taxelCentre3d(int row, int col) const {
  const Eigen::Vector2d xy = taxelCentre(row, col);
  return {xy.x(), xy.y(), 0.0};
}

void checkPadObservation(const PadObservation& pad, const PadGeometry& geometry,
                         const std::string& what) {
  if (pad.pressure_kpa.rows() != geometry.rows || pad.pressure_kpa.cols() != geometry.cols) {
    std::ostringstream os;
    os << what << ": the pressure image is " << pad.pressure_kpa.rows() << " x "
       << pad.pressure_kpa.cols() << "; the pad has " << geometry.rows << " x " << geometry.cols
       << " taxels (rows along the 30 mm side)";
    throw Error(os.str());
  }
  for (Eigen::Index r = 0; r < pad.pressure_kpa.rows(); ++r) {
    for (Eigen::Index c = 0; c < pad.pressure_kpa.cols(); ++c) {
      const double p = pad.pressure_kpa(r, c);
      if (std::isinf(p) || p < -1.0) {
        std::ostringstream os;
        os << what << ": pressure " << p << " kPa at taxel (" << r << ", " << c
           << ") is not a calibrated pressure; use NaN for a taxel without a reading";
        throw Error(os.str());
      }
    }
  }
  for (std::size_t i = 0; i < pad.contact_points.size(); ++i) {
    if (!pad.contact_points[i].allFinite()) {
      throw Error(what + ": contact point " + std::to_string(i) +
                  " is not finite; drop it before computing the descriptor");
    }
  }
}

}  // namespace palpate
