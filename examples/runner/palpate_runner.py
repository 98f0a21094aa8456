#!/usr/bin/env python3
"""Palpate's reference runner: executes a study's plan.json files and writes one probe file per
grasp (docs/external_runner.md, format "palpate plan 2" / "palpate probe 2").

It is the skeleton of a lab's own runner. Everything that touches the arm is in the class `Arm`:
five functions a lab replaces with its arm's calls (docs/external_runner.md "The reference runner"
maps each to the Kortex API of a Kinova Gen3). What is here around them is what any runner needs:
finding the plans, the order of the steps of a grasp, a fault with the step it happened in, and
probe files written atomically (a temporary name, then a rename), so Palpate never reads half a
file.

This file moves no arm. `--fake` runs `FakeArm`, which makes up the tactile data: every probe file
it writes says so ("device": {"fabricated": true, ...}), and the runner says so on stderr. Use it
to try the exchange end to end (tests/study/test_reference_runner.cpp does, on the sample study),
never as data.

Standard library only (Python 3.8 or later).
"""

import argparse
import glob
import json
import math
import os
import random
import sys
import time

PLAN_FORMAT = "palpate plan 2"
PROBE_FORMAT = "palpate probe 2"
ROWS, COLS = 10, 18  # taxels of one pad (the plan's "pad" says so too)
# The fault steps of a probe file, in the order of a grasp (docs/external_runner.md).
STEPS = ["pre_grasp", "approach", "close", "squeeze", "release", "retreat"]


class Fault(Exception):
    """A grasp that could not be executed: the step it happened in and what the arm said."""

    def __init__(self, step, message):
        super().__init__(message)
        self.step = step
        self.message = message


class Arm:
    """The functions a lab replaces with its arm's own calls. Poses are 4 x 4 row-major lists of
    16 numbers in the robot base frame (m), of the grasp frame: the tool frame must be set to it
    (the Hand-E's TCP midway between the pads). Each raises Fault(step, message) when the arm or
    the gripper does not do what it was asked, which the runner records in the probe file."""

    fabricated = False  # True only for an arm that makes its data up

    def move_joints(self, pose, step):
        """Joint-space move to `pose` (the pre-grasp): any collision-free path."""
        raise NotImplementedError("move_joints: call your arm here (docs/external_runner.md)")

    def move_linear(self, pose, step):
        """Straight-line Cartesian move of the tool frame to `pose` (approach, retreat)."""
        raise NotImplementedError("move_linear: call your arm here")

    def open_gripper(self, width_m, step):
        """Open the jaws to `width_m` (m between the pads)."""
        raise NotImplementedError("open_gripper: call your gripper here")

    def close_to_force(self, force_n, squeeze_m, step):
        """Close slowly until contact, then squeeze: squeeze_m == 0 means by force only (the
        jaws close on until the object pushes back with force_n); squeeze_m > 0 closes at most
        that much further, force_n still limiting. Returns the jaw opening reached (m)."""
        raise NotImplementedError("close_to_force: call your gripper here")

    def read_pads(self, frames, step):
        """`frames` frames of both pads: [pad of finger 0, pad of finger 1], each a list of
        (t_s, rows) with rows = 10 lists of 18 tared pressures in kPa (no contact = 0)."""
        raise NotImplementedError("read_pads: call your tactile arrays here")


