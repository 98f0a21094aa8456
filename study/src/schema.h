#pragma once

// The session store's schema and its migrations (private to palpate_study).
//
// Schema 1 and its migrations (2: probe checksums; 3: pad coverage and the oracle's probes; 4:
// the oracle probes' pad records).
// Timestamps: `*_wall` ISO 8601 UTC text, `*_mono_ns` steady clock nanoseconds. Grasp poses are
// base frame: position (m) and quaternion (w, x, y, z).

#include <string>
#include <vector>

namespace palpate::study::detail {

// SQLite's application_id for Palpate study files ('PALP').
inline constexpr int kApplicationId = 0x50414c50;

inline const char* kSchemaV1 = R"SQL(
CREATE TABLE studies(
  id INTEGER PRIMARY KEY,
  title TEXT NOT NULL,
  definition_path TEXT NOT NULL,
  definition_yaml TEXT NOT NULL,
  definition_hash TEXT NOT NULL,
  seed INTEGER NOT NULL,
  backend TEXT NOT NULL CHECK(backend IN ('sim', 'real')),
  pilot INTEGER NOT NULL CHECK(pilot IN (0, 1)),
  trials_per_object INTEGER NOT NULL CHECK(trials_per_object >= 1),
  conditions_json TEXT NOT NULL,
  method_params_json TEXT NOT NULL,
  backend_params_json TEXT NOT NULL,
  hand_geometry TEXT NOT NULL,
  counterbalance TEXT NOT NULL,
  created_by_version TEXT NOT NULL,
  created_by_git TEXT NOT NULL,
  created_wall TEXT NOT NULL);

CREATE TABLE sessions(
  id INTEGER PRIMARY KEY,
  study_id INTEGER NOT NULL REFERENCES studies(id),
  software_version TEXT NOT NULL,
  git_revision TEXT NOT NULL,
  backend TEXT NOT NULL,
  backend_provenance_json TEXT NOT NULL,
  seed INTEGER NOT NULL,
  pilot INTEGER NOT NULL,
  method_params_json TEXT NOT NULL,
  command TEXT NOT NULL,
  pid INTEGER NOT NULL,
  started_wall TEXT NOT NULL,
  started_mono_ns INTEGER NOT NULL);

CREATE TABLE objects(
  id INTEGER PRIMARY KEY,
  study_id INTEGER NOT NULL REFERENCES studies(id),
  position INTEGER NOT NULL,
  name TEXT NOT NULL,
  abbreviation TEXT NOT NULL,
  mesh TEXT NOT NULL,
  capture TEXT NOT NULL,
  UNIQUE(study_id, position), UNIQUE(study_id, name));

CREATE TABLE participants(
  id INTEGER PRIMARY KEY,
  study_id INTEGER NOT NULL REFERENCES studies(id),
  position INTEGER NOT NULL,
  code TEXT NOT NULL,
  kind TEXT NOT NULL CHECK(kind IN ('human', 'scripted')),
  script TEXT NOT NULL,
  pilot INTEGER NOT NULL CHECK(pilot IN (0, 1)),
  object_order_json TEXT NOT NULL,
  UNIQUE(study_id, position), UNIQUE(study_id, code));

CREATE TABLE trials(
  id INTEGER PRIMARY KEY,
  participant_id INTEGER NOT NULL REFERENCES participants(id),
  object_id INTEGER NOT NULL REFERENCES objects(id),
  trial_index INTEGER NOT NULL CHECK(trial_index >= 0),
  sequence INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  base_from_object_json TEXT NOT NULL,
  step TEXT NOT NULL CHECK(step IN ('capture', 'pool', 'select', 'subject', 'execute',
                                    'metrics', 'done')),
  status TEXT NOT NULL CHECK(status IN ('pending', 'active', 'paused', 'done', 'skipped')),
  skip_reason TEXT NOT NULL DEFAULT '',
  capture_attempt INTEGER NOT NULL DEFAULT 0,
  n_a INTEGER NOT NULL DEFAULT 0,
  subject_kind TEXT NOT NULL DEFAULT '' CHECK(subject_kind IN ('', 'human', 'scripted')),
  subject_source TEXT NOT NULL DEFAULT '',
  UNIQUE(participant_id, object_id, trial_index), UNIQUE(participant_id, sequence));

CREATE TABLE clouds(
  id INTEGER PRIMARY KEY,
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  attempt INTEGER NOT NULL,
  file TEXT NOT NULL,
  checksum_fnv1a64 TEXT NOT NULL,
  points INTEGER NOT NULL,
  base_from_camera_json TEXT NOT NULL,
  source TEXT NOT NULL,
  superseded INTEGER NOT NULL DEFAULT 0,
  UNIQUE(trial_id, attempt));

CREATE TABLE pools(
  id INTEGER PRIMARY KEY,
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  cloud_id INTEGER NOT NULL UNIQUE REFERENCES clouds(id),
  sampled INTEGER NOT NULL,
  feasible INTEGER NOT NULL,
  kept INTEGER NOT NULL,
  time_ms REAL NOT NULL,
  superseded INTEGER NOT NULL DEFAULT 0);

CREATE TABLE pool_grasps(
  pool_id INTEGER NOT NULL REFERENCES pools(id),
  grasp_id INTEGER NOT NULL,
  x REAL NOT NULL, y REAL NOT NULL, z REAL NOT NULL,
  qw REAL NOT NULL, qx REAL NOT NULL, qy REAL NOT NULL, qz REAL NOT NULL,
  width_m REAL NOT NULL,
  score REAL NOT NULL,
  antipodal REAL NOT NULL,
  approach_angle_rad REAL NOT NULL,
  config_distance_rad REAL NOT NULL,
  reachable INTEGER NOT NULL,
  PRIMARY KEY(pool_id, grasp_id));

CREATE TABLE selections(
  id INTEGER PRIMARY KEY,
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  pool_id INTEGER NOT NULL REFERENCES pools(id),
  condition TEXT NOT NULL CHECK(condition IN ('algorithm', 'random', 'top_ranked', 'human')),
  details_json TEXT NOT NULL,
  UNIQUE(pool_id, condition));

CREATE TABLE selection_grasps(
  selection_id INTEGER NOT NULL REFERENCES selections(id),
  rank INTEGER NOT NULL,
  pool_id INTEGER NOT NULL,
  grasp_id INTEGER NOT NULL,
  PRIMARY KEY(selection_id, rank),
  UNIQUE(selection_id, grasp_id),
  FOREIGN KEY(pool_id, grasp_id) REFERENCES pool_grasps(pool_id, grasp_id));

CREATE TABLE events(
  id INTEGER PRIMARY KEY,
  session_id INTEGER REFERENCES sessions(id),
  trial_id INTEGER REFERENCES trials(id),
  kind TEXT NOT NULL CHECK(kind IN ('trial_start', 'capture', 'redo_capture', 'pool',
      'selection', 'selection_start', 'select', 'deselect', 'undo', 'view_change', 'confirm',
      'probe', 'device_fault', 'execution_done', 'metrics', 'trial_done', 'pause', 'resume',
      'skip')),
  grasp_id INTEGER,
  payload_json TEXT NOT NULL,
  wall_time TEXT NOT NULL,
  mono_ns INTEGER NOT NULL);
CREATE INDEX events_by_trial ON events(trial_id, id);

CREATE TABLE probes(
  id INTEGER PRIMARY KEY,
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  pool_id INTEGER NOT NULL,
  grasp_id INTEGER NOT NULL,
  ok INTEGER NOT NULL CHECK(ok IN (0, 1)),
  fault TEXT NOT NULL,
  fault_step TEXT NOT NULL,
  width_m REAL,
  pad0_pressure_kpa BLOB NOT NULL,
  pad1_pressure_kpa BLOB NOT NULL,
  pad0_contacts BLOB NOT NULL,
  pad1_contacts BLOB NOT NULL,
  UNIQUE(pool_id, grasp_id),
  FOREIGN KEY(pool_id, grasp_id) REFERENCES pool_grasps(pool_id, grasp_id));

CREATE TABLE metrics(
  id INTEGER PRIMARY KEY,
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  condition TEXT NOT NULL CHECK(condition IN ('algorithm', 'random', 'top_ranked')),
  grasp_id INTEGER NOT NULL,
  human_grasp_id INTEGER NOT NULL,
  position_error_m REAL,
  orientation_error_phi REAL,
  orientation_error_geodesic_rad REAL,
  orientation_error_jaw_symmetric_rad REAL,
  cosine_similarity REAL,
  entropy_bits REAL,
  human_entropy_bits REAL,
  missing_reason TEXT NOT NULL,
  UNIQUE(trial_id, condition, grasp_id));

CREATE TABLE agreement(
  id INTEGER PRIMARY KEY,
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  reference_trial_id INTEGER NOT NULL REFERENCES trials(id),
  grasp_id INTEGER NOT NULL,
  reference_grasp_id INTEGER NOT NULL,
  position_error_m REAL,
  orientation_error_phi REAL,
  orientation_error_geodesic_rad REAL,
  orientation_error_jaw_symmetric_rad REAL,
  cosine_similarity REAL,
  entropy_bits REAL,
  reference_entropy_bits REAL,
  missing_reason TEXT NOT NULL,
  UNIQUE(trial_id, reference_trial_id, grasp_id));
)SQL";

