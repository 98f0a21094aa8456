#include <cmath>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "palpate/core/error.h"
#include "palpate/study/analysis.h"
#include "palpate/study/backend_registry.h"
#include "palpate/core/method_params.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/study/sim/sim_backend.h"
#include "palpate/study/sim/simulation_backends.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

using ::testing::HasSubstr;
using testing::TempDir;

std::string simStudyYaml(const std::string& objects, const std::string& backend_params = "") {
  return "palpate_study: 1\n"
         "title: Sim backend test\n"
         "seed: 11\n"
         "backend: sim\n"
         "trials_per_object: 1\n"
         "conditions: [algorithm, random]\n" +
         (backend_params.empty() ? std::string() : "backend_params:\n" + backend_params) +
         "objects:\n" + objects + "participants:\n  - id: P01\n";
}

std::string mugObject() {
  return "  - {name: mug, abbreviation: mug, mesh: " + testing::ycb("025_mug.ply") + "}\n";
}

StudyDefinition definition(const TempDir& dir, const std::string& yaml) {
  return loadStudyDefinition(testing::writeFile(dir / "study.yaml", yaml));
}

CaptureRequest request(const StudyDefinition& def, int attempt = 0) {
  CaptureRequest r;
  r.object = &def.objects[0];
  r.object_index = 0;
  r.trial_index = 0;
  r.base_from_object = objectPose(def, 0, 0);
  r.seed = 99;
  r.attempt = attempt;
  return r;
}

