#!/usr/bin/python3
"""The paper's experiments (issue 7, reproductions 1-4) from the runs of an `exo_scenario sweep`.

usage: /usr/bin/python3 scripts/plot_paper.py NAME SWEEP_DIR OUT_DIR
  NAME  weights | zero_torque | assist | interaction
Reads SWEEP_DIR/runs/*/point.json and summary.json (assist and interaction also the CSV logs of
keep_logs: true) and writes into OUT_DIR PNG figures, the CSV of the numbers behind them and
findings.md (the measured numbers in words). scripts/reproduce.sh runs the sweep and this.

weights      (Fig. optWeights) per weight set w1, w2, w3: the controller's first recovery step as
             planned once the push has ended (eq. costStep's cop_T and T), over push force and
             direction: weights.png (step length from the swing foot, duration), weights_top.png
             (the planned positions from above), weights.csv.
zero_torque  (Fig. experimentCond) per virtual subject and side: the angle between the step the
             person landed and the step the controller computed, both from the swing foot's
             lift-off position, positive when the landed step points further to the swing leg's
             side (outward: counter-clockwise for a left step, clockwise for a right one, so
             that the two sides of a symmetric body compare; the CSV also has the plain
             counter-clockwise angle): zero_torque.png, zero_torque_steps.csv. Per subject and push direction the step of the weakest push
             after which the person stepped with the leg the controller chose (the paper did not
             record trials with another strategy).
assist       (Figs. jointTrajectoriesZTandK04, desiredTorquesRightK04) right hip and knee flexion,
             desired vs measured, mean and standard deviation over the repeated pushes, aligned
             at the controller's balance-loss detection, in zero-torque and assist:
             assist_trajectories.png, assist_torques.png, assist_trajectories.csv, assist.csv.
interaction  the right thigh and shank cuffs' interaction force and torque on the person and the
             person's muscle torques in both modes, the human effort after the push, and whether
             the exo's torque at a joint has the sign of the person's (assisting) or the opposite
             (fighting): interaction.png, interaction.csv.
Needs matplotlib and numpy (Debian's python3-matplotlib, hence /usr/bin/python3).
"""
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exoplot import fmt, help_requested, plt, save, top_view_axes, write_csv  # noqa: E402
from exoplot import runs as sweep_runs  # noqa: E402

PAPER_ANGLE_RANGE_DEG = (-5.0, 10.0)  # paper Sec. V: mean angle differences within [-5, 10] deg
VALID_STEP_M = 0.10                   # a landed step shorter than this is a shuffle, not a step
MIN_COMPUTED_M = 0.05                 # a computed step shorter than this has no direction to speak of
MIN_EXO_RMS_NM = 1.0                  # below this RMS exo torque at a joint, no agreement index
WINDOW_S = (-0.1, 0.8)                # around the balance-loss detection
EFFORT_WINDOW_S = 1.0                 # human effort from the detection over this long
MODE_COLOURS = {"zero_torque": "tab:blue", "assist": "tab:red"}
PRESET_COLOURS = {"w1": "tab:green", "w2": "tab:orange", "w3": "tab:purple"}


def runs(sweep_dir):
    """(values, summary, run_dir) of every finished run of a sweep, in run order."""
    return sweep_runs(sweep_dir, "plot_paper")


def push_of(s):
    """(force N, direction deg) of a run's first push, from its summary."""
    if not s.get("pushes"):
        raise SystemExit(f"plot_paper: run {s.get('scenario')}: no pushes in its summary.json "
                         "(a run without a push, or made before exohil recorded them: run the "
                         "sweep again into a new directory)")
    p = s["pushes"][0]
    return float(p["force_n"]), float(p["direction_deg"])


def mean_of(values, digits=1):
    """The mean of the values that are not None, as text; empty without any."""
    v = [x for x in values if x is not None]
    return f"{np.mean(v):.{digits}f}" if v else ""


def top_view(ax):
    top_view_axes(ax)


def wrap_deg(a):
    return (a + 180.0) % 360.0 - 180.0


def heading_deg(v):
    return math.degrees(math.atan2(v[1], v[0]))


# --- 1. weight sets ------------------------------------------------------------------------------

