#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#ifdef _OPENMP
#include <omp.h>
#endif

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/core/statistics.h"
#include "palpate/core/tactile_descriptor.h"

namespace palpate {
namespace {

double flat(double, double) { return 0.0005; }
// Ridges across the pad: 1 mm deep, 15 mm period along x.
double ridged(double x, double) { return 0.0005 + 0.0005 * std::cos(2 * M_PI * x / 0.015); }
// A cylinder pressed along y (radius 2 cm).
double cylinder(double x, double) { return 0.001 - x * x / (2 * 0.02); }

PadObservation pad(double (*f)(double, double)) {
  const PadGeometry g;
  PadObservation p;
  p.pressure_kpa = Eigen::MatrixXd::Zero(g.rows, g.cols);
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const Eigen::Vector2d xy = g.taxelCentre(r, c);
      const double z = f(xy.x(), xy.y());
      p.contact_points.emplace_back(xy.x(), xy.y(), z);
      p.pressure_kpa(r, c) = 20000.0 * std::max(z, 0.0);  // 1 mm -> 20 kPa
    }
  return p;
}

ProbeObservation probe(int id, double (*a)(double, double), double (*b)(double, double)) {
  ProbeObservation p;
  p.grasp_id = id;
  p.pads = {pad(a), pad(b)};
  return p;
}

TEST(TactileDescriptor, HasSixHundredSixteenNormalizedBins) {
  const TactileDescriptor d = computeTactileDescriptor(probe(1, ridged, flat));
  ASSERT_TRUE(d.valid());
  EXPECT_EQ(d.values.size(), 616u);
  EXPECT_TRUE(d.missing_reason.empty());
  // PCL normalizes each of the f1, f2, f3 and viewpoint sub-histograms to 100; the distance
  // component is off by default.
  double f1 = 0, vp = 0, dist = 0;
  for (int i = 0; i < 45; ++i) f1 += d.values[i];
  for (int i = 135; i < 180; ++i) dist += d.values[i];
  for (int i = 180; i < 308; ++i) vp += d.values[i];
  EXPECT_NEAR(f1, 100.0, 1.0);
  EXPECT_NEAR(vp, 100.0, 1.0);
  EXPECT_EQ(dist, 0.0);
  EXPECT_TRUE(d.pads[0].contact && d.pads[1].contact);
  EXPECT_LT(d.pads[1].fit.rms_residual, 1e-6);
}

TEST(TactileDescriptor, IdenticalPatchesHaveCosineOne) {
  const TactileDescriptor a = computeTactileDescriptor(probe(1, ridged, cylinder));
  const TactileDescriptor b = computeTactileDescriptor(probe(2, ridged, cylinder));
  EXPECT_NEAR(cosineSimilarity(a.values, b.values), 1.0, 1e-12);
}

TEST(TactileDescriptor, FlatAndRidgedPatchesAreClearlyLessSimilar) {
  const TactileDescriptor f = computeTactileDescriptor(probe(1, flat, flat));
  const TactileDescriptor r = computeTactileDescriptor(probe(2, ridged, ridged));
  const TactileDescriptor c = computeTactileDescriptor(probe(3, cylinder, cylinder));
  const double fr = cosineSimilarity(f.values, r.values);
  const double fc = cosineSimilarity(f.values, c.values);
  const double rc = cosineSimilarity(r.values, c.values);
  RecordProperty("cos_flat_ridged", std::to_string(fr));
  RecordProperty("cos_flat_cylinder", std::to_string(fc));
  RecordProperty("cos_ridged_cylinder", std::to_string(rc));
  std::cout << "cosine flat/ridged " << fr << ", flat/cylinder " << fc << ", ridged/cylinder " << rc
            << "\n";
  EXPECT_LT(fr, 0.85);  // 0.75 as measured; identical patches give 1
  EXPECT_LT(fc, 0.95);
  EXPECT_GT(fr, 0.0);  // histograms are non-negative
}

TEST(TactileDescriptor, ViewpointIsAboveThePadCentre) {
  // Tilting the flat contact changes the viewpoint component.
  TactileDescriptorParams p;
  const TactileDescriptor a = computeTactileDescriptor(probe(1, flat, flat), p);
  p.viewpoint_height = 0.01;
  const TactileDescriptor b = computeTactileDescriptor(probe(1, flat, flat), p);
  EXPECT_NEAR(cosineSimilarity(a.values, b.values), 1.0, 1e-9);  // flat: normals all +z
  ProbeObservation tilted = probe(1, flat, flat);
  for (auto& q : tilted.pads[0].contact_points) q.z() += 0.3 * q.x();
  TactileDescriptorParams d;
  const TactileDescriptor t = computeTactileDescriptor(tilted, d);
  EXPECT_LT(cosineSimilarity(a.values, t.values), 0.99);
}

TEST(TactileDescriptor, ProbeWithoutContactHasNoDescriptor) {
  ProbeObservation none = probe(7, flat, flat);
  none.pads[0].contact_points.clear();
  none.pads[0].pressure_kpa.setZero();
  const TactileDescriptor d = computeTactileDescriptor(none);
  EXPECT_FALSE(d.valid());
  EXPECT_TRUE(d.values.empty());
  EXPECT_NE(d.missing_reason.find("pad 0"), std::string::npos);
  EXPECT_FALSE(d.pads[0].contact);
  EXPECT_TRUE(d.pads[1].contact);
  none.pads[1].contact_points.clear();  // below min_contact_points = 1
  const TactileDescriptor e = computeTactileDescriptor(none);
  EXPECT_FALSE(e.valid());
  EXPECT_NE(e.missing_reason.find("pad 1"), std::string::npos);
}

TEST(TactileDescriptor, ContactBoundsSamplingFocusesOnTheContact) {
  ProbeObservation small = probe(1, cylinder, cylinder);
  for (auto& pd : small.pads) {
    std::vector<Eigen::Vector3d> keep;
    for (const auto& q : pd.contact_points)
      if (std::abs(q.x()) < 0.008) keep.push_back(q);
    pd.contact_points = keep;
  }
  TactileDescriptorParams bounds;
  bounds.sample_contact_bounds = true;
  const TactileDescriptor whole = computeTactileDescriptor(small);
  const TactileDescriptor focused = computeTactileDescriptor(small, bounds);
  ASSERT_TRUE(whole.valid() && focused.valid());
  EXPECT_LT(cosineSimilarity(whole.values, focused.values), 0.999);
}

TEST(TactileDescriptor, ManyProbesGiveTheSameResultWithAnyThreadCount) {
  std::vector<ProbeObservation> probes;
  for (int i = 0; i < 8; ++i) probes.push_back(probe(i, i % 2 ? ridged : cylinder, flat));
  const auto many = computeTactileDescriptors(probes);
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
#endif
  const auto one = computeTactileDescriptors(probes);
#ifdef _OPENMP
  omp_set_num_threads(threads);
#endif
  ASSERT_EQ(many.size(), one.size());
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(many[i].grasp_id, static_cast<int>(i));
    EXPECT_EQ(many[i].values, one[i].values);
  }
}

