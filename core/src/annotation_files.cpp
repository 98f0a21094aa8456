// Saliency-map and annotation files (annotation_files.h).

#include "palpate/core/annotation_files.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"

namespace palpate {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& fault) {
  throw Error("cannot read '" + path + "': " + fault);
}

// The file as a cloud of finite points with the fields asked for; refuses meshes.
LoadedCloud loadPerPoint(const std::string& path, const std::string& field, const char* remedy) {
  LoadOptions options;
  options.scalar_fields = {field, "salient"};
  LoadedCloud loaded = loadCloud(path, options);
  if (loaded.from_mesh) {
    fail(path, std::string("it is a mesh (it has faces); ") + remedy);
  }
  if (loaded.finite_points != loaded.cloud->size()) {
    fail(path, std::to_string(loaded.cloud->size() - loaded.finite_points) + " of its " +
                   std::to_string(loaded.cloud->size()) +
                   " points are not finite; a per-point file holds finite points only");
  }
  if (!loaded.scalars.count(field)) {
    fail(path, "its points have no '" + field + "' field; " + remedy);
  }
  return loaded;
}

template <typename T>
void put(std::ofstream& out, T v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}

}  // namespace

SaliencyMapFile loadSaliencyMapFile(const std::string& path) {
  LoadedCloud loaded =
      loadPerPoint(path, "saliency",
                   "pass a map with a per-vertex saliency, e.g. palpate saliency's saliency.ply");
  SaliencyMapFile out;
  out.cloud = loaded.cloud;
  out.saliency = loaded.scalars["saliency"];
  for (std::size_t i = 0; i < out.saliency.size(); ++i) {
    if (!std::isfinite(out.saliency[i])) {
      fail(path, "the saliency of point " + std::to_string(i) + " is not finite");
    }
  }
  const auto flag = loaded.scalars.find("salient");
  out.has_salient = flag != loaded.scalars.end();
  out.salient.resize(out.saliency.size());
  for (std::size_t i = 0; i < out.saliency.size(); ++i) {
    out.salient[i] = out.has_salient ? (flag->second[i] != 0.0) : (out.saliency[i] >= 0.5);
  }
  return out;
}

AnnotationFile loadAnnotationFile(const std::string& path) {
  LoadedCloud loaded =
      loadPerPoint(path, "label", "pass an annotation with a per-vertex label (1 painted, 0 not)");
  AnnotationFile out;
  out.cloud = loaded.cloud;
  const std::vector<double>& labels = loaded.scalars["label"];
  out.labels.resize(labels.size());
  for (std::size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] != 0.0 && labels[i] != 1.0) {
      std::ostringstream os;
      os << "the label of point " << i << " is " << labels[i]
         << "; an annotation's labels are 1 (painted) or 0 (not)";
      fail(path, os.str());
    }
    out.labels[i] = labels[i] == 1.0 ? 1 : 0;
  }
  return out;
}

void saveAnnotationFile(const std::string& path, const Cloud& cloud, const PointLabels& labels) {
  if (labels.size() != cloud.size()) {
    throw Error("cannot write '" + path + "': " + std::to_string(labels.size()) + " labels for " +
                std::to_string(cloud.size()) + " points");
  }
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\ncomment palpate annotation\n"
      << "element vertex " << cloud.size() << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "property uchar label\nend_header\n";
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const PointT& p = cloud[i];
    put<float>(out, p.x);
    put<float>(out, p.y);
    put<float>(out, p.z);
    put<std::uint8_t>(out, p.r);
    put<std::uint8_t>(out, p.g);
    put<std::uint8_t>(out, p.b);
    put<std::uint8_t>(out, labels[i] ? 1 : 0);
  }
  out.flush();
  if (!out) throw Error("cannot write '" + path + "' (disk full or no permission?)");
}

void checkSamePoints(const Cloud& reference, const std::string& reference_name, const Cloud& other,
                     const std::string& other_name, double tolerance_m) {
  if (reference.size() != other.size()) {
    throw Error("'" + other_name + "' has " + std::to_string(other.size()) + " points and '" +
                reference_name + "' " + std::to_string(reference.size()) +
                "; labels and map must be of the same cloud (label the map's own points)");
  }
  for (std::size_t i = 0; i < reference.size(); ++i) {
    const double d = (reference[i].getVector3fMap() - other[i].getVector3fMap()).norm();
    if (!(d <= tolerance_m)) {
      std::ostringstream os;
      os << "point " << i << " of '" << other_name << "' is " << d * 1000.0 << " mm from point "
         << i << " of '" << reference_name
         << "'; labels and map must list the same points in the same order (label the map's own "
            "cloud)";
      throw Error(os.str());
    }
  }
}

}  // namespace palpate
