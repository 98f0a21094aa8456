// A study whose capture comes from the Kinova wrist camera (the "kinova" perception, over RTSP from
// the test server of tests/hardware/rtsp_server_util.h) and whose execution comes from an external
// runner (the simulator reading plan.json and writing probe files): it runs to a report; with the
// camera gone the capture step records a fault naming the URL, and a resume after the camera is
// back finishes. And the study file's camera section: validated, overridable, stored.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>

#include "palpate/core/camera_file.h"
#include "palpate/core/error.h"
#include "palpate/core/file_formats.h"
#include "palpate/study/backend_registry.h"
#include "palpate/study/camera_settings.h"
#include "palpate/study/export.h"
#include "palpate/study/external/external_backend.h"
#include "palpate/study/external/kinova_perception.h"
#include "palpate/study/protocol.h"
#include "palpate/study/scripted_participant.h"
#include "palpate/study/sim/sim_backend.h"
#include "palpate/study/sim/simulation_backends.h"
#include "rtsp_server_util.h"
#include "study_fixture.h"

namespace palpate::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::TempDir;

// The test server's scene seen by a camera looking straight down from 0.5 m above the table:
// camera x = base x, camera y = base -y, camera z = base -z, the optical centre at (0, -0.45,
// 0.5). The table (camera z = 0.5) is then the base's z = 0 and the box stands on it at
// x 0.10-0.20, y -0.56 to -0.48 m, 0.10 m tall.
Pose baseFromCamera() {
  Pose p = Pose::Identity();
  p.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  p.translation() = Eigen::Vector3d(0, -0.45, 0.5);
  return p;
}

std::string matrixText(const Pose& p) {
  std::string s = "[";
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) s += (r + c ? ", " : "") + std::to_string(p.matrix()(r, c));
  return s + "]";
}

