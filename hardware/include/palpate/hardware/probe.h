#pragma once

#include <array>
#include <string>
#include <vector>

#include "palpate/core/file_formats.h"
#include "palpate/core/tactile_data.h"
#include "palpate/core/types.h"
#include "palpate/hardware/arm.h"
#include "palpate/hardware/gripper.h"
#include "palpate/hardware/kinematics.h"
#include "palpate/hardware/tactile.h"

namespace palpate::hw {

// Prehensile probing of one grasp (paper IV, "prehensile probing manipulation"), step by step.
enum class ProbeStep {
  kPrepare,   // bring devices up, open the jaws, tare the pads in free air
  kPreGrasp,  // joint move to the grasp backed off along -approach
  kApproach,  // straight line to the grasp
  kClose,     // close slowly until contact (gOBJ = 2 or pad pressure over the threshold)
  kSqueeze,   // close a little further, to the squeeze target
  kRecord,    // record N tactile frames per pad
  kRelease,   // open the jaws
  kRetreat,   // straight line back to the pre-grasp
  kDone,
};
const char* toString(ProbeStep step);
// The step as a ProbeObservation names where a probe faulted: "pre_grasp", "approach" (prepare,
// approach), "close", "squeeze" (squeeze, record), "release", "retreat"; kDone -> "".
const char* observationStepName(ProbeStep step);

enum class ProbeOutcome { kContact, kNoContact, kFault };
const char* toString(ProbeOutcome outcome);

struct ProbeParams {
  double pre_grasp_distance = 0.10;   // m back along -approach, >= 0
  double open_clearance = 0.010;      // m added to the grasp width for the approach (capped by
                                      // the stroke), >= 0
  double close_speed = 0.02;          // m/s while closing onto the object, > 0
  double close_force = 20.0;          // N force limit while closing (the Hand-E minimum)
  double contact_pressure_kpa = 2.0;  // kPa on any taxel that counts as contact, > 0
  // The squeeze after contact. 0 = force-limited, as the Hand-E does it: close on until the
  // object pushes back with squeeze_force (the force register's setting; 20-130 N), the jaws
  // stop there (gOBJ = 2). > 0: close at most this much further (m), the force still limiting.
  double squeeze = 0.0;
  double squeeze_force = 20.0;  // N, the grip force of the squeeze (docs/tactile_model.md)
  int frames = 10;              // tactile frames recorded per pad, >= 1
  int tare_frames = 5;          // frames averaged for the tare, >= 1
  Duration frame_period = std::chrono::milliseconds(10);  // between recorded frames
  Duration poll_period = std::chrono::milliseconds(5);    // gripper/pad polling while closing
  double contact_threshold_kpa = 0.5;                     // kPa for a contact point, >= 0
  // Timeouts per step.
  Duration arm_timeout = std::chrono::seconds(20);
  Duration gripper_timeout = std::chrono::seconds(5);
  Duration record_timeout = std::chrono::seconds(2);
  FoamModel foam;  // for the contact points (the same model as the pads')
};

// The device-level detail behind one pad's observation.
struct PadTrace {
  std::vector<PressureFrame> frames;   // recorded frames (tared, kPa)
  PressureFrame mean;                  // their mean
  std::vector<ContactPoint> contacts;  // from the mean frame
  Pose base_from_pad = Pose::Identity();
};

struct StepTiming {
  ProbeStep step = ProbeStep::kPrepare;
  double start_ms = 0.0;  // on the probe's clock, from the probe's start
  double duration_ms = 0.0;
};

struct ProbeRecord {
  // What the probe observed, in core's probe model: grasp id, ok / fault / fault_step (in
  // observationStepName's words), the jaw width while recording and per pad the mean frame
  // (rows x cols of the pad's geometry) with its contact points in the pad frame. The fields below
  // are the device-level detail.
  ProbeObservation observation;
  ProbeOutcome outcome = ProbeOutcome::kFault;
  Status fault;                             // why, when outcome == kFault
  ProbeStep fault_step = ProbeStep::kDone;  // the step it happened in
  bool contact_by_gripper = false;          // gOBJ = 2 stopped the close
  bool contact_by_pressure = false;         // the pressure threshold stopped the close
  double contact_width = 0.0;  // m, jaw width at first contact (no contact: where the close ended)
  double squeezed_width = 0.0;              // m, jaw width while recording
  std::array<PadTrace, 2> pads;
  Pose world_from_tcp = Pose::Identity();  // feedback pose at the grasp
  Pose world_from_base = Pose::Identity();
  std::vector<StepTiming> timings;
  double total_ms = 0.0;
};

// The devices a probe drives. The grasp is in the world frame; kinematics maps it to the base.
struct ProbeRig {
  Arm* arm = nullptr;
  Gripper* gripper = nullptr;
  std::array<TactileSensor*, 2> pads{{nullptr, nullptr}};
  const Gen3Kinematics* kinematics = nullptr;
};

// Executes one grasp. Never throws (bad params or a missing device give a kFault record): on a
// fault every device is stopped and deactivated (the faulty one stays in kError) and the record
// names the fault and the step.
ProbeRecord probeGrasp(const ProbeRig& rig, const Grasp& grasp, const ProbeParams& params = {});

// A probe as its probe file (file_formats.h ProbeFile, kProbeFormat): the record's grasp id,
// outcome, fault and squeezed width, each pad's recorded frames (t_s: seconds on the probe's
// clock), and the device detail under "device" (outcome, fault code, contact flags and widths,
// poses, step timings, per pad its pose and localized contacts in the pad, base and world frames).
// `trial_id` is the plan's trial ("" outside a study).
ProbeFile probeFileOf(const ProbeRecord& record, const std::string& trial_id);

// What a probe file observed, in core's probe model: its grasp id, ok / fault and width, and per
// pad that recorded frames their mean (pressure_kpa) and the contact points of that mean in the
// pad frame (contactPoints with params.foam and params.contact_threshold_kpa). Every reader of
// probe files derives the pads this way, so a file gives the same observation whoever wrote it.
ProbeObservation observationOf(const ProbeFile& file, const ProbeParams& params);

// The most frames a recording can take within params.record_timeout at params.frame_period
// (frames x period <= timeout); more would always end in a timeout fault.
int maxRecordFrames(const ProbeParams& params);

}  // namespace palpate::hw
