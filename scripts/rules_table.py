#!/usr/bin/env python3
"""The controller's rules compared on a sweep of models/sweeps/controller_rules.yaml (issue 20).

Usage: scripts/rules_table.py SWEEP_DIR [--csv FILE] [--legs]

Reads SWEEP_DIR/runs/*/point.json and summary.json and prints, per case of the sweep, a markdown
table of what the rules do with the person's recovery steps:
  detection        median time from the push's start to the balance-loss detection (s)
  DCM error        median |estimate - true DCM| at the detection, and its RMS from the push to 1 s
                   after it, median over the runs (m; the calibration's offset removed)
  leg toward push  sideways and diagonal pushes whose first recovery step (the leg the controller
                   chose at the detection, or the one the person lifted) is the leg on the push's side
  first assisted   pushes in any direction with an assisted step whose first assisted step was
                   planned toward the push (the plan from where the foot lifted, along the push)
  assisted         the person's steps the exo drove from their lift-off / all of the person's steps
  later assisted   the same for the second and later steps
  no lift-off      recovery-step episodes that ended without a lift-off / all episodes
  falls            runs that fell
--csv FILE also writes one row per run. --legs prints instead, for sideways pushes (a sweep over
push.force_n, e.g. models/sweeps/lateral_legs.yaml), one line per case or exo.mode, strength and
direction, and per force the person's first step after the push as a code:
  N  the near leg (the one on the push's side)     m  the far leg, landed on its own side (medial)
  X  the far leg, landed across the other foot (a crossover)
then the exo's plan for that step, if it had one: x across the other foot, t toward the push on
its own side, a away from the push; the number of the person's steps; F when the run fell; - no
step. Only the standard library: runs under any python3.
"""
import argparse
import csv
import math
import os
import statistics
import sys
from pathlib import Path

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweepruns import runs  # noqa: E402


def push_side(direction_deg):
    """'left', 'right' or None (forward / backward): the side a push moves the body to."""
    y = math.sin(math.radians(direction_deg))
    if abs(y) < 0.3:
        return None
    return "left" if y > 0 else "right"


def toward(step, direction_deg):
    """The exo's plan for a step of the person, from where the foot lifted, points along the push
    (dot > 0)."""
    start, plan = step["lifted_from_m"], step["planned_position_m"]
    d = (math.cos(math.radians(direction_deg)), math.sin(math.radians(direction_deg)))
    return (plan[0] - start[0]) * d[0] + (plan[1] - start[1]) * d[1] > 0.0


def first_step_code(person, side, stance):
    """The --legs code of the person's first step after a sideways push (see the usage)."""
    if not person:
        return "-"
    f, sign = person[0], 1.0 if side == "left" else -1.0
    other_y = stance["left_m" if side == "left" else "right_m"][1]  # the near foot, before the push
    if f["leg"] == side:
        code = "N"
    else:
        code = "X" if sign * (f["landed_position_m"][1] - other_y) > 0.0 else "m"
    plan = f["planned_position_m"]
    if plan is not None:
        if sign * (plan[1] - other_y) > 0.0:
            code += "x"
        else:
            code += "t" if sign * (plan[1] - f["lifted_from_m"][1]) > 0.0 else "a"
    return code + str(len(person))


def row_of(params, s, run_dir):
    name = os.path.basename(run_dir)
    if not s["pushes"]:
        raise KeyError("pushes")
    push = min(s["pushes"], key=lambda p: p["start_s"])  # the first push's direction decides
    direction, push_start = float(push["direction_deg"]), push["start_s"]
    episodes = s["controller_steps"]
    err = s.get("controller_dcm_error_m") or {}
    first = episodes[0] if episodes else None
    # the person's steps after the push; assisted: the exo drove that leg while its foot was up
    person = [st for st in s["steps"] if st["lift_off_time_s"] >= push_start]
    helped = [i for i, st in enumerate(person) if st["planned_position_m"] is not None]
    side = push_side(direction)
    return {
        "run": name,
        "case": params.get("case", params.get("exo.mode", "-")),
        "strength": params.get("human.strength_scale", "-"),
        "direction_deg": direction,
        "force_n": float(push["force_n"]),
        "detection_s": (s["balance_loss_time_s"] - push_start)
        if s["balance_loss_time_s"] is not None else None,
        "dcm_error_at_detection_m": err.get("at_detection"),
        "dcm_error_rms_m": err.get("rms"),
        "side": side,
        "first_leg": first["leg"] if first else None,
        "first_assisted_toward": toward(person[helped[0]], direction) if helped else None,
        "person_steps": len(person),
        "assisted": len(helped),
        "later_assisted": sum(1 for i in helped if i > 0),
        "episodes": len(episodes),
        "no_lift_off": s.get("controller_steps_no_lift_off", 0),
        "fell": bool(s["fell"]),
        "first_step": (first_step_code(person, side, s["stance"]) + ("F" if s["fell"] else ""))
        if side else None,
    }