TEST(TactileDescriptor, BadInputThrows) {
  EXPECT_THROW(cosineSimilarity({1, 2}, {1, 2, 3}), Error);
  EXPECT_THROW(cosineSimilarity({}, {}), Error);
  EXPECT_THROW(cosineSimilarity({0, 0}, {1, 2}), Error);
  EXPECT_THROW(cosineSimilarity({std::nan(""), 1}, {1, 2}), Error);
  ProbeObservation wrong = probe(1, flat, flat);
  wrong.pads[1].pressure_kpa = Eigen::MatrixXd::Zero(18, 10);
  EXPECT_THROW(computeTactileDescriptor(wrong), Error);
  ProbeObservation nan_point = probe(1, flat, flat);
  nan_point.pads[0].contact_points[4].x() = std::nan("");
  EXPECT_THROW(computeTactileDescriptor(nan_point), Error);
  EXPECT_THROW(computeTactileDescriptors({probe(1, flat, flat), nan_point}), Error);
  TactileDescriptorParams bad;
  bad.grid_x = 1;
  EXPECT_THROW(computeTactileDescriptor(probe(1, flat, flat), bad), Error);
  EXPECT_THROW(computeVfh(pcl::PointCloud<pcl::PointNormal>(), Eigen::Vector3f(0, 0, 0.1f)), Error);
  EXPECT_NEAR(cosineSimilarity({1, 0}, {-1, 0}), -1.0, 1e-15);
}

