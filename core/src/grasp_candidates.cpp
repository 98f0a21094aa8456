// PCL's templates used here are instantiated in this file, not loaded from PCL's compute
// libraries (docs/architecture.md "The two executables": what each command loads).
#define PCL_NO_PRECOMPILE
#include "grasp_candidates.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include <pcl/features/normal_3d_omp.h>
#include <pcl/search/kdtree.h>
#include <Eigen/Eigenvalues>

#include "palpate/core/error.h"
#include "voxel_key.h"

namespace palpate::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool finitePoint(const PointT& p) {
  return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
}
bool finiteNormal(const PointT& p) {
  return std::isfinite(p.normal_x) && std::isfinite(p.normal_y) && std::isfinite(p.normal_z) &&
         (p.normal_x * p.normal_x + p.normal_y * p.normal_y + p.normal_z * p.normal_z) > 1e-12f;
}

std::uint64_t voxelKey(long ix, long iy, long iz) {
  constexpr long kOff = detail::kVoxelKeyCells / 2;  // +-2^20 cells: +-2 km at 2 mm leaves
  return detail::packVoxelKey(ix + kOff, iy + kOff, iz + kOff);
}

// Normals on the prepared points: k nearest neighbours (PCL NormalEstimationOMP), oriented away
// from the object's centroid; a point whose neighbourhood is degenerate gets the centroid ray.
void computeNormals(PreparedCloud& pc, const PoolParams& params) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr pts(new pcl::PointCloud<pcl::PointXYZ>);
  pts->resize(pc.size());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < pc.size(); ++i) {
    (*pts)[i].x = pc.x[i];
    (*pts)[i].y = pc.y[i];
    (*pts)[i].z = pc.z[i];
    centroid += pc.point(i);
  }
  centroid /= static_cast<double>(pc.size());
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne;
  if (params.threads > 0) ne.setNumberOfThreads(static_cast<unsigned>(params.threads));
  ne.setInputCloud(pts);
  ne.setSearchMethod(
      pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
  ne.setKSearch(std::min<int>(params.normal_k, static_cast<int>(pc.size())));
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  for (std::size_t i = 0; i < pc.size(); ++i) {
    Eigen::Vector3d n(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
    const Eigen::Vector3d out = pc.point(i) - centroid;
    if (!n.allFinite() || n.norm() < 1e-9) n = out.norm() > 1e-12 ? out : Eigen::Vector3d::UnitZ();
    n.normalize();
    if (n.dot(out) < 0) n = -n;
    pc.nx[i] = static_cast<float>(n.x());
    pc.ny[i] = static_cast<float>(n.y());
    pc.nz[i] = static_cast<float>(n.z());
  }
  pc.normals_computed = true;
}

}  // namespace

namespace {

// The finite points of the object; throws palpate::Error when fewer than 10.
std::vector<int> finitePoints(const Cloud& object) {
  std::vector<int> finite;
  finite.reserve(object.size());
  for (std::size_t i = 0; i < object.size(); ++i) {
    if (finitePoint(object[i])) finite.push_back(static_cast<int>(i));
  }
  if (finite.size() < 10) {
    throw Error("grasp pool: the object cloud has " + std::to_string(finite.size()) +
                " finite points (of " + std::to_string(object.size()) +
                "); give the segmented object with at least 10 points");
  }
  return finite;
}

// Throws palpate::Error when the table plane is degenerate or more than 1% of the points lie
// further than max_below_table below it (a cloud not in the base frame).
void checkAgainstTable(const Cloud& object, const std::vector<int>& finite,
                       const PoolParams& params) {
  const Eigen::Vector3d n = params.table_plane.head<3>();
  const double norm = n.norm();
  if (!params.table_plane.allFinite() || norm < 1e-9) {
    throw Error("grasp pool: the table plane must be finite with a non-zero normal");
  }
  std::size_t below = 0;
  for (int i : finite) {
    const Eigen::Vector3d p = object[i].getVector3fMap().cast<double>();
    if ((n.dot(p) + params.table_plane[3]) / norm < -params.max_below_table) ++below;
  }
  if (below > finite.size() / 100) {
    throw Error("grasp pool: " + std::to_string(below) + " of " + std::to_string(finite.size()) +
                " object points lie more than " + std::to_string(params.max_below_table) +
                " m below the table plane; the cloud must be in the base frame with Z up and "
                "the table at the plane (as `palpate segment` writes it), or switch the table "
                "check off");
  }
}

// The finite points keyed by their voxel of `voxel` metres and sorted: the entries of one voxel
// are consecutive.
std::vector<std::pair<std::uint64_t, int>> byVoxel(const Cloud& object,
                                                   const std::vector<int>& finite, double voxel) {
  std::vector<std::pair<std::uint64_t, int>> keyed;
  keyed.reserve(finite.size());
  const double inv = 1.0 / voxel;
  for (int i : finite) {
    const Eigen::Vector3d p = object[i].getVector3fMap().cast<double>();
    keyed.emplace_back(voxelKey(static_cast<long>(std::floor(p.x() * inv)),
                                static_cast<long>(std::floor(p.y() * inv)),
                                static_cast<long>(std::floor(p.z() * inv))),
                       i);
  }
  std::sort(keyed.begin(), keyed.end());
  return keyed;
}

}  // namespace