TEST(MethodParams, ParsesTheStudyKeysAndRejectsUnknownOnes) {
  const auto p = methodParamsFromJson(nlohmann::json::parse(
      R"({"saliency": {"normal_k": 40, "seed_resolution_m": 0.012},
          "pool": {"samples": 300, "reachability": false},
          "selection": {"n_per_pose": 2, "ranking": "geodesic"}})"));
  EXPECT_EQ(p.saliency.normals.k, 40);
  EXPECT_DOUBLE_EQ(p.saliency.supervoxels.seed_resolution, 0.012);
  EXPECT_EQ(p.pool.samples, 300u);
  EXPECT_FALSE(p.reachability);
  EXPECT_EQ(p.selection.per_pose, 2);
  EXPECT_EQ(p.selection.ranking, OrientationRanking::kGeodesic);
  // Defaults are the paper's.
  const auto d = methodParamsFromJson(nlohmann::json::object());
  EXPECT_EQ(d.saliency.normals.k, 50);
  EXPECT_EQ(d.selection.per_pose, 3);
  EXPECT_EQ(d.selection.max_grasps, 0);  // no cap: the paper's n_a
  EXPECT_EQ(methodParamsFromJson(nlohmann::json::parse(R"({"selection": {"max_grasps": 20}})"))
                .selection.max_grasps,
            20);

  auto message = [](const char* text) {
    try {
      methodParamsFromJson(nlohmann::json::parse(text));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_THAT(message(R"({"saliency": {"normal_kk": 40}})"), HasSubstr("method.saliency.normal_kk"));
  EXPECT_THAT(message(R"({"pool": {"samples": -3}})"), HasSubstr("method.pool.samples"));
  EXPECT_THAT(message(R"({"selection": {"n_per_pose": 2.5}})"), HasSubstr("whole number"));
  EXPECT_THAT(message(R"({"grasping": {}})"), HasSubstr("method.grasping"));
  // The squeeze force: the Hand-E's range, 20 N (its lowest setting) by default.
  EXPECT_DOUBLE_EQ(d.probe.squeeze_force, 20.0);
  EXPECT_TRUE(d.pool.centre_on_pads);
  EXPECT_DOUBLE_EQ(
      methodParamsFromJson(nlohmann::json::parse(R"({"probe": {"squeeze_force_n": 60}})"))
          .probe.squeeze_force,
      60.0);
  EXPECT_THAT(message(R"({"probe": {"squeeze_force_n": 10}})"),
              HasSubstr("method.probe.squeeze_force_n"));
  EXPECT_THAT(message(R"({"probe": {"squeeze_force_n": 200}})"),
              HasSubstr("method.probe.squeeze_force_n"));
  for (const char* bad : {R"({"selection": {"max_grasps": 0}})", R"({"selection": {"max_grasps": -4}})",
                          R"({"selection": {"max_grasps": 7.5}})",
                          R"({"selection": {"max_grasps": "twenty"}})"}) {
    EXPECT_THAT(message(bad), HasSubstr("method.selection.max_grasps")) << bad;
  }
}

TEST(SimBackend, SourceRoundTripsTheObjectPoseExactly) {
  SimTrialBackend::SourceInfo info;
  info.object_index = 3;
  info.trial_index = 1;
  info.base_from_object.linear() =
      Eigen::AngleAxisd(0.7321, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  info.base_from_object.translation() = Eigen::Vector3d(0.0123456789, -0.45, 0.031);
  const auto back =
      SimTrialBackend::decodeSource(SimTrialBackend::encodeSource("025_mug.ply", info));
  EXPECT_EQ(back.object_index, 3);
  EXPECT_EQ(back.trial_index, 1);
  EXPECT_LT((back.base_from_object.matrix() - info.base_from_object.matrix()).norm(), 1e-12);
  EXPECT_THROW(SimTrialBackend::decodeSource("fake:mug"), Error);
}

TEST(SimBackend, IsRegisteredAndRejectsObjectsWithoutMesh) {
  TempDir dir;
  registerSimulationBackends();
  const auto def = definition(dir, simStudyYaml(mugObject()));
  EXPECT_NE(makeTrialBackend("sim", def), nullptr);
  auto bad = def;
  bad.objects[0].mesh.clear();
  EXPECT_THROW(SimTrialBackend(bad, simBackendParams(bad)), Error);
}

// The whole chain on the simulated robot: capture -> pool -> selection -> probes -> metrics.
TEST(SimBackend, MugTrialRunsTheRealPipelineDeterministically) {
  TempDir dir;
  const auto def = definition(dir, simStudyYaml(mugObject()));
  SimTrialBackend backend(def, simBackendParams(def));

  const CaptureResult cap = backend.capture(request(def));
  ASSERT_TRUE(cap.cloud);
  ASSERT_GT(cap.cloud->size(), 1000u);
  // The object of interest lies on the table where the study placed it.
  const Eigen::Vector3d at = objectPose(def, 0, 0).translation();
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& p : cap.cloud->points) centroid += Eigen::Vector2d(p.x, p.y);
  centroid /= static_cast<double>(cap.cloud->size());
  EXPECT_LT((centroid - at.head<2>()).norm(), 0.04);  // the mug's visible side, handle included
  double zmin = 1e9;
  for (const auto& p : cap.cloud->points) {
    zmin = std::min<double>(zmin, p.z);
    EXPECT_LT((Eigen::Vector2d(p.x, p.y) - at.head<2>()).norm(), 0.12);
  }
  EXPECT_GT(zmin, 0.0);
  EXPECT_LT(zmin, 0.03);
  // Same request, same cloud.
  const CaptureResult again = backend.capture(request(def));
  ASSERT_EQ(again.cloud->size(), cap.cloud->size());
  EXPECT_EQ(again.source, cap.source);
  // A redo is a new capture (new noise).
  auto same = [](const Cloud& a, const Cloud& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i) {
      if (a[i].getVector3fMap() != b[i].getVector3fMap()) return false;
    }
    return true;
  };
  EXPECT_TRUE(same(*again.cloud, *cap.cloud));
  const CaptureResult redo = backend.capture(request(def, 1));
  EXPECT_FALSE(same(*redo.cloud, *cap.cloud));

  const GraspPool pool = backend.computePool(cap, 5);
  ASSERT_GE(pool.grasps.size(), 20u);
  for (const auto& g : pool.grasps) EXPECT_TRUE(g.reachable);
  const GraspPool pool2 = backend.computePool(cap, 5);
  ASSERT_EQ(pool2.grasps.size(), pool.grasps.size());
  EXPECT_EQ(pool2.grasps.back().frame.matrix(), pool.grasps.back().frame.matrix());

  const AlgorithmSelection sel = backend.selectAlgorithm(cap, pool);
  ASSERT_GE(sel.grasp_ids.size(), 1u);
  std::set<int> ids;
  for (const auto& g : pool.grasps) ids.insert(g.id);
  for (int id : sel.grasp_ids) EXPECT_TRUE(ids.count(id)) << id;
  EXPECT_GT(sel.details.at("supervoxels").get<int>(), 0);

  // Execute the algorithm's set and the pool's first grasps; the pads feel the mug.
  std::vector<Grasp> algorithm, human;
  std::vector<ProbeResult> algorithm_probes, human_probes;
  for (const auto& g : pool.grasps) {
    if (std::count(sel.grasp_ids.begin(), sel.grasp_ids.end(), g.id)) algorithm.push_back(g);
  }
  for (std::size_t i = 0; i < 3; ++i) human.push_back(pool.grasps[i]);
  int touched = 0;
  for (const auto& g : algorithm) {
    algorithm_probes.push_back(backend.probe(cap, g, 1000 + g.id));
    const auto& p = algorithm_probes.back();
    EXPECT_TRUE(p.ok) << p.fault;
    touched += p.pads[0].pressure_kpa.maxCoeff() > 1.0 || p.pads[1].pressure_kpa.maxCoeff() > 1.0;
  }
  EXPECT_GT(touched, 0);
  for (const auto& g : human) human_probes.push_back(backend.probe(cap, g, 1000 + g.id));
  // Same seed, same probe.
  const ProbeResult repeat = backend.probe(cap, algorithm[0], 1000 + algorithm[0].id);
  EXPECT_EQ(repeat.pads[0].pressure_kpa, algorithm_probes[0].pads[0].pressure_kpa);

  const auto metrics = backend.compare(human, human_probes, algorithm, algorithm_probes);
  ASSERT_EQ(metrics.size(), algorithm.size());
  int with_cosine = 0, with_entropy = 0;
  for (const auto& m : metrics) {
    EXPECT_GE(m.position_error_m, 0.0);
    EXPECT_LT(m.position_error_m, 0.3);
    EXPECT_GE(m.orientation_error_phi, 0.0);
    if (std::isfinite(m.entropy_bits)) {
      ++with_entropy;
      EXPECT_GE(m.entropy_bits, 0.0);
      EXPECT_LE(m.entropy_bits, 6.0 + 1e-9);  // at most log2(L^2) = 6 bits for L = 8
    }
    if (std::isfinite(m.cosine_similarity)) {
      ++with_cosine;
      EXPECT_GE(m.cosine_similarity, -1.0);
      EXPECT_LE(m.cosine_similarity, 1.0 + 1e-12);
    } else {
      // A pad without a contact point gives no surface to describe, and that is said, not
      // zero-filled.
      EXPECT_THAT(m.missing_reason, HasSubstr("contact point"));
    }
  }
  EXPECT_EQ(with_entropy, static_cast<int>(metrics.size()));
  RecordProperty("probes_with_descriptor", with_cosine);
}

// The pads saturate per taxel, as the real array does: at the Hand-E's full 130 N a mug's pads
// clip where the load is highest, and those probes are data at full scale, not faults.
TEST(SimBackend, SaturatedTaxelsAreDataAtFullScaleNotAFault) {
  TempDir dir;
  const std::string yaml = simStudyYaml(mugObject());
  const auto def = definition(dir, yaml.substr(0, yaml.find("objects:")) +
                                       "method:\n  probe: {squeeze_force_n: 130}\n" +
                                       yaml.substr(yaml.find("objects:")));
  ASSERT_DOUBLE_EQ(simBackendParams(def).method.probe.squeeze_force, 130.0);
  SimTrialBackend backend(def, simBackendParams(def));
  const CaptureResult cap = backend.capture(request(def));
  const GraspPool pool = backend.computePool(cap, 5);
  ASSERT_GE(pool.grasps.size(), 10u);
  const double full = PadGeometry{}.max_pressure_kpa;
  int clipped_ok = 0;
  for (std::size_t i = 0; i < 10; ++i) {
    const ProbeResult p = backend.probe(cap, pool.grasps[i], 2000 + i);
    if (!p.ok) {
      // A fault here is never the saturation: only a pad stuck at full scale everywhere is one.
      EXPECT_THAT(p.fault, ::testing::Not(HasSubstr("saturated"))) << p.fault;
      continue;
    }
    bool clipped = false;
    for (const auto& pad : p.pads) {
      clipped = clipped || (pad.pressure_kpa.array() >= 0.99 * full).any();
      EXPECT_LE(pad.pressure_kpa.maxCoeff(), full + 1e-9);  // never above full scale
    }
    clipped_ok += clipped;
  }
  EXPECT_GT(clipped_ok, 0);
}

TEST(SimBackend, InjectedFaultsAreReportedWithTheirStep) {
  TempDir dir;
  const auto def = definition(
      dir, simStudyYaml(mugObject(), "  sim_faults:\n"
                                     "    - {object: mug, trial: 1, kind: arm_abort}\n"
                                     "    - {object: mug, trial: 1, kind: camera_empty}\n"));
  SimTrialBackend backend(def, simBackendParams(def));
  try {
    backend.capture(request(def, 0));
    FAIL() << "an empty capture must throw";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("empty cloud"));
    EXPECT_THAT(e.what(), HasSubstr("redo the capture"));
  }
  const CaptureResult cap = backend.capture(request(def, 1));  // the redo works
  auto params = simBackendParams(def);
  params.method.reachability = false;
  SimTrialBackend quick(def, params);
  const GraspPool pool = quick.computePool(cap, 5);
  ASSERT_FALSE(pool.grasps.empty());
  const ProbeResult p = backend.probe(cap, pool.grasps[0], 3);
  EXPECT_FALSE(p.ok);
  EXPECT_THAT(p.fault, HasSubstr("abort"));
  EXPECT_FALSE(p.fault_step.empty());

  for (const char* kind : {"gripper_timeout", "tactile_dropout", "emergency_stop"}) {
    TempDir d2;
    const auto def2 = definition(
        d2, simStudyYaml(mugObject(), std::string("  sim_faults:\n    - {object: mug, trial: 1, "
                                                  "kind: ") + kind + "}\n"));
    SimTrialBackend b2(def2, simBackendParams(def2));
    const ProbeResult r = b2.probe(cap, pool.grasps[0], 3);
    EXPECT_FALSE(r.ok) << kind;
    EXPECT_FALSE(r.fault.empty()) << kind;
  }
  // A fault naming an object the study does not have is refused when the backend is made.
  TempDir d3;
  const auto def3 = definition(d3, simStudyYaml(mugObject(), "  sim_faults:\n    - {object: cup, "
                                                             "trial: 1, kind: arm_abort}\n"));
  EXPECT_THROW(simBackendParams(def3), Error);
}

TEST(SimBackend, OneTrialStudyCompletesOnTheSimulatedRobot) {
  TempDir dir;
  const std::string yaml = testing::writeFile(dir / "study.yaml", simStudyYaml(mugObject()));
  SessionStore::create(dir / "store", loadStudyDefinition(yaml));
  SessionStore store(dir / "store");
  registerSimulationBackends();
  auto backend = makeTrialBackend("sim", store.definition());
  ProtocolEngine engine(store, *backend);
  const RunSummary s =
      runStudy(engine, [](const ParticipantRow&) { return std::make_unique<PolicyParticipant>(); });
  EXPECT_EQ(s.trials_remaining, 0u);
  const auto trials = store.trials();
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_EQ(trials[0].status, TrialStatus::kDone);
  EXPECT_GE(trials[0].n_a, 1);
  EXPECT_FALSE(store.probes(trials[0].id).empty());
  EXPECT_EQ(store.integrityCheck(), "ok");
}

}  // namespace
}  // namespace palpate::study
