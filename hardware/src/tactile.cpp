#include "palpate/hardware/tactile.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>
#include <vector>

#include <png.h>

#include "inferno_table.h"
#include "palpate/core/error.h"

namespace palpate::hw {

double FoamModel::pressureKpa(double compression) const {
  return stiffness * std::max(0.0, compression);
}

double FoamModel::compressionFor(double pressure_kpa) const {
  return std::clamp(pressure_kpa / stiffness, 0.0, thickness);
}

double PressureFrame::max() const {
  return kpa.empty() ? 0.0 : *std::max_element(kpa.begin(), kpa.end());
}
double PressureFrame::sum() const { return std::accumulate(kpa.begin(), kpa.end(), 0.0); }
int PressureFrame::count(double threshold) const {
  return static_cast<int>(
      std::count_if(kpa.begin(), kpa.end(), [&](double p) { return p > threshold; }));
}

PressureFrame toPressure(const TactileFrame& f, const TaxelCalibration& c) {
  const std::size_t n = static_cast<std::size_t>(f.rows) * f.cols;
  if (f.rows <= 0 || f.cols <= 0 || f.counts.size() != n) {
    std::ostringstream os;
    os << "tactile frame of pad " << f.pad << ": " << f.counts.size() << " counts for " << f.rows
       << " x " << f.cols << " taxels";
    throw Error(os.str());
  }
  if (!c.offset_counts.empty() && c.offset_counts.size() != n) {
    throw Error("TaxelCalibration.offset_counts has " + std::to_string(c.offset_counts.size()) +
                " entries for " + std::to_string(n) + " taxels; tare the sensor again");
  }
  PressureFrame p;
  p.pad = f.pad;
  p.stamp = f.stamp;
  p.rows = f.rows;
  p.cols = f.cols;
  p.kpa.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double offset = c.offset_counts.empty() ? 0.0 : c.offset_counts[i];
    p.kpa[i] = std::clamp((f.counts[i] - offset) * c.kpa_per_count, 0.0, c.full_scale_kpa);
  }
  return p;
}

PressureFrame meanPressure(const std::vector<PressureFrame>& frames) {
  if (frames.empty()) throw Error("meanPressure: no frames given");
  PressureFrame m = frames.front();
  for (std::size_t k = 1; k < frames.size(); ++k) {
    if (frames[k].kpa.size() != m.kpa.size()) throw Error("meanPressure: frames differ in size");
    for (std::size_t i = 0; i < m.kpa.size(); ++i) m.kpa[i] += frames[k].kpa[i];
  }
  for (double& v : m.kpa) v /= static_cast<double>(frames.size());
  m.stamp = frames.back().stamp;
  return m;
}

std::vector<ContactPoint> contactPoints(const PressureFrame& p, const Pose& base_from_pad,
                                        const PadGeometry& g, const FoamModel& foam,
                                        double threshold) {
  if (p.rows != g.rows || p.cols != g.cols ||
      p.kpa.size() != static_cast<std::size_t>(g.taxels())) {
    throw Error("contactPoints: the frame is " + std::to_string(p.rows) + " x " +
                std::to_string(p.cols) + ", the pad geometry " + std::to_string(g.rows) + " x " +
                std::to_string(g.cols));
  }
  std::vector<ContactPoint> out;
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) {
      const double kpa = p.at(r, c);
      if (!(kpa > threshold)) continue;
      ContactPoint cp;
      cp.row = r;
      cp.col = c;
      cp.pressure_kpa = kpa;
      cp.compression = foam.compressionFor(kpa);
      // The object surface sits where the foam is pushed in: below the taxel along -n.
      cp.pad = g.taxelCentre3d(r, c) - cp.compression * Eigen::Vector3d::UnitZ();
      cp.base = base_from_pad * cp.pad;
      out.push_back(cp);
    }
  }
  return out;
}