PreparedCloud prepareCloud(const Cloud& object, const PoolParams& params) {
  const std::vector<int> finite = finitePoints(object);
  if (params.use_table) checkAgainstTable(object, finite, params);
  bool has_normals = true;
  for (int i : finite) has_normals = has_normals && finiteNormal(object[i]);

  PreparedCloud pc;
  pc.finite_input = finite.size();
  auto push = [&pc](const Eigen::Vector3d& p, const Eigen::Vector3d& n, double r) {
    pc.x.push_back(static_cast<float>(p.x()));
    pc.y.push_back(static_cast<float>(p.y()));
    pc.z.push_back(static_cast<float>(p.z()));
    pc.nx.push_back(static_cast<float>(n.x()));
    pc.ny.push_back(static_cast<float>(n.y()));
    pc.nz.push_back(static_cast<float>(n.z()));
    pc.r.push_back(static_cast<float>(r));
  };
  auto pointOf = [&object](int i) { return object[i].getVector3fMap().cast<double>().eval(); };
  auto normalOf = [&object, has_normals](int i) {
    return has_normals ? object[i].getNormalVector3fMap().cast<double>().normalized().eval()
                       : Eigen::Vector3d(0, 0, 0);
  };
  if (params.voxel > 0) {
    // One point per voxel: the centroid, the mean normal, the radius holding every input point.
    const auto keyed = byVoxel(object, finite, params.voxel);
    for (std::size_t a = 0; a < keyed.size();) {
      std::size_t b = a;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero(), nsum = Eigen::Vector3d::Zero();
      while (b < keyed.size() && keyed[b].first == keyed[a].first) {
        sum += pointOf(keyed[b].second);
        nsum += normalOf(keyed[b].second);
        ++b;
      }
      const Eigen::Vector3d c = sum / static_cast<double>(b - a);
      double r = 0;
      for (std::size_t k = a; k < b; ++k) r = std::max(r, (pointOf(keyed[k].second) - c).norm());
      if (has_normals && nsum.norm() < 1e-9) nsum = normalOf(keyed[a].second);
      push(c, has_normals ? nsum.normalized() : nsum, r);
      a = b;
    }
  } else {
    for (int i : finite) push(pointOf(i), normalOf(i), 0.0);
  }
  if (!has_normals) computeNormals(pc, params);
  for (float r : pc.r) pc.r_max = std::max(pc.r_max, static_cast<double>(r));
  return pc;
}