class FakeArm(Arm):
    """Moves nothing and makes the tactile data up: a smooth contact patch per pad, seeded by
    the plan's seed, so a rerun writes the same numbers. Every `fault_every`-th grasp (counted
    from the start of this process; 0 = never) faults, the step cycling through STEPS."""

    fabricated = True

    def __init__(self, fault_every=0, grasp_s=0.0):
        self.fault_every = fault_every
        self.grasp_s = grasp_s
        self.count = 0
        self.faults = 0
        self.seed = 0
        self.width = 0.05
        self.planned_width = 0.05

    def begin_grasp(self, seed, width_m):
        self.count += 1
        self.seed = seed
        self.planned_width = width_m
        self.fail_at = None
        if self.fault_every > 0 and self.count % self.fault_every == 0:
            self.fail_at = STEPS[self.faults % len(STEPS)]
            self.faults += 1
        if self.grasp_s > 0:
            time.sleep(self.grasp_s)  # as if the arm took this long

    def _maybe_fail(self, step):
        if self.fail_at == step:
            raise Fault(step, "fake arm: fault injected at %s (every %d grasps; no arm moved)"
                        % (step, self.fault_every))

    def move_joints(self, pose, step):
        self._maybe_fail(step)

    def move_linear(self, pose, step):
        self._maybe_fail(step)

    def open_gripper(self, width_m, step):
        self._maybe_fail(step)
        self.width = width_m

    def close_to_force(self, force_n, squeeze_m, step):
        self._maybe_fail(step)
        rng = random.Random(self.seed)
        return round(rng.uniform(0.85, 1.0) * min(self.planned_width, self.width), 5)

    def read_pads(self, frames, step):
        self._maybe_fail(step)
        pads = []
        for finger in (0, 1):
            rng = random.Random(self.seed * 2 + finger)
            r0, c0 = rng.uniform(2, ROWS - 3), rng.uniform(3, COLS - 4)
            peak, spread = rng.uniform(6.0, 24.0), rng.uniform(1.5, 3.5)
            pad = []
            for n in range(frames):
                rows = []
                for r in range(ROWS):
                    row = []
                    for c in range(COLS):
                        d2 = (r - r0) ** 2 + (c - c0) ** 2
                        v = peak * math.exp(-d2 / (2 * spread * spread)) + rng.gauss(0.0, 0.05)
                        row.append(round(max(v, 0.0) if v > 0.3 else 0.0, 3))
                    rows.append(row)
                pad.append((round(0.01 * n, 3), rows))
            pads.append(pad)
        return pads


def execute_grasp(arm, grasp, frames):
    """One grasp in the documented order; returns the probe file's fields (without the ids)."""
    if isinstance(arm, FakeArm):
        arm.begin_grasp(int(grasp["seed"]), grasp["width_m"])
    width, pads = 0.0, [[], []]
    try:
        arm.open_gripper(grasp["open_width_m"], "pre_grasp")
        arm.move_joints(grasp["base_from_pre_grasp"], "pre_grasp")
        arm.move_linear(grasp["base_from_grasp"], "approach")
        width = arm.close_to_force(grasp["force_n"], grasp["squeeze_m"], "close")
        pads = arm.read_pads(frames, "squeeze")
        arm.open_gripper(grasp["open_width_m"], "release")
        arm.move_linear(grasp["base_from_retreat"], "retreat")
    except Fault as f:
        # The pads' frames are only kept from a grasp that reached its end.
        return {"outcome": "fault", "fault": {"step": f.step, "message": f.message},
                "squeezed_width_m": 0.0, "pads": [{"finger": 0, "frames": []},
                                                  {"finger": 1, "frames": []}]}
    return {"outcome": "ok", "squeezed_width_m": width,
            "pads": [{"finger": k, "frames": [{"t_s": t, "pressure_kpa": rows}
                                              for t, rows in pads[k]]} for k in (0, 1)]}


FSYNC = True  # --no-fsync: tests on a busy disk; a lab keeps it (a power cut loses no probe)


def write_atomically(path, value):
    """Writes JSON to path + ".tmp", flushes it to disk, then renames: a reader sees the whole
    file or none (Palpate reads only *.json)."""
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as out:
        json.dump(value, out, separators=(",", ":"))
        out.write("\n")
        out.flush()
        if FSYNC:
            os.fsync(out.fileno())
    os.replace(tmp, path)


def read_plan(path):
    with open(path, encoding="utf-8") as f:
        plan = json.load(f)
    if plan.get("format") != PLAN_FORMAT:
        raise SystemExit("%s: format %r, this runner reads %r (docs/external_runner.md)"
                         % (path, plan.get("format"), PLAN_FORMAT))
    return plan