Pose tcpFromPad(int pad, double width) {
  if (pad != 0 && pad != 1)
    throw Error("tcpFromPad: pad must be 0 or 1, got " + std::to_string(pad));
  Pose p = Pose::Identity();
  const double s = pad == 0 ? 1.0 : -1.0;
  p.linear().col(0) = Eigen::Vector3d::UnitX();
  p.linear().col(1) = -s * Eigen::Vector3d::UnitZ();
  p.linear().col(2) = s * Eigen::Vector3d::UnitY();
  p.translation() = Eigen::Vector3d(0, -s * 0.5 * width, 0);
  return p;
}

TactileSensor::TactileSensor(std::string name, ClockPtr clock, int pad, PadGeometry geometry,
                             TaxelCalibration calibration)
    : Device(std::move(name), std::move(clock)),
      pad_(pad),
      geometry_(geometry),
      calibration_(std::move(calibration)) {
  if (geometry_.rows <= 0 || geometry_.cols <= 0 || !(geometry_.length > 0) ||
      !(geometry_.width > 0)) {
    throw Error("PadGeometry: rows, cols, length and width must be positive");
  }
  if (!(calibration_.kpa_per_count > 0) || !(calibration_.full_scale_kpa > 0)) {
    throw Error("TaxelCalibration: kpa_per_count and full_scale_kpa must be > 0");
  }
}

Status TactileSensor::tare(int frames, Duration period) {
  if (frames <= 0)
    return Status::fail(FaultCode::kInvalidCommand, name() + ": tare needs >= 1 frame");
  std::vector<double> sum(static_cast<std::size_t>(geometry_.taxels()), 0.0);
  for (int k = 0; k < frames; ++k) {
    TactileFrame f;
    if (Status s = read(f); !s) return s;
    if (f.counts.size() != sum.size()) {
      return fault(FaultCode::kDeviceFault, name() + ": frame size differs from the pad geometry");
    }
    for (std::size_t i = 0; i < sum.size(); ++i) sum[i] += f.counts[i];
    if (k + 1 < frames) clock()->sleepFor(period);
  }
  for (double& v : sum) v /= frames;
  calibration_.offset_counts = std::move(sum);
  return {};
}

void writePressurePng(const std::string& path, const PressureFrame& f, double full_scale,
                      int scale) {
  if (scale < 1 || !(full_scale > 0)) throw Error("writePressurePng: scale >= 1, full scale > 0");
  // An empty image (a probe that faulted before its mean was taken) has nothing to draw.
  if (f.rows < 1 || f.cols < 1 || f.kpa.size() != static_cast<std::size_t>(f.rows) * f.cols) {
    throw Error("cannot write the pressure image '" + path + "': the pressure frame holds " +
                std::to_string(f.kpa.size()) + " values, not " + std::to_string(f.rows) + " x " +
                std::to_string(f.cols));
  }
  // Each taxel as a scale x scale block in the inferno colour map (OpenCV's, as a generated
  // table: hardware/tools/inferno_table.cpp), written with libpng's simplified API (OpenCV's
  // imgcodecs would load GDAL and 120 other libraries into every headless command:
  // docs/architecture.md "The two executables").
  const int width = f.cols * scale, height = f.rows * scale;
  std::vector<png_byte> rgb(static_cast<std::size_t>(width) * height * 3);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const auto level = static_cast<std::size_t>(
          std::lround(255.0 * std::clamp(f.at(y / scale, x / scale) / full_scale, 0.0, 1.0)));
      const auto& c = detail::kInfernoRgb[level];
      std::copy(c.begin(), c.end(), &rgb[(static_cast<std::size_t>(y) * width + x) * 3]);
    }
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = static_cast<png_uint_32>(width);
  image.height = static_cast<png_uint_32>(height);
  image.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&image, path.c_str(), 0, rgb.data(), 0, nullptr)) {
    const std::string why = image.message[0] ? image.message : "unknown libpng error";
    png_image_free(&image);
    throw Error("cannot write the pressure image '" + path + "': " + why +
                " (does the folder exist and is it writable?)");
  }
}

}  // namespace palpate::hw