def weights(sweep_dir, out_dir):
    rows, unplanned = [], 0
    for values, s, _ in runs(sweep_dir):
        steps = s["controller_steps"]
        if not steps or "plan_after_push" not in steps[0]:
            unplanned += 1  # no recovery step, or one that had ended before the push did
            continue
        st = steps[0]
        plan = st["plan_after_push"]
        p = plan["position_m"]
        length = math.dist(p, st["swing_from_m"])
        force, direction = push_of(s)
        rows.append({"preset": s["preset"], "force": force, "direction": direction, "leg": st["leg"],
                     "x": p[0], "y": p[1], "length": length, "duration": plan["duration_s"],
                     "end": st["end_reason"], "fell": s["fell"]})
    if not rows:
        raise SystemExit(f"plot_paper: {sweep_dir}: no run has a recovery step planned after its "
                         f"push ({unplanned} runs without)")
    presets = sorted({r["preset"] for r in rows})
    directions = sorted({r["direction"] for r in rows})
    write_csv(os.path.join(out_dir, "weights.csv"),
              ["preset", "push_force_n", "push_direction_deg", "swing_leg", "planned_x_m",
               "planned_y_m", "planned_step_length_m", "planned_duration_s", "step_end_reason",
               "fell"],
              [[r["preset"], fmt(r["force"], 1), fmt(r["direction"], 1), r["leg"], fmt(r["x"]),
                fmt(r["y"]), fmt(r["length"]), fmt(r["duration"]), r["end"], int(r["fell"])]
               for r in rows])

    fig, axes = plt.subplots(2, len(directions), figsize=(3.6 * len(directions), 6.4),
                             squeeze=False, sharey="row")
    for j, d in enumerate(directions):
        for p in presets:
            rs = sorted((r for r in rows if r["preset"] == p and r["direction"] == d),
                        key=lambda r: r["force"])
            f = [r["force"] for r in rs]
            axes[0][j].plot(f, [r["length"] for r in rs], "o-", color=PRESET_COLOURS.get(p), label=p)
            axes[1][j].plot(f, [r["duration"] for r in rs], "o-", color=PRESET_COLOURS.get(p), label=p)
        axes[0][j].set_title(f"push {d:.0f} deg")
        axes[1][j].set_xlabel("push force (N, 0.1 s half-sine)")
    axes[0][0].set_ylabel("planned step length (m)")
    axes[1][0].set_ylabel("planned step duration T (s)")
    axes[0][0].legend()
    for ax in axes.flat:
        ax.grid(alpha=0.3)
    fig.suptitle("Weight sets (Fig. optWeights): the first recovery step as planned once the push "
                 "has ended (exo assist, default user)", fontsize=10)
    save(fig, out_dir, "weights.png")

    fig, ax = plt.subplots(figsize=(6.5, 6))
    for p in presets:
        rs = [r for r in rows if r["preset"] == p]
        ax.scatter([r["y"] for r in rs], [r["x"] for r in rs], s=[r["force"] / 12 for r in rs],
                   color=PRESET_COLOURS.get(p), alpha=0.6, label=p)
    top_view(ax)
    ax.legend(fontsize=8)
    ax.set_title("Planned next step positions (marker size: push force)", fontsize=10)
    save(fig, out_dir, "weights_top.png")

    # w3 against the others, per push: shorter step and longer duration?
    lines = ["# Weight sets (paper Fig. optWeights)", "",
             f"{len(rows)} runs: presets {', '.join(presets)}; push forces "
             f"{min(r['force'] for r in rows):.0f}-{max(r['force'] for r in rows):.0f} N; "
             f"directions {', '.join(f'{d:.0f}' for d in directions)} deg"
             + (f"; {unplanned} runs without a step planned after the push, left out." if unplanned
                else "."), ""]
    lines.append("| preset | mean planned step length (m) | mean planned duration (s) | "
                 "duration range (s) |")
    lines.append("|---|---|---|---|")
    for p in presets:
        rs = [r for r in rows if r["preset"] == p]
        lines.append(f"| {p} | {np.mean([r['length'] for r in rs]):.3f} | "
                     f"{np.mean([r['duration'] for r in rs]):.3f} | "
                     f"{min(r['duration'] for r in rs):.3f}-{max(r['duration'] for r in rs):.3f} |")
    if "w3" in presets:
        lines += ["", "Pushes after which w3 plans a shorter step and a longer duration than "
                  "every other set (per push force; 1 mm / 1 ms ties count as not):", ""]
        lines.append("| push force (N) | w3 shorter | w3 longer | pushes |")
        lines.append("|---|---|---|---|")
        for f in sorted({r["force"] for r in rows}):
            shorter = longer = n = 0
            for d in directions:
                at = {r["preset"]: r for r in rows if r["force"] == f and r["direction"] == d}
                if "w3" not in at or len(at) < 2:
                    continue
                n += 1
                others = [v for k, v in at.items() if k != "w3"]
                shorter += all(at["w3"]["length"] < o["length"] - 1e-3 for o in others)
                longer += all(at["w3"]["duration"] > o["duration"] + 1e-3 for o in others)
            lines.append(f"| {f:.0f} | {shorter} | {longer} | {n} |")
    return lines


