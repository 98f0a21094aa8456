#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <QWidget>

#include "palpate/core/saliency.h"
#include "palpate/core/types.h"
#include "palpate/widgets/saliency_worker.h"

class QCustomPlot;
class QLabel;
class QSlider;

namespace palpate::widgets {

// One slider of the inspector: a field of SaliencyParams over [min, max] in steps of `step`,
// with its unit (docs/method.md: "params structs with units").
struct ParamSlider {
  std::string key;    // "voxel_resolution", ...
  std::string label;  // "V_res"
  std::string unit;   // "m", "rad", ""
  double min = 0, max = 1, step = 0.01;
  std::function<double(const SaliencyParams&)> get;
  std::function<void(SaliencyParams&, double)> set;
};
// V_res, S_dist, lambda, mu, eps (eq. 2) and the region thresholds (smoothness angle, curvature,
// the area above which a region is large and gets supervoxels (theta_surf, the tactile patch),
// minimum region size), in that order.
const std::vector<ParamSlider>& inspectorSliders();

// What the inspector says about one supervoxel (paper III-B, Fig. 2).
struct SupervoxelInfo {
  int label = -1;  // supervoxel index
  int region = -1;
  std::size_t points = 0, voxels = 0;
  double area_m2 = 0;  // estimateSurfaceArea of its points at the regions' area voxel
  Eigen::Vector3f lab = Eigen::Vector3f::Zero();  // mean feature (CIELab)
  Fpfh fpfh = Fpfh::Zero();                       // mean FPFH (33 bins, sums to 1)
  std::vector<int> neighbours;                    // adjacent supervoxel labels
};
// Throws palpate::Error for a label out of range.
SupervoxelInfo supervoxelInfo(const Cloud& cloud, const SaliencyMap& map, int label,
                              const SaliencyParams& params);

// The supervoxel inspector: sliders for the method's parameters with live recompute in a worker
// thread (SaliencyWorker: a new change supersedes the running one), and the details of the
// supervoxel under a click (size, area, mean Lab, FPFH histogram, neighbours).
class SupervoxelInspector : public QWidget {
  Q_OBJECT
 public:
  explicit SupervoxelInspector(QWidget* parent = nullptr);

  // A new cloud; starts a computation with the current params when `compute` (else the first
  // slider change does).
  void setCloud(CloudConstPtr cloud, bool compute = true);
  // A map computed elsewhere on this cloud with these params (the study pipeline's): shown
  // without recomputing; the sliders move to the params.
  void adoptMap(CloudConstPtr cloud, std::shared_ptr<const SaliencyMap> map,
                const SaliencyParams& params);
  // Moves the sliders to these params (nearest step) and recomputes.
  void setParams(const SaliencyParams& params);
  const SaliencyParams& params() const { return params_; }
  // The map of the latest finished computation (null before the first), and its params.
  std::shared_ptr<const SaliencyMap> map() const { return map_; }
  const SaliencyParams& mapParams() const { return map_params_; }
  SaliencyWorker* worker() const { return worker_; }
  QSlider* slider(const std::string& key) const;

  // Shows the supervoxel that cloud point `index` belongs to; false (and says so) when the
  // point is in no supervoxel (small region or edge point) or nothing is computed yet.
  bool inspectPoint(int index);
  bool inspectSupervoxel(int label);
  int shownSupervoxel() const { return shown_; }
  QString detailsText() const;

 signals:
  // A new map is in (per-point layers and tactile poses follow from it).
  void mapChanged(std::shared_ptr<const palpate::SaliencyMap> map);

 private:
  void onSlider(std::size_t i, int position);
  void recompute();
  void moveSliders();
  void onComputed(const SaliencyWorker::Result& r);

  SaliencyWorker* worker_;
  std::vector<QSlider*> sliders_;
  std::vector<QLabel*> values_;
  QLabel* status_;
  QLabel* details_;
  QCustomPlot* fpfh_plot_;
  CloudConstPtr cloud_;
  SaliencyParams params_;
  SaliencyParams map_params_;
  std::shared_ptr<const SaliencyMap> map_;
  int shown_ = -1;
};

}  // namespace palpate::widgets

Q_DECLARE_METATYPE(std::shared_ptr<const palpate::SaliencyMap>)