def run_plan(arm, plan_path, log):
    """Executes the grasps of one plan that have no probe file yet; returns how many it wrote."""
    plan = read_plan(plan_path)
    probes_dir = plan["probes_dir"]  # absolute: where Palpate looks
    os.makedirs(probes_dir, exist_ok=True)
    written = 0
    for g in plan["grasps"]:
        path = os.path.join(probes_dir, g["probe_file"])
        if os.path.exists(path):
            continue  # done before (a rerun after a stop or a crash)
        probe = {"format": PROBE_FORMAT, "study_id": plan["study_id"],
                 "trial_id": plan["trial_id"], "grasp_id": g["grasp_id"],
                 "pressure_unit": "kPa"}
        probe.update(execute_grasp(arm, g, plan["frames_per_pad"]))
        probe["device"] = {"runner": "palpate reference runner (examples/runner)",
                           "fabricated": arm.fabricated}
        if arm.fabricated:
            probe["device"]["note"] = "FAKE DATA: no arm moved; the pressures are made up"
        write_atomically(path, probe)
        written += 1
        if probe["outcome"] == "fault":
            log("%s grasp %d: fault at %s: %s" % (plan["trial_id"], g["grasp_id"],
                                                  probe["fault"]["step"],
                                                  probe["fault"]["message"]))
    if written:
        log("%s: %d probe file(s) -> %s" % (plan["trial_id"], written, probes_dir))
    return written


def watch(arm, execution_dir, poll_s, idle_exit_s, log):
    """Looks for STORE/execution/trial_*/plan.json and executes what each still needs, until
    nothing new came for idle_exit_s seconds (0 = forever; Ctrl-C stops)."""
    last = time.monotonic()
    while True:
        for plan_path in sorted(glob.glob(os.path.join(execution_dir, "trial_*", "plan.json"))):
            if run_plan(arm, plan_path, log):
                last = time.monotonic()
        if idle_exit_s > 0 and time.monotonic() - last > idle_exit_s:
            log("nothing new for %.0f s: done" % idle_exit_s)
            return
        time.sleep(poll_s)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--watch", metavar="EXECUTION_DIR",
                     help="a study store's execution/ folder: run every plan that appears there")
    src.add_argument("--plan", metavar="PLAN_JSON", help="run this one plan and exit")
    ap.add_argument("--fake", action="store_true",
                    help="fabricate the data (FakeArm): no arm is moved; the files say so")
    ap.add_argument("--fault-every", type=int, default=0, metavar="N",
                    help="--fake: every N-th grasp faults, cycling through the steps (0 = never)")
    ap.add_argument("--grasp-s", type=float, default=0.0, metavar="S",
                    help="--fake: seconds each grasp takes")
    ap.add_argument("--poll-s", type=float, default=0.2, help="--watch: how often to look (s)")
    ap.add_argument("--idle-exit-s", type=float, default=0.0, metavar="S",
                    help="--watch: exit after S seconds without a new plan (0 = never)")
    ap.add_argument("--no-fsync", action="store_true",
                    help="rename without flushing each file to disk first (still atomic for "
                         "readers, not across a power cut; for tests)")
    args = ap.parse_args(argv)
    global FSYNC
    FSYNC = not args.no_fsync

    def log(text):
        print("palpate_runner: " + text, file=sys.stderr, flush=True)

    if not args.fake:
        ap.error("this reference runner drives no arm: replace the functions of class Arm with "
                 "your arm's calls (docs/external_runner.md), or pass --fake to fabricate data")
    arm = FakeArm(args.fault_every, args.grasp_s)
    log("FAKE DATA: no arm is moved; every probe file this run writes is made up and says so")
    if args.plan:
        run_plan(arm, args.plan, log)
    else:
        watch(arm, args.watch, args.poll_s, args.idle_exit_s, log)
    return 0


if __name__ == "__main__":
    sys.exit(main())
