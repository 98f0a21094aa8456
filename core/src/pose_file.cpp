// Pose files and the rigid-transform check (declared in scene.h), apart from the scene's point
// cloud processing so that the file readers that take a pose (camera_file.h, a study's camera
// section) need nothing of PCL's segmentation.

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/core/safe_files.h"
#include "palpate/core/scene.h"

namespace palpate {

void validatePose(const Pose& pose, const std::string& what) {
  const Eigen::Matrix4d m = pose.matrix();
  if (!m.allFinite()) throw Error(what + ": the pose has non-finite entries");
  const Eigen::Matrix3d r = pose.linear();
  const double ortho = (r.transpose() * r - Eigen::Matrix3d::Identity()).norm();
  if (ortho > 1e-4 || std::abs(r.determinant() - 1.0) > 1e-4) {
    std::ostringstream os;
    os << what << ": the rotation part is not a rotation (|R'R - I| = " << ortho
       << ", det = " << r.determinant() << "); give a rigid transform";
    throw Error(os.str());
  }
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    throw Error(what + ": the last row of the 4x4 matrix must be 0 0 0 1");
  }
}

Pose loadPose(const std::string& path) {
  // A pose file holds 16 numbers: a megabyte is far more than any comment-laden one needs.
  const std::string text = readInputFile(path, "pose", 1u << 20);
  std::vector<double> values;
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && (text[first] == '[' || text[first] == '{')) {
    try {
      auto j = parseJsonOrThrow(text, "pose", path);
      if (j.is_object()) {
        j = j.contains("base_from_camera") ? j["base_from_camera"] : j["matrix"];
      }
      values = j.get<std::vector<double>>();
    } catch (const nlohmann::json::exception& e) {
      throw Error("pose file '" + path + "': not a JSON array of 16 numbers (" + e.what() + ")");
    }
  } else {
    std::string cleaned;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
      line = line.substr(0, line.find('#'));
      std::replace(line.begin(), line.end(), ',', ' ');
      cleaned += line + "\n";
    }
    std::istringstream is(cleaned);
    for (std::string tok; is >> tok;) {
      try {
        std::size_t pos = 0;
        values.push_back(std::stod(tok, &pos));
        if (pos != tok.size()) throw std::invalid_argument(tok);
      } catch (const std::exception&) {
        // The token itself is not shown: the file may be anything (docs/robustness.md).
        throw Error("pose file '" + path + "': value " + std::to_string(values.size() + 1) +
                    " is not a number; a pose file holds the 16 numbers of a row-major 4x4 "
                    "matrix (text or a JSON array)");
      }
    }
  }
  if (values.size() != 16) {
    throw Error("pose file '" + path + "': " + std::to_string(values.size()) +
                " numbers, 16 expected (a row-major 4x4 matrix)");
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = values[4 * r + c];
  Pose pose;
  pose.matrix() = m;
  validatePose(pose, "pose file '" + path + "'");
  return pose;
}

}  // namespace palpate
