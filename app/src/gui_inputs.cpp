#include "gui_inputs.h"

#include <cmath>
#include <cstring>
#include <filesystem>

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <QPoint>
#include <QWidget>
#include <nlohmann/json.hpp>

#include "palpate/core/error.h"
#include "palpate/core/safe_files.h"
#include "palpate/widgets/cloud_view.h"

namespace palpate::app {
namespace {

pcl::PCLPointCloud2 readBlob(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw Error("cannot read '" + path + "': no such file");
  }
  std::string ext = fs::path(path).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  // Meshes' face lists and foreign elements make PCL warn; the caller only wants the vertices.
  const pcl::console::VERBOSITY_LEVEL verbosity = pcl::console::getVerbosityLevel();
  pcl::console::setVerbosityLevel(pcl::console::L_ERROR);
  struct Restore {
    pcl::console::VERBOSITY_LEVEL level;
    ~Restore() { pcl::console::setVerbosityLevel(level); }
  } restore{verbosity};
  if (ext == ".pcd") {
    pcl::PCDReader reader;
    rc = reader.read(path, blob);
  } else if (ext == ".ply") {
    pcl::PLYReader reader;
    rc = reader.read(path, blob);
  } else {
    throw Error("cannot read '" + path + "': per-point layers come in .pcd or .ply files");
  }
  if (rc < 0) throw Error("cannot read '" + path + "': corrupt or truncated file");
  return blob;
}

double fieldValue(const std::uint8_t* p, std::uint8_t type) {
  switch (type) {
    case pcl::PCLPointField::INT8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::UINT8: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case pcl::PCLPointField::INT16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::UINT16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case pcl::PCLPointField::INT32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::UINT32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case pcl::PCLPointField::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return std::nan("");
  }
}

const pcl::PCLPointField* findField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

}  // namespace

bool hasPointProperty(const std::string& path, const std::string& name) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext != ".pcd" && ext != ".ply") return false;
  return findField(readBlob(path), name) != nullptr;
}

std::vector<double> readPointProperty(const std::string& path, const std::string& name) {
  const pcl::PCLPointCloud2 blob = readBlob(path);
  const pcl::PCLPointField* f = findField(blob, name);
  if (!f) {
    std::string fields;
    for (const auto& g : blob.fields) fields += (fields.empty() ? "" : " ") + g.name;
    throw Error("'" + path + "' has no per-point '" + name + "' property (fields: " + fields +
                "); `palpate saliency` writes it in regions.ply, supervoxels.ply and saliency.ply");
  }
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = fieldValue(blob.data.data() + i * blob.point_step + f->offset, f->datatype);
  }
  return out;
}

namespace {

// Writes `text` to `path` as core writes every output (whole or not at all, safe_files.h); a
// failure names the option and the reason.
void replaceWithJson(const std::string& path, const std::string& text, const char* option) {
  try {
    writeTextAtomically(path, text + "\n");
  } catch (const Error& e) {
    throw Error(std::string(option) + ": " + e.what());
  }
}

}  // namespace

void writeMarkTargets(const widgets::CloudView& view, const std::string& path) {
  nlohmann::json marks = nlohmann::json::array();
  int clickable = 0;
  for (const widgets::CloudView::MarkTarget& t : view.markTargets()) {
    marks.push_back({{"grasp_id", t.grasp_id},
                     {"row", t.row},
                     {"x", t.pixel.x()},
                     {"y", t.pixel.y()},
                     {"clickable", t.clickable}});
    clickable += t.clickable;
  }
  const QWidget* w = view.renderWidget();
  const double ratio = w ? w->devicePixelRatioF() : 1.0;
  // Where the image's top-left pixel is, for tools that click from outside (xdotool): in the
  // top-level window and on the screen, in logical px (image px / device pixel ratio).
  const QPoint in_window = w ? w->mapTo(w->window(), QPoint(0, 0)) : QPoint();
  const QPoint on_screen = w ? w->mapToGlobal(QPoint(0, 0)) : QPoint();
  const nlohmann::json j = {
      {"image_width", w ? static_cast<int>(std::lround(w->width() * ratio)) : 0},
      {"device_pixel_ratio", ratio},
      {"origin_in_window", {in_window.x(), in_window.y()}},
      {"origin_on_screen", {on_screen.x(), on_screen.y()}},
      {"image_height", w ? static_cast<int>(std::lround(w->height() * ratio)) : 0},
      {"note",
       "x, y: pixels of --view-screenshot's image (origin top-left); a click there picks "
       "that grasp when clickable is true"},
      {"clickable", clickable},
      {"marks", marks},
  };
  replaceWithJson(path, j.dump(1), "--markers-out");
}

void writeSampleTargets(const widgets::CloudView& view, const std::string& path) {
  nlohmann::json samples = nlohmann::json::array();
  for (const widgets::CloudView::SampleTarget& t : view.sampleTargets()) {
    if (!std::isfinite(t.pixel.x()) || !std::isfinite(t.pixel.y())) continue;
    samples.push_back({t.row, t.col, t.pixel.x(), t.pixel.y(), t.xyz.x(), t.xyz.y(), t.xyz.z()});
  }
  const QWidget* w = view.renderWidget();
  const double ratio = w ? w->devicePixelRatioF() : 1.0;
  const nlohmann::json j = {
      {"image_width", w ? static_cast<int>(std::lround(w->width() * ratio)) : 0},
      {"image_height", w ? static_cast<int>(std::lround(w->height() * ratio)) : 0},
      {"note",
       "per sample: grid row, grid column, x, y (pixels of --view-screenshot's image, origin "
       "top-left), and the sample's position (m)"},
      {"fields", {"row", "col", "x", "y", "X", "Y", "Z"}},
      {"samples", samples},
  };
  replaceWithJson(path, j.dump(), "--samples-out");
}

std::vector<int> toLabels(const std::vector<double>& values) {
  std::vector<int> out(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    out[i] = std::isfinite(values[i]) ? static_cast<int>(std::lround(values[i])) : -1;
  }
  return out;
}

std::vector<float> toFloats(const std::vector<double>& values) {
  return std::vector<float>(values.begin(), values.end());
}

}  // namespace palpate::app
