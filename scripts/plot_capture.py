#!/usr/bin/python3
"""Capturability maps of `exo_scenario capture`, beside the linear inverted pendulum's bound.

usage: /usr/bin/python3 scripts/plot_capture.py CAPTURE_DIR [--with OTHER_DIR NAME ...]

Reads CAPTURE_DIR/capture.csv and capture.json and writes into CAPTURE_DIR (--with: also the
rows of OTHER_DIR/capture.csv, their conditions named CONDITION_NAME, e.g. the capture map of
the paper's controller beside the default's: --with reports/capture_paper paper):
  capture_map.png    per user a polar plot: per push direction (0 = forward, 90 = to the left)
                     the largest push impulse recovered from, per exo condition, and the one-step
                     bound of the linear inverted pendulum (dashed) for the same mass
  capture_bound.csv  the bound per user, condition and direction, and the measured value beside it

The bound (Koolen et al., 2012, "Capturability-based analysis and control of legged locomotion,
Part 1", one-step capture region): an impulse J at rest puts the instantaneous capture point at
xi = J / (m omega), omega = sqrt(g / z). One step of at most l(theta) from the stance foot, taken
no sooner than dt after the push, captures it while |xi| <= r(theta) + l(theta) exp(-omega dt),
with r(theta) the reach of the CoP in the support before the step. So J_max = m omega (r + l
exp(-omega dt)). l: the controller's step limits (max_forward_m ahead, max_backward_m behind,
max_width_m sideways; an ellipse per quadrant); dt: the controller's fastest step
(duration_min_s) plus the human's step reaction delay; r: the double-stance support (SUPPORT_*
below); m and z: the model's mass and CoM height, read from the runs. The push lasts 0.1 s, not
an instant: the CoM moves about 1 cm during it, which the bound ignores.
Needs matplotlib (Debian's python3-matplotlib, hence /usr/bin/python3).
"""
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exoplot import help_requested, plt, save  # noqa: E402

# CoP reach of the double-stance support from its centre (m): toes ahead of the ankles, the heels
# behind, the outer edge of a foot sideways (feet 0.18 m apart, 0.10 m wide)
SUPPORT_FORWARD_M = 0.15
SUPPORT_BACKWARD_M = 0.05
SUPPORT_LATERAL_M = 0.14
COLOURS = {"none": "tab:gray", "zero_torque": "tab:blue", "assist": "tab:red",
           "assist_paper": "tab:orange"}
LABELS = {"none": "human alone", "zero_torque": "exo zero-torque", "assist": "exo assist",
          "assist_paper": "exo assist, the paper's controller"}


def ellipse(theta, ahead, behind, side):
    """Radius at theta of an ellipse with semi-axes ahead/behind (x) and side (y)."""
    a = ahead if math.cos(theta) >= 0 else behind
    c, s = math.cos(theta) / a, math.sin(theta) / side
    return 1.0 / math.sqrt(c * c + s * s)


def bound_ns(theta, mass, com_height, meta):
    g = meta["gravity_m_per_s2"]
    lim = meta["step_limits"]
    omega = math.sqrt(g / com_height)
    dt = lim["duration_min_s"] + meta["human_step_reaction_delay_s"]
    reach = ellipse(theta, lim["max_forward_m"], lim["max_backward_m"], lim["max_width_m"])
    support = ellipse(theta, SUPPORT_FORWARD_M, SUPPORT_BACKWARD_M, SUPPORT_LATERAL_M)
    return mass * omega * (support + reach * math.exp(-omega * dt))


def main(argv):
    help_requested(argv, __doc__)
    if len(argv) < 2 or (len(argv) - 2) % 3 != 0 or any(a != "--with" for a in argv[2::3]):
        print(__doc__, file=sys.stderr)
        return 2
    d = argv[1]
    try:
        meta = json.load(open(os.path.join(d, "capture.json")))
        rows = list(csv.DictReader(open(os.path.join(d, "capture.csv"))))
        for other, name in zip(argv[3::3], argv[4::3]):
            for r in csv.DictReader(open(os.path.join(other, "capture.csv"))):
                r["condition"] = f"{r['condition']}_{name}"
                rows.append(r)
    except (OSError, ValueError) as e:
        print(f"plot_capture: {e} (run exo_scenario capture SPEC --out DIR first)", file=sys.stderr)
        return 2
    users = list(dict.fromkeys(r["user"] for r in rows))
    conditions = list(dict.fromkeys(r["condition"] for r in rows))
    out_rows = []
    fig, axes = plt.subplots(1, len(users), subplot_kw={"projection": "polar"},
                             figsize=(5.5 * len(users), 5.5), squeeze=False)
    for ax, user in zip(axes[0], users):
        ax.set_theta_zero_location("N")  # forward up
        ax.set_theta_direction(1)        # counter-clockwise: 90 deg = to the left
        for cond in conditions:
            rs = sorted((r for r in rows if r["user"] == user and r["condition"] == cond),
                        key=lambda r: float(r["direction_deg"]))
            ok = [r for r in rs if r["max_recovered_impulse_ns"] != "" and r["total_mass_kg"] != ""]
            if not ok:
                continue
            th = [math.radians(float(r["direction_deg"])) for r in ok]
            j = [float(r["max_recovered_impulse_ns"]) for r in ok]
            b = [bound_ns(t, float(r["total_mass_kg"]), float(r["com_height_m"]), meta) for t, r in zip(th, ok)]
            closed = len(th) > 2 and (max(th) - min(th)) > math.pi
            cl = (lambda v: v + v[:1]) if closed else (lambda v: v)
            colour = COLOURS.get(cond, None)
            ax.plot(cl(th), cl(j), "o-", color=colour, label=LABELS.get(cond, cond))
            ax.plot(cl(th), cl(b), "--", color=colour, alpha=0.6,
                    label=f"LIPM 1-step bound, {float(ok[0]['total_mass_kg']):.0f} kg")
            for t, r, jj, bb in zip(th, ok, j, b):
                out_rows.append([user, cond, r["direction_deg"], f"{jj:.3f}", f"{bb:.3f}",
                                 f"{jj / bb:.3f}", r["censored"]])
        ax.set_title(f"{user}: largest recovered push impulse (N s)", pad=18)
        ax.legend(loc="lower left", bbox_to_anchor=(-0.15, -0.28), fontsize=8, ncol=2)
    fig.suptitle(f"{meta['name']}: capturability, {meta['push']['duration_s']:.2f} s pushes, "
                 f"bisection of {meta['iterations']} steps in {meta['impulse_ns']} N s", fontsize=10)
    save(fig, d, "capture_map.png")
    with open(os.path.join(d, "capture_bound.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["user", "condition", "direction_deg", "max_recovered_impulse_ns",
                    "lipm_one_step_bound_ns", "ratio", "censored"])
        w.writerows(out_rows)
    print(f"plot_capture: {os.path.join(d, 'capture_map.png')} and capture_bound.csv "
          f"({len(out_rows)} directions)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
