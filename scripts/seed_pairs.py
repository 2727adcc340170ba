#!/usr/bin/env python3
"""Two modes compared on the same seeds: does assistance make the difference, beyond the draw?

Usage: scripts/seed_pairs.py SWEEP[=LABEL] ... [--modes A,B] [--by COLUMN] [--against LABEL]
                             [--csv FILE]

Each SWEEP is a sweep folder (its results.csv) or a results.csv; LABEL names it in the table
(default: the folder's name), e.g. the same sweep run with two physics steps
(models/sweeps/step_size_pair.yaml). Runs are paired by their `seed`: the same sway, pushed the
same, in mode A and in mode B (--by, default exo.mode; --modes, default zero_torque,assist).
Prints a markdown table, one row per SWEEP:
  seeds          seeds run in both modes (runs whose status is not ok are left out and counted)
  A, B           of them, those that recovered (did not fall) in each mode
  B only, A only the discordant seeds: recovered in B and fell in A, and the opposite
  p              McNemar's exact test on the discordant seeds (two-sided binomial, 1/2): the
                 chance of a split at least as uneven if the mode made no difference
  as LABEL       with --against: runs (seed and mode) whose outcome is the one of that sweep
--csv FILE also writes one row per run: label, mode, seed, recovered. Only the standard library.
"""
import argparse
import csv
import math
import sys
from pathlib import Path


def fail(message):
    print(f"seed_pairs.py: {message}", file=sys.stderr)
    sys.exit(2)


def mcnemar_exact(b, c):
    """Two-sided exact McNemar p for b and c discordant pairs."""
    n = b + c
    if n == 0:
        return 1.0
    tail = sum(math.comb(n, i) for i in range(min(b, c) + 1)) / 2.0**n
    return min(1.0, 2.0 * tail)


def load(spec, by):
    path, _, label = spec.partition("=")
    p = Path(path)
    csv_path = p / "results.csv" if p.is_dir() else p
    if not csv_path.is_file():
        fail(f"{path}: no results.csv (not a sweep folder or a results file)")
    with open(csv_path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        fail(f"{csv_path}: no runs")
    for column in ("seed", by, "status", "fell"):
        if column not in rows[0]:
            fail(f"{csv_path}: no column '{column}' (columns: {', '.join(rows[0])})")
    outcomes, skipped = {}, 0
    for r in rows:
        if r["status"] != "ok":
            skipped += 1
            continue
        if r["fell"] not in ("0", "1"):
            fail(f"{csv_path}: run {r.get('run', '?')}: fell is '{r['fell']}', not 0 or 1")
        key = (r[by], r["seed"])
        if key in outcomes:
            fail(f"{csv_path}: seed {r['seed']} twice in {by} {r[by]}: pair by seed over one "
                 "varied parameter only")
        outcomes[key] = r["fell"] == "0"
    return label or (p.name if p.is_dir() else p.parent.name), outcomes, skipped


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweeps", nargs="+", metavar="SWEEP[=LABEL]")
    ap.add_argument("--modes", default="zero_torque,assist", help="A,B (default: %(default)s)")
    ap.add_argument("--by", default="exo.mode",
                    help="the column of the modes (default: %(default)s)")
    ap.add_argument("--against", metavar="LABEL", help="count runs with that sweep's outcome")
    ap.add_argument("--csv", metavar="FILE", help="one row per run")
    args = ap.parse_args()
    modes = args.modes.split(",")
    if len(modes) != 2 or not all(modes) or modes[0] == modes[1]:
        fail(f"--modes '{args.modes}': two different modes, A,B")
    a, b = modes
    loaded = [load(s, args.by) for s in args.sweeps]
    labels = [label for label, _, _ in loaded]
    if len(set(labels)) != len(labels):
        fail(f"two sweeps are both labelled {sorted(l for l in labels if labels.count(l) > 1)[0]}: "
             "name them SWEEP=LABEL")
    ref = None
    if args.against:
        if args.against not in labels:
            fail(f"--against {args.against}: not one of {', '.join(labels)}")
        ref = loaded[labels.index(args.against)][1]
    head = f"| sweep | seeds | {a} | {b} | {b} only | {a} only | p |"
    rule = "|---|---|---|---|---|---|---|"
    if ref is not None:
        head += f" as {args.against} |"
        rule += "---|"
    print(head)
    print(rule)
    for label, outcomes, skipped in loaded:
        seeds = sorted({s for m, s in outcomes if m == a} & {s for m, s in outcomes if m == b},
                       key=lambda s: (len(s), s))
        if not seeds:
            present = sorted({m for m, _ in outcomes})
            fail(f"{label}: no seed run in both {a} and {b} ({args.by}: {', '.join(present)})")
        ra = sum(outcomes[(a, s)] for s in seeds)
        rb = sum(outcomes[(b, s)] for s in seeds)
        b_only = sum(outcomes[(b, s)] and not outcomes[(a, s)] for s in seeds)
        a_only = sum(outcomes[(a, s)] and not outcomes[(b, s)] for s in seeds)
        n = f"{len(seeds)}" + (f" ({skipped} not ok)" if skipped else "")
        line = (f"| {label} | {n} | {ra} | {rb} | {b_only} | {a_only} | "
                f"{mcnemar_exact(b_only, a_only):.3g} |")
        if ref is not None:
            common = [k for k in outcomes if k in ref]
            same = sum(outcomes[k] == ref[k] for k in common)
            line += f" {same} of {len(common)} |"
        print(line)
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            w = csv.writer(f, lineterminator="\n")
            w.writerow(["sweep", args.by, "seed", "recovered"])
            for label, outcomes, _ in loaded:
                for (m, s), rec in sorted(outcomes.items(),
                                          key=lambda kv: (kv[0][0], len(kv[0][1]), kv[0][1])):
                    w.writerow([label, m, s, int(rec)])


if __name__ == "__main__":
    main()
