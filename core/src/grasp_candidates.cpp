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

PreparedCloud prepareCloud(const Cloud& object, const PoolParams& params) {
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
  if (params.use_table) {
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
    std::vector<std::pair<std::uint64_t, int>> keyed;
    keyed.reserve(finite.size());
    const double inv = 1.0 / params.voxel;
    for (int i : finite) {
      const Eigen::Vector3d p = pointOf(i);
      keyed.emplace_back(voxelKey(static_cast<long>(std::floor(p.x() * inv)),
                                  static_cast<long>(std::floor(p.y() * inv)),
                                  static_cast<long>(std::floor(p.z() * inv))),
                         i);
    }
    std::sort(keyed.begin(), keyed.end());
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

}  // namespace

Candidate evaluateCandidate(const PreparedCloud& cloud, int sample, const Eigen::Matrix3d& frame,
                            double angle, const HandModel& model, const PoolParams& params,
                            Workspace& ws) {
  Candidate out;
  const HandGeometry& h = model.hand;
  const std::size_t n = cloud.size();
  const std::size_t nb = ws.band.size();
  const float ca = static_cast<float>(std::cos(angle)), sa = static_cast<float>(std::sin(angle));
  ws.bx.resize(nb);
  ws.by.resize(nb);
  ws.bz.resize(nb);
  ws.br.resize(nb);
  for (std::size_t j = 0; j < nb; ++j) {
    const int i = ws.band[j];
    ws.bx[j] = ca * ws.x0[i] + sa * ws.y0[i];
    ws.by[j] = -sa * ws.x0[i] + ca * ws.y0[i];
    ws.bz[j] = ws.z0[i];
    ws.br[j] = cloud.r[i];
  }
  const Eigen::Vector3d ex = std::cos(angle) * frame.col(0) + std::sin(angle) * frame.col(1);
  const Eigen::Vector3d ey = -std::sin(angle) * frame.col(0) + std::cos(angle) * frame.col(1);
  const Eigen::Vector3d ez = frame.col(2);
  const Eigen::Vector3d ps = cloud.point(sample);

  const double W = model.open, t = h.finger_thickness, hz = 0.5 * h.finger_width;
  const double D = h.finger_depth, clr = params.clearance;
  const double s_lo = h.pad_tip_inset + params.min_insertion;  // fingertip depth past the sample
  // The sample no deeper than the palm face (the palm check decides); without centring, the
  // sample stays on the pad (the placement before pad centring).
  const double s_hi = params.centre_on_pads ? D : h.pad_tip_inset + h.pad_length;
  const int K = params.finger_placements;
  const double dc = K > 1 ? W / (K - 1) : 0.0, c0 = K > 1 ? -0.5 * W : 0.0;

  // 1. Fingers, open at the full stroke, swept along the approach: a point in a finger column
  // limits the fingertip to stop `e` short of it, so the deepest insertion at an offset is the
  // minimum over the points in its two columns (closed form, no stepping). Each point (widened by
  // its e) marks the bins along the closing axis it covers with its limit; a column takes the
  // minimum over the bins it touches, so binning can only make the test stricter (by <= 1 bin).
  const double bin = params.closing_bin, y0 = -(W + t + bin);
  const int n_bins = static_cast<int>(std::ceil(-2.0 * y0 / bin)) + 1;
  const double inv_bin = 1.0 / bin;
  ws.bins.assign(static_cast<std::size_t>(n_bins), kInf);
  for (std::size_t j = 0; j < nb; ++j) {
    const double e = clr + ws.br[j];
    const double lim = ws.bx[j] - e;
    if (lim >= s_hi || std::abs(ws.bz[j]) > hz + e) continue;
    const int k0 = std::max(0, static_cast<int>((ws.by[j] - e - y0) * inv_bin));
    const int k1 = std::min(n_bins - 1, static_cast<int>((ws.by[j] + e - y0) * inv_bin));
    for (int k = k0; k <= k1; ++k) ws.bins[k] = std::min(ws.bins[k], lim);
  }
  ws.limit.assign(static_cast<std::size_t>(K), kInf);
  auto columnMin = [&](double lo, double hi) {
    const int k0 = std::max(0, static_cast<int>(std::floor((lo - y0) * inv_bin)));
    const int k1 = std::min(n_bins - 1, static_cast<int>(std::floor((hi - y0) * inv_bin)));
    double m = kInf;
    for (int k = k0; k <= k1; ++k) m = std::min(m, ws.bins[k]);
    return m;
  };
  for (int k = 0; k < K; ++k) {
    const double c = c0 + k * dc;
    ws.limit[k] = std::min(columnMin(c + 0.5 * W, c + 0.5 * W + t),   // right finger
                           columnMin(c - 0.5 * W - t, c - 0.5 * W));  // left finger
  }

  TableLine tl;
  if (params.use_table) {
    const Eigen::Vector3d up = params.table_plane.head<3>();
    const double norm = up.norm();
    tl.h0 = (up.dot(ps) + params.table_plane[3]) / norm;
    tl.na = up.dot(ex) / norm;
    tl.nb = up.dot(ey) / norm;
    tl.nc = up.dot(ez) / norm;
  }

  // 2. Offset: the deepest feasible insertion; among near-ties the middle of the longest run.
  std::vector<double>& depth = ws.depth;
  depth.assign(static_cast<std::size_t>(K), -kInf);
  double best = -kInf;
  const double low_boxes = params.use_table ? lowestCorner(tl, model.boxes, model.tip) : 0.0;
  for (int k = 0; k < K; ++k) {
    double lo = s_lo, hi = std::min(ws.limit[k], s_hi);
    if (params.use_table) tableBounds(tl, low_boxes, c0 + k * dc, params, lo, hi);
    if (hi >= lo) {
      depth[k] = hi;
      best = std::max(best, hi);
    }
  }
  if (best == -kInf) return out;  // kNoPlacement
  int run_start = -1, run_len = 0, cur_start = -1, cur_len = 0;
  for (int k = 0; k <= K; ++k) {
    const bool in = k < K && depth[k] >= best - 0.002;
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
  const int kc = run_start + (run_len - 1) / 2;
  const double c = c0 + kc * dc;
  double s = depth[kc];

  // 3. What lies between the open fingers over their length: the closing width and the centre.
  auto closing = [&](double depth_s) {
    Closing cl;
    for (std::size_t j = 0; j < nb; ++j) {
      const double r = ws.br[j];
      if (std::abs(ws.bz[j]) > hz + r || ws.bx[j] + r < depth_s - D || ws.bx[j] - r > depth_s ||
          std::abs(ws.by[j] - c) >= 0.5 * W) {
        continue;
      }
      ++cl.count;
      cl.ymin = std::min(cl.ymin, ws.by[j] - r);
      cl.ymax = std::max(cl.ymax, ws.by[j] + r);
    }
    return cl;
  };
  // 4. Palm, body and camera swept along the approach with the hand centred on the object: the
  // deepest insertion they allow, in closed form as for the fingers.
  auto boxLimit = [&](double cy) {
    double front = -kInf;
    for (const HandModel::Box& b : model.boxes) front = std::max(front, b.hi.x() - model.tip);
    double lim = kInf;
    for (std::size_t i = 0; i < n; ++i) {
      const double e = clr + cloud.r[i];
      const double x = ca * ws.x0[i] + sa * ws.y0[i];
      if (x - front - e >= s) continue;  // ahead of every box at this insertion
      const double y = -sa * ws.x0[i] + ca * ws.y0[i];
      for (const HandModel::Box& b : model.boxes) {
        if (ws.z0[i] < b.lo.z() - e || ws.z0[i] > b.hi.z() + e) continue;
        if (y < cy + b.lo.y() - e || y > cy + b.hi.y() + e) continue;
        lim = std::min(lim, x - (b.hi.x() - model.tip) - e);
      }
    }
    return lim;
  };
  auto tableFor = [&](double cy, double width, double& lo, double& hi) {
    if (!params.use_table) return;
    const double xb = model.tip - D;
    const std::vector<HandModel::Box> fingers = {
        {{xb, -0.5 * width - t, -hz}, {model.tip, -0.5 * width, hz}},
        {{xb, 0.5 * width, -hz}, {model.tip, 0.5 * width + t, hz}}};
    const double low = std::min(low_boxes, lowestCorner(tl, fingers, model.tip));
    tableBounds(tl, low, cy, params, lo, hi);
  };

  Closing cl = closing(s);
  double centre = 0, width = 0;
  for (int pass = 0; pass < 2; ++pass) {
    if (cl.count < params.min_closing_points) {
      out.reject = Reject::kEmptyClosing;
      return out;
    }
    width = cl.ymax - cl.ymin;
    if (width + 2 * clr > h.max_width || width < h.min_width) {
      out.reject = Reject::kWidth;
      return out;
    }
    centre = 0.5 * (cl.ymin + cl.ymax);
    const double box_lim = boxLimit(centre);
    double lo = s_lo, hi = std::min(s, box_lim);
    tableFor(centre, width + 2 * clr, lo, hi);
    if (hi < lo) {
      out.reject = box_lim < std::max(s_lo, lo) ? Reject::kCollision : Reject::kTable;
      return out;
    }
    if (hi >= s - 1e-9) break;  // the centred hand reaches the same depth: done
    if (pass == 1) {            // a second reduction would shift the centre again
      out.reject = Reject::kCollision;
      return out;
    }
    s = hi;
    cl = closing(s);
  }

  // 4b. Centre the material between the jaws on the pads (docs/tactile_model.md "Grasp depth"):
  // the midpoint of its extent along the approach (over the pads' width, clipped to the fingers'
  // length) should sit at the pad centre. An object longer than the fingers there keeps the
  // deepest insertion (the palm or the fingers stop the hand); a shorter one whose material lies
  // behind the pad centre at that depth backs off until it is centred. The shallower pose passes
  // every check again (width, palm/body/camera sweep, table); if one fails, the deepest is kept.
  auto materialOffset = [&](double depth_s) {
    const double hw = 0.5 * h.pad_width;
    double lo = kInf, hi = -kInf;
    for (std::size_t j = 0; j < nb; ++j) {
      const double r = ws.br[j];
      if (std::abs(ws.bz[j]) > hw + r || ws.bx[j] + r < depth_s - D || ws.bx[j] - r > depth_s ||
          std::abs(ws.by[j] - c) >= 0.5 * W) {
        continue;
      }
      lo = std::min(lo, static_cast<double>(ws.bx[j]));
      hi = std::max(hi, static_cast<double>(ws.bx[j]));
    }
    if (lo > hi) return 0.0;
    lo = std::max(lo, depth_s - D);
    hi = std::min(hi, depth_s);
    return 0.5 * (lo + hi) - (depth_s - model.tip);
  };
  if (params.centre_on_pads && materialOffset(s) < -1e-4) {
    double lo_s = s_lo, hi_s = s;
    if (materialOffset(lo_s) < 0) {
      hi_s = lo_s;
    } else {
      for (int it = 0; it < 14; ++it) {  // (D - s_lo) / 2^14: about 3 um
        const double mid = 0.5 * (lo_s + hi_s);
        (materialOffset(mid) < 0 ? hi_s : lo_s) = mid;
      }
    }
    const double s2 = hi_s;
    const Closing cl2 = closing(s2);
    const double width2 = cl2.ymax - cl2.ymin;
    if (cl2.count >= params.min_closing_points && width2 + 2 * clr <= h.max_width &&
        width2 >= h.min_width) {
      const double centre2 = 0.5 * (cl2.ymin + cl2.ymax);
      double lo = s_lo, hi = std::min(s2, boxLimit(centre2));
      tableFor(centre2, width2 + 2 * clr, lo, hi);
      if (hi >= s2 - 1e-9 && s2 >= lo) {
        s = s2;
        cl = cl2;
        width = width2;
        centre = centre2;
      }
    }
  }

  // 5. Contacts on the pads and their antipodal quality (GPD's friction-cone test about the
  // closing axis, unsigned normals). Both pads must touch; the quality is a score, and a filter
  // only when min_antipodal_contacts > 0.
  const double pad_front = s - h.pad_tip_inset, pad_back = pad_front - h.pad_length;
  const double cos_cone = std::cos(params.friction_cone), cd = params.contact_distance;
  int nl = 0, nr = 0, il = 0, ir = 0;
  for (std::size_t j = 0; j < nb; ++j) {
    const double r = ws.br[j];
    if (std::abs(ws.bz[j]) > 0.5 * h.pad_width + r || ws.bx[j] + r < pad_back ||
        ws.bx[j] - r > pad_front || std::abs(ws.by[j] - c) >= 0.5 * W) {
      continue;
    }
    const bool left = ws.by[j] - r <= cl.ymin + cd, right = ws.by[j] + r >= cl.ymax - cd;
    if (!left && !right) continue;
    const bool in_cone = std::abs(cloud.normal(ws.band[j]).dot(ey)) >= cos_cone;
    if (left) {
      ++nl;
      il += in_cone;
    }
    if (right) {
      ++nr;
      ir += in_cone;
    }
  }
  if (nl == 0 || nr == 0) {
    out.reject = Reject::kNoContact;
    return out;
  }
  if (il < params.min_antipodal_contacts || ir < params.min_antipodal_contacts) {
    out.reject = Reject::kNotAntipodal;
    return out;
  }
  out.reject = Reject::kNone;
  out.width = width;
  out.antipodal = static_cast<double>(il + ir) / static_cast<double>(nl + nr);
  out.frame = Pose::Identity();
  out.frame.linear().col(0) = ex;
  out.frame.linear().col(1) = ey;
  out.frame.linear().col(2) = ez;
  out.frame.translation() = ps + ex * (s - model.tip) + ey * centre;
  return out;
}

}  // namespace palpate::detail
