#!/usr/bin/python3
"""The virtual human's validation report (issue 19): yardsticks Y1-Y9 of HUMAN_MODEL.md.

usage: /usr/bin/python3 scripts/plot_human.py QUIET_SWEEP_DIR PUSH_SWEEP_DIR OUT_DIR
  QUIET_SWEEP_DIR  the runs of models/sweeps/human_quiet.yaml (60 s quiet stances, CSV logs kept)
  PUSH_SWEEP_DIR   the runs of models/sweeps/human_pushes.yaml (push series, healthy and impaired)
Writes into OUT_DIR one figure and one CSV per yardstick and findings.md, which compares each with
its number from the literature and says plainly where the model falls short:
  Y1  quiet standing in six stances: CoP sway, and Winter's split of it into the ankle and the
      load/unload mechanisms (y1_quiet.png, y1_quiet.csv)
  Y2  the same with ankles of 0.9 m g h (Loram & Lakie 2002) (in y1_quiet)
  Y3  the largest push absorbed without a step: its peak xCoM against the base of support
      (y3_base_of_support.png/.csv)
  Y4  foot placement at touchdown against the xCoM (y4_placement.png/.csv)
  Y5  step length per N s of impulse (y5_step_length.png/.csv)
  Y6  foot-off latency (y6_foot_off.png/.csv)
  Y8  steps against impulse, healthy and impaired (y8_steps.png/.csv)
  Y9  the capture threshold against the N-step LIPM bound (Koolen et al. 2012) (y9_capture.png/.csv)
scripts/reproduce.sh human runs the sweeps and this. Needs matplotlib and numpy (Debian's
python3-matplotlib, hence /usr/bin/python3).
"""
import csv
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exoplot import fmt, help_requested, plt, runs, save, write_csv  # noqa: E402

G = 9.81
PUSH_SHAPE = 2.0 / math.pi       # impulse of a half-sine push: F T 2 / pi
LIT_FOOT_OFF_S = {"non-fallers (older)": (0.337, 0.088), "recurrent fallers": (0.441, 0.095)}
HEALTHY_FOOT_OFF_S = (0.25, 0.35)  # HUMAN_MODEL.md Y6
Y5_BAND_M_PER_NS = (0.020, 0.029)  # HUMAN_MODEL.md Y5 (calc)
EFFECTIVE_BOS_FRACTION = 0.30     # Hof & Curtze 2016: effective base of support ~30 % of static
DIRECTION_NAMES = {0.0: "forward", 90.0: "left", 180.0: "backward"}


def impulse_ns(s):
    p = s["pushes"][0]
    return float(p["force_n"]) * float(p["duration_s"]) * PUSH_SHAPE


def direction(s):
    return float(s["pushes"][0]["direction_deg"]) % 360.0


def unit(deg):
    return np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])


def omega(s):
    return math.sqrt(G / float(s["standing_com_height_m"]))


def case_of(values):
    return values.get("case", "")


def feet_geometry(s):
    """Foot length and width of the run's subject (models.cpp: Winter's fractions of height)."""
    h = float(s["subject"]["height_m"])
    return 0.152 * h, 0.055 * h


# --- Y1 / Y2: quiet standing ----------------------------------------------------------------------

def read_truth(run_dir):
    cols = ["time_s", "left_foot_force_n", "right_foot_force_n", "left_foot_cop_x_m",
            "left_foot_cop_y_m", "right_foot_cop_x_m", "right_foot_cop_y_m", "cop_x_m", "cop_y_m",
            "com_x_m", "com_y_m", "fell"]
    data = {c: [] for c in cols}
    with open(os.path.join(run_dir, "truth.csv")) as f:
        for row in csv.DictReader(f):
            for c in cols:
                data[c].append(float(row[c]))
    return {c: np.array(v) for c, v in data.items()}