PointGrid::PointGrid(const PreparedCloud& cloud, double cell) : cloud_(cloud), cell_(cell) {
  std::vector<std::pair<std::uint64_t, int>> keyed(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    keyed[i] = {key(static_cast<long>(std::floor(cloud.x[i] / cell_)),
                    static_cast<long>(std::floor(cloud.y[i] / cell_)),
                    static_cast<long>(std::floor(cloud.z[i] / cell_))),
                static_cast<int>(i)};
  }
  std::sort(keyed.begin(), keyed.end());
  order_.resize(keyed.size());
  for (std::size_t i = 0; i < keyed.size(); ++i) {
    order_[i] = keyed[i].second;
    if (i == 0 || keyed[i].first != keyed[i - 1].first) {
      keys_.push_back(keyed[i].first);
      start_.push_back(static_cast<int>(i));
    }
  }
  start_.push_back(static_cast<int>(keyed.size()));
}

std::uint64_t PointGrid::key(long ix, long iy, long iz) const { return voxelKey(ix, iy, iz); }

void PointGrid::radius(const Eigen::Vector3d& p, double radius, std::vector<int>& out) const {
  out.clear();
  const long cx = static_cast<long>(std::floor(p.x() / cell_));
  const long cy = static_cast<long>(std::floor(p.y() / cell_));
  const long cz = static_cast<long>(std::floor(p.z() / cell_));
  const double r2 = radius * radius;
  for (long dx = -1; dx <= 1; ++dx) {
    for (long dy = -1; dy <= 1; ++dy) {
      for (long dz = -1; dz <= 1; ++dz) {
        const std::uint64_t k = key(cx + dx, cy + dy, cz + dz);
        const auto it = std::lower_bound(keys_.begin(), keys_.end(), k);
        if (it == keys_.end() || *it != k) continue;
        const std::size_t c = static_cast<std::size_t>(it - keys_.begin());
        for (int j = start_[c]; j < start_[c + 1]; ++j) {
          const int i = order_[j];
          if ((cloud_.point(i) - p).squaredNorm() <= r2) out.push_back(i);
        }
      }
    }
  }
  std::sort(out.begin(), out.end());
}

HandModel::HandModel(const HandGeometry& h) : hand(h), tip(h.tipOffset()), open(h.max_width) {
  const std::vector<HandPart> parts = h.parts(h.max_width);
  for (std::size_t i = 2; i < parts.size(); ++i)
    boxes.push_back({parts[i].box.min(), parts[i].box.max()});
}

Eigen::Matrix3d localFrame(const PreparedCloud& cloud, const PointGrid& grid, int sample,
                           const PoolParams& params, Workspace& ws) {
  const Eigen::Vector3d n0 = cloud.normal(sample);
  grid.radius(cloud.point(sample), params.frame_radius, ws.neighbours);
  Eigen::Vector3d normal = n0, axis;
  if (ws.neighbours.size() >= 3) {
    Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
    for (int j : ws.neighbours) {
      const Eigen::Vector3d n = cloud.normal(j);
      m += n * n.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m);
    normal = es.eigenvectors().col(2);  // largest eigenvalue: the mean normal direction
    if (normal.dot(n0) < 0) normal = -normal;
    axis = es.eigenvectors().col(0);  // smallest: the direction the normals vary least along
  } else {
    axis = n0.unitOrthogonal();
  }
  axis -= axis.dot(normal) * normal;
  if (axis.norm() < 1e-9) axis = normal.unitOrthogonal();
  axis.normalize();
  // The hand axis points up (away from the table) where it can: the wrist camera then sits on the
  // side away from the table for side grasps. Sign choice only; the rotations cover the rest.
  const Eigen::Vector3d up = params.table_plane.head<3>().normalized();
  const double au = axis.dot(up);
  if (au < -1e-9 || (std::abs(au) <= 1e-9 && axis.x() + axis.y() < 0)) axis = -axis;
  Eigen::Matrix3d frame;
  frame.col(0) = -normal;
  frame.col(2) = axis;
  frame.col(1) = axis.cross(-normal);
  return frame;
}

