#include "palpate/study/protocol.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <numeric>
#include <random>
#include <set>

#include "palpate/core/cloud_io.h"
#include "palpate/core/error.h"
#include "palpate/study/subject_record.h"
#include "store_internal.h"
#include "study_util.h"

namespace palpate::study {

namespace fs = std::filesystem;

namespace {

bool stopRequested(const std::atomic<bool>* stop) { return stop && stop->load(); }

const Grasp& findGrasp(const GraspPool& pool, int id) {
  for (const auto& g : pool.grasps) {
    if (g.id == id) return g;
  }
  throw Error("grasp " + std::to_string(id) + " is not in this trial's pool");
}

std::vector<Grasp> graspsOf(const GraspPool& pool, const std::vector<int>& ids,
                            GraspSource source) {
  std::vector<Grasp> out;
  for (int id : ids) {
    Grasp g = findGrasp(pool, id);
    g.source = source;
    out.push_back(g);
  }
  return out;
}

using detail::probesOfIds;

// The backend's missing reasons call the two sides "compared" and "reference"; the stored ones
// name the condition and the participant.
std::string relabel(std::string reason, Condition cond) {
  const std::string who = cond == Condition::kAlgorithm ? "algorithm"
                          : cond == Condition::kRandom  ? "random control"
                                                        : "top-ranked control";
  const std::pair<std::string, std::string> names[] = {
      {"compared probe", who + " probe"},   {"compared set", who + " set"},
      {"compared grasp", who + " grasp"},   {"reference probe", "participant probe"},
      {"reference set", "participant set"}, {"reference grasp", "participant grasp"}};
  for (const auto& [from, to] : names) {
    for (std::size_t at = reason.find(from); at != std::string::npos;
         at = reason.find(from, at + to.size())) {
      reason.replace(at, from.size(), to);
    }
  }
  return reason;
}

const StoredSelection* findSelection(const std::vector<StoredSelection>& all,
                                     const std::string& condition) {
  for (const auto& s : all) {
    if (s.condition == condition) return &s;
  }
  return nullptr;
}

}  // namespace

std::vector<int> randomControl(const GraspPool& pool, int n_a, std::uint64_t seed) {
  if (static_cast<int>(pool.grasps.size()) < n_a) {
    throw Error("the pool has " + std::to_string(pool.grasps.size()) +
                " grasps, fewer than n_a = " + std::to_string(n_a));
  }
  std::vector<int> ids;
  for (const auto& g : pool.grasps) ids.push_back(g.id);
  std::sort(ids.begin(), ids.end());
  // Partial Fisher-Yates with indices from the raw generator output (the same on every library).
  std::mt19937_64 rng(seed);
  for (int i = 0; i < n_a; ++i) {
    const std::uint64_t span = ids.size() - static_cast<std::size_t>(i);
    const std::size_t j = static_cast<std::size_t>(i) + static_cast<std::size_t>(rng() % span);
    std::swap(ids[i], ids[j]);
  }
  ids.resize(n_a);
  return ids;
}

std::vector<int> topRankedControl(const GraspPool& pool, int n_a) {
  if (static_cast<int>(pool.grasps.size()) < n_a) {
    throw Error("the pool has " + std::to_string(pool.grasps.size()) +
                " grasps, fewer than n_a = " + std::to_string(n_a));
  }
  std::vector<const Grasp*> sorted;
  for (const auto& g : pool.grasps) sorted.push_back(&g);
  std::stable_sort(sorted.begin(), sorted.end(), [](const Grasp* a, const Grasp* b) {
    if (a->scores.score != b->scores.score) return a->scores.score < b->scores.score;
    return a->id < b->id;
  });
  std::vector<int> ids;
  for (int i = 0; i < n_a; ++i) ids.push_back(sorted[i]->id);
  return ids;
}

ProtocolEngine::ProtocolEngine(SessionStore& store, TrialBackend& backend,
                               const EngineOptions& options)
    : store_(store), backend_(backend), def_(store.definition()) {
  store_.beginSession(backend_.name(), backend_.provenance(), options.command);
}

std::optional<TrialRow> ProtocolEngine::nextTrial(const std::string& participant) const {
  std::optional<TrialRow> pending;
  for (const TrialRow& t : store_.trials()) {
    if (!participant.empty() && t.participant != participant) continue;
    if (t.status == TrialStatus::kActive || t.status == TrialStatus::kPaused) return t;
    if (t.status == TrialStatus::kPending && !pending) pending = t;
  }
  return pending;
}

void ProtocolEngine::begin(std::int64_t trial_id, const std::string& subject_kind,
                           const std::string& subject_source) {
  const TrialRow t = store_.trial(trial_id);
  if (t.status == TrialStatus::kPending) {
    store_.startTrial(trial_id, subject_kind, subject_source);
  } else if (t.status == TrialStatus::kPaused) {
    store_.resumeTrial(trial_id);
  }
}

CaptureResult ProtocolEngine::loadCapture(std::int64_t trial_id) {
  const auto stored = store_.currentCapture(trial_id);
  PALPATE_CHECK(stored.has_value(), "trial " << trial_id << " has no capture");
  if (stored->cloud_id == cached_cloud_id_ && cached_capture_.cloud) return cached_capture_;
  CaptureResult c;
  LoadedCloud loaded = loadCloud(store_.verifiedCaptureFile(trial_id, *stored));
  c.cloud = loaded.cloud;
  c.grid = std::move(loaded.grid);
  c.base_from_camera = stored->base_from_camera;
  c.source = stored->source;
  cached_cloud_id_ = stored->cloud_id;
  cached_capture_ = c;
  return c;
}

void ProtocolEngine::doCapture(const TrialRow& t) {
  CaptureRequest req;
  req.object = &def_.objects.at(t.object_index);
  req.object_index = t.object_index;
  req.trial_index = t.trial_index;
  req.base_from_object = objectPose(def_, t.object_index, t.trial_index);
  req.seed = deriveSeed(t.seed, {10, static_cast<std::uint64_t>(t.capture_attempt)});
  req.attempt = t.capture_attempt;
  req.record_dir = (fs::path(store_.dir()) / "captures" / ("trial_" + std::to_string(t.id)) /
                    ("attempt_" + std::to_string(t.capture_attempt)))
                       .string();
  const CaptureResult c = backend_.capture(req);
  if (!c.cloud || c.cloud->empty()) {
    throw Error("the capture of '" + t.object + "' (trial " + std::to_string(t.trial_index + 1) +
                ") gave no points; check the object and the camera, then resume");
  }
  const std::string tmp =
      (fs::path(store_.dir()) / "clouds" / (".capture-" + std::to_string(::getpid()) + ".pcd"))
          .string();
  saveCloud(tmp, *c.cloud, c.grid);
  store_.commitCapture(t.id, tmp, c.cloud->size(), c.base_from_camera, c.source);
}

void ProtocolEngine::doPool(const TrialRow& t) {
  const CaptureResult c = loadCapture(t.id);
  const GraspPool pool = backend_.computePool(
      c, deriveSeed(t.seed, {20, static_cast<std::uint64_t>(t.capture_attempt)}));
  if (pool.grasps.empty()) {
    throw Error("no feasible grasp on '" + t.object + "' (trial " +
                std::to_string(t.trial_index + 1) + "); redo the capture or skip the trial");
  }
  store_.commitPool(t.id, store_.currentCapture(t.id)->cloud_id, pool);
}

void ProtocolEngine::doSelect(const TrialRow& t) {
  const CaptureResult c = loadCapture(t.id);
  const std::int64_t pool_id = *store_.currentPoolId(t.id);
  // The stored pool, not the in-memory one: a resumed trial must see the same numbers.
  const GraspPool pool = store_.pool(pool_id);
  const AlgorithmSelection alg = backend_.selectAlgorithm(c, pool);
  std::set<int> seen;
  for (int id : alg.grasp_ids) {
    findGrasp(pool, id);
    if (!seen.insert(id).second) {
      throw InternalError("the backend's algorithm selection lists grasp " + std::to_string(id) +
                          " twice");
    }
  }
  if (alg.grasp_ids.empty()) {
    store_.skipTrial(t.id,
                     "the algorithm selected no grasp (n_a = 0): no tactile pose matched "
                     "the pool");
    return;
  }
  const int n_a = static_cast<int>(alg.grasp_ids.size());
  std::vector<StoredSelection> sels;
  for (Condition cond : def_.conditions) {
    StoredSelection s;
    s.condition = toString(cond);
    if (cond == Condition::kAlgorithm) {
      s.grasp_ids = alg.grasp_ids;
      s.details = alg.details;
    } else if (cond == Condition::kRandom) {
      const std::uint64_t seed =
          deriveSeed(t.seed, {30, static_cast<std::uint64_t>(t.capture_attempt)});
      s.grasp_ids = randomControl(pool, n_a, seed);
      s.details = {{"seed", std::to_string(seed)}};
    } else {
      s.grasp_ids = topRankedControl(pool, n_a);
      s.details = {{"rule", "lowest ranking cost, ties by id"}};
    }
    sels.push_back(std::move(s));
  }
  store_.commitSelections(t.id, pool_id, sels);
}

std::vector<int> ProtocolEngine::probeOrder(std::int64_t trial_id) const {
  const auto sels = store_.selections(trial_id);
  // Human picks first, then each condition's; a grasp in several sets is probed once.
  std::vector<int> order;
  std::set<int> queued;
  auto queue = [&](const StoredSelection* s) {
    if (!s) return;
    for (int id : s->grasp_ids) {
      if (queued.insert(id).second) order.push_back(id);
    }
  };
  queue(findSelection(sels, kHumanSelection));
  for (Condition cond : def_.conditions) queue(findSelection(sels, toString(cond)));
  return order;
}

std::vector<int> ProtocolEngine::probesRemaining(std::int64_t trial_id) const {
  std::set<int> done;
  for (const auto& p : store_.probes(trial_id)) done.insert(p.grasp_id);
  std::vector<int> out;
  for (int id : probeOrder(trial_id)) {
    if (!done.count(id)) out.push_back(id);
  }
  return out;
}

bool ProtocolEngine::doExecute(const TrialRow& t, const std::atomic<bool>* stop) {
  const CaptureResult c = loadCapture(t.id);
  const GraspPool pool = store_.pool(*store_.currentPoolId(t.id));
  const auto sels = store_.selections(t.id);
  // The request lists every grasp of probeOrder with the sets it belongs to; those with a stored
  // probe are marked done (a resumed execution probes only the rest).
  ExecutionRequest req;
  req.study_id = store_.studyId();
  req.trial_id = t.id;
  req.participant = t.participant;
  req.object = t.object;
  req.trial_index = t.trial_index;
  req.capture = &c;
  std::map<int, std::size_t> index;
  for (int id : probeOrder(t.id)) {
    index.emplace(id, req.items.size());
    ExecutionRequest::Item item;
    item.grasp = findGrasp(pool, id);
    item.seed = deriveSeed(t.seed, {40, static_cast<std::uint64_t>(id)});
    req.items.push_back(std::move(item));
  }
  std::vector<std::string> set_names{kHumanSelection};
  for (Condition cond : def_.conditions) set_names.push_back(toString(cond));
  for (const auto& name : set_names) {
    if (const StoredSelection* s = findSelection(sels, name)) {
      for (int id : s->grasp_ids) req.items[index.at(id)].conditions.push_back(name);
    }
  }
  for (const auto& p : store_.probes(t.id)) {
    const auto it = index.find(p.grasp_id);
    if (it != index.end()) req.items[it->second].done = true;
  }
  req.exchange_dir =
      (fs::path(store_.dir()) / "execution" / ("trial_" + std::to_string(t.id))).string();
  const PadGeometry pad_geometry;
  const auto commit = [&](const ProbeResult& r) {
    const auto it = index.find(r.grasp_id);
    if (it == index.end() || req.items[it->second].done) {
      throw InternalError("the backend executed grasp " + std::to_string(r.grasp_id) +
                          ", which is not to be probed in this trial");
    }
    for (const auto& pad : r.pads) {
      if (pad.pressure_kpa.rows() != pad_geometry.rows ||
          pad.pressure_kpa.cols() != pad_geometry.cols) {
        throw InternalError("the backend's pressure image is not " +
                            std::to_string(pad_geometry.rows) + " x " +
                            std::to_string(pad_geometry.cols));
      }
    }
    store_.commitProbe(t.id, r);
    req.items[it->second].done = true;
  };
  if (!backend_.execute(req, commit, stop)) return false;
  for (const auto& item : req.items) {
    if (!item.done) {
      throw InternalError("the backend's execution left grasp " + std::to_string(item.grasp.id) +
                          " without a probe");
    }
  }
  store_.setStep(t.id, TrialStep::kMetrics);
  return true;
}

void ProtocolEngine::doMetrics(const TrialRow& t) {
  const GraspPool pool = store_.pool(*store_.currentPoolId(t.id));
  const auto sels = store_.selections(t.id);
  const auto probes = store_.probes(t.id);
  const StoredSelection* human_sel = findSelection(sels, kHumanSelection);
  PALPATE_CHECK(human_sel, "metrics without the subject's selection");
  const auto human = graspsOf(pool, human_sel->grasp_ids, GraspSource::kHuman);
  const auto human_probes = probesOfIds(probes, human_sel->grasp_ids);
  std::vector<SessionStore::MetricRow> rows;
  for (Condition cond : def_.conditions) {
    const StoredSelection* s = findSelection(sels, toString(cond));
    PALPATE_CHECK(s, "condition " << toString(cond) << " has no selection");
    const auto grasps =
        graspsOf(pool, s->grasp_ids,
                 cond == Condition::kAlgorithm ? GraspSource::kAlgorithm : GraspSource::kPool);
    const auto matches =
        backend_.compare(human, human_probes, grasps, probesOfIds(probes, s->grasp_ids));
    PALPATE_CHECK(matches.size() == grasps.size(), "the backend compared "
                                                       << matches.size() << " of " << grasps.size()
                                                       << " grasps");
    for (MatchMetrics m : matches) {
      m.missing_reason = relabel(m.missing_reason, cond);
      rows.push_back({toString(cond), m});
    }
  }
  // Inter-participant agreement: this subject's picks against every earlier participant's on
  // the same object and trial (same seeded pose, so base-frame grasps are comparable).
  std::vector<SessionStore::AgreementRow> agreement;
  for (const TrialRow& other : store_.trials()) {
    if (other.participant_id == t.participant_id || other.object_index != t.object_index ||
        other.trial_index != t.trial_index || other.status != TrialStatus::kDone) {
      continue;
    }
    const auto other_sels = store_.selections(other.id);
    const StoredSelection* other_human = findSelection(other_sels, kHumanSelection);
    if (!other_human) continue;
    const GraspPool other_pool = store_.pool(*store_.currentPoolId(other.id));
    const auto reference = graspsOf(other_pool, other_human->grasp_ids, GraspSource::kHuman);
    const auto reference_probes = probesOfIds(store_.probes(other.id), other_human->grasp_ids);
    for (const auto& m : backend_.compare(reference, reference_probes, human, human_probes)) {
      agreement.push_back({other.id, m});
    }
  }
  store_.commitMetrics(t.id, rows, agreement);
}

TrialStep ProtocolEngine::advance(std::int64_t trial_id, const std::atomic<bool>* stop) {
  for (;;) {
    const TrialRow t = store_.trial(trial_id);
    if (t.status == TrialStatus::kSkipped || t.status == TrialStatus::kDone) return t.step;
    if (t.status != TrialStatus::kActive) {
      throw Error("trial " + std::to_string(trial_id) + " is " + toString(t.status) +
                  "; begin or resume it first");
    }
    if (t.step == TrialStep::kSubject || stopRequested(stop)) return t.step;
    // A failing device or perception step is recorded as a fault event; the trial stays at its
    // step, to be retried (resume), redone (redo capture) or skipped.
    auto recorded = [&](const std::function<void()>& step) {
      try {
        step();
      } catch (const TryAgainLater&) {
        throw;  // waiting for an input (the runner's probe files) is no fault
      } catch (const Error& e) {
        try {
          store_.recordFault(t.id, std::string(toString(t.step)) + ": " + e.what());
        } catch (const std::exception&) {
          // The store itself failed (full, locked): the original error says more.
        }
        throw;
      }
    };
    switch (t.step) {
      case TrialStep::kCapture:
        recorded([&] { doCapture(t); });
        break;
      case TrialStep::kPool:
        recorded([&] { doPool(t); });
        break;
      case TrialStep::kSelect:
        recorded([&] { doSelect(t); });
        break;
      case TrialStep::kExecute: {
        bool finished = false;
        recorded([&] { finished = doExecute(t, stop); });
        if (!finished) return TrialStep::kExecute;
        break;
      }
      case TrialStep::kMetrics:
        doMetrics(t);
        break;
      default:
        return t.step;
    }
  }
}

SubjectView ProtocolEngine::subjectView(std::int64_t trial_id) {
  const TrialRow t = store_.trial(trial_id);
  if (t.step != TrialStep::kSubject || t.status != TrialStatus::kActive) {
    throw Error("trial " + std::to_string(trial_id) + " is not waiting for the subject (step " +
                toString(t.step) + ", " + toString(t.status) + ")");
  }
  view_trial_ = t;
  view_pool_ = store_.pool(*store_.currentPoolId(trial_id));
  loadCapture(trial_id);  // fills the cache, which outlives the view
  SubjectView v;
  v.trial = &view_trial_;
  v.cloud = cached_capture_.cloud.get();
  v.pool = &view_pool_;
  v.n_a = t.n_a;
  const auto events = store_.subjectEvents(trial_id);
  v.picks = replayPicks(events);
  v.actions = events.size();
  return v;
}

void ProtocolEngine::checkPickable(std::int64_t trial_id, int grasp_id) {
  const TrialRow t = store_.trial(trial_id);
  if (t.step != TrialStep::kSubject || t.status != TrialStatus::kActive) {
    throw Error("trial " + std::to_string(trial_id) + " is not waiting for the subject");
  }
  if (grasp_id >= 0) findGrasp(store_.pool(*store_.currentPoolId(trial_id)), grasp_id);
}

void ProtocolEngine::select(std::int64_t trial_id, int grasp_id) {
  checkPickable(trial_id, grasp_id);
  store_.addSubjectEvent(trial_id, SubjectEventKind::kSelect, grasp_id, {});
}

void ProtocolEngine::deselect(std::int64_t trial_id, int grasp_id) {
  checkPickable(trial_id, grasp_id);
  store_.addSubjectEvent(trial_id, SubjectEventKind::kDeselect, grasp_id, {});
}

void ProtocolEngine::undo(std::int64_t trial_id) {
  checkPickable(trial_id, -1);
  // With the grasp whose pick it reverts: a resumed selection rebuilds its undo history from it.
  store_.addSubjectEvent(trial_id, SubjectEventKind::kUndo, undoTarget(store_, trial_id), {});
}

void ProtocolEngine::viewChange(std::int64_t trial_id, const Pose& camera) {
  checkPickable(trial_id, -1);
  if (!camera.matrix().allFinite()) throw Error("view change: the camera pose is not finite");
  store_.addSubjectEvent(trial_id, SubjectEventKind::kViewChange, -1,
                         {{"base_from_view", detail::poseToJson(camera)}});
}

void ProtocolEngine::confirm(std::int64_t trial_id) {
  store_.confirmHuman(trial_id, replayPicks(store_.subjectEvents(trial_id)));
}

void ProtocolEngine::apply(std::int64_t trial_id, const SubjectAction& a) {
  switch (a.kind) {
    case SubjectEventKind::kSelect:
      select(trial_id, a.grasp_id);
      return;
    case SubjectEventKind::kDeselect:
      deselect(trial_id, a.grasp_id);
      return;
    case SubjectEventKind::kUndo:
      undo(trial_id);
      return;
    case SubjectEventKind::kRedo:  // flagged, so the redo history survives a resume
      checkPickable(trial_id, a.grasp_id);
      store_.addSubjectEvent(trial_id,
                             a.picked ? SubjectEventKind::kSelect : SubjectEventKind::kDeselect,
                             a.grasp_id, {{"redo", true}});
      return;
    case SubjectEventKind::kViewChange:
      viewChange(trial_id, a.camera);
      return;
    case SubjectEventKind::kConfirm:
      confirm(trial_id);
      return;
  }
}

void ProtocolEngine::pause(std::int64_t trial_id, const std::string& reason) {
  store_.pauseTrial(trial_id, reason);
}

void ProtocolEngine::redoCapture(std::int64_t trial_id, const std::string& reason) {
  store_.redoCapture(trial_id, reason);
  cached_cloud_id_ = 0;
  cached_capture_ = {};
}

void ProtocolEngine::skip(std::int64_t trial_id, const std::string& reason) {
  store_.skipTrial(trial_id, reason);
}

bool ProtocolEngine::runTrial(std::int64_t trial_id, Subject& subject,
                              const std::atomic<bool>* stop) {
  TrialRow t = store_.trial(trial_id);
  if (t.status == TrialStatus::kDone || t.status == TrialStatus::kSkipped) return true;
  if (t.status != TrialStatus::kPending && t.subject_kind != subject.kind()) {
    throw Error("trial " + std::to_string(trial_id) + " of " + t.participant +
                " was started with a " + t.subject_kind + " subject; continue it the same way");
  }
  begin(trial_id, subject.kind(), subject.source());
  auto stopHere = [&] {
    store_.pauseTrial(trial_id, "stop requested");
    return false;
  };
  for (;;) {
    const TrialStep step = advance(trial_id, stop);
    t = store_.trial(trial_id);
    if (t.status == TrialStatus::kDone || t.status == TrialStatus::kSkipped) return true;
    if (step != TrialStep::kSubject) return stopHere();  // advance() only stops early on `stop`
    for (;;) {
      if (stopRequested(stop)) return stopHere();
      const SubjectView view = subjectView(trial_id);
      const SubjectAction a = subject.next(view);
      apply(trial_id, a);
      if (a.kind == SubjectAction::Kind::kConfirm) break;
    }
  }
}

RunSummary runStudy(
    ProtocolEngine& engine,
    const std::function<std::unique_ptr<Subject>(const ParticipantRow&)>& subject_for,
    const RunOptions& options) {
  RunSummary summary;
  std::map<std::int64_t, ParticipantRow> participants;
  for (const auto& p : engine.store().participants()) participants[p.id] = p;
  if (!options.participant.empty()) {
    bool known = false;
    for (const auto& [id, p] : participants) known = known || p.code == options.participant;
    if (!known) throw Error("no participant '" + options.participant + "' in this study");
  }
  std::size_t done_before = 0;
  for (const auto& t : engine.store().trials()) {
    if (!options.participant.empty() && t.participant != options.participant) continue;
    ++summary.trials_total;
    if (t.status == TrialStatus::kDone || t.status == TrialStatus::kSkipped) ++done_before;
  }
  std::map<std::int64_t, std::unique_ptr<Subject>> subjects;
  while (auto t = engine.nextTrial(options.participant)) {
    auto& subject = subjects[t->participant_id];
    if (!subject) subject = subject_for(participants.at(t->participant_id));
    bool finished = false;
    try {
      finished = engine.runTrial(t->id, *subject, options.stop);
    } catch (const TryAgainLater&) {
      throw;  // the trial waits (an external runner): never redone or skipped for it
    } catch (const Error& e) {
      if (options.unattended_attempts <= 0) throw;
      const TrialRow now = engine.store().trial(t->id);
      const std::string reason = std::string("unattended run: ") + e.what();
      if (now.capture_attempt < options.unattended_attempts && now.step < TrialStep::kExecute) {
        engine.redoCapture(t->id, reason);
        ++summary.recaptures;
      } else {
        engine.skip(t->id, reason);
        ++summary.trials_skipped;
      }
      continue;
    }
    if (!finished) {
      summary.stopped = true;
      break;
    }
    ++summary.trials_done;
    if (options.progress) {
      options.progress(done_before + summary.trials_done, summary.trials_total,
                       engine.store().trial(t->id));
    }
  }
  summary.trials_remaining = summary.trials_total - done_before - summary.trials_done;
  return summary;
}

}  // namespace palpate::study