def median(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else float("nan")


def table(rows):
    cases = list(dict.fromkeys(r["case"] for r in rows))
    out = ["| case | runs | detection (ms) | DCM error at detection / RMS (m) | leg toward push | "
           "first assisted toward push | assisted steps | later steps assisted | "
           "episodes without lift-off | falls |", "|" + "---|" * 10]
    for c in cases:
        rs = [r for r in rows if r["case"] == c]
        sided = [r for r in rs if r["side"] is not None and r["first_leg"] is not None]
        with_assist = [r for r in rs if r["first_assisted_toward"] is not None]
        persons = sum(r["person_steps"] for r in rs)
        later = sum(max(0, r["person_steps"] - 1) for r in rs)
        out.append(
            f"| {c} | {len(rs)} | {1000 * median(r['detection_s'] for r in rs):.0f} | "
            f"{median(r['dcm_error_at_detection_m'] for r in rs):.3f} / "
            f"{median(r['dcm_error_rms_m'] for r in rs):.3f} | "
            f"{sum(r['first_leg'] == r['side'] for r in sided)} of {len(sided)} | "
            f"{sum(r['first_assisted_toward'] for r in with_assist)} of {len(with_assist)} | "
            f"{sum(r['assisted'] for r in rs)} of {persons} | "
            f"{sum(r['later_assisted'] for r in rs)} of {later} | "
            f"{sum(r['no_lift_off'] for r in rs)} of {sum(r['episodes'] for r in rs)} | "
            f"{sum(r['fell'] for r in rs)} |")
    return "\n".join(out)


def legs(rows):
    """The --legs grid: per case, strength and direction, the first step's code per force."""
    rows = [r for r in rows if r["first_step"] is not None]
    if not rows:
        sys.exit("rules_table.py: --legs: no sideways or diagonal push in this sweep")
    forces = sorted({r["force_n"] for r in rows})
    keys = list(dict.fromkeys((r["case"], r["strength"], r["direction_deg"]) for r in rows))
    grid = {(r["case"], r["strength"], r["direction_deg"], r["force_n"]): r["first_step"]
            for r in rows}
    out = ["| case | strength | direction (deg) | " + " | ".join(f"{f:g} N" for f in forces) + " |",
           "|" + "---|" * (3 + len(forces))]
    for k in keys:
        out.append(f"| {k[0]} | {k[1]} | {k[2]:g} | " +
                   " | ".join(grid.get(k + (f,), "") for f in forces) + " |")
    return "\n".join(out)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("sweep", type=Path, help="a sweep's --out folder")
    ap.add_argument("--csv", type=Path, help="also write one row per run here")
    ap.add_argument("--legs", action="store_true",
                    help="the first step's leg and landing per force on sideways pushes instead")
    a = ap.parse_args()
    if not (a.sweep / "runs").is_dir():
        sys.exit(f"rules_table.py: {a.sweep} is not a sweep folder (no runs/)")
    try:
        rows = [row_of(*r) for r in runs(str(a.sweep), "rules_table.py")]
    except KeyError as e:
        sys.exit(f"rules_table.py: a run of {a.sweep} lacks {e}: not a controller_rules sweep?")
    print(legs(rows) if a.legs else table(rows))
    if a.csv:
        with a.csv.open("w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)


if __name__ == "__main__":
    main()
