#pragma once

// The session store: one SQLite file per study (docs/method.md "Study protocol"), in a folder
//   STORE/study.sqlite     the database (WAL journal, foreign keys on, synchronous = FULL)
//   STORE/clouds/*.pcd     captured clouds, referenced from the `clouds` table with a checksum
//   STORE/study.lock       held (flock) by the one process that writes the study
// Every change is one transaction that also records its event, committed before the call
// returns, so killing the process at any moment loses nothing that was committed and never leaves
// half a step. Opening checks, before writing anything, that the file is a Palpate study of a
// schema this build knows, that SQLite finds it sound (quick_check), that it is writable and that
// no other process holds it. A completed (or skipped) trial is checkpointed into study.sqlite, so
// it survives the loss of the -wal file. Stored probes and clouds carry a checksum verified on
// every read (docs/robustness.md).

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "palpate/study/oracle_probe.h"
#include "palpate/study/study_definition.h"
#include "palpate/study/trial_backend.h"

namespace SQLite {
class Database;
}

namespace palpate::study {

namespace detail {
struct StoreSql;
struct AnnotationSql;
}

// 2: probes.checksum_fnv1a64; 3: pool_grasps.pad_coverage and oracle_probes (with checksums);
// 4: the oracle probes' pad records.
inline constexpr int kSchemaVersion = 4;

// Steps of a trial, in protocol order; a trial row's `step` is the next one to do.
enum class TrialStep { kCapture, kPool, kSelect, kSubject, kExecute, kMetrics, kDone };
const char* toString(TrialStep step);
TrialStep trialStepFromString(const std::string& s);

enum class TrialStatus { kPending, kActive, kPaused, kDone, kSkipped };
const char* toString(TrialStatus status);
TrialStatus trialStatusFromString(const std::string& s);

// What a subject does while picking: the one enum of the store, the protocol engine, the scripted
// participants and the GUI. The store records select, deselect, undo and view changes as events
// (addSubjectEvent); a redo is recorded as the select or deselect it re-applies, a confirm by
// confirmHuman.
enum class SubjectEventKind { kSelect, kDeselect, kUndo, kRedo, kViewChange, kConfirm };
const char* toString(SubjectEventKind kind);  // "select", ..., "view_change", "confirm"

struct StoreOptions {
  bool read_only = false;     // status, export, report: no lock, no write
  int busy_timeout_ms = 250;  // wait this long for another connection's lock, then fail
  // Caps the database size in pages (0 = no cap). For tests of "disk full" and for quotas.
  long long max_page_count = 0;
};

struct ParticipantRow {
  std::int64_t id = 0;
  int index = 0;     // position in the study file
  std::string code;  // pseudonymous id
  std::string kind;  // as declared: "human" | "scripted"
  std::string script;
  bool pilot = false;
};

struct TrialRow {
  std::int64_t id = 0;
  std::int64_t participant_id = 0;
  std::string participant;  // code
  int participant_index = 0;
  int object_index = 0;
  std::string object;   // name
  int trial_index = 0;  // 0-based (reported 1-based)
  int sequence = 0;     // order of presentation within the participant
  std::uint64_t seed = 0;
  TrialStep step = TrialStep::kCapture;
  TrialStatus status = TrialStatus::kPending;
  std::string skip_reason;
  int capture_attempt = 0;
  int n_a = 0;  // 0 until the algorithm has selected
  std::string
      subject_kind;  // who actually picked: "human" | "scripted"; "" before the subject step
  std::string subject_source;  // scripted: "policy" or the pick file
};

struct StoredCapture {
  std::int64_t cloud_id = 0;
  int attempt = 0;
  std::string file;      // absolute path
  std::string checksum;  // FNV-1a 64 of the file's bytes
  std::size_t points = 0;
  Pose base_from_camera = Pose::Identity();
  std::string source;
};

// The condition name of the subject's own set among a trial's selections (the others are the
// study's conditions, toString(Condition)).
inline constexpr const char* kHumanSelection = "human";

struct StoredSelection {
  std::string condition;  // "algorithm" | "random" | "top_ranked" | kHumanSelection
  std::vector<int> grasp_ids;
  nlohmann::json details;
};

// One stored event (the store's journal of every change), for reports and checks.
struct EventRow {
  std::int64_t id = 0;
  std::int64_t trial_id = 0;  // 0: not about a trial (e.g. a session's start)
  std::string kind;           // "select", "view_change", "pause", "device_fault", ...
  int grasp_id = -1;
  nlohmann::json payload = nlohmann::json::object();
};

// A value of a query result (NULL, integer, real or text).
using SqlValue = std::variant<std::nullptr_t, std::int64_t, double, std::string>;
struct SqlTable {
  std::vector<std::string> columns;
  std::vector<std::vector<SqlValue>> rows;
};

class SessionStore {
 public:
  static std::string databasePath(const std::string& dir);  // dir/study.sqlite
  static bool exists(const std::string& dir);

