#include "palpate/hardware/probe.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>

namespace palpate::hw {

const char* toString(ProbeStep step) {
  switch (step) {
    case ProbeStep::kPrepare:
      return "prepare";
    case ProbeStep::kPreGrasp:
      return "pre_grasp";
    case ProbeStep::kApproach:
      return "approach";
    case ProbeStep::kClose:
      return "close";
    case ProbeStep::kSqueeze:
      return "squeeze";
    case ProbeStep::kRecord:
      return "record";
    case ProbeStep::kRelease:
      return "release";
    case ProbeStep::kRetreat:
      return "retreat";
    case ProbeStep::kDone:
      return "done";
  }
  return "?";
}

const char* observationStepName(ProbeStep step) {
  switch (step) {
    case ProbeStep::kPreGrasp:
      return "pre_grasp";
    case ProbeStep::kPrepare:
    case ProbeStep::kApproach:
      return "approach";
    case ProbeStep::kClose:
      return "close";
    case ProbeStep::kSqueeze:
    case ProbeStep::kRecord:
      return "squeeze";
    case ProbeStep::kRelease:
      return "release";
    case ProbeStep::kRetreat:
      return "retreat";
    case ProbeStep::kDone:
      return "";
  }
  return "";
}

const char* toString(ProbeOutcome outcome) {
  switch (outcome) {
    case ProbeOutcome::kContact:
      return "contact";
    case ProbeOutcome::kNoContact:
      return "no_contact";
    case ProbeOutcome::kFault:
      return "fault";
  }
  return "?";
}

namespace {

std::string checkParams(const ProbeParams& p) {
  std::ostringstream os;
  if (!(p.pre_grasp_distance >= 0)) os << "pre_grasp_distance must be >= 0 m; ";
  if (!(p.open_clearance >= 0)) os << "open_clearance must be >= 0 m; ";
  if (!(p.close_speed > 0)) os << "close_speed must be > 0 m/s; ";
  if (!(p.close_force > 0) || !(p.squeeze_force > 0)) os << "forces must be > 0 N; ";
  if (!(p.contact_pressure_kpa > 0)) os << "contact_pressure_kpa must be > 0; ";
  if (!(p.squeeze >= 0)) os << "squeeze must be >= 0 m; ";
  if (p.frames < 1 || p.tare_frames < 1) os << "frames and tare_frames must be >= 1; ";
  if (p.poll_period.count() <= 0 || p.frame_period.count() < 0) os << "periods must be > 0; ";
  if (!(p.contact_threshold_kpa >= 0)) os << "contact_threshold_kpa must be >= 0; ";
  if (p.frames > maxRecordFrames(p)) {
    os << p.frames << " frames at " << toMilliseconds(p.frame_period)
       << " ms take longer than the record timeout of " << toMilliseconds(p.record_timeout)
       << " ms (at most " << maxRecordFrames(p) << " frames); ";
  }
  return os.str();
}

class Probe {
 public:
  Probe(const ProbeRig& rig, const ProbeParams& p, ProbeRecord& rec)
      : rig_(rig), p_(p), rec_(rec), clock_(rig.arm->clock()), t0_(clock_->now()) {}

  void run(const Grasp& grasp) {
    if (!prepare(grasp)) return;
    const Pose base_from_grasp = rig_.kinematics->baseFromWorld() * grasp.frame;
    Pose base_from_pre = base_from_grasp;
    base_from_pre.translation() -= p_.pre_grasp_distance * base_from_grasp.linear().col(0);

    begin(ProbeStep::kPreGrasp);
    if (!ok(rig_.arm->moveToPose(base_from_pre, MotionKind::kJoint, p_.arm_timeout))) return;
    begin(ProbeStep::kApproach);
    if (!ok(rig_.arm->moveToPose(base_from_grasp, MotionKind::kLinear, p_.arm_timeout))) return;
    const Pose base_from_tcp = rig_.arm->readState().base_from_tcp;
    rec_.world_from_tcp = rig_.kinematics->params().world_from_base * base_from_tcp;

    begin(ProbeStep::kClose);
    bool contact = false;
    if (!close(contact)) return;
    if (contact) {
      begin(ProbeStep::kSqueeze);
      const auto& g = rig_.gripper->geometry();
      const double target = p_.squeeze > 0
                                ? std::max(g.closed_width, rec_.contact_width - p_.squeeze)
                                : g.closed_width;  // force-limited: the load stops the jaws
      if (!ok(rig_.gripper->command({target, p_.close_speed, p_.squeeze_force}))) return;
      GripperState st;
      if (!ok(waitForGripper(*rig_.gripper, p_.gripper_timeout, p_.poll_period, &st))) return;
    }
    begin(ProbeStep::kRecord);
    if (!record(base_from_tcp)) return;
    const bool touched = rec_.pads[0].contacts.size() + rec_.pads[1].contacts.size() > 0;
    rec_.outcome = contact || touched ? ProbeOutcome::kContact : ProbeOutcome::kNoContact;

    begin(ProbeStep::kRelease);
    if (!openJaws()) return;
    begin(ProbeStep::kRetreat);
    if (!ok(rig_.arm->moveToPose(base_from_pre, MotionKind::kLinear, p_.arm_timeout))) return;
    begin(ProbeStep::kDone);
    finish();
  }

