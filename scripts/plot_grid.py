#!/usr/bin/python3
"""Outcomes that behave like physics (issue 19, item 6): the push grids of models/sweeps/human_grid.yaml.

usage: /usr/bin/python3 scripts/plot_grid.py GRID_DIR [NO_SWAY_GRID_DIR] OUT_DIR
  GRID_DIR          the runs of human_grid.yaml (subjects x exo modes x directions x forces)
  NO_SWAY_GRID_DIR  the runs of human_grid_no_sway.yaml (the same grid without the human's motor
                    noise): tells the exceptions the noise makes from the model's own
Writes OUT_DIR/grid.png (per subject and mode, fall or stand over direction and force, with the
steps taken), grid.csv (every run), exceptions.csv and findings.md: whether the fall outcome is
monotone in the push (no stand above a fall in the same direction) and whether mirrored pushes
(45/315, 90/270, 135/225 degrees) give mirrored outcomes, every exception with its cause.
scripts/reproduce.sh grid runs the sweeps and this. Needs matplotlib and numpy (/usr/bin/python3).
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exoplot import help_requested, plt, runs, save, write_csv  # noqa: E402

MIRRORS = [(45.0, 315.0), (90.0, 270.0), (135.0, 225.0)]
NEAR_N = 50.0  # an exception within this of a direction's first fall is "at the threshold"


def load(grid_dir):
    """{(case, mode, direction, force): (fell, steps)}"""
    out = {}
    for values, s, _ in runs(grid_dir):
        p = s["pushes"][0]
        key = (values.get("case", ""), s["exo_mode"], float(p["direction_deg"]) % 360.0, float(p["force_n"]))
        out[key] = (bool(s["fell"]), len(s["steps"]))
    return out


def first_fall(cells, case, mode, direction):
    forces = sorted(f for (c, m, d, f) in cells if (c, m, d) == (case, mode, direction))
    return next((f for f in forces if cells[(case, mode, direction, f)][0]), None), forces


def monotone_exceptions(cells):
    """Stands above the first fall of the same subject, mode and direction."""
    out = []
    for case, mode, d in sorted({(c, m, d) for (c, m, d, _) in cells}):
        ff, forces = first_fall(cells, case, mode, d)
        if ff is None:
            continue
        for f in forces:
            if f > ff and not cells[(case, mode, d, f)][0]:
                out.append({"kind": "monotone", "case": case, "mode": mode, "direction": d, "force": f,
                            "first_fall": ff})
    return out


def mirror_exceptions(cells):
    out = []
    for case, mode in sorted({(c, m) for (c, m, _, _) in cells}):
        for a, b in MIRRORS:
            for (c, m, d, f), (fell, _) in sorted(cells.items()):
                if (c, m, d) != (case, mode, a) or (case, mode, b, f) not in cells:
                    continue
                other = cells[(case, mode, b, f)][0]
                if fell != other:
                    out.append({"kind": "mirror", "case": case, "mode": mode, "direction": a, "force": f,
                                "mirror": b, "fell": fell, "mirror_fell": other})
    return out


def cause(e, cells, quiet_cells):
    """Why an exception: at the threshold (within NEAR_N of the first fall of either direction
    involved) and whether the grid without the motor noise has it too."""
    dirs = [e["direction"]] + ([e["mirror"]] if e["kind"] == "mirror" else [])
    falls = [first_fall(cells, e["case"], e["mode"], d)[0] for d in dirs]
    near = any(ff is not None and abs(e["force"] - ff) <= NEAR_N for ff in falls)
    text = f"within {NEAR_N:.0f} N of the first fall" if near else "away from the threshold"
    key = (e["case"], e["mode"], e["direction"], e["force"])
    if quiet_cells is not None and key in quiet_cells:
        if e["kind"] == "monotone":
            ff, _ = first_fall(quiet_cells, e["case"], e["mode"], e["direction"])
            still = ff is not None and e["force"] > ff and not quiet_cells[key][0]
        else:
            mkey = (e["case"], e["mode"], e["mirror"], e["force"])
            still = mkey in quiet_cells and quiet_cells[key][0] != quiet_cells[mkey][0]
        own = "the model's own" if e["mode"] == "none" else "the model's own with the exoskeleton"
        text += "; without the sway: " + (f"still there ({own})" if still else "gone (the sway's draw)")
    elif e["mode"] != "none":
        text += "; with the exoskeleton (no run without the sway to tell)"
    return text


def figure(cells, out_dir):
    cases = sorted({c for (c, _, _, _) in cells})
    modes = [m for m in ("none", "zero_torque", "assist") if any(k[1] == m for k in cells)]
    dirs = sorted({d for (_, _, d, _) in cells})
    forces = sorted({f for (_, _, _, f) in cells})
    fig, axes = plt.subplots(len(cases), len(modes), figsize=(4.2 * len(modes), 2.9 * len(cases)),
                             squeeze=False)
    for i, case in enumerate(cases):
        for j, mode in enumerate(modes):
            ax = axes[i][j]
            img = np.full((len(dirs), len(forces)), np.nan)
            for a, d in enumerate(dirs):
                for b, f in enumerate(forces):
                    if (case, mode, d, f) in cells:
                        fell, steps = cells[(case, mode, d, f)]
                        img[a, b] = -1.0 if fell else min(steps, 4)
            ax.imshow(img, aspect="auto", cmap="RdYlGn", vmin=-1, vmax=4, origin="lower",
                      extent=(forces[0] - 12.5, forces[-1] + 12.5, -0.5, len(dirs) - 0.5))
            ax.set_yticks(range(len(dirs)), [f"{d:.0f}" for d in dirs], fontsize=7)
            ax.set_title(f"{case}, {mode}", fontsize=9)
            if i == len(cases) - 1:
                ax.set_xlabel("push force (N, 0.1 s half-sine)")
            if j == 0:
                ax.set_ylabel("direction (deg)")
    fig.suptitle("red: fell; yellow to green: stood, after 0 to 4+ steps", fontsize=9)
    save(fig, out_dir, "grid.png")


def main(argv):
    help_requested(argv, __doc__)
    if len(argv) not in (3, 4):
        raise SystemExit(__doc__)
    grid_dir, out_dir = argv[1], argv[-1]
    quiet_cells = load(argv[2]) if len(argv) == 4 else None
    cells = load(grid_dir)
    os.makedirs(out_dir, exist_ok=True)
    figure(cells, out_dir)
    write_csv(os.path.join(out_dir, "grid.csv"), ["case", "mode", "direction_deg", "force_n", "fell", "steps"],
              [[c, m, f"{d:.0f}", f"{f:.0f}", int(fl), n] for (c, m, d, f), (fl, n) in sorted(cells.items())])
    mono, mirror = monotone_exceptions(cells), mirror_exceptions(cells)
    for e in mono + mirror:
        e["cause"] = cause(e, cells, quiet_cells)
    write_csv(os.path.join(out_dir, "exceptions.csv"),
              ["kind", "case", "mode", "direction_deg", "force_n", "first_fall_n", "mirror_deg", "cause"],
              [[e["kind"], e["case"], e["mode"], f"{e['direction']:.0f}", f"{e['force']:.0f}",
                f"{e['first_fall']:.0f}" if "first_fall" in e else "", f"{e['mirror']:.0f}" if "mirror" in e else "",
                e["cause"]] for e in mono + mirror])
    lines = ["# Push grids: outcomes that behave like physics", "",
             f"{len(cells)} runs of models/sweeps/human_grid.yaml"
             + (f" and {len(quiet_cells)} of human_grid_no_sway.yaml" if quiet_cells else "") + "; "
             "grid.png, grid.csv, exceptions.csv beside this file.", "",
             "## First fall per direction (N; - : none up to 700 N)", "",
             "| subject | mode | " + " | ".join(f"{d:.0f} deg" for d in sorted({k[2] for k in cells})) + " |",
             "|---|---|" + "---|" * len({k[2] for k in cells})]
    for case, mode in sorted({(c, m) for (c, m, _, _) in cells}, key=lambda x: (x[0], ["none", "zero_torque", "assist"].index(x[1]))):
        row = []
        for d in sorted({k[2] for k in cells}):
            ff, _ = first_fall(cells, case, mode, d)
            row.append("-" if ff is None else f"{ff:.0f}")
        lines.append(f"| {case} | {mode} | " + " | ".join(row) + " |")
    total_dirs = len({(c, m, d) for (c, m, d, _) in cells})
    bad_dirs = len({(e["case"], e["mode"], e["direction"]) for e in mono})
    lines += ["", "## Monotone in the push", "",
              f"{total_dirs - bad_dirs} of {total_dirs} subject-mode-direction series are monotone "
              f"(no stand above the first fall); {len(mono)} runs stand above a fall:", ""]
    lines += [f"- {e['case']}, {e['mode']}, {e['direction']:.0f} deg, {e['force']:.0f} N stands "
              f"(first fall {e['first_fall']:.0f} N): {e['cause']}." for e in mono] or ["- none."]
    pairs = len([1 for (c, m, d, f) in cells if d in [a for a, _ in MIRRORS]])
    lines += ["", "## Mirrored pushes", "",
              f"{pairs - len(mirror)} of {pairs} mirrored pairs (45/315, 90/270, 135/225 degrees, same "
              f"force) give the same outcome; {len(mirror)} differ:", ""]
    lines += [f"- {e['case']}, {e['mode']}, {e['force']:.0f} N: {e['direction']:.0f} deg "
              f"{'falls' if e['fell'] else 'stands'}, {e['mirror']:.0f} deg "
              f"{'falls' if e['mirror_fell'] else 'stands'}: {e['cause']}." for e in mirror] or ["- none."]
    with open(os.path.join(out_dir, "findings.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print(f"plot_grid: {out_dir}: {len(cells)} runs, {len(mono)} monotone and {len(mirror)} mirror exceptions")


if __name__ == "__main__":
    main(sys.argv)