  // Creates the store for a validated definition: every participant and trial row (pending),
  // in one transaction. Throws palpate::Error if a store exists there already, another process is
  // creating or using it (study.lock), or anything fails, and then leaves no database behind.
  static void create(const std::string& dir, const StudyDefinition& def);

  // Opens an existing store. Throws palpate::Error (nothing changed) when: there is none, it is
  // not a Palpate study, its schema is newer than this build, it or its folder is read-only
  // (unless options.read_only), another process writes it, or SQLite reports corruption. An
  // older schema is migrated in one transaction.
  explicit SessionStore(const std::string& dir, const StoreOptions& options = {});
  ~SessionStore();
  SessionStore(const SessionStore&) = delete;
  SessionStore& operator=(const SessionStore&) = delete;

  const std::string& dir() const { return dir_; }
  int schemaVersion() const;

  // The definition as stored at creation (text and the path it came from).
  std::string definitionText() const;
  std::string definitionPath() const;
  std::string definitionHash() const;
  // The store's own id, "S" and 16 hex digits: a hash of the stored definition's hash and the
  // store's creation time (ms), so two stores of the same study file have different ids. The
  // external runner's plan and probe files carry it (docs/external_runner.md).
  std::string studyId() const;
  StudyDefinition definition() const;  // re-parsed (and re-validated) from the stored text
  std::string title() const;           // the study's title, as stored
  int trialsPerObject() const;
  std::size_t sessionCount() const;  // process runs that opened the store for writing

  // A process run: software version, git revision, backend, seed, params, pilot, command line.
  // The backend is part of the study's identity: throws palpate::Error (nothing written) when an
  // earlier session ran another backend, since its rows would mix with this one's.
  std::int64_t beginSession(const std::string& backend, const nlohmann::json& backend_provenance,
                            const std::string& command);
  std::int64_t sessionId() const { return session_id_; }

  std::vector<ParticipantRow> participants() const;
  std::vector<TrialRow> trials() const;  // by participant position, then sequence
  TrialRow trial(std::int64_t trial_id) const;

  // ---- steps (each one transaction, with its event) ----
  void startTrial(std::int64_t trial_id, const std::string& subject_kind,
                  const std::string& subject_source);
  // Moves the capture file (written to a temporary path by the caller) into clouds/ durably and
  // records it. Returns the stored capture.
  StoredCapture commitCapture(std::int64_t trial_id, const std::string& temporary_cloud_file,
                              std::size_t points, const Pose& base_from_camera,
                              const std::string& source);
  std::int64_t commitPool(std::int64_t trial_id, std::int64_t cloud_id, const GraspPool& pool);
  // The algorithm's and the controls' sets; n_a = algorithm set size; starts the subject step
  // ("selection_start" event with n_a: what the subject is told).
  void commitSelections(std::int64_t trial_id, std::int64_t pool_id,
                        const std::vector<StoredSelection>& selections);
  // kind: select, deselect, undo or view change (palpate::Error for redo and confirm).
  void addSubjectEvent(std::int64_t trial_id, SubjectEventKind kind, int grasp_id,
                       const nlohmann::json& payload);
  // Throws palpate::Error (nothing written) unless picks are exactly n_a distinct pool grasps.
  void confirmHuman(std::int64_t trial_id, const std::vector<int>& picks);
  void commitProbe(std::int64_t trial_id, const ProbeResult& probe);
  void setStep(std::int64_t trial_id, TrialStep step);
  struct MetricRow {
    std::string condition;  // condition name
    MatchMetrics m;
  };
  struct AgreementRow {
    std::int64_t reference_trial_id = 0;
    MatchMetrics m;
  };
  void commitMetrics(std::int64_t trial_id, const std::vector<MetricRow>& metrics,
                     const std::vector<AgreementRow>& agreement);