// Schema 2: each probe row carries the FNV-1a 64 checksum of its values (see probeChecksum in
// session_store_steps.cpp), verified on read; '' on rows written by schema 1 (not verifiable).
inline const char* kSchemaV2 = R"SQL(
ALTER TABLE probes ADD COLUMN checksum_fnv1a64 TEXT NOT NULL DEFAULT '';
)SQL";

// Schema 3: each pool grasp's expected pad coverage (0 on rows written by schema 2: not
// recorded); the oracle participant's own probes of the whole pool (kept apart from the
// conditions' probes: docs/tactile_model.md "Oracle"), one row per pool grasp with the figures
// the oracle ranks by and the FNV-1a 64 checksum of those figures, verified on read.
inline const char* kSchemaV3 = R"SQL(
ALTER TABLE pool_grasps ADD COLUMN pad_coverage REAL NOT NULL DEFAULT 0;

CREATE TABLE oracle_probes(
  id INTEGER PRIMARY KEY,
  trial_id INTEGER NOT NULL REFERENCES trials(id),
  pool_id INTEGER NOT NULL,
  grasp_id INTEGER NOT NULL,
  ok INTEGER NOT NULL CHECK(ok IN (0, 1)),
  fault TEXT NOT NULL,
  entropy_bits REAL,
  pad0_entropy_bits REAL,
  pad1_entropy_bits REAL,
  pad0_contact_taxels INTEGER NOT NULL,
  pad1_contact_taxels INTEGER NOT NULL,
  contact_area_m2 REAL NOT NULL,
  checksum_fnv1a64 TEXT NOT NULL,
  UNIQUE(pool_id, grasp_id),
  FOREIGN KEY(pool_id, grasp_id) REFERENCES pool_grasps(pool_id, grasp_id));
