#include "palpate/study/sim/fake_backend.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <sstream>
#include <thread>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "study_util.h"

namespace palpate::study {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Library-independent draws from the raw 64-bit output (std distributions are
// implementation-defined, and a stored study must replay the same on every machine).
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }
double uniform(std::mt19937_64& rng, double lo, double hi) { return lo + (hi - lo) * unit(rng); }
double gauss(std::mt19937_64& rng) {
  const double u1 = std::max(unit(rng), 1e-300), u2 = unit(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& v) {
  const Eigen::Vector3d a =
      std::abs(v.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
  return v.cross(a).normalized();
}

double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace

const std::vector<BackendParamSpec>& fakeBackendParamSpecs() {
  static const std::vector<BackendParamSpec> specs{
      {"fake_latency_ms", "sleep per step and probe (ms)", true, 0.0, 60000.0},
      {"fake_fault_rate", "probability that a probe faults", true, 0.0, 1.0},
      {"fake_pool_size", "grasps per pool", true, 10.0, 100000.0},
      {"fake_cloud_points", "mesh samples per capture", true, 100.0, 1e7}};
  return specs;
}

FakeBackendParams fakeBackendParams(const nlohmann::json& j) {
  FakeBackendParams p;
  auto number = [&](const char* key, double& out) {
    if (!j.contains(key)) return;
    const auto& specs = fakeBackendParamSpecs();
    const BackendParamSpec& s = *std::find_if(
        specs.begin(), specs.end(), [&](const BackendParamSpec& x) { return x.key == key; });
    if (!j[key].is_number() || !(j[key].get<double>() >= s.min && j[key].get<double>() <= s.max)) {
      std::ostringstream os;
      os << "backend_params." << key << " must be a number in [" << s.min << ", " << s.max << "] ("
         << s.description << "), got " << j[key].dump().substr(0, 60);
      throw Error(os.str());
    }
    out = j[key].get<double>();
  };
  double pool = p.pool_size, points = p.cloud_points;
  number("fake_latency_ms", p.latency_ms);
  number("fake_fault_rate", p.fault_rate);
  number("fake_pool_size", pool);
  number("fake_cloud_points", points);
  p.pool_size = static_cast<int>(pool);
  p.cloud_points = static_cast<int>(points);
  return p;
}

FakeTrialBackend::FakeTrialBackend(const FakeBackendParams& params) : params_(params) {}

nlohmann::json FakeTrialBackend::provenance() const {
  return {{"kind", "fake (synthetic data, not the paper's method)"},
          {"latency_ms", params_.latency_ms},
          {"fault_rate", params_.fault_rate},
          {"pool_size", params_.pool_size},
          {"cloud_points", params_.cloud_points}};
}

void FakeTrialBackend::sleep() const {
  if (params_.latency_ms > 0) {
    std::this_thread::sleep_for(
        std::chrono::microseconds(static_cast<long long>(params_.latency_ms * 1000.0)));
  }
}

CaptureResult FakeTrialBackend::capture(const CaptureRequest& request) {
  sleep();
  PALPATE_CHECK(request.object, "capture request without an object");
  const ObjectSpec& obj = *request.object;
  CaptureResult out;
  out.base_from_camera = Pose::Identity();
  if (obj.capture.rfind("file:", 0) == 0) {
    out.cloud = loadCloud(obj.capture.substr(5)).cloud;
    out.source = obj.capture;
    return out;
  }
  if (obj.capture == "camera") {
    throw Error("object '" + obj.name +
                "' is captured by the real camera, which the fake "
                "backend does not have; use capture: sim (with a mesh) or file:PATH");
  }
  auto& mesh = meshes_[obj.mesh];
  if (!mesh) mesh = std::make_shared<const Mesh>(loadMesh(obj.mesh));
  MeshSampling sampling;
  sampling.points = static_cast<std::size_t>(params_.cloud_points);
  sampling.seed = request.seed;
  const CloudPtr model = sampleMesh(*mesh, sampling);
  // Rest the model on the table: yaw and offset from the trial's pose, lowest point at its z.
  double min_z = std::numeric_limits<double>::infinity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : model->points) {
    min_z = std::min<double>(min_z, p.z);
    centre += p.getVector3fMap().cast<double>();
  }
  centre /= static_cast<double>(std::max<std::size_t>(model->size(), 1));
  Pose place = request.base_from_object;
  place = place * Eigen::Translation3d(-centre.x(), -centre.y(), -min_z);
  const Eigen::Vector3d camera =
      request.base_from_object.translation() + Eigen::Vector3d(0.0, 0.30, 0.45);
  std::mt19937_64 rng(request.seed ^ 0x5eedULL);
  out.cloud.reset(new Cloud);
  for (const auto& p : model->points) {
    const Eigen::Vector3d x = place * p.getVector3fMap().cast<double>();
    const Eigen::Vector3d n = place.linear() * p.getNormalVector3fMap().cast<double>();
    if (n.allFinite() && n.dot(camera - x) <= 0.0) continue;  // facing away from the camera
    PointT q = p;
    const Eigen::Vector3d noisy = x + 0.001 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    q.getVector3fMap() = noisy.cast<float>();
    q.getNormalVector3fMap() = n.cast<float>();
    out.cloud->push_back(q);
  }
  Pose cam = Pose::Identity();
  cam.translation() = camera;
  out.base_from_camera = cam;
  out.source = "fake-sim:" + obj.mesh;
  return out;
}

GraspPool FakeTrialBackend::computePool(const CaptureResult& capture, std::uint64_t seed) {
  sleep();
  const Cloud& cloud = *capture.cloud;
  PALPATE_CHECK(!cloud.empty(), "fake pool on an empty cloud");
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : cloud.points) centroid += p.getVector3fMap().cast<double>();
  centroid /= static_cast<double>(cloud.size());
  std::mt19937_64 rng(seed);
  GraspPool pool;
  for (int i = 0; i < params_.pool_size; ++i) {
    const auto& p = cloud.points[rng() % cloud.size()];
    const Eigen::Vector3d x = p.getVector3fMap().cast<double>();
    Eigen::Vector3d n = p.getNormalVector3fMap().cast<double>();
    if (!n.allFinite() || n.norm() < 1e-6) n = x - centroid;
    if (n.norm() < 1e-9) n = Eigen::Vector3d::UnitZ();
    n.normalize();
    const Eigen::Vector3d tilt_axis = anyPerpendicular(n);
    const Eigen::Vector3d approach =
        Eigen::AngleAxisd(uniform(rng, -M_PI / 6, M_PI / 6), tilt_axis) * (-n);
    const Eigen::Vector3d closing =
        Eigen::AngleAxisd(uniform(rng, 0.0, 2.0 * M_PI), approach) * anyPerpendicular(approach);
    Grasp g;
    g.id = i;
    g.frame = graspFrame(x + approach * uniform(rng, 0.005, 0.02), approach, closing);
    g.width = uniform(rng, 0.010, 0.050);
    g.scores.approach_angle =
        std::acos(std::clamp(approach.dot(-Eigen::Vector3d::UnitZ()), -1.0, 1.0));
    g.scores.antipodal = uniform(rng, 0.3, 1.0);
    g.scores.config_distance = uniform(rng, 0.5, 3.0);
    g.scores.score = g.scores.approach_angle + 0.2 * g.scores.config_distance;
    g.reachable = unit(rng) > 0.05;
    g.source = GraspSource::kPool;
    pool.grasps.push_back(g);
  }
  pool.stats.sampled = static_cast<std::size_t>(params_.pool_size) * 8;
  pool.stats.feasible = static_cast<std::size_t>(params_.pool_size);
  pool.stats.kept = pool.grasps.size();
  pool.stats.time_ms = 0.0;  // not measured: the store must be equal across replays
  return pool;
}

AlgorithmSelection FakeTrialBackend::selectAlgorithm(const CaptureResult& capture,
                                                     const GraspPool& pool) {
  sleep();
  // Seeded by the pool's content, so the same pool always gives the same set.
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (const auto& g : pool.grasps) {
    const Eigen::Vector3d p = g.position();
    h = detail::fnv1a64(&g.id, sizeof g.id, h);
    h = detail::fnv1a64(p.data(), sizeof(double) * 3, h);
  }
  std::mt19937_64 rng(h);
  const Cloud& cloud = *capture.cloud;
  const int seeds = 1 + static_cast<int>(rng() % 3);
  AlgorithmSelection sel;
  nlohmann::json salient = nlohmann::json::array();
  for (int s = 0; s < seeds; ++s) {
    const auto& p = cloud.points[rng() % cloud.size()];
    const Eigen::Vector3d x = p.getVector3fMap().cast<double>();
    salient.push_back({x.x(), x.y(), x.z()});
    std::vector<std::pair<double, int>> near;
    for (const auto& g : pool.grasps) near.emplace_back((g.position() - x).norm(), g.id);
    std::stable_sort(near.begin(), near.end());
    for (int k = 0, added = 0; k < static_cast<int>(near.size()) && added < 3; ++k) {
      if (std::find(sel.grasp_ids.begin(), sel.grasp_ids.end(), near[k].second) ==
          sel.grasp_ids.end()) {
        sel.grasp_ids.push_back(near[k].second);
        ++added;
      }
    }
  }
  sel.details = {{"fake", true}, {"salient_points", salient}};
  return sel;
}

ProbeResult FakeTrialBackend::probe(const CaptureResult&, const Grasp& grasp, std::uint64_t seed) {
  sleep();
  std::mt19937_64 rng(seed);
  ProbeResult r;
  r.grasp_id = grasp.id;
  if (unit(rng) < params_.fault_rate) {
    r.ok = false;
    r.fault = "fake gripper: object slipped";
    r.fault_step = "squeeze";
    r.width_m = kNaN;
    return r;
  }
  r.width_m = grasp.width * 0.9;
  const Eigen::Vector3d x = grasp.position();
  const PadGeometry geometry;
  for (int pad = 0; pad < 2; ++pad) {
    PadObservation& rec = r.pads[pad];
    const double cr = uniform(rng, 2.0, 7.0), cc = uniform(rng, 4.0, 13.0);
    const double sigma = uniform(rng, 1.5, 4.0), peak = uniform(rng, 5.0, 30.0);
    const double ripple = 200.0 * (x.x() + x.y() + x.z()) + pad;
    for (int row = 0; row < geometry.rows; ++row) {
      for (int col = 0; col < geometry.cols; ++col) {
        const double d2 = (row - cr) * (row - cr) + (col - cc) * (col - cc);
        double v = peak * std::exp(-d2 / (2 * sigma * sigma)) *
                   (1.0 + 0.3 * std::sin(ripple + 0.9 * col + 0.5 * row));
        v = std::clamp(v, 0.0, geometry.max_pressure_kpa);
        rec.pressure_kpa(row, col) = v;
        if (v > 2.0) {
          // The taxel's centre, pushed into 3 mm of foam in proportion to the pressure.
          const Eigen::Vector2d xy = geometry.taxelCentre(row, col);
          rec.contact_points.emplace_back(xy.x(), xy.y(), -0.003 * v / geometry.max_pressure_kpa);
        }
      }
    }
  }
  return r;
}

std::vector<MatchMetrics> FakeTrialBackend::compare(
    const std::vector<Grasp>& reference, const std::vector<ProbeResult>& reference_probes,
    const std::vector<Grasp>& compared, const std::vector<ProbeResult>& compared_probes) {
  if (reference.empty()) throw Error("compare: the reference (human) set is empty");
  auto findProbe = [](const std::vector<ProbeResult>& all, int id) -> const ProbeResult* {
    for (const auto& p : all) {
      if (p.grasp_id == id) return &p;
    }
    return nullptr;
  };
  auto entropy = [](const ProbeResult* p) {
    if (!p || !p->ok) return kNaN;
    double e = 0;
    for (const auto& pad : p->pads) e += std::log2(1.0 + (pad.pressure_kpa.array() > 1.0).count());
    return e / 2.0;
  };
  std::vector<MatchMetrics> out;
  for (const Grasp& g : compared) {
    std::size_t best = 0;
    double best_d = std::numeric_limits<double>::infinity(), best_angle = best_d;
    for (std::size_t i = 0; i < reference.size(); ++i) {
      const double d = (reference[i].position() - g.position()).norm();
      const double a = rotationAngle(reference[i].frame.linear(), g.frame.linear());
      if (d < best_d - 1e-12 || (std::abs(d - best_d) <= 1e-12 && a < best_angle)) {
        best = i;
        best_d = d;
        best_angle = a;
      }
    }
    const Grasp& h = reference[best];
    MatchMetrics m;
    m.grasp_id = g.id;
    m.reference_grasp_id = h.id;
    m.position_error_m = best_d;
    m.orientation_error_geodesic_rad = best_angle;
    const Eigen::Matrix3d flipped =
        g.frame.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
    m.orientation_error_jaw_symmetric_rad =
        std::min(best_angle, rotationAngle(h.frame.linear(), flipped));
    m.orientation_error_phi = best_angle;  // stand-in, see the header
    const ProbeResult* pg = findProbe(compared_probes, g.id);
    const ProbeResult* ph = findProbe(reference_probes, h.id);
    m.entropy_bits = entropy(pg);
    m.reference_entropy_bits = entropy(ph);
    if (!pg || !ph || !pg->ok || !ph->ok) {
      m.cosine_similarity = kNaN;
      m.missing_reason = (!pg || !pg->ok) ? "compared probe faulted or missing"
                                          : "reference probe faulted or missing";
    } else {
      const Eigen::Index n = PadGeometry{}.taxels();
      Eigen::VectorXd a(2 * n), b(a.size());
      a << Eigen::Map<const Eigen::VectorXd>(pg->pads[0].pressure_kpa.data(), n),
          Eigen::Map<const Eigen::VectorXd>(pg->pads[1].pressure_kpa.data(), n);
      b << Eigen::Map<const Eigen::VectorXd>(ph->pads[0].pressure_kpa.data(), n),
          Eigen::Map<const Eigen::VectorXd>(ph->pads[1].pressure_kpa.data(), n);
      const double na = a.norm(), nb = b.norm();
      m.cosine_similarity = (na > 0 && nb > 0) ? a.dot(b) / (na * nb) : kNaN;
      if (!(na > 0 && nb > 0)) m.missing_reason = "a probe touched nothing";
    }
    out.push_back(m);
  }
  return out;
}

}  // namespace palpate::study