// The box of the test scene as a mesh in the base frame (for the simulated runner's probes).
std::string writeBoxMesh(const std::string& path, const palpate::testing::BoxScene& scene) {
  const Pose bc = baseFromCamera();
  const Eigen::Vector3d a = bc * scene.box_min, b = bc * scene.box_max;
  const Eigen::Vector3d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
  std::ofstream out(path);
  out << "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
         "property float z\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < 8; ++i) {
    out << (i & 1 ? hi.x() : lo.x()) << " " << (i & 2 ? hi.y() : lo.y()) << " "
        << (i & 4 ? hi.z() : lo.z()) << "\n";
  }
  // Two triangles per face, wound outwards.
  const int faces[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                            {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  for (const auto& f : faces) out << "3 " << f[0] << " " << f[1] << " " << f[2] << "\n";
  return path;
}

// One object, one trial; the camera at `url`. `object` is the object's entry (the runner's study
// renders it from the mesh, the camera study captures it).
std::string studyYaml(const std::string& url, const std::string& object,
                      const std::string& camera_extra = "") {
  return "palpate_study: 1\n"
         "title: Wrist camera and external runner\n"
         "seed: 5\n"
         "trials_per_object: 1\n"
         "conditions: [algorithm, random, top_ranked]\n"
         "pose_randomization: {table_centre_m: [0.15, -0.52, 0.0], x_range_m: 0, y_range_m: 0, "
         "yaw_range_deg: 0}\n"
         "backend_params:\n  external: {perception: kinova, wait_s: 600, poll_s: 0.02}\n"
         "camera:\n"
         "  host: " +
         url +
         "\n"
         "  base_from_camera: " +
         matrixText(baseFromCamera()) +
         "\n"
         "  timeout_s: 3\n"
         "  sync_tolerance_s: 0.5\n" +
         camera_extra +
         "method:\n  selection: {n_per_pose: 3}\n"
         "objects:\n  - " +
         object +
         "\n"
         "participants:\n  - id: P01\n";
}

// The simulator as the lab's runner: probes every planned grasp on the box mesh (where the camera
// saw it) and writes the probe files in the documented format.
void runPlan(const std::string& plan_path, SimTrialBackend& sim) {
  const ExecutionPlan plan = readExecutionPlan(plan_path);
  CaptureResult capture;
  SimTrialBackend::SourceInfo where;  // object 0, trial 0, the mesh in base coordinates
  capture.source = SimTrialBackend::encodeSource("box.ply", where);
  capture.base_from_camera = plan.base_from_camera;
  for (const PlannedGrasp& g : plan.grasps) {
    Grasp grasp;
    grasp.id = g.grasp_id;
    grasp.frame = g.base_from_grasp;
    grasp.width = g.width_m;
    const ProbeResult r = sim.probe(capture, grasp, g.seed);
    ProbeFile f;
    f.study_id = plan.study_id;
    f.trial_id = plan.trial_key;
    f.observation = r;
    f.observation.grasp_id = g.grasp_id;
    if (r.ok) {
      for (int k = 0; k < 2; ++k) {
        PadFrame frame;
        frame.t_s = 0.01 * g.order;
        frame.pressure_kpa = r.pads[k].pressure_kpa;
        f.frames[k].push_back(frame);
      }
    }
    fs::create_directories(plan.probes_dir);
    writeProbeFile((fs::path(plan.probes_dir) / probeFileName(g.grasp_id)).string(), f);
  }
}

class KinovaStudy : public ::testing::Test {
 protected:
  void SetUp() override {
    registerSimulationBackends();
    registerExternalBackend();
  }
};

RunSummary runWith(SessionStore& store, TrialBackend& backend) {
  ProtocolEngine engine(store, backend);
  return runStudy(engine,
                  [](const ParticipantRow&) { return std::make_unique<PolicyParticipant>(); });
}

TEST_F(KinovaStudy, CapturesFromTheWristCameraRecordsItsFaultAndResumesToAReport) {
  TempDir dir;
  const palpate::testing::BoxScene scene;
  const std::string mesh = writeBoxMesh(dir / "box.ply", scene);
  // A port that was free a moment ago: nothing serves it until the camera "comes back" below.
  int port = 0;
  {
    palpate::testing::RtspTestServer probe(scene);
    port = probe.port();
  }
  const std::string url = "rtsp://127.0.0.1:" + std::to_string(port);
  const std::string yaml = testing::writeFile(
      dir / "study.yaml", studyYaml(url, "{name: box, abbreviation: box, capture: camera}"));
  const StudyDefinition def = loadStudyDefinition(yaml);
  SessionStore::create(dir / "store", def);
  {
    // The camera is unreachable: the capture step's fault names the URL; the trial waits there.
    SessionStore store(dir / "store");
    auto external = makeTrialBackend("external", def);
    const std::string error = testing::errorOf([&] { runWith(store, *external); });
    EXPECT_THAT(error, HasSubstr(url + "/")) << error;  // the colour or the depth stream
    EXPECT_THAT(error, HasSubstr("check that the arm is powered")) << error;  // the remedy
    EXPECT_THAT(error, HasSubstr("resume")) << error;
    const auto faults = store.events("device_fault");
    ASSERT_EQ(faults.size(), 1u);
    EXPECT_THAT(faults[0].payload.dump(), HasSubstr(url)) << faults[0].payload.dump();
    EXPECT_THAT(faults[0].payload.dump(), HasSubstr("capture")) << faults[0].payload.dump();
    ASSERT_EQ(store.trials().size(), 1u);
    EXPECT_EQ(store.trials()[0].step, TrialStep::kCapture);
    EXPECT_EQ(store.trials()[0].status, TrialStatus::kActive);
  }

  // The camera is back (on the same address); the runner executes each plan as it appears.
  palpate::testing::RtspTestServer server(scene, 10, port);
  const std::string runner_yaml = testing::writeFile(
      dir / "runner.yaml", studyYaml(url, "{name: box, abbreviation: box, mesh: " + mesh + "}"));
  const StudyDefinition runner_def = loadStudyDefinition(runner_yaml);
  SimTrialBackend runner_sim(runner_def, simBackendParams(runner_def));
  std::atomic<bool> stop{false};
  std::atomic<int> plans{0};
  std::thread runner([&] {
    std::set<std::string> done;
    while (!stop.load()) {
      std::error_code ec;
      for (const auto& e : fs::directory_iterator(dir.fsPath() / "store" / "execution", ec)) {
        const fs::path plan = e.path() / "plan.json";
        if (!fs::exists(plan) || done.count(plan.string())) continue;
        runPlan(plan.string(), runner_sim);
        done.insert(plan.string());
        ++plans;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  RunSummary s;
  std::string error;
  {
    SessionStore store(dir / "store");
    auto external = makeTrialBackend("external", def);
    error = testing::errorOf([&] { s = runWith(store, *external); });
  }
  stop = true;
  runner.join();
  ASSERT_EQ(error, "");
  EXPECT_EQ(s.trials_remaining, 0u);
  EXPECT_EQ(plans.load(), 1);

  SessionStore store(dir / "store");
  const auto trials = store.trials();
  ASSERT_EQ(trials.size(), 1u);
  EXPECT_EQ(trials[0].status, TrialStatus::kDone);
  // The grasps planned on the camera's cloud, in the base frame, close on the box where the
  // simulated runner has it: the camera pose carried the plan into the robot's frame.
  const auto probes = store.probes(trials[0].id);
  const auto ok = std::count_if(probes.begin(), probes.end(), [](const auto& p) { return p.ok; });
  EXPECT_GE(probes.size(), 3u);
  EXPECT_GE(2 * ok, static_cast<long>(probes.size())) << ok << " of " << probes.size() << " ok";
  // The capture is the camera's: its source names the stream, its raw cloud and camera file are
  // in the store (the first attempt's folder: the failed one wrote nothing).
  const auto capture = store.currentCapture(trials[0].id);
  ASSERT_TRUE(capture.has_value());
  EXPECT_THAT(capture->source, HasSubstr("kinova:" + url + "/depth"));
  EXPECT_TRUE(capture->base_from_camera.isApprox(baseFromCamera(), 1e-9));
  const fs::path raw =
      dir.fsPath() / "store" / "captures" / ("trial_" + std::to_string(trials[0].id)) / "attempt_0";
  ASSERT_TRUE(fs::exists(raw / "capture.pcd"));
  const CameraFile file = readCameraFile((raw / "camera.json").string());
  EXPECT_EQ(file.depth_url, url + "/depth");
  ASSERT_TRUE(file.base_from_camera.has_value());
  EXPECT_TRUE(file.base_from_camera->isApprox(baseFromCamera(), 1e-9));
  EXPECT_GT(file.finite_points, 100000u);

  AnalysisOptions ao;
  ao.include_scripted = true;
  ao.include_pilot = true;
  writeReport(store, dir / "report", ao);
  for (const char* f : {"table1.csv", "fig7.csv", "report.md"}) {
    EXPECT_TRUE(fs::exists(dir.fsPath() / "report" / f)) << f;
    EXPECT_GT(fs::file_size(dir.fsPath() / "report" / f), 0u) << f;
  }
}

// The camera section: the host, a camera file and inline overrides (inline over the file over
// Kinova's defaults), the pose from the arm and the wrist; unknown keys and bad values refused
// with the file, the line and the field.
TEST(StudyCameraSection, IsValidatedAndOverridesTheCalibration) {
  TempDir dir;
  CameraFile cal;
  cal.calibration.color.fx = 1300.5;
  cal.calibration.depth.cx = 240.0;
  writeCameraFile(dir / "camera.json", cal);
  const std::string object = "{name: box, abbreviation: box, capture: camera}";
  const std::string yaml = testing::writeFile(
      dir / "study.yaml",
      studyYaml("rtsp://10.0.0.7", object,
                "  calibration: camera.json\n"
                "  depth: {width: 480, height: 270, fx: 361, fy: 362, cx: 241, cy: 138}\n"
                "  frames: 3\n"));
  const StudyDefinition def = loadStudyDefinition(yaml);
  const hw::KinovaCameraParams p = cameraSettings(def.camera, def.source_path);
  EXPECT_EQ(p.color_url, "rtsp://10.0.0.7/color");
  EXPECT_EQ(p.depth_url, "rtsp://10.0.0.7/depth");
  EXPECT_DOUBLE_EQ(p.calibration.color.fx, 1300.5);   // from the camera file
  EXPECT_DOUBLE_EQ(p.calibration.color.cy, 238.280);  // Kinova's, kept by the file
  EXPECT_DOUBLE_EQ(p.calibration.depth.fx, 361);      // inline, over the file
  EXPECT_DOUBLE_EQ(p.calibration.depth.cx, 241);
  EXPECT_EQ(p.frames, 3);
  EXPECT_DOUBLE_EQ(p.timeout_s, 3);
  ASSERT_TRUE(p.base_from_camera.has_value());
  EXPECT_TRUE(p.base_from_camera->isApprox(baseFromCamera(), 1e-9));
  // The backend's provenance records the calibration it captured with.
  const KinovaPerceptionBackend backend(kinovaPerceptionParams(def));
  EXPECT_DOUBLE_EQ(backend.provenance()["depth"]["fx"].get<double>(), 361);
  EXPECT_DOUBLE_EQ(backend.provenance()["color"]["fx"].get<double>(), 1300.5);

  // arm_pose x wrist_extrinsics.
  Pose arm = Pose::Identity();
  arm.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  Pose wrist = Pose::Identity();
  wrist.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  std::string chained = studyYaml("rtsp://10.0.0.7", object);
  const auto at = chained.find("  base_from_camera:");
  chained.replace(at, chained.find('\n', at) - at,
                  "  arm_pose: " + matrixText(arm) + "\n  wrist_extrinsics: " + matrixText(wrist));
  const StudyDefinition def2 =
      loadStudyDefinition(testing::writeFile(dir / "chained.yaml", chained));
  EXPECT_TRUE(
      cameraSettings(def2.camera, def2.source_path).base_from_camera->isApprox(arm * wrist, 1e-9));

  const auto refused = [&](const std::string& extra) {
    const std::string path =
        testing::writeFile(dir / "bad.yaml", studyYaml("rtsp://10.0.0.7", object, extra));
    return testing::errorOf([&] { loadStudyDefinition(path); });
  };
  std::string e = refused("  exposure: 3\n");
  EXPECT_THAT(e, HasSubstr("bad.yaml:"));
  EXPECT_THAT(e, HasSubstr("field 'camera.exposure'"));
  EXPECT_THAT(e, HasSubstr("host, color_url, depth_url, calibration"));
  e = refused("  depth: {width: 480, height: 270, fx: 361, fy: 362, cx: 241}\n");
  EXPECT_THAT(e, HasSubstr("depth.cy"));
  EXPECT_THAT(e, HasSubstr("missing"));
  e = refused("  color: {width: 1280, height: 720, fx: -1, fy: 1, cx: 1, cy: 1}\n");
  EXPECT_THAT(e, HasSubstr("fx = -1"));
  e = refused("  calibration: nowhere.json\n");
  EXPECT_THAT(e, HasSubstr("field 'camera.calibration'"));
  EXPECT_THAT(e, HasSubstr("nowhere.json"));
  e = refused("  frames: 0\n");
  EXPECT_THAT(e, HasSubstr("frames"));
  std::ofstream(dir / "broken.json")
      << R"({"format": "palpate camera 1", "color": {"width": 1280}})";
  e = refused("  calibration: broken.json\n");
  EXPECT_THAT(e, HasSubstr("broken.json"));
  EXPECT_THAT(e, HasSubstr("color.height"));

  // Without a camera pose the kinova perception is refused: plans are in the base frame.
  std::string no_pose = studyYaml("rtsp://10.0.0.7", object);
  const auto bp = no_pose.find("  base_from_camera:");
  no_pose.erase(bp, no_pose.find('\n', bp) - bp + 1);
  const StudyDefinition def3 = loadStudyDefinition(testing::writeFile(dir / "np.yaml", no_pose));
  EXPECT_THAT(testing::errorOf([&] { kinovaPerceptionParams(def3); }),
              HasSubstr("camera.base_from_camera"));
}

}  // namespace
}  // namespace palpate::study