CREATE INDEX oracle_probes_by_trial ON oracle_probes(trial_id, pool_id);
)SQL";

// Schema 4: the oracle's probes keep what the pads recorded (as the probes table does, with a
// checksum over the same values), so that settings of the analysis (the GLCM, the descriptor)
// can be re-measured on them without probing again (a sweep, docs/architecture.md "Sweeps").
// NULL on rows written by schema 3 (figures only).
inline const char* kSchemaV4 = R"SQL(
ALTER TABLE oracle_probes ADD COLUMN fault_step TEXT NOT NULL DEFAULT '';
ALTER TABLE oracle_probes ADD COLUMN width_m REAL;
ALTER TABLE oracle_probes ADD COLUMN pad0_pressure_kpa BLOB;
ALTER TABLE oracle_probes ADD COLUMN pad1_pressure_kpa BLOB;
ALTER TABLE oracle_probes ADD COLUMN pad0_contacts BLOB;
ALTER TABLE oracle_probes ADD COLUMN pad1_contacts BLOB;
ALTER TABLE oracle_probes ADD COLUMN probe_checksum_fnv1a64 TEXT NOT NULL DEFAULT '';
)SQL";

// migrations[k] takes a database from schema k to k + 1 (0 = empty file).
inline const std::vector<const char*>& migrations() {
  static const std::vector<const char*> all{kSchemaV1, kSchemaV2, kSchemaV3, kSchemaV4};
  return all;
}

}  // namespace palpate::study::detail
