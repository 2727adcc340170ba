#!/usr/bin/python3
"""Plots of a run's logs (exo_scenario or exo_record: the same files).

usage: /usr/bin/python3 scripts/plot_report.py RUN_DIR [RUN_DIR ...]

Writes into each RUN_DIR:
  top_view.png      DCM and CoP from above, the feet, the controller's planned and the landed steps
  joint_angles.png  exoskeleton joint angles, desired (controller) vs measured
  exo_torques.png   exoskeleton torques, commanded vs applied by the actuators
  interaction.png   cuff interaction torques and forces (what the exo does to the person)
  drives.png        bench HIL (drives.csv): each CAN joint's torque asked of its drive vs measured,
                    and the drive's state (shaded where it is not operational)
With several RUN_DIRs, also compare.png in the folder of the first: the runs side by side.
Needs matplotlib (Debian's python3-matplotlib, hence /usr/bin/python3).
"""
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exoplot import help_requested, plt, read_csv, save  # noqa: E402

JOINTS = ["left_hip_abd_add", "left_hip_flex_ext", "left_knee_flex_ext",
          "right_hip_abd_add", "right_hip_flex_ext", "right_knee_flex_ext"]
CUFFS = ["trunk", "left_thigh", "left_shank", "left_foot", "right_thigh", "right_shank", "right_foot"]


def shade_steps(ax, summary):
    for s in summary.get("controller_steps", []):
        t0, t1 = s.get("lift_off_time_s"), s.get("touchdown_time_s")
        if t0 is not None:
            ax.axvspan(t0, t1 if t1 is not None else t0 + s.get("planned_duration_s", 0.3),
                       color="tab:orange", alpha=0.15, lw=0)


def title(summary):
    verdict = "fell" if summary["fell"] else "recovered"
    return "%s  (%s, %s)" % (summary["scenario"], summary["exo_mode"], verdict)


