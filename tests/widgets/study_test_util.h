#pragma once

// A small study on the fake backend for the widget tests: one object, one trial, one human
// participant, in a temporary folder.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "palpate/study/session_store.h"
#include "palpate/study/sim/fake_backend.h"
#include "palpate/study/study_definition.h"
#include "palpate/widgets/study_controller.h"
#include "temp_dir.h"

namespace palpate::testing {

inline std::string guiStudyYaml(double latency_ms = 0.0, int objects = 1) {
  const std::string ycb = std::string(PALPATE_SAMPLES) + "/objects/ycb/";
  std::string y =
      "palpate_study: 1\n"
      "title: GUI test study\n"
      "seed: 11\n"
      "backend: sim\n"
      "trials_per_object: 1\n"
      "conditions: [algorithm, random]\n"
      "backend_params:\n"
      "  fake_latency_ms: " +
      std::to_string(latency_ms) +
      "\n"
      "  fake_fault_rate: 0.0\n"
      "  fake_pool_size: 60\n"
      "  fake_cloud_points: 1500\n"
      "objects:\n"
      "  - {name: mug, abbreviation: mug, mesh: " +
      ycb + "025_mug.ply}\n";
  if (objects > 1) y += "  - {name: apple, abbreviation: ap, mesh: " + ycb + "013_apple.ply}\n";
  return y + "participants:\n  - id: P01\n";
}

// A controller on a fresh store of guiStudyYaml, with the fake backend.
inline std::unique_ptr<widgets::StudyController> makeStudy(const TempDir& dir,
                                                           double latency_ms = 0.0,
                                                           int objects = 1) {
  const std::string yaml = dir / "study.yaml";
  std::ofstream(yaml) << guiStudyYaml(latency_ms, objects);
  const study::StudyDefinition def = study::loadStudyDefinition(yaml);
  const std::string store_dir = dir / "store";
  study::SessionStore::create(store_dir, def);
  auto store = std::make_unique<study::SessionStore>(store_dir);
  auto backend =
      std::make_unique<study::FakeTrialBackend>(study::fakeBackendParams(def.backend_params));
  return std::make_unique<widgets::StudyController>(std::move(store), std::move(backend));
}

}  // namespace palpate::testing