def winter_split(t, skip_s=5.0):
    """Winter et al. 1996: CoP_net = CoP_l F_l/F + CoP_r F_r/F; the ankle mechanism is the part
    from the feet's CoPs moving (the loads held at their means), load/unload the part from the
    loads moving (the CoPs held at theirs). RMS of each about its mean, per axis (x, y)."""
    keep = t["time_s"] >= skip_s
    fl, fr = t["left_foot_force_n"][keep], t["right_foot_force_n"][keep]
    total = fl + fr
    wl, wr = fl / total, fr / total
    out = {}
    for axis in ("x", "y"):
        pl, pr = t[f"left_foot_cop_{axis}_m"][keep], t[f"right_foot_cop_{axis}_m"][keep]
        net = t[f"cop_{axis}_m"][keep]
        ankle = wl.mean() * pl + wr.mean() * pr
        load = wl * pl.mean() + wr * pr.mean()
        rms = lambda v: float(np.sqrt(np.mean((v - v.mean()) ** 2)))
        out[axis] = {"net": rms(net), "ankle": rms(ankle), "load": rms(load)}
    out["least_share"] = float(min(wl.min(), wr.min()))
    com = np.stack([t["com_x_m"][keep], t["com_y_m"][keep]], axis=1)
    n = len(com)
    first, last = com[: max(1, n // 12)].mean(axis=0), com[-max(1, n // 12):].mean(axis=0)
    minutes = (t["time_s"][keep][-1] - t["time_s"][keep][0]) / 60.0
    out["drift_m_per_min"] = float(np.linalg.norm(last - first) / max(minutes, 1e-9))
    out["fell"] = bool(t["fell"].max() > 0.5)
    return out


def quiet(sweep_dir, out_dir):
    rows = []
    for values, s, d in runs(sweep_dir):
        if not os.path.exists(os.path.join(d, "truth.csv")):
            raise SystemExit(f"plot_human: {d}: no truth.csv (the quiet sweep keeps its logs)")
        w = winter_split(read_truth(d))
        rows.append({"stance": case_of(values), "ankles_mgh": float(values["human.ankle_stiffness_mgh"]),
                     **{f"{k}_{a}": w[a][k] for a in ("x", "y") for k in ("net", "ankle", "load")},
                     "least_share": w["least_share"], "drift": w["drift_m_per_min"], "fell": w["fell"]})
    stances = list(dict.fromkeys(r["stance"] for r in rows))
    stiffness = sorted({r["ankles_mgh"] for r in rows}, reverse=True)
    fig, axes = plt.subplots(len(stiffness), 2, figsize=(11, 3.6 * len(stiffness)), squeeze=False)
    for i, k in enumerate(stiffness):
        for j, axis in enumerate(("x", "y")):
            ax = axes[i][j]
            sel = [next(r for r in rows if r["stance"] == st and r["ankles_mgh"] == k) for st in stances]
            x = np.arange(len(stances))
            ax.bar(x - 0.2, [1000 * r[f"ankle_{axis}"] for r in sel], 0.4, label="ankle mechanism")
            ax.bar(x + 0.2, [1000 * r[f"load_{axis}"] for r in sel], 0.4, label="load/unload mechanism")
            ax.plot(x, [1000 * r[f"net_{axis}"] for r in sel], "k_", markersize=18, label="net CoP")
            ax.set_xticks(x, stances, rotation=25, fontsize=8)
            ax.set_ylabel("CoP sway RMS (mm)")
            ax.set_title(f"{'AP (x)' if axis == 'x' else 'ML (y)'}, ankles {k:g} m g h")
            ax.grid(alpha=0.3, axis="y")
            if i == 0 and j == 0:
                ax.legend(fontsize=8)
    save(fig, out_dir, "y1_quiet.png")
    write_csv(os.path.join(out_dir, "y1_quiet.csv"),
              ["stance", "ankles_mgh", "fell", "drift_m_per_min", "least_foot_share",
               "net_x_rms_m", "ankle_x_rms_m", "load_x_rms_m", "net_y_rms_m", "ankle_y_rms_m",
               "load_y_rms_m"],
              [[r["stance"], fmt(r["ankles_mgh"], 2), int(r["fell"]), fmt(r["drift"]),
                fmt(r["least_share"], 3), fmt(r["net_x"]), fmt(r["ankle_x"]), fmt(r["load_x"]),
                fmt(r["net_y"]), fmt(r["ankle_y"]), fmt(r["load_y"])] for r in rows])
    return rows


def dominant(r, axis):
    return "ankle" if r[f"ankle_{axis}"] >= r[f"load_{axis}"] else "load/unload"


# --- the push series ---------------------------------------------------------------------------

def push_rows(sweep_dir):
    rows = []
    for values, s, _ in runs(sweep_dir):
        own = [st for st in s["steps"]]
        rows.append({"case": case_of(values), "direction": direction(s), "impulse": impulse_ns(s),
                     "force": float(s["pushes"][0]["force_n"]), "start": float(s["pushes"][0]["start_s"]),
                     "fell": bool(s["fell"]), "steps": own, "omega": omega(s),
                     "mass": float(s["subject"]["mass_kg"]), "summary": s})
    return rows


def first_step(r):
    return r["steps"][0] if r["steps"] else None


def along(r, v):
    return float(np.dot(np.asarray(v), unit(r["direction"])))


def placement(rows, out_dir):
    """Y4: the landed foot centre against the xCoM at touchdown, along the push (first steps)."""
    data = []
    for r in rows:
        st = first_step(r)
        if st is None or st.get("xcom_at_touchdown_m") is None:
            continue
        data.append((r["case"], r["direction"], along(r, st["xcom_at_touchdown_m"]),
                     along(r, st["landed_position_m"]), r["fell"]))
    fig, ax = plt.subplots(figsize=(6.5, 5))
    fits = {}
    for case in sorted({d[0] for d in data}):
        sel = [d for d in data if d[0] == case]
        x, y = np.array([d[2] for d in sel]), np.array([d[3] for d in sel])
        ax.scatter(x, y, s=14, label=case)
        if len(sel) >= 3 and np.ptp(x) > 1e-6:
            slope, icpt = np.polyfit(x, y, 1)
            fits[case] = (slope, icpt, float(np.mean(y - x)), len(sel))
            xs = np.linspace(x.min(), x.max(), 10)
            ax.plot(xs, slope * xs + icpt, "--", linewidth=1)
    lim = [min([d[2] for d in data] + [0]), max([d[3] for d in data] + [0.1])]
    ax.plot(lim, lim, "k:", linewidth=1, label="foot = xCoM")
    ax.set_xlabel("xCoM at touchdown, along the push (m)")
    ax.set_ylabel("landed foot centre, along the push (m)")
    ax.set_title("Y4 foot placement (first steps)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, out_dir, "y4_placement.png")
    write_csv(os.path.join(out_dir, "y4_placement.csv"),
              ["case", "direction_deg", "xcom_at_touchdown_m", "foot_m", "fell"],
              [[c, fmt(dd, 0), fmt(x), fmt(y), int(f)] for c, dd, x, y, f in data])
    return fits


def step_length(rows, out_dir):
    """Y5: first step length (landed minus lift-off, along the push) against the impulse."""
    data = []
    for r in rows:
        st = first_step(r)
        if st is None:
            continue
        length = along(r, np.subtract(st["landed_position_m"], st["lifted_from_m"]))
        data.append((r["case"], r["direction"], r["impulse"], length, len(r["steps"]), r["fell"]))
    fig, ax = plt.subplots(figsize=(6.5, 5))
    fits = {}
    for case in sorted({d[0] for d in data}):
        for dirn in sorted({d[1] for d in data}):
            sel = [d for d in data if d[0] == case and d[1] == dirn and not d[5]]
            if not sel:
                fits[(case, dirn)] = (None, 0)
                continue
            x, y = np.array([d[2] for d in sel]), np.array([d[3] for d in sel])
            ax.plot(x, y, "o-" if case == "healthy" else "s--", markersize=4,
                    label=f"{case}, {DIRECTION_NAMES.get(dirn, dirn)}")
            if len(sel) >= 3 and np.ptp(x) > 1e-6:
                fits[(case, dirn)] = (float(np.polyfit(x, y, 1)[0]), len(sel))
            else:
                fits[(case, dirn)] = (None, len(sel))
    j = np.linspace(0, max([d[2] for d in data] + [10]), 10)
    lo, hi = Y5_BAND_M_PER_NS
    ax.fill_between(j, lo * (j - j[0]), hi * (j - j[0]), color="0.85", label="0.020-0.029 m per N s")
    ax.set_xlabel("push impulse (N s)")
    ax.set_ylabel("first step length along the push (m)")
    ax.set_title("Y5 step length against impulse (recovered runs)")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    save(fig, out_dir, "y5_step_length.png")
    write_csv(os.path.join(out_dir, "y5_step_length.csv"),
              ["case", "direction_deg", "impulse_ns", "first_step_length_m", "steps", "fell"],
              [[c, fmt(dd, 0), fmt(j_, 2), fmt(l), n, int(f)] for c, dd, j_, l, n, f in data])
    return fits


def foot_off(rows, out_dir):
    """Y6: the first foot-off after the push's start."""
    data = []
    for r in rows:
        st = first_step(r)
        if st is None:
            continue
        data.append((r["case"], r["direction"], r["impulse"], st["lift_off_time_s"] - r["start"]))
    fig, ax = plt.subplots(figsize=(6.5, 5))
    stats = {}
    for case in sorted({d[0] for d in data}):
        sel = [d for d in data if d[0] == case]
        lat = np.array([d[3] for d in sel])
        stats[case] = (float(np.mean(lat)), float(np.std(lat, ddof=1)) if len(lat) > 1 else 0.0,
                       float(lat.min()), float(lat.max()), len(lat))
        ax.scatter([d[2] for d in sel], lat, s=14, label=case)
    lo, hi = HEALTHY_FOOT_OFF_S
    ax.axhspan(lo, hi, color="0.9", label="healthy 0.25-0.35 s")
    for name, (m, sd) in LIT_FOOT_OFF_S.items():
        ax.axhline(m, linestyle="--", linewidth=1)
        ax.text(0.5, m + 0.005, f"{name} {1000 * m:.0f} ms", fontsize=7)
    ax.set_xlabel("push impulse (N s)")
    ax.set_ylabel("foot-off after the push's start (s)")
    ax.set_title("Y6 foot-off latency")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    save(fig, out_dir, "y6_foot_off.png")
    write_csv(os.path.join(out_dir, "y6_foot_off.csv"), ["case", "direction_deg", "impulse_ns", "foot_off_s"],
              [[c, fmt(dd, 0), fmt(j, 2), fmt(l)] for c, dd, j, l in data])
    return stats


def steps_vs_impulse(rows, out_dir):
    """Y8: the person's landed steps against impulse, healthy and impaired."""
    fig, ax = plt.subplots(figsize=(6.5, 5))
    table = []
    monotone = {}
    for case in sorted({r["case"] for r in rows}):
        for dirn in sorted({r["direction"] for r in rows}):
            sel = sorted((r for r in rows if r["case"] == case and r["direction"] == dirn),
                         key=lambda r: r["impulse"])
            rec = [r for r in sel if not r["fell"]]
            x = [r["impulse"] for r in rec]
            y = [len(r["steps"]) for r in rec]
            ax.plot(x, y, "o-" if case == "healthy" else "s--", markersize=4,
                    label=f"{case}, {DIRECTION_NAMES.get(dirn, dirn)}")
            drops = [(a["force"], b["force"]) for a, b in zip(rec, rec[1:]) if len(b["steps"]) < len(a["steps"])]
            monotone[(case, dirn)] = drops
            for r in sel:
                table.append([case, fmt(dirn, 0), fmt(r["force"], 0), fmt(r["impulse"], 2), len(r["steps"]),
                              int(r["fell"])])
    ax.set_xlabel("push impulse (N s)")
    ax.set_ylabel("steps (recovered runs)")
    ax.set_title("Y8 steps against impulse")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    save(fig, out_dir, "y8_steps.png")
    write_csv(os.path.join(out_dir, "y8_steps.csv"),
              ["case", "direction_deg", "force_n", "impulse_ns", "steps", "fell"], table)
    return monotone


def thresholds(rows):
    """Per case and direction: the largest impulse recovered from below the first fall, the first
    fall, and the largest absorbed without a step."""
    out = {}
    for case in sorted({r["case"] for r in rows}):
        for dirn in sorted({r["direction"] for r in rows}):
            sel = sorted((r for r in rows if r["case"] == case and r["direction"] == dirn),
                         key=lambda r: r["impulse"])
            first_fall = next((r for r in sel if r["fell"]), None)
            below = [r for r in sel if not r["fell"] and (first_fall is None or r["impulse"] < first_fall["impulse"])]
            no_step = [r for r in below if not r["steps"]]
            out[(case, dirn)] = {"recovered": below[-1] if below else None, "fell": first_fall,
                                 "no_step": no_step[-1] if no_step else None,
                                 "exceptions": [r["force"] for r in sel if first_fall and not r["fell"]
                                                and r["impulse"] > first_fall["impulse"]]}
    return out


def base_of_support(rows, th, out_dir):
    """Y3: the peak xCoM excursion of the largest push absorbed without a step, against the static
    base of support (from the stance at t = 0) in that direction and 30 % of it."""
    table = []
    for (case, dirn), t in th.items():
        r = t["no_step"]
        if r is None:
            continue
        s = r["summary"]
        foot_l, foot_w = feet_geometry(s)
        hw = 0.0535 * float(s["subject"]["height_m"])
        # from the mean CoM at rest (~ the middle, 5 cm ahead of the ankles) to the soles' edge
        if dirn == 0.0:
            static = 0.75 * foot_l - 0.05
        elif dirn == 180.0:
            static = 0.25 * foot_l + 0.05
        else:
            static = hw + 0.5 * foot_w
        table.append((case, dirn, r["impulse"], float(s["max_dcm_excursion_m"]), static))
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    x = np.arange(len(table))
    ax.bar(x - 0.25, [t[3] for t in table], 0.25, label="peak xCoM, largest no-step push")
    ax.bar(x, [t[4] for t in table], 0.25, label="static base of support")
    ax.bar(x + 0.25, [EFFECTIVE_BOS_FRACTION * t[4] for t in table], 0.25, label="30 % of it")
    ax.set_xticks(x, [f"{t[0]}\n{DIRECTION_NAMES.get(t[1], t[1])}" for t in table], fontsize=8)
    ax.set_ylabel("from the CoM at rest (m)")
    ax.set_title("Y3 effective base of support")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    save(fig, out_dir, "y3_base_of_support.png")
    write_csv(os.path.join(out_dir, "y3_base_of_support.csv"),
              ["case", "direction_deg", "largest_no_step_impulse_ns", "peak_xcom_m", "static_bos_m"],
              [[c, fmt(d, 0), fmt(j, 2), fmt(p), fmt(b)] for c, d, j, p, b in table])
    return table


def koolen_bounds(omega_, dt_first, dt_next, r=0.11, l_max=0.7, n_max=4):
    """HUMAN_MODEL.md B5 / Koolen et al. 2012: d_N = (d_{N-1} + l_max - r) e^{-omega dt} + r,
    d_0 = r: the largest initial DCM offset an N-step recovery captures."""
    d = [r]
    for n in range(1, n_max + 1):
        dt = dt_first if n == 1 else dt_next
        d.append((d[-1] + l_max - r) * math.exp(-omega_ * dt) + r)
    return d


def capture(rows, th, foot_off_stats, out_dir):
    """Y9: the largest recovered push as an initial DCM offset (J / (m omega)) against the N-step
    bound with the model's own step timing."""
    healthy = [r for r in rows if r["case"] == "healthy" and r["steps"]]
    om = float(np.mean([r["omega"] for r in rows]))
    lift = foot_off_stats.get("healthy", (0.3,))[0]
    swings = [st["touchdown_time_s"] - st["lift_off_time_s"] for r in healthy for st in r["steps"]
              if st.get("touchdown_time_s") is not None]
    swing = float(np.median(swings)) if swings else 0.35
    bounds = koolen_bounds(om, lift + swing, swing)
    table = []
    for (case, dirn), t in th.items():
        rec = t["recovered"]
        if rec is None:
            continue
        ddcm = rec["impulse"] / (rec["mass"] * rec["omega"])
        table.append((case, dirn, rec["impulse"], ddcm, len(rec["steps"])))
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    x = np.arange(len(table))
    ax.bar(x, [t[3] for t in table], 0.5, label="largest recovered push (initial DCM offset)")
    for n, d in enumerate(bounds[1:4], start=1):
        ax.axhline(d, linestyle="--", linewidth=1, color=f"C{n}")
        ax.text(len(table) - 0.5, d + 0.003, f"{n}-step bound {d:.3f} m", fontsize=7, ha="right")
    ax.set_xticks(x, [f"{t[0]}\n{DIRECTION_NAMES.get(t[1], t[1])}" for t in table], fontsize=8)
    ax.set_ylabel("DCM offset J / (m omega) (m)")
    ax.set_title("Y9 capture threshold against the N-step LIPM bound")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    save(fig, out_dir, "y9_capture.png")
    write_csv(os.path.join(out_dir, "y9_capture.csv"),
              ["case", "direction_deg", "largest_recovered_impulse_ns", "initial_dcm_offset_m",
               "steps", "bound_1_step_m", "bound_2_steps_m", "bound_3_steps_m"],
              [[c, fmt(d, 0), fmt(j, 2), fmt(o), n, fmt(bounds[1]), fmt(bounds[2]), fmt(bounds[3])]
               for c, d, j, o, n in table])
    return table, bounds, lift + swing, swing


def findings(out_dir, quiet_rows, bos, fits4, fits5, lat, mono, th, cap):
    table, bounds, dt1, dt2 = cap
    lines = ["# The virtual human: validation against human push-recovery data (Y1-Y9)", "",
             "Numbers from `scripts/reproduce.sh human` (models/sweeps/human_quiet.yaml, "
             "human_pushes.yaml); the figures and CSVs beside this file. Each yardstick: the "
             "literature, what the model does, and where it falls short.", ""]
    lines += ["## Y1, Y2: quiet standing in six stances (60 s)", "",
              "Winter et al. 1996: side by side, AP sway by the ankles, ML by load/unload; tandem, "
              "the reverse; 45 degrees, both. Loram & Lakie 2002: ankle intrinsic stiffness "
              "91 +- 23 % of m g h.", "",
              "| stance | ankles (m g h) | fell | drift (mm/min) | least foot share | AP RMS net / ankle / load (mm) | ML RMS net / ankle / load (mm) | AP by | ML by |",
              "|---|---|---|---|---|---|---|---|---|"]
    for r in quiet_rows:
        lines.append(f"| {r['stance']} | {r['ankles_mgh']:g} | {'yes' if r['fell'] else 'no'} | "
                     f"{1000 * r['drift']:.1f} | {r['least_share']:.2f} | "
                     f"{1000 * r['net_x']:.1f} / {1000 * r['ankle_x']:.1f} / {1000 * r['load_x']:.1f} | "
                     f"{1000 * r['net_y']:.1f} / {1000 * r['ankle_y']:.1f} / {1000 * r['load_y']:.1f} | "
                     f"{dominant(r, 'x')} | {dominant(r, 'y')} |")
    lines += ["", "AP is x (forward), ML is y (left): the stances' axes, not the foot line's."]
    lines += ["", "## Y3: effective base of support", "",
              "Hof & Curtze 2016: after a perturbation the usable base of support is about 30 % of "
              "the static one.", "", "| user | direction | largest no-step push (N s) | peak xCoM (m) | static BoS (m) | ratio |",
              "|---|---|---|---|---|---|"]
    for c, d, j, p, b in bos:
        lines.append(f"| {c} | {DIRECTION_NAMES.get(d, d)} | {j:.1f} | {p:.3f} | {b:.3f} | {p / b:.2f} |")
    lines += ["", "## Y4: foot placement", "",
              "Hof et al. 2010: the foot lands a constant offset beyond the xCoM (slope 1).", ""]
    for case, (slope, icpt, offset, n) in fits4.items():
        lines.append(f"- {case}: foot = {slope:.2f} x xCoM + {icpt:.3f} m over {n} first steps; "
                     f"mean offset beyond the xCoM {offset:.3f} m.")
    lines += ["", "## Y5: step length per N s", "",
              f"HUMAN_MODEL.md: {Y5_BAND_M_PER_NS[0]}-{Y5_BAND_M_PER_NS[1]} m per N s up to reach "
              "(calc: Delta v / omega grown over the step).", ""]
    for (case, dirn), (slope, n) in fits5.items():
        if slope is None:
            lines.append(f"- {case}, {DIRECTION_NAMES.get(dirn, dirn)}: {n} recovered run(s) with a "
                         "step, too few for a slope (the model recovers with a step in a narrow band).")
            continue
        inside = Y5_BAND_M_PER_NS[0] <= slope <= Y5_BAND_M_PER_NS[1]
        lines.append(f"- {case}, {DIRECTION_NAMES.get(dirn, dirn)}: {slope:.4f} m per N s over {n} "
                     f"recovered runs ({'inside' if inside else 'outside'} the band).")
    lines += ["", "## Y6: foot-off latency", "",
              "BMC Geriatr 2020 (lateral pulls): 337 +- 88 ms in older non-fallers, 441 +- 95 ms "
              "in recurrent fallers; HUMAN_MODEL.md wants 0.25-0.35 s for the healthy model.", ""]
    for case, (m, sd, lo, hi, n) in lat.items():
        lines.append(f"- {case}: {1000 * m:.0f} +- {1000 * sd:.0f} ms (range {1000 * lo:.0f}-{1000 * hi:.0f}, n = {n}).")
    lines += ["", "## Y8: steps against impulse", "",
              "Borrelli et al. 2021: young adults use a single side step, older adults several "
              "steps or crossovers; the number of steps grows with the impulse.", ""]
    for (case, dirn), drops in mono.items():
        t = th[(case, dirn)]
        steps_at_limit = len(t["recovered"]["steps"]) if t["recovered"] else 0
        lines.append(f"- {case}, {DIRECTION_NAMES.get(dirn, dirn)}: "
                     f"{'monotone' if not drops else 'fewer steps for a larger push at ' + ', '.join(f'{a:.0f}->{b:.0f} N' for a, b in drops)}; "
                     f"{steps_at_limit} steps at the largest recovered push.")
    lines += ["", "## Y9: capture threshold against the N-step bound", "",
              f"Koolen et al. 2012, HUMAN_MODEL.md's form with r = 0.11 m, l_max = 0.7 m and the "
              f"model's own timing (first step {dt1:.2f} s from the push to touchdown, later steps "
              f"{dt2:.2f} s): 1 step {bounds[1]:.3f} m, 2 steps {bounds[2]:.3f} m, 3 steps {bounds[3]:.3f} m "
              "of initial DCM offset.", "",
              "| user | direction | largest recovered push (N s) | initial DCM offset (m) | of the 1-step bound | steps | falls above it, yet recovers at |",
              "|---|---|---|---|---|---|---|"]
    for c, d, j, o, n in table:
        exc = th[(c, d)]["exceptions"]
        lines.append(f"| {c} | {DIRECTION_NAMES.get(d, d)} | {j:.1f} | {o:.3f} | {o / bounds[1]:.0%} | {n} | "
                     f"{', '.join(f'{x:.0f} N' for x in exc) if exc else '-'} |")
    with open(os.path.join(out_dir, "findings.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


def main(argv):
    help_requested(argv, __doc__)
    if len(argv) != 4:
        raise SystemExit(__doc__)
    quiet_dir, push_dir, out_dir = argv[1:]
    os.makedirs(out_dir, exist_ok=True)
    quiet_rows = quiet(quiet_dir, out_dir)
    rows = push_rows(push_dir)
    th = thresholds(rows)
    bos = base_of_support(rows, th, out_dir)
    fits4 = placement(rows, out_dir)
    fits5 = step_length(rows, out_dir)
    lat = foot_off(rows, out_dir)
    mono = steps_vs_impulse(rows, out_dir)
    cap = capture(rows, th, lat, out_dir)
    findings(out_dir, quiet_rows, bos, fits4, fits5, lat, mono, th, cap)
    print(f"plot_human: {out_dir}: findings.md and the Y1-Y9 figures")


if __name__ == "__main__":
    main(sys.argv)