void loadSampleFrame(const PreparedCloud& cloud, int sample, const Eigen::Matrix3d& frame,
                     const HandModel& model, const PoolParams& params, Workspace& ws) {
  const std::size_t n = cloud.size();
  ws.x0.resize(n);
  ws.y0.resize(n);
  ws.z0.resize(n);
  ws.band.clear();
  const Eigen::Matrix3f rt = frame.transpose().cast<float>();
  const float px = cloud.x[sample], py = cloud.y[sample], pz = cloud.z[sample];
  const float band = static_cast<float>(0.5 * model.hand.finger_width + params.clearance);
  for (std::size_t i = 0; i < n; ++i) {
    const float dx = cloud.x[i] - px, dy = cloud.y[i] - py, dz = cloud.z[i] - pz;
    ws.x0[i] = rt(0, 0) * dx + rt(0, 1) * dy + rt(0, 2) * dz;
    ws.y0[i] = rt(1, 0) * dx + rt(1, 1) * dy + rt(1, 2) * dz;
    ws.z0[i] = rt(2, 0) * dx + rt(2, 1) * dy + rt(2, 2) * dz;
    if (std::abs(ws.z0[i]) <= band + cloud.r[i]) ws.band.push_back(static_cast<int>(i));
  }
}

namespace {

// Table bounds on the insertion s (fingertip depth past the sample, m): every corner of the
// given grasp-frame boxes, with the grasp origin at (s - tip, c, 0), stays table_clearance above
// the table at the grasp and at the pre-grasp pose approach_distance back. Heights are linear in
// s and c, so the lowest corner decides and the bounds are closed form.
struct TableLine {
  double h0 = 0, na = 0, nb = 0, nc = 0;  // height of the sample; table normal in the frame
};
double lowestCorner(const TableLine& t, const std::vector<HandModel::Box>& boxes, double tip) {
  double low = kInf;
  for (const HandModel::Box& b : boxes) {
    for (int corner = 0; corner < 8; ++corner) {
      const double vx = (corner & 1) ? b.hi.x() : b.lo.x();
      const double vy = (corner & 2) ? b.hi.y() : b.lo.y();
      const double vz = (corner & 4) ? b.hi.z() : b.lo.z();
      low = std::min(low, t.h0 + (vx - tip) * t.na + vy * t.nb + vz * t.nc);
    }
  }
  return low;
}
void tableBounds(const TableLine& t, double low, double c, const PoolParams& params, double& lo,
                 double& hi) {
  const double rest = low + c * t.nb, need = params.table_clearance;
  if (t.na < -1e-12) {
    hi = std::min(hi, (rest - need) / -t.na);  // deeper = lower
  } else if (t.na > 1e-12) {
    lo = std::max(lo, params.approach_distance + (need - rest) / t.na);  // pre-grasp is lower
  } else if (rest < need) {
    hi = -kInf;
  }
}

struct Closing {
  int count = 0;
  double ymin = kInf, ymax = -kInf;
};

// One candidate: the hand in the sample's local frame turned by `angle` about the hand axis. Its
// axes in the base frame, the hand's sizes and the bounds on the insertion s (the fingertip's
// depth past the sample) that every step below reads.
struct CandidateHand {
  const PreparedCloud& cloud;
  const HandModel& model;
  const PoolParams& params;
  Workspace& ws;
  float ca = 0, sa = 0;        // the turn, as the band's coordinates use it
  Eigen::Vector3d ex, ey, ez;  // approach, closing axis, hand axis
  Eigen::Vector3d ps;          // the sample
  double W = 0, t = 0, hz = 0, D = 0, clr = 0;
  double s_lo = 0, s_hi = 0;  // bounds on the insertion
  int K = 0;                  // finger placements along the closing axis
  double dc = 0, c0 = 0;      // their step and the first's offset
  TableLine tl;
  double low_boxes = 0;  // the non-finger boxes' lowest corner over the table
};

CandidateHand candidateHand(const PreparedCloud& cloud, int sample, const Eigen::Matrix3d& frame,
                            double angle, const HandModel& model, const PoolParams& params,
                            Workspace& ws) {
  CandidateHand c{cloud, model, params, ws};
  const HandGeometry& h = model.hand;
  c.ca = static_cast<float>(std::cos(angle));
  c.sa = static_cast<float>(std::sin(angle));
  c.ex = std::cos(angle) * frame.col(0) + std::sin(angle) * frame.col(1);
  c.ey = -std::sin(angle) * frame.col(0) + std::cos(angle) * frame.col(1);
  c.ez = frame.col(2);
  c.ps = cloud.point(sample);
  c.W = model.open;
  c.t = h.finger_thickness;
  c.hz = 0.5 * h.finger_width;
  c.D = h.finger_depth;
  c.clr = params.clearance;
  c.s_lo = h.pad_tip_inset + params.min_insertion;
  // The sample no deeper than the palm face (the palm check decides); without centring, the
  // sample stays on the pad (the placement before pad centring).
  c.s_hi = params.centre_on_pads ? c.D : h.pad_tip_inset + h.pad_length;
  c.K = params.finger_placements;
  c.dc = c.K > 1 ? c.W / (c.K - 1) : 0.0;
  c.c0 = c.K > 1 ? -0.5 * c.W : 0.0;
  if (params.use_table) {
    const Eigen::Vector3d up = params.table_plane.head<3>();
    const double norm = up.norm();
    c.tl.h0 = (up.dot(c.ps) + params.table_plane[3]) / norm;
    c.tl.na = up.dot(c.ex) / norm;
    c.tl.nb = up.dot(c.ey) / norm;
    c.tl.nc = up.dot(c.ez) / norm;
    c.low_boxes = lowestCorner(c.tl, model.boxes, model.tip);
  }
  return c;
}

// The finger band turned into the candidate's frame (ws.bx/by/bz, with each point's radius).
void turnBand(const CandidateHand& c) {
  Workspace& ws = c.ws;
  const std::size_t nb = ws.band.size();
  ws.bx.resize(nb);
  ws.by.resize(nb);
  ws.bz.resize(nb);
  ws.br.resize(nb);
  for (std::size_t j = 0; j < nb; ++j) {
    const int i = ws.band[j];
    ws.bx[j] = c.ca * ws.x0[i] + c.sa * ws.y0[i];
    ws.by[j] = -c.sa * ws.x0[i] + c.ca * ws.y0[i];
    ws.bz[j] = ws.z0[i];
    ws.br[j] = c.cloud.r[i];
  }
}

// 1. Fingers, open at the full stroke, swept along the approach: a point in a finger column
// limits the fingertip to stop `e` short of it, so the deepest insertion at an offset is the
// minimum over the points in its two columns (closed form, no stepping). Each point (widened by
// its e) marks the bins along the closing axis it covers with its limit; a column takes the
// minimum over the bins it touches, so binning can only make the test stricter (by <= 1 bin).
// The deepest insertion of each placement goes to ws.limit.
void sweepFingers(const CandidateHand& c) {
  Workspace& ws = c.ws;
  const double bin = c.params.closing_bin, y0 = -(c.W + c.t + bin);
  const int n_bins = static_cast<int>(std::ceil(-2.0 * y0 / bin)) + 1;
  const double inv_bin = 1.0 / bin;
  ws.bins.assign(static_cast<std::size_t>(n_bins), kInf);
  for (std::size_t j = 0; j < ws.band.size(); ++j) {
    const double e = c.clr + ws.br[j];
    const double lim = ws.bx[j] - e;
    if (lim >= c.s_hi || std::abs(ws.bz[j]) > c.hz + e) continue;
    const int k0 = std::max(0, static_cast<int>((ws.by[j] - e - y0) * inv_bin));
    const int k1 = std::min(n_bins - 1, static_cast<int>((ws.by[j] + e - y0) * inv_bin));
    for (int k = k0; k <= k1; ++k) ws.bins[k] = std::min(ws.bins[k], lim);
  }
  ws.limit.assign(static_cast<std::size_t>(c.K), kInf);
  auto columnMin = [&](double lo, double hi) {
    const int k0 = std::max(0, static_cast<int>(std::floor((lo - y0) * inv_bin)));
    const int k1 = std::min(n_bins - 1, static_cast<int>(std::floor((hi - y0) * inv_bin)));
    double m = kInf;
    for (int k = k0; k <= k1; ++k) m = std::min(m, ws.bins[k]);
    return m;
  };
  const double W = c.W, t = c.t;
  for (int k = 0; k < c.K; ++k) {
    const double off = c.c0 + k * c.dc;
    ws.limit[k] = std::min(columnMin(off + 0.5 * W, off + 0.5 * W + t),   // right finger
                           columnMin(off - 0.5 * W - t, off - 0.5 * W));  // left finger
  }
}

// 2. Offset: the deepest feasible insertion; among near-ties the middle of the longest run.
// Returns the placement's index, or -1 when no placement is feasible; its depth is ws.depth[k].
int placeFingers(const CandidateHand& c) {
  Workspace& ws = c.ws;
  std::vector<double>& depth = ws.depth;
  depth.assign(static_cast<std::size_t>(c.K), -kInf);
  double best = -kInf;
  for (int k = 0; k < c.K; ++k) {
    double lo = c.s_lo, hi = std::min(ws.limit[k], c.s_hi);
    if (c.params.use_table) tableBounds(c.tl, c.low_boxes, c.c0 + k * c.dc, c.params, lo, hi);
    if (hi >= lo) {
      depth[k] = hi;
      best = std::max(best, hi);
    }
  }
  if (best == -kInf) return -1;
  int run_start = -1, run_len = 0, cur_start = -1, cur_len = 0;
  for (int k = 0; k <= c.K; ++k) {
    const bool in = k < c.K && depth[k] >= best - 0.002;
    if (in) {
      if (cur_len == 0) cur_start = k;
      ++cur_len;
    } else if (cur_len > 0) {
      if (cur_len > run_len) {
        run_len = cur_len;
        run_start = cur_start;
      }
      cur_len = 0;
    }
  }
  return run_start + (run_len - 1) / 2;
}

// Whether band point j lies between the open fingers at offset `off`, over the fingers' length at
// insertion `depth_s`, within `half_z` of the hand-axis plane (each widened by its radius).
bool betweenFingers(const CandidateHand& c, std::size_t j, double off, double depth_s,
                    double half_z) {
  const Workspace& ws = c.ws;
  const double r = ws.br[j];
  return !(std::abs(ws.bz[j]) > half_z + r || ws.bx[j] + r < depth_s - c.D ||
           ws.bx[j] - r > depth_s || std::abs(ws.by[j] - off) >= 0.5 * c.W);
}

// 3. What lies between the open fingers over their length: the closing width and the centre.
Closing closingAt(const CandidateHand& c, double off, double depth_s) {
  const Workspace& ws = c.ws;
  Closing cl;
  for (std::size_t j = 0; j < ws.band.size(); ++j) {
    if (!betweenFingers(c, j, off, depth_s, c.hz)) continue;
    const double r = ws.br[j];
    ++cl.count;
    cl.ymin = std::min(cl.ymin, ws.by[j] - r);
    cl.ymax = std::max(cl.ymax, ws.by[j] + r);
  }
  return cl;
}

// 4. Palm, body and camera swept along the approach with the hand centred at `cy`: the deepest
// insertion they allow, in closed form as for the fingers (points ahead of every box at insertion
// `s` cannot limit an insertion up to s and are skipped).
double boxLimit(const CandidateHand& c, double cy, double s) {
  const HandModel& model = c.model;
  const Workspace& ws = c.ws;
  double front = -kInf;
  for (const HandModel::Box& b : model.boxes) front = std::max(front, b.hi.x() - model.tip);
  double lim = kInf;
  for (std::size_t i = 0; i < c.cloud.size(); ++i) {
    const double e = c.clr + c.cloud.r[i];
    const double x = c.ca * ws.x0[i] + c.sa * ws.y0[i];
    if (x - front - e >= s) continue;  // ahead of every box at this insertion
    const double y = -c.sa * ws.x0[i] + c.ca * ws.y0[i];
    for (const HandModel::Box& b : model.boxes) {
      if (ws.z0[i] < b.lo.z() - e || ws.z0[i] > b.hi.z() + e) continue;
      if (y < cy + b.lo.y() - e || y > cy + b.hi.y() + e) continue;
      lim = std::min(lim, x - (b.hi.x() - model.tip) - e);
    }
  }
  return lim;
}

// The table's bounds on the insertion with the hand centred at `cy` and closed to `width`.
void tableFor(const CandidateHand& c, double cy, double width, double& lo, double& hi) {
  if (!c.params.use_table) return;
  const double xb = c.model.tip - c.D, t = c.t, hz = c.hz;
  const std::vector<HandModel::Box> fingers = {
      {{xb, -0.5 * width - t, -hz}, {c.model.tip, -0.5 * width, hz}},
      {{xb, 0.5 * width, -hz}, {c.model.tip, 0.5 * width + t, hz}}};
  const double low = std::min(c.low_boxes, lowestCorner(c.tl, fingers, c.model.tip));
  tableBounds(c.tl, low, cy, c.params, lo, hi);
}

// Where the hand closes: the insertion, what lies between the jaws, and the jaws' centre and
// width along the closing axis.
struct Jaws {
  double s = 0;
  Closing cl;
  double centre = 0, width = 0;
};

// 3-4. The hand centred on what lies between the fingers at offset `off`, the insertion reduced
// (once) until the palm, body, camera and table allow it. Returns Reject::kNone or why not.
Reject centreHand(const CandidateHand& c, double off, Jaws& jaws) {
  const HandGeometry& h = c.model.hand;
  jaws.cl = closingAt(c, off, jaws.s);
  for (int pass = 0; pass < 2; ++pass) {
    if (jaws.cl.count < c.params.min_closing_points) return Reject::kEmptyClosing;
    jaws.width = jaws.cl.ymax - jaws.cl.ymin;
    if (jaws.width + 2 * c.clr > h.max_width || jaws.width < h.min_width) return Reject::kWidth;
    jaws.centre = 0.5 * (jaws.cl.ymin + jaws.cl.ymax);
    const double box_lim = boxLimit(c, jaws.centre, jaws.s);
    double lo = c.s_lo, hi = std::min(jaws.s, box_lim);
    tableFor(c, jaws.centre, jaws.width + 2 * c.clr, lo, hi);
    if (hi < lo) return box_lim < std::max(c.s_lo, lo) ? Reject::kCollision : Reject::kTable;
    if (hi >= jaws.s - 1e-9) break;            // the centred hand reaches the same depth: done
    if (pass == 1) return Reject::kCollision;  // a second reduction would shift the centre again
    jaws.s = hi;
    jaws.cl = closingAt(c, off, jaws.s);
  }
  return Reject::kNone;
}

// How far the middle of the material between the jaws (along the approach, over the pads' width,
// clipped to the fingers' length) lies ahead of the pad centre at insertion `depth_s`.
double materialOffset(const CandidateHand& c, double off, double depth_s) {
  const Workspace& ws = c.ws;
  double lo = kInf, hi = -kInf;
  for (std::size_t j = 0; j < ws.band.size(); ++j) {
    if (!betweenFingers(c, j, off, depth_s, 0.5 * c.model.hand.pad_width)) continue;
    lo = std::min(lo, static_cast<double>(ws.bx[j]));
    hi = std::max(hi, static_cast<double>(ws.bx[j]));
  }
  if (lo > hi) return 0.0;
  lo = std::max(lo, depth_s - c.D);
  hi = std::min(hi, depth_s);
  return 0.5 * (lo + hi) - (depth_s - c.model.tip);
}

// 4b. Centre the material between the jaws on the pads (docs/tactile_model.md "Grasp depth"):
// the midpoint of its extent along the approach should sit at the pad centre. An object longer
// than the fingers there keeps the deepest insertion (the palm or the fingers stop the hand); a
// shorter one whose material lies behind the pad centre at that depth backs off until it is
// centred. The shallower pose passes every check again (width, palm/body/camera sweep, table); if
// one fails, the deepest is kept.
void centreOnPads(const CandidateHand& c, double off, Jaws& jaws) {
  if (!(c.params.centre_on_pads && materialOffset(c, off, jaws.s) < -1e-4)) return;
  const HandGeometry& h = c.model.hand;
  double lo_s = c.s_lo, hi_s = jaws.s;
  if (materialOffset(c, off, lo_s) < 0) {
    hi_s = lo_s;
  } else {
    for (int it = 0; it < 14; ++it) {  // (D - s_lo) / 2^14: about 3 um
      const double mid = 0.5 * (lo_s + hi_s);
      (materialOffset(c, off, mid) < 0 ? hi_s : lo_s) = mid;
    }
  }
  const double s2 = hi_s;
  const Closing cl2 = closingAt(c, off, s2);
  const double width2 = cl2.ymax - cl2.ymin;
  if (!(cl2.count >= c.params.min_closing_points && width2 + 2 * c.clr <= h.max_width &&
        width2 >= h.min_width)) {
    return;
  }
  const double centre2 = 0.5 * (cl2.ymin + cl2.ymax);
  double lo = c.s_lo, hi = std::min(s2, boxLimit(c, centre2, jaws.s));
  tableFor(c, centre2, width2 + 2 * c.clr, lo, hi);
  if (hi >= s2 - 1e-9 && s2 >= lo) jaws = Jaws{s2, cl2, centre2, width2};
}

// 5. Contacts on the pads and their antipodal quality (GPD's friction-cone test about the
// closing axis, unsigned normals). Both pads must touch; the quality is a score, and a filter
// only when min_antipodal_contacts > 0. Returns Reject::kNone with the quality in `antipodal`.
Reject padContacts(const CandidateHand& c, double off, const Jaws& jaws, double& antipodal) {
  const HandGeometry& h = c.model.hand;
  const Workspace& ws = c.ws;
  const double pad_front = jaws.s - h.pad_tip_inset, pad_back = pad_front - h.pad_length;
  const double cos_cone = std::cos(c.params.friction_cone), cd = c.params.contact_distance;
  int nl = 0, nr = 0, il = 0, ir = 0;
  for (std::size_t j = 0; j < ws.band.size(); ++j) {
    const double r = ws.br[j];
    if (std::abs(ws.bz[j]) > 0.5 * h.pad_width + r || ws.bx[j] + r < pad_back ||
        ws.bx[j] - r > pad_front || std::abs(ws.by[j] - off) >= 0.5 * c.W) {
      continue;
    }
    const bool left = ws.by[j] - r <= jaws.cl.ymin + cd, right = ws.by[j] + r >= jaws.cl.ymax - cd;
    if (!left && !right) continue;
    const bool in_cone = std::abs(c.cloud.normal(ws.band[j]).dot(c.ey)) >= cos_cone;
    if (left) {
      ++nl;
      il += in_cone;
    }
    if (right) {
      ++nr;
      ir += in_cone;
    }
  }
  if (nl == 0 || nr == 0) return Reject::kNoContact;
  if (il < c.params.min_antipodal_contacts || ir < c.params.min_antipodal_contacts) {
    return Reject::kNotAntipodal;
  }
  antipodal = static_cast<double>(il + ir) / static_cast<double>(nl + nr);
  return Reject::kNone;
}

}  // namespace

Candidate evaluateCandidate(const PreparedCloud& cloud, int sample, const Eigen::Matrix3d& frame,
                            double angle, const HandModel& model, const PoolParams& params,
                            Workspace& ws) {
  Candidate out;
  const CandidateHand c = candidateHand(cloud, sample, frame, angle, model, params, ws);
  turnBand(c);
  sweepFingers(c);
  const int kc = placeFingers(c);
  if (kc < 0) return out;  // kNoPlacement
  const double off = c.c0 + kc * c.dc;
  Jaws jaws;
  jaws.s = ws.depth[kc];
  out.reject = centreHand(c, off, jaws);
  if (out.reject != Reject::kNone) return out;
  centreOnPads(c, off, jaws);
  out.reject = padContacts(c, off, jaws, out.antipodal);
  if (out.reject != Reject::kNone) return out;
  out.width = jaws.width;
  out.frame = Pose::Identity();
  out.frame.linear().col(0) = c.ex;
  out.frame.linear().col(1) = c.ey;
  out.frame.linear().col(2) = c.ez;
  out.frame.translation() = c.ps + c.ex * (jaws.s - model.tip) + c.ey * jaws.centre;
  return out;
}

}  // namespace palpate::detail