  // Stops and deactivates every device; the faulty one stays in kError. Never throws.
  void makeSafe() {
    auto guard = [](auto&& f) {
      try {
        f();
      } catch (...) {
      }
    };
    if (rig_.arm) guard([&] { rig_.arm->stop(); });
    if (rig_.gripper && rig_.gripper->state() != LifecycleState::kUnconfigured)
      guard([&] { rig_.gripper->stop(); });
    std::vector<Device*> devices = {rig_.arm, rig_.gripper, rig_.pads[0], rig_.pads[1]};
    for (Device* d : devices) {
      if (d && d->active()) guard([&] { d->deactivate(); });
    }
  }

  void fail(Status s) {
    if (rec_.outcome == ProbeOutcome::kFault && !rec_.fault.ok()) return;  // keep the first
    rec_.outcome = ProbeOutcome::kFault;
    rec_.fault = std::move(s);
    rec_.fault_step = step_;
    finish();
    makeSafe();
  }

 private:
  bool ok(Status s) {
    if (s.ok()) return true;
    fail(std::move(s));
    return false;
  }

  void begin(ProbeStep s) {
    closeTiming();
    step_ = s;
    if (s != ProbeStep::kDone)
      rec_.timings.push_back({s, toMilliseconds(clock_->now() - t0_), 0.0});
  }
  void closeTiming() {
    if (!rec_.timings.empty() && rec_.timings.back().duration_ms == 0.0) {
      rec_.timings.back().duration_ms =
          toMilliseconds(clock_->now() - t0_) - rec_.timings.back().start_ms;
    }
  }
  void finish() {
    closeTiming();
    rec_.total_ms = toMilliseconds(clock_->now() - t0_);
  }

  double openWidth() const {
    const auto& g = rig_.gripper->geometry();
    return std::min(g.open_width, std::max(g.closed_width, grasp_width_ + p_.open_clearance));
  }

  bool openJaws() {
    const auto& g = rig_.gripper->geometry();
    if (!ok(rig_.gripper->command({openWidth(), g.max_speed, p_.close_force}))) return false;
    GripperState st;
    return ok(waitForGripper(*rig_.gripper, p_.gripper_timeout, p_.poll_period, &st));
  }

  bool prepare(const Grasp& grasp) {
    begin(ProbeStep::kPrepare);
    grasp_width_ = grasp.width > 0 && std::isfinite(grasp.width)
                       ? grasp.width
                       : rig_.gripper->geometry().open_width;
    if (!grasp.frame.matrix().allFinite()) {
      return ok(Status::fail(FaultCode::kInvalidCommand,
                             "grasp " + std::to_string(grasp.id) + " has a non-finite frame"));
    }
    std::vector<Device*> devices = {rig_.arm, rig_.gripper, rig_.pads[0], rig_.pads[1]};
    for (Device* d : devices) {
      if (!ok(d->bringUp())) return false;
    }
    if (!openJaws()) return false;
    for (TactileSensor* pad : rig_.pads) {
      if (!ok(pad->tare(p_.tare_frames, p_.frame_period))) return false;
    }
    return true;
  }

  bool readPressure(int k, PressureFrame& out) {
    TactileFrame f;
    if (!ok(rig_.pads[k]->read(f))) return false;
    out = rig_.pads[k]->pressure(f);
    return true;
  }

  bool close(bool& contact) {
    const auto& g = rig_.gripper->geometry();
    if (!ok(rig_.gripper->command({g.closed_width, p_.close_speed, p_.close_force}))) return false;
    const TimePoint start = clock_->now();
    for (;;) {
      clock_->sleepFor(p_.poll_period);
      GripperState st;
      if (!ok(rig_.gripper->read(st))) return false;
      double peak = 0.0;
      for (int k = 0; k < 2; ++k) {
        PressureFrame pf;
        if (!readPressure(k, pf)) return false;
        peak = std::max(peak, pf.max());
      }
      if (st.object == HandEObject::kContactClosing) rec_.contact_by_gripper = true;
      if (peak > p_.contact_pressure_kpa) rec_.contact_by_pressure = true;
      if (rec_.contact_by_gripper || rec_.contact_by_pressure) {
        if (!rec_.contact_by_gripper && !ok(rig_.gripper->stop())) return false;
        contact = true;
        rec_.contact_width = st.width;
        return true;
      }
      if (st.object == HandEObject::kAtPosition || st.object == HandEObject::kContactOpening) {
        contact = false;  // closed on nothing
        rec_.contact_width = st.width;
        return true;
      }
      if (clock_->now() - start >= p_.gripper_timeout) {
        std::ostringstream os;
        os << "no contact and not closed after " << toMilliseconds(p_.gripper_timeout)
           << " ms (width " << st.width * 1e3 << " mm)";
        return ok(Status::fail(FaultCode::kTimeout, os.str()));
      }
    }
  }