// Real geometry: a pad pressed 2 mm into YCB meshes (the bundled cracker box and tennis ball).
// Contact points are the mesh samples inside the pad's footprint that the pressed pad reaches,
// at their penetration depth; pressure is 15 kPa per mm of penetration. The figures printed are
// the distribution reported for the issue; the assertion is the ordering that must hold.
namespace real {

std::vector<ProbeObservation> pressOn(const std::string& file, std::size_t samples, int probes,
                                      std::uint64_t seed) {
  const Mesh mesh = loadMesh(std::string(PALPATE_SAMPLES) + "/objects/ycb/" + file);
  MeshSampling ms;
  ms.points = samples;
  ms.seed = seed;
  const CloudPtr cloud = sampleMesh(mesh, ms);
  const PadGeometry g;
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, cloud->size() - 1);
  std::uniform_real_distribution<double> turn(-M_PI, M_PI);
  std::vector<ProbeObservation> out;
  while (static_cast<int>(out.size()) < probes) {
    const PointT& s = (*cloud)[pick(rng)];
    const Eigen::Vector3d p0 = s.getVector3fMap().cast<double>();
    const Eigen::Vector3d n = s.getNormalVector3fMap().cast<double>().normalized();
    if (!n.allFinite()) continue;
    // Pad frame: z towards the object (-n), x at a random angle about it.
    const Eigen::Vector3d z = -n;
    Eigen::Vector3d x = z.unitOrthogonal();
    x = Eigen::AngleAxisd(turn(rng), z) * x;
    const Eigen::Vector3d y = z.cross(x);
    ProbeObservation probe;
    probe.grasp_id = static_cast<int>(out.size());
    std::vector<Eigen::Vector3d> local;
    double top = -1e9;  // most protruding height towards the pad (m)
    for (const PointT& q : cloud->points) {
      const Eigen::Vector3d d = q.getVector3fMap().cast<double>() - p0;
      const Eigen::Vector3d u(d.dot(x), d.dot(y), d.dot(n));  // u.z: out of the object
      if (std::abs(u.x()) > 0.5 * g.length || std::abs(u.y()) > 0.5 * g.width) continue;
      if (u.z() < -0.01 || q.getNormalVector3fMap().cast<double>().dot(n) < 0.0) continue;
      local.push_back(u);
      top = std::max(top, u.z());
    }
    for (auto& pad : probe.pads) {
      pad.pressure_kpa = Eigen::MatrixXd::Zero(g.rows, g.cols);
      for (const Eigen::Vector3d& u : local) {
        const double h = u.z() - (top - 0.002);  // penetration of a pad pressed 2 mm in
        if (h <= 0.0) continue;
        pad.contact_points.emplace_back(u.x(), u.y(), h);
        const int c =
            std::clamp(static_cast<int>((u.x() + 0.5 * g.length) / g.pitchX()), 0, g.cols - 1);
        const int r =
            std::clamp(static_cast<int>((u.y() + 0.5 * g.width) / g.pitchY()), 0, g.rows - 1);
        pad.pressure_kpa(r, c) = std::max(pad.pressure_kpa(r, c), std::min(15000.0 * h, 34.47));
      }
    }
    out.push_back(probe);
  }
  return out;
}

Summary pairwise(const std::vector<TactileDescriptor>& a, const std::vector<TactileDescriptor>& b,
                 bool same) {
  std::vector<double> c;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = same ? i + 1 : 0; j < b.size(); ++j)
      if (a[i].valid() && b[j].valid()) c.push_back(cosineSimilarity(a[i].values, b[j].values));
  return summarize(c);
}

}  // namespace real

TEST(TactileDescriptor, RealMeshContactsSeparateABoxFromABall) {
  const auto box = computeTactileDescriptors(real::pressOn("003_cracker_box.ply", 150000, 12, 1));
  const auto ball = computeTactileDescriptors(real::pressOn("056_tennis_ball.ply", 30000, 12, 2));
  const Summary bb = real::pairwise(box, box, true);
  const Summary tt = real::pairwise(ball, ball, true);
  const Summary bt = real::pairwise(box, ball, false);
  std::cout << std::fixed << std::setprecision(3) << "cosine box/box " << bb.mean << " +- " << bb.sd
            << " (n " << bb.n << "), ball/ball " << tt.mean << " +- " << tt.sd << " (n " << tt.n
            << "), box/ball " << bt.mean << " +- " << bt.sd << " (n " << bt.n << ")\n";
  ASSERT_GT(bb.n, 20u);
  ASSERT_GT(tt.n, 20u);
  EXPECT_GT(tt.mean, bt.mean + 0.05);  // a ball looks like a ball wherever it is pressed
  EXPECT_GT(bb.mean, bt.mean);
}

}  // namespace
}  // namespace palpate
