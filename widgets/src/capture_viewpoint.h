#pragma once

// Where a capture was taken from, recovered from its depth grid (docs/subject_view.md "The first
// view"): internal to palpate_widgets.

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>

namespace palpate::widgets::detail {

struct CaptureViewpoint {
  Eigen::Vector3d eye = Eigen::Vector3d::Zero();  // the camera's centre (the cloud's frame, m)
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // the image's up (towards row 0), unit
  double rms_px = 0.0;                            // reprojection error of the fit
};

// The pinhole camera that maps each sample (position, m) to its grid cell (column, row): the
// direct linear transform over up to `max_samples` evenly strided samples, with Hartley's
// normalization. Empty when the samples cannot fix a camera: fewer than 12, nearly coplanar
// (a flat face seen alone), or a fit that does not reproduce the grid within `max_rms_px`.
std::optional<CaptureViewpoint> captureViewpoint(const std::vector<Eigen::Vector3f>& positions,
                                                 const std::vector<std::int32_t>& rows,
                                                 const std::vector<std::int32_t>& cols,
                                                 std::size_t max_samples = 3000,
                                                 double max_rms_px = 2.0);

}  // namespace palpate::widgets::detail