  bool record(const Pose& base_from_tcp) {
    const TimePoint start = clock_->now();
    for (int i = 0; i < p_.frames; ++i) {
      for (int k = 0; k < 2; ++k) {
        PressureFrame pf;
        if (!readPressure(k, pf)) return false;
        rec_.pads[k].frames.push_back(std::move(pf));
      }
      if (clock_->now() - start > p_.record_timeout) {
        return ok(Status::fail(FaultCode::kTimeout, "recording took longer than the timeout"));
      }
      if (i + 1 < p_.frames) clock_->sleepFor(p_.frame_period);
    }
    GripperState st;
    if (!ok(rig_.gripper->read(st))) return false;
    rec_.squeezed_width = st.width;
    for (int k = 0; k < 2; ++k) {
      PadTrace& pad = rec_.pads[k];
      pad.base_from_pad = base_from_tcp * tcpFromPad(k, st.width);
      pad.mean = meanPressure(pad.frames);
      const PadGeometry& g = rig_.pads[k]->geometry();
      pad.contacts =
          contactPoints(pad.mean, pad.base_from_pad, g, p_.foam, p_.contact_threshold_kpa);
      PadObservation& obs = rec_.observation.pads[k];
      obs.pressure_kpa.resize(g.rows, g.cols);
      for (int r = 0; r < g.rows; ++r) {
        for (int c = 0; c < g.cols; ++c) obs.pressure_kpa(r, c) = pad.mean.at(r, c);
      }
      obs.contact_points.clear();
      for (const ContactPoint& cp : pad.contacts) obs.contact_points.push_back(cp.pad);
    }
    return true;
  }

  const ProbeRig& rig_;
  const ProbeParams& p_;
  ProbeRecord& rec_;
  ClockPtr clock_;
  TimePoint t0_;
  ProbeStep step_ = ProbeStep::kPrepare;
  double grasp_width_ = 0.0;
};

}  // namespace

namespace {

// The record's observation summary: ok / fault / fault step and the jaw width (the pads are
// filled when they record).
void summarise(ProbeRecord& rec) {
  ProbeObservation& o = rec.observation;
  o.width_m = rec.squeezed_width;
  o.ok = rec.outcome != ProbeOutcome::kFault;
  if (!o.ok) {
    o.fault = std::string(toString(rec.fault.code)) + ": " + rec.fault.message;
    o.fault_step = observationStepName(rec.fault_step);
    if (o.fault_step.empty()) o.fault_step = "approach";
  }
}

ProbeRecord probeGraspUnsummarised(const ProbeRig& rig, const Grasp& grasp,
                                   const ProbeParams& params) {
  ProbeRecord rec;
  rec.observation.grasp_id = grasp.id;
  if (!rig.arm || !rig.gripper || !rig.pads[0] || !rig.pads[1] || !rig.kinematics) {
    rec.fault = Status::fail(FaultCode::kInvalidCommand,
                             "probe: the rig needs an arm, a gripper, two pads and kinematics");
    rec.fault_step = ProbeStep::kPrepare;
    return rec;
  }
  rec.world_from_base = rig.kinematics->params().world_from_base;
  if (const std::string bad = checkParams(params); !bad.empty()) {
    rec.fault = Status::fail(FaultCode::kInvalidCommand, "ProbeParams: " + bad);
    rec.fault_step = ProbeStep::kPrepare;
    return rec;
  }
  Probe probe(rig, params, rec);
  try {
    probe.run(grasp);
  } catch (const std::exception& e) {
    probe.fail(Status::fail(FaultCode::kInternal, std::string("probe: unexpected: ") + e.what()));
  } catch (...) {
    probe.fail(Status::fail(FaultCode::kInternal, "probe: unexpected non-standard exception"));
  }
  return rec;
}

}  // namespace

ProbeRecord probeGrasp(const ProbeRig& rig, const Grasp& grasp, const ProbeParams& params) {
  ProbeRecord rec = probeGraspUnsummarised(rig, grasp, params);
  summarise(rec);
  return rec;
}

int maxRecordFrames(const ProbeParams& params) {
  if (params.frame_period.count() <= 0) return std::numeric_limits<int>::max();
  const auto n = params.record_timeout / params.frame_period;
  return static_cast<int>(std::clamp<decltype(n)>(n, 1, std::numeric_limits<int>::max()));
}

}  // namespace palpate::hw