  void pauseTrial(std::int64_t trial_id, const std::string& reason);
  void resumeTrial(std::int64_t trial_id);
  // Discards the current capture and everything computed from it (kept, marked superseded);
  // only before execution starts.
  void redoCapture(std::int64_t trial_id, const std::string& reason);
  void skipTrial(std::int64_t trial_id, const std::string& reason);
  // A device fault outside a probe (the probe's own faults are recorded by commitProbe).
  void recordFault(std::int64_t trial_id, const std::string& fault);
  // The operator took the view back from the subject during the selection (left = true) or handed
  // it back, with the subject's pick count then: a protocol deviation (subject_record.h), stored
  // as a "pause" / "resume" event whose payload's "deviation" is "subject_mode_left" /
  // "subject_mode_returned" (the trial's status does not change). Throws palpate::Error unless
  // the trial waits for the subject.
  void recordSubjectModeChange(std::int64_t trial_id, bool left, int picks);

  // ---- reads of the current (non-superseded) attempt ----
  std::optional<StoredCapture> currentCapture(std::int64_t trial_id) const;
  std::optional<std::int64_t> currentPoolId(std::int64_t trial_id) const;
  GraspPool pool(std::int64_t pool_id) const;
  std::vector<StoredSelection> selections(std::int64_t trial_id) const;  // incl. "human"
  // Subject events since the selection started, in order: (kind, grasp id).
  std::vector<std::pair<SubjectEventKind, int>> subjectEvents(std::int64_t trial_id) const;
  // Throws palpate::Error when a stored probe does not match its checksum.
  std::vector<ProbeResult> probes(std::int64_t trial_id) const;
  // Every event of one kind, in the order it was recorded (trial_id 0: of every trial).
  std::vector<EventRow> events(const std::string& kind, std::int64_t trial_id = 0) const;
  // The capture's file after checking that it exists and matches its recorded checksum; throws
  // palpate::Error naming the file and the remedy otherwise.
  std::string verifiedCaptureFile(std::int64_t trial_id, const StoredCapture& capture) const;
  // Every problem found with the files and checksums of the current attempts: missing or changed
  // capture files, probes that do not match their checksum. Empty when all is sound.
  std::vector<std::string> verifyRecords() const;

  // ---- the oracle participant's own probes of the whole pool (session_store_oracle.cpp) ----
  // All of a trial's at once, one transaction, for its current pool; kept apart from `probes`.
  // `observations` (empty, or one per figure in the same order) are what the pads recorded, kept
  // so that the figures can be re-measured with other analysis settings.
  void commitOracleProbes(std::int64_t trial_id, const std::vector<OracleProbe>& probes,
                          const std::vector<ProbeResult>& observations = {});
  std::vector<OracleProbe> oracleProbes(std::int64_t trial_id) const;  // current pool, by id
  // The recorded observations of the current pool's oracle probes, by grasp id, checksums
  // verified; empty when the trial has none. Throws palpate::Error when the figures were stored
  // without them (a store written before schema 4).
  std::vector<ProbeResult> oracleObservations(std::int64_t trial_id) const;
  // Every table's rows in primary-key order without the columns named in `skip_columns` and
  // without the tables in `skip_tables`, as text (tests compare two stores with it).
  std::string dump(const std::vector<std::string>& skip_tables,
                   const std::vector<std::string>& skip_columns) const;
  std::string integrityCheck() const;  // "ok" when sound

 private:
  // Generic read, for the study library's own exports and analysis only (through
  // detail::StoreSql, store_internal.h): everything outside palpate_study uses the typed reads
  // above. Throws palpate::Error on a bad query.
  SqlTable query(const std::string& sql) const;
  friend struct detail::StoreSql;
  friend struct detail::AnnotationSql;  // the annotation task's tables (annotation_task.h)

  void checkWritable() const;
  void checkpoint();  // copies the WAL into study.sqlite (after a trial completes)
  std::int64_t insertEvent(std::int64_t trial_id, const std::string& kind, int grasp_id,
                           const nlohmann::json& payload);
  std::string dir_;
  StoreOptions options_;
  std::unique_ptr<SQLite::Database> db_;
  int lock_fd_ = -1;
  int schema_ = 0;  // the file's schema version when opened
  std::int64_t session_id_ = 0;
};

// The picks a sequence of subject events leaves (select adds, deselect removes, undo reverts the
// last select or deselect not yet undone), in pick order.
std::vector<int> replayPicks(const std::vector<std::pair<SubjectEventKind, int>>& events);

}  // namespace palpate::study