# --- 2. zero-torque: landed vs computed step -----------------------------------------------------

def zero_torque(sweep_dir, out_dir):
    candidates = {}
    for values, s, _ in runs(sweep_dir):
        subject = values.get("case", "default")
        force, direction = push_of(s)
        human = [h for h in s["steps"]
                 if math.dist(h["landed_position_m"], h["lifted_from_m"]) > VALID_STEP_M]
        rec = {"subject": subject, "direction": direction, "force": force, "fell": s["fell"],
               "status": "no step"}
        if human:
            h = human[0]
            before = [c for c in s["controller_steps"] if c["lift_off_time_s"] <= h["lift_off_time_s"]]
            rec.update(leg=h["leg"], lifted=h["lifted_from_m"], landed=h["landed_position_m"],
                       delay=None)
            if not before:
                rec["status"] = "no controller step"
            elif before[-1]["leg"] != h["leg"]:
                rec["status"] = "other leg"
            else:
                c = before[-1]
                lf = h["lifted_from_m"]
                landed = [h["landed_position_m"][i] - lf[i] for i in range(2)]
                final = [c["planned_position_m"][i] - lf[i] for i in range(2)]
                early = [c["plan_after_push"]["position_m"][i] - lf[i] for i in range(2)] \
                    if "plan_after_push" in c else None
                side = 1.0 if h["leg"] == "left" else -1.0
                if math.hypot(*final) < MIN_COMPUTED_M:
                    rec["status"] = "computed step too short"
                else:
                    ccw = wrap_deg(heading_deg(landed) - heading_deg(final))
                    rec.update(status="ok", computed=c["planned_position_m"],
                               delay=h["lift_off_time_s"] - c["lift_off_time_s"],
                               ended_before_lift_off=c["touchdown_time_s"] is not None
                               and c["touchdown_time_s"] <= h["lift_off_time_s"],
                               angle_ccw=ccw, angle=side * ccw,
                               angle_early=side * wrap_deg(heading_deg(landed) - heading_deg(early))
                               if early and math.hypot(*early) >= MIN_COMPUTED_M else None,
                               landed_len=math.hypot(*landed), computed_len=math.hypot(*final))
        candidates.setdefault((subject, direction), []).append(rec)
    # per subject and direction: the weakest push with a usable step
    chosen, all_rows = [], []
    for key in sorted(candidates):
        recs = sorted(candidates[key], key=lambda r: r["force"])
        ok = [r for r in recs if r["status"] == "ok"]
        if ok:
            chosen.append(ok[0])
        all_rows += recs
    write_csv(os.path.join(out_dir, "zero_torque_steps.csv"),
              ["subject", "push_direction_deg", "push_force_n", "status", "used", "leg",
               "lifted_x_m", "lifted_y_m", "landed_x_m", "landed_y_m", "computed_x_m",
               "computed_y_m", "angle_diff_outward_deg", "angle_diff_ccw_deg",
               "angle_diff_plan_after_push_outward_deg", "landed_length_m", "computed_length_m",
               "lift_off_after_detection_s", "controller_step_ended_before_lift_off", "fell"],
              [[r["subject"], fmt(r["direction"], 1), fmt(r["force"], 1), r["status"],
                int(r in chosen), r.get("leg", ""),
                *(fmt(v) for v in (r.get("lifted") or [None, None])),
                *(fmt(v) for v in (r.get("landed") or [None, None])),
                *(fmt(v) for v in (r.get("computed") or [None, None])),
                fmt(r.get("angle"), 2), fmt(r.get("angle_ccw"), 2), fmt(r.get("angle_early"), 2),
                fmt(r.get("landed_len")), fmt(r.get("computed_len")), fmt(r.get("delay"), 3),
                "" if "ended_before_lift_off" not in r else int(r["ended_before_lift_off"]),
                int(r["fell"])]
               for r in all_rows])
    subjects = sorted({r["subject"] for r in all_rows})

    fig, (ax_top, ax_box) = plt.subplots(1, 2, figsize=(12, 5.2),
                                         gridspec_kw={"width_ratios": [1, 1.4]})
    # (B) an example per side: the steps of the middle subject, lines from the swing foot
    mid = subjects[len(subjects) // 2] if subjects else None
    for r in (r for r in chosen if r["subject"] == mid):
        lf = r["lifted"]
        ax_top.plot([lf[1], r["landed"][1]], [lf[0], r["landed"][0]], "-", color="tab:green", alpha=0.8)
        ax_top.plot([lf[1], r["computed"][1]], [lf[0], r["computed"][0]], "--", color="tab:red", alpha=0.8)
        ax_top.plot(r["landed"][1], r["landed"][0], "o", color="tab:green")
        ax_top.plot(r["computed"][1], r["computed"][0], "x", color="tab:red")
    ax_top.plot([], [], "-o", color="tab:green", label="landed (virtual human)")
    ax_top.plot([], [], "--x", color="tab:red", label="computed (controller)")
    top_view(ax_top)
    ax_top.legend(fontsize=8, loc="upper center")
    ax_top.set_title(f"(B) subject {mid}: steps from the swing foot", fontsize=10)
    # (C) angle differences per subject and side
    labels, data = [], []
    for sub in subjects:
        for leg in ("left", "right"):
            labels.append(f"{sub}\n{leg}")
            data.append([r["angle"] for r in chosen if r["subject"] == sub and r["leg"] == leg])
    ax_box.axhspan(*PAPER_ANGLE_RANGE_DEG, color="tab:gray", alpha=0.2,
                   label="paper: mean in [-5, 10] deg")
    pos = list(range(1, len(data) + 1))
    ax_box.boxplot([d if d else [float("nan")] for d in data], positions=pos, widths=0.5)
    for x, d in zip(pos, data):
        ax_box.plot([x] * len(d), d, "o", color="tab:blue", alpha=0.6)
        if d:
            ax_box.plot(x, np.mean(d), "D", color="tab:red")
    ax_box.plot([], [], "D", color="tab:red", label="mean")
    ax_box.set_xticks(pos)
    ax_box.set_xticklabels(labels)
    ax_box.axhline(0, color="k", lw=0.6)
    ax_box.set_ylabel("landed minus computed step direction (deg, + = outward)")
    ax_box.grid(alpha=0.3)
    ax_box.legend(fontsize=8)
    ax_box.set_title("(C) angle difference per subject and swing leg (zero-torque)", fontsize=10)
    save(fig, out_dir, "zero_torque.png")

    lines = ["# Zero-torque: landed vs computed step (paper Sec. IV-B-1, Fig. experimentCond)", "",
             f"{len(all_rows)} runs; {len(chosen)} steps used (status per run in "
             "zero_torque_steps.csv).", "",
             "Computed step: the controller's last plan of the recovery step the person's step "
             "answers (its plan once the push had ended in the last column).", "",
             "| subject | leg | steps | mean (deg) | SD (deg) | min | max | mean landed / computed "
             "length (m) | mean, plan after the push (deg) |", "|---|---|---|---|---|---|---|---|---|"]
    for sub in subjects:
        for leg in ("left", "right"):
            rs = [r for r in chosen if r["subject"] == sub and r["leg"] == leg]
            if not rs:
                lines.append(f"| {sub} | {leg} | 0 | | | | | | |")
                continue
            a = [r["angle"] for r in rs]
            sd = np.std(a, ddof=1) if len(a) > 1 else float("nan")
            lines.append(f"| {sub} | {leg} | {len(rs)} | {np.mean(a):.1f} | {sd:.1f} | "
                         f"{min(a):.1f} | {max(a):.1f} | "
                         f"{np.mean([r['landed_len'] for r in rs]):.2f} / "
                         f"{np.mean([r['computed_len'] for r in rs]):.2f} | "
                         f"{mean_of([r['angle_early'] for r in rs])} |")
    if chosen:
        a = [r["angle"] for r in chosen]
        inside = sum(PAPER_ANGLE_RANGE_DEG[0] <= x <= PAPER_ANGLE_RANGE_DEG[1] for x in a)
        means = {(r["subject"], r["leg"]) for r in chosen}
        means_inside = sum(
            PAPER_ANGLE_RANGE_DEG[0]
            <= np.mean([r["angle"] for r in chosen if (r["subject"], r["leg"]) == k])
            <= PAPER_ANGLE_RANGE_DEG[1] for k in means)
        lines += ["", f"All {len(chosen)} steps: mean {np.mean(a):.1f} deg, SD "
                  f"{np.std(a, ddof=1) if len(a) > 1 else float('nan'):.1f} deg, mean |angle| "
                  f"{np.mean(np.abs(a)):.1f} deg; {means_inside} of {len(means)} subject-and-side "
                  f"means and {inside} of {len(chosen)} single steps inside [-5, 10] deg. "
                  f"Lift-off {np.mean([r['delay'] for r in chosen]):.3f} s after the detection "
                  f"(mean); {sum(r['ended_before_lift_off'] for r in chosen)} of the controller's "
                  f"steps had ended before the person lifted the foot; "
                  f"{sum(bool(r['fell']) for r in chosen)} of the steps are from runs in which "
                  "the person fell later; forces used: "
                  + ", ".join(f"{f:.0f} N x {sum(r['force'] == f for r in chosen)}"
                              for f in sorted({r['force'] for r in chosen})) + "."]
    skipped = {}
    for r in all_rows:
        if r["status"] != "ok":
            skipped[r["status"]] = skipped.get(r["status"], 0) + 1
    if skipped:
        lines.append("Runs not used: " + ", ".join(f"{v} {k}" for k, v in sorted(skipped.items())) + ".")
    return lines


# --- 3. and 4. assist vs zero-torque: trajectories, torques, interaction -------------------------

def read_columns(path, names):
    with open(path) as f:
        reader = csv.reader(f)
        header = next(reader)
        idx = [header.index(n) for n in names]
        data = np.array([[float(row[i]) for i in idx] for row in reader])
    return {n: data[:, k] for k, n in enumerate(names)}


def aligned(sweep_dir, columns, need_logs="exo.csv"):
    """Per mode: the common time axis and per run the columns (dict file -> names) resampled on
    it, from the balance-loss detection; NaN after a fall."""
    grid = np.arange(WINDOW_S[0], WINDOW_S[1] + 1e-9, 0.005)
    per_mode = {}
    for values, s, d in runs(sweep_dir):
        if not os.path.exists(os.path.join(d, need_logs)):
            raise SystemExit(f"plot_paper: {d}: no CSV logs (the sweep needs keep_logs: true)")
        t0 = s["balance_loss_time_s"]
        if t0 is None:
            continue
        run = {"fell": s["fell"], "summary": s, "values": values}
        for file, names in columns.items():
            cols = read_columns(os.path.join(d, file), ["time_s"] + names)
            t = cols["time_s"] - t0
            for n in names:
                y = np.interp(grid, t, cols[n], left=np.nan, right=np.nan)
                if s["fall_time_s"] is not None:
                    y[grid + t0 > s["fall_time_s"]] = np.nan
                run[n] = y
        per_mode.setdefault(s["exo_mode"], []).append(run)
    return grid, per_mode


def band(ax, t, ys, colour, label, style="-"):
    y = np.array(ys)
    m, sd = np.nanmean(y, axis=0), np.nanstd(y, axis=0)
    ax.plot(t, m, style, color=colour, label=label)
    ax.fill_between(t, m - sd, m + sd, color=colour, alpha=0.18)
    return m, sd


ASSIST_JOINTS = [("right_hip_flex_ext", "right hip flex./ext."), ("right_knee_flex_ext", "right knee flex./ext.")]


def assist(sweep_dir, out_dir):
    cols = {"exo.csv": [f"{p}_{j}_{u}" for j, _ in ASSIST_JOINTS
                        for p, u in (("q", "rad"), ("q_desired", "rad"), ("tau_command", "nm"))],
            "controller.csv": ["step_active"]}
    t, per_mode = aligned(sweep_dir, cols)
    modes = [m for m in ("zero_torque", "assist") if m in per_mode]
    fig, axes = plt.subplots(len(ASSIST_JOINTS), len(modes), figsize=(6 * len(modes), 7),
                             squeeze=False, sharey="row")
    traj_rows, summary = [], []
    for j, (joint, label) in enumerate(ASSIST_JOINTS):
        for k, mode in enumerate(modes):
            ax = axes[j][k]
            rs = per_mode[mode]
            meas = [np.degrees(r[f"q_{joint}_rad"]) for r in rs]
            des = [np.where(r["step_active"] > 0.5, np.degrees(r[f"q_desired_{joint}_rad"]), np.nan)
                   for r in rs]
            mm, ms = band(ax, t, meas, "k", "measured")
            with np.errstate(all="ignore"):
                dm, ds = band(ax, t, des, MODE_COLOURS[mode], "desired (recovery step)", "--")
            tau = np.array([r[f"tau_command_{joint}_nm"] for r in rs])
            for i, tt in enumerate(t):
                traj_rows.append([mode, joint, f"{tt:.3f}", fmt(mm[i]), fmt(ms[i]), fmt(dm[i]),
                                  fmt(ds[i]), fmt(np.nanmean(tau[:, i])), fmt(np.nanstd(tau[:, i]))])
            summary.append({"mode": mode, "joint": joint, "runs": len(rs),
                             "sd_measured_deg": float(np.nanmean(ms)),
                             "rms_tracking_deg": float(np.sqrt(np.nanmean(
                                 (np.array(meas) - np.array(des)) ** 2))),
                             "peak_desired_torque_nm": float(np.nanmax(np.abs(tau))),
                             "falls": sum(r["fell"] for r in rs)})
            ax.axvline(0, color="gray", lw=0.6)
            ax.set_title(f"{mode.replace('_', '-')}: {label} ({len(rs)} pushes)", fontsize=10)
            ax.grid(alpha=0.3)
            if k == 0:
                ax.set_ylabel("angle (deg, + = flexion)")
            if j == len(ASSIST_JOINTS) - 1:
                ax.set_xlabel("time from the balance-loss detection (s)")
    axes[0][0].legend(fontsize=8)
    fig.suptitle("Joint trajectories, zero-torque vs assist (Fig. jointTrajectoriesZTandK04): mean "
                 "+- SD over the pushes", fontsize=10)
    save(fig, out_dir, "assist_trajectories.png")

    fig, axes = plt.subplots(1, len(ASSIST_JOINTS), figsize=(12, 4.2), squeeze=False)
    for j, (joint, label) in enumerate(ASSIST_JOINTS):
        ax = axes[0][j]
        for mode in modes:
            band(ax, t, [r[f"tau_command_{joint}_nm"] for r in per_mode[mode]], MODE_COLOURS[mode],
                 mode.replace("_", "-"))
        ax.axvline(0, color="gray", lw=0.6)
        ax.set_title(f"desired torque, {label}", fontsize=10)
        ax.set_xlabel("time from the balance-loss detection (s)")
        ax.set_ylabel("torque command (N m)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Desired torques of the impedance controller (Fig. desiredTorquesRightK04): mean "
                 "+- SD", fontsize=10)
    save(fig, out_dir, "assist_torques.png")
    write_csv(os.path.join(out_dir, "assist_trajectories.csv"),
              ["mode", "joint", "time_from_detection_s", "measured_mean_deg", "measured_sd_deg",
               "desired_mean_deg", "desired_sd_deg", "torque_command_mean_nm",
               "torque_command_sd_nm"], traj_rows)
    write_csv(os.path.join(out_dir, "assist.csv"),
              ["mode", "joint", "runs", "mean_sd_measured_deg", "rms_desired_minus_measured_deg",
               "peak_abs_torque_command_nm", "falls"],
              [[r["mode"], r["joint"], r["runs"], fmt(r["sd_measured_deg"], 3),
                fmt(r["rms_tracking_deg"], 3), fmt(r["peak_desired_torque_nm"], 2), r["falls"]]
               for r in summary])
    lines = ["# Assistance vs zero-torque: joint trajectories and desired torques", "",
             f"Window {WINDOW_S[0]} to {WINDOW_S[1]} s around the controller's balance-loss "
             "detection; SD across the pushes, averaged over the window.", "",
             "| mode | joint | pushes | mean SD of the measured angle (deg) | RMS desired - measured "
             "(deg) | peak torque command (N m) | falls |", "|---|---|---|---|---|---|---|"]
    for r in summary:
        lines.append(f"| {r['mode']} | {r['joint']} | {r['runs']} | {r['sd_measured_deg']:.2f} | "
                     f"{r['rms_tracking_deg']:.2f} | {r['peak_desired_torque_nm']:.1f} | {r['falls']} |")
    by = {(r["mode"], r["joint"]): r for r in summary}
    for joint, _ in ASSIST_JOINTS:
        a, z = by.get(("assist", joint)), by.get(("zero_torque", joint))
        if a and z and z["sd_measured_deg"] > 0:
            lines.append(f"- {joint}: SD with assist / zero-torque = "
                         f"{a['sd_measured_deg'] / z['sd_measured_deg']:.2f}")
    return lines


INTERACTION_CUFFS = [("right_thigh", "right thigh cuff"), ("right_shank", "right shank cuff")]


def interaction(sweep_dir, out_dir):
    cols = {"cuffs.csv": [f"{c}_{q}_{a}_{u}" for c, _ in INTERACTION_CUFFS
                          for q, u in (("force", "n"), ("torque", "nm")) for a in "xyz"],
            "human.csv": [f"muscle_torque_{j}_nm" for j, _ in ASSIST_JOINTS],
            "exo.csv": [f"tau_applied_{j}_nm" for j, _ in ASSIST_JOINTS]}
    t, per_mode = aligned(sweep_dir, cols, "cuffs.csv")
    modes = [m for m in ("zero_torque", "assist") if m in per_mode]
    # the whole-body effort after the detection, from each run's human.csv
    effort = {}
    for values, s, d in runs(sweep_dir):
        t0 = s["balance_loss_time_s"]
        if t0 is None:
            continue
        with open(os.path.join(d, "human.csv")) as f:
            reader = csv.reader(f)
            header = next(reader)
            mt = [i for i, n in enumerate(header) if n.startswith("muscle_torque_")]
            total, prev = 0.0, None
            end = t0 + EFFORT_WINDOW_S
            if s["fall_time_s"] is not None:
                end = min(end, s["fall_time_s"])  # as the trajectories: nothing after a fall
            for row in reader:
                tt = float(row[0])
                if t0 <= tt <= end:
                    if prev is not None:
                        total += sum(abs(float(row[i])) for i in mt) * (tt - prev)
                    prev = tt
        effort.setdefault(s["exo_mode"], []).append(total)

    fig, axes = plt.subplots(3, 2, figsize=(12, 10))
    for k, (cuff, label) in enumerate(INTERACTION_CUFFS):
        for mode in modes:
            rs = per_mode[mode]
            band(axes[0][k], t, [np.hypot(r[f"{cuff}_force_x_n"], r[f"{cuff}_force_y_n"]) for r in rs],
                 MODE_COLOURS[mode], mode.replace("_", "-"))
            band(axes[1][k], t, [r[f"{cuff}_torque_y_nm"] for r in rs], MODE_COLOURS[mode],
                 mode.replace("_", "-"))
        axes[0][k].set_title(f"{label}: horizontal force on the person", fontsize=10)
        axes[0][k].set_ylabel("N")
        axes[1][k].set_title(f"{label}: torque on the person about y (pitch)", fontsize=10)
        axes[1][k].set_ylabel("N m")
    for k, (joint, label) in enumerate(ASSIST_JOINTS):
        for mode in modes:
            band(axes[2][k], t, [r[f"muscle_torque_{joint}_nm"] for r in per_mode[mode]],
                 MODE_COLOURS[mode], mode.replace("_", "-"))
        axes[2][k].set_title(f"the person's muscle torque, {label}", fontsize=10)
        axes[2][k].set_ylabel("N m")
        axes[2][k].set_xlabel("time from the balance-loss detection (s)")
    for ax in axes.flat:
        ax.axvline(0, color="gray", lw=0.6)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Interaction: cuff forces and torques on the person, and the person's muscle "
                 "torques (mean +- SD over the pushes)", fontsize=10)
    save(fig, out_dir, "interaction.png")

    rows, lines = [], ["# Interaction: cuff torques and the human effort, zero-torque vs assist", "",
                       f"Effort: the integral of |muscle torque| over every joint for "
                       f"{EFFORT_WINDOW_S} s from the detection. Agreement at a joint: "
                       "int(tau_exo * tau_muscle) / int(|tau_exo| |tau_muscle|) over the window "
                       "(+1: the exo always pushes the way the person does, -1: always against; "
                       f"none where the exo's RMS torque at the joint is below {MIN_EXO_RMS_NM} N m, "
                       "as in zero-torque, where the sign of a transparency torque says nothing).",
                       "",
                       "| mode | pushes | effort mean (N m s) | effort SD | right hip: exo RMS torque "
                       "(N m), agreement | right knee: exo RMS torque (N m), agreement | peak right "
                       "thigh / shank cuff torque (N m) |",
                       "|---|---|---|---|---|---|---|"]
    for mode in modes:
        rs = per_mode[mode]
        agree, rms = [], []
        for joint, _ in ASSIST_JOINTS:
            a = np.array([r[f"tau_applied_{joint}_nm"] for r in rs])
            b = np.array([r[f"muscle_torque_{joint}_nm"] for r in rs])
            num, den = np.nansum(a * b), np.nansum(np.abs(a * b))
            rms.append(float(np.sqrt(np.nanmean(a * a))))
            agree.append(num / den if den > 0 and rms[-1] >= MIN_EXO_RMS_NM else float("nan"))
        peaks = [np.nanmax(np.abs([r[f"{c}_torque_y_nm"] for r in rs])) for c, _ in INTERACTION_CUFFS]
        e = effort.get(mode, [])
        esd = float(np.std(e, ddof=1)) if len(e) > 1 else float("nan")
        rows.append([mode, len(rs), fmt(float(np.mean(e)), 2), fmt(esd, 2), fmt(rms[0], 3),
                     fmt(agree[0], 3), fmt(rms[1], 3), fmt(agree[1], 3), fmt(peaks[0], 2),
                     fmt(peaks[1], 2)])
        lines.append(f"| {mode} | {len(rs)} | {np.mean(e):.1f} | {esd:.1f} | {rms[0]:.2f}, "
                     f"{fmt(agree[0], 2) or 'none'} | {rms[1]:.2f}, {fmt(agree[1], 2) or 'none'} | "
                     f"{peaks[0]:.1f} / {peaks[1]:.1f} |")
    write_csv(os.path.join(out_dir, "interaction.csv"),
              ["mode", "pushes", "effort_mean_nm_s", "effort_sd_nm_s", "exo_rms_torque_right_hip_nm",
               "agreement_right_hip", "exo_rms_torque_right_knee_nm", "agreement_right_knee",
               "peak_right_thigh_cuff_torque_y_nm",
               "peak_right_shank_cuff_torque_y_nm"], rows)
    if "assist" in effort and "zero_torque" in effort:
        ratio = np.mean(effort["assist"]) / np.mean(effort["zero_torque"])
        lines += ["", f"Effort with assist / zero-torque: {ratio:.2f}."]
    return lines


def main(argv):
    help_requested(argv, __doc__)
    commands = {"weights": weights, "zero_torque": zero_torque, "assist": assist,
                "interaction": interaction}
    if len(argv) != 4 or argv[1] not in commands:
        print(__doc__, file=sys.stderr)
        return 2
    name, sweep_dir, out_dir = argv[1:]
    if not os.path.isdir(os.path.join(sweep_dir, "runs")):
        print(f"plot_paper: {sweep_dir}: not a sweep directory (no runs/)", file=sys.stderr)
        return 2
    os.makedirs(out_dir, exist_ok=True)
    lines = commands[name](sweep_dir, out_dir)
    with open(os.path.join(out_dir, "findings.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"plot_paper {name}: {out_dir} ({', '.join(sorted(os.listdir(out_dir)))})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
