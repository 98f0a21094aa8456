#!/usr/bin/env python3
"""Clicks the marks that `palpate gui --markers-out` lists, as a subject would, and checks each
click through `--events-out` (docs/subject_view.md "Picking").

Run beside a live `palpate gui ... --mode subject --markers-out M --events-out E` under Xvfb with
QT_QPA_PLATFORM=xcb (xdotool sends real X clicks):
    click_marks.py M E [--clicks 20] [--delay 0.4]
Prints each click's grasp id and what the store heard, then "N of M clicks picked their grasp,
K unpicks of another grasp". Exit 1 when fewer than 19 of 20 (the same share of another count)
picked their grasp or any click unpicked one.
"""
import argparse
import json
import subprocess
import sys
import time


def events(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("markers")
    ap.add_argument("events")
    ap.add_argument("--clicks", type=int, default=20)
    ap.add_argument("--delay", type=float, default=0.4)
    a = ap.parse_args()
    m = json.load(open(a.markers))
    marks = [t for t in m["marks"] if t["clickable"]]
    if not marks:
        sys.exit("no clickable mark in " + a.markers)
    step = max(1, len(marks) // a.clicks)
    chosen = marks[::step][: a.clicks]
    ratio = m.get("device_pixel_ratio", 1.0)
    ox, oy = m["origin_on_screen"]
    for t in chosen:
        before = len(events(a.events))
        x = int(round(ox + t["x"] / ratio))
        y = int(round(oy + t["y"] / ratio))
        subprocess.run(["xdotool", "mousemove", str(x), str(y)], check=True)
        time.sleep(0.15)
        subprocess.run(["xdotool", "click", "1"], check=True)
        time.sleep(a.delay)
        new = [e for e in events(a.events)[before:] if e["kind"] in ("select", "deselect")]
        print(f"grasp {t['grasp_id']:4d} at ({x}, {y}): "
              + (", ".join(f"{e['kind']} {e['grasp_id']}" for e in new) or "nothing"))
    # An event may reach the file after its click's wait: the tally is over the whole file.
    time.sleep(a.delay)
    picked = {e["grasp_id"] for e in events(a.events) if e["kind"] == "select"}
    lost = sum(1 for e in events(a.events) if e["kind"] == "deselect")
    good = sum(1 for t in chosen if t["grasp_id"] in picked)
    print(f"{good} of {len(chosen)} clicks picked their grasp, {lost} unpicks of another grasp")
    return 0 if good * 20 >= 19 * len(chosen) and lost == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