def top_view(d, summary, truth, ctl):
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.plot(truth["cop_x_m"], truth["cop_y_m"], color="0.6", lw=0.8, label="CoP (truth)")
    ax.plot(truth["dcm_x_m"], truth["dcm_y_m"], color="tab:blue", lw=1.5, label="DCM (truth)")
    if ctl is not None:
        ax.plot(ctl["dcm_x_m"], ctl["dcm_y_m"], color="tab:cyan", lw=1, ls="--",
                label="DCM (controller estimate)")
    for side, c in (("left", "tab:green"), ("right", "tab:red")):
        x, y = truth[side + "_foot_x_m"], truth[side + "_foot_y_m"]
        ax.plot(x[0], y[0], "s", color=c, ms=9, mfc="none", label=side + " foot at start")
    for i, s in enumerate(summary.get("controller_steps", [])):
        p = s["planned_position_m"]
        ax.plot(p[0], p[1], "x", color="tab:orange", ms=10, mew=2,
                label="planned step (controller)" if i == 0 else None)
    for i, s in enumerate(summary.get("steps", [])):
        p = s.get("landed_position_m")
        if p:
            ax.plot(p[0], p[1], "o", color="k", ms=8, mfc="none",
                    label="landed step (person)" if i == 0 else None)
    ax.set_xlabel("x forward [m]")
    ax.set_ylabel("y left [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    ax.set_title(title(summary), fontsize=10)
    save(fig, d, "top_view.png")


def joint_plots(d, summary, exo, name, pairs, ylabel, scale):
    fig, axes = plt.subplots(2, 3, figsize=(12, 6), sharex=True)
    t = exo["time_s"]
    for ax, j in zip(axes.flat, JOINTS):
        for fmt, (col, label) in zip(("-", "--"), pairs):
            ax.plot(t, [v * scale for v in exo[col % j]], fmt, lw=1, label=label)
        shade_steps(ax, summary)
        ax.set_title(j.replace("_", " "), fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel(ylabel)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title(summary) + "; shaded: recovery steps", fontsize=10)
    save(fig, d, name)


def interaction(d, summary, cuffs):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
    t = cuffs["time_s"]
    for c in CUFFS:
        tq = [math.sqrt(x * x + y * y + z * z) for x, y, z in
              zip(cuffs[c + "_torque_x_nm"], cuffs[c + "_torque_y_nm"], cuffs[c + "_torque_z_nm"])]
        fr = [math.sqrt(x * x + y * y + z * z) for x, y, z in
              zip(cuffs[c + "_force_x_n"], cuffs[c + "_force_y_n"], cuffs[c + "_force_z_n"])]
        a1.plot(t, tq, lw=1, label=c.replace("_", " "))
        a2.plot(t, fr, lw=1, label=c.replace("_", " "))
    for a in (a1, a2):
        shade_steps(a, summary)
        a.grid(alpha=0.3)
    a1.set_ylabel("cuff torque on the person |M| [Nm]")
    a2.set_ylabel("cuff force on the person |F| [N]")
    a2.set_xlabel("time [s]")
    a1.legend(fontsize=8, ncol=4)
    a1.set_title(title(summary) + "; shaded: recovery steps", fontsize=10)
    save(fig, d, "interaction.png")


def drives_plot(d, summary):
    path = os.path.join(d, "drives.csv")
    if not os.path.exists(path):
        return
    rows = list(csv.DictReader(open(path)))
    if not rows:
        return
    joints = [k[:-len("_drive")] for k in rows[0] if k.endswith("_drive")]
    t = [float(r["time_s"]) for r in rows]
    fig, axes = plt.subplots(len(joints), 1, figsize=(11, 3.2 * len(joints)), sharex=True,
                             squeeze=False)
    for ax, j in zip(axes[:, 0], joints):
        ax.plot(t, [float(r[j + "_torque_command_nm"]) for r in rows], lw=1, label="asked of the drive")
        ax.plot(t, [float(r[j + "_torque_measured_nm"]) for r in rows], "--", lw=1,
                label="measured by the drive (applied in the simulator)")
        # shade where the drive is not operational, with its fault named
        start = None
        for i, r in enumerate(rows + [None]):
            bad = r is not None and r[j + "_drive"] != "operational"
            if bad and start is None:
                start = i
            if not bad and start is not None:
                ax.axvspan(t[start], t[min(i, len(t) - 1)], color="red", alpha=0.12)
                ax.text(t[start], ax.get_ylim()[1] * 0.85, rows[start][j + "_fault"], fontsize=7,
                        color="darkred")
                start = None
        shade_steps(ax, summary)
        ax.set_ylabel("torque [Nm]")
        ax.set_title(j.replace("_", " ") + " (CAN drive)", fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.suptitle(title(summary) + "; red: drive not operational", fontsize=10)
    save(fig, d, "drives.png")


def plot_run(d):
    summary = json.load(open(os.path.join(d, "summary.json")))
    truth = read_csv(os.path.join(d, "truth.csv"))
    exo = read_csv(os.path.join(d, "exo.csv"))
    cuffs = read_csv(os.path.join(d, "cuffs.csv"))
    ctl_path = os.path.join(d, "controller.csv")
    ctl = read_csv(ctl_path) if os.path.exists(ctl_path) else None
    top_view(d, summary, truth, ctl)
    joint_plots(d, summary, exo, "joint_angles.png",
                [("q_%s_rad", "measured"), ("q_desired_%s_rad", "desired")], "angle [deg]",
                180.0 / math.pi)
    joint_plots(d, summary, exo, "exo_torques.png",
                [("tau_applied_%s_nm", "applied"), ("tau_command_%s_nm", "commanded")],
                "torque [Nm]", 1.0)
    interaction(d, summary, cuffs)
    drives_plot(d, summary)
    return summary, truth, cuffs


def compare(out, runs):
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(11, 7), sharex=True)
    for d, (summary, truth, cuffs) in runs:
        label = "%s (%s)" % (summary["exo_mode"], "fell" if summary["fell"] else "recovered")
        a1.plot(truth["time_s"], truth["dcm_x_m"], lw=1.2, label=label)
        tq = [sum(abs(cuffs[c + "_torque_y_nm"][i]) for c in CUFFS) for i in range(len(cuffs["time_s"]))]
        a2.plot(cuffs["time_s"], tq, lw=1, label=label)
    a1.set_ylabel("DCM x [m]")
    a2.set_ylabel("sum of |cuff pitch torque| [Nm]")
    a2.set_xlabel("time [s]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    a1.set_title("the same push, with and without assistance", fontsize=10)
    save(fig, out, "compare.png")


def main(argv):
    help_requested(argv, __doc__)
    if len(argv) < 2:
        print(__doc__, file=sys.stderr)
        return 2
    runs = []
    for d in argv[1:]:
        if not os.path.exists(os.path.join(d, "summary.json")):
            print("plot_report: %s: no summary.json (not a run's folder)" % d, file=sys.stderr)
            return 2
        runs.append((d, plot_run(d)))
    if len(runs) > 1:
        compare(os.path.dirname(os.path.abspath(argv[1])), runs)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
