#!/usr/bin/env python3
"""Two modes compared on the same seeds: does assistance make the difference, beyond the draw?

Usage: scripts/seed_pairs.py SWEEP[=LABEL] ... [--modes A,B] [--by COLUMN] [--against LABEL]
                             [--csv FILE]

Each SWEEP is a sweep folder (its results.csv) or a results.csv; LABEL names it in the table
(default: the folder's name), e.g. the same sweep run with two physics steps
(models/sweeps/step_size_pair.yaml). Runs are paired by their `seed`: the same sway, pushed the
same, in mode A and in mode B (--by, default exo.mode; --modes, default zero_torque,assist).
Prints a markdown table, one row per SWEEP:
  seeds          seeds run in both modes; runs of A or B whose status is not ok are left out, and
                 seeds run in one of the modes only, and both are counted
  A, B           of them, those that recovered (did not fall) in each mode
  B only, A only the discordant seeds: recovered in B and fell in A, and the opposite
  p              McNemar's exact test on the discordant seeds (two-sided binomial, 1/2): the
                 chance of a split at least as uneven if the mode made no difference
  as LABEL       with --against: runs (seed and mode) whose outcome is the one of that sweep
With --against, a second table compares each sweep with that one mode by mode, on the same seeds:
those that recovered only here, only there, and McNemar's p (is it the same physics?).
--csv FILE also writes one row per run: sweep (its label), the --by column, seed, recovered (1 or
0). Only the standard library.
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
    tail = sum(math.comb(n, i) for i in range(min(b, c) + 1))
    return min(1.0, 2 * tail / 2**n)  # integers: exact for any n


def load(spec, by, modes):
    """(label, {(mode, seed): recovered}, runs of the modes not ok) of a sweep or results.csv."""
    path, _, label = spec.partition("=")
    p = Path(path)
    csv_path = p / "results.csv" if p.is_dir() else p
    if not csv_path.is_file():
        fail(f"{path}: no results.csv (not a sweep folder or a results file)")
    try:
        with open(csv_path, newline="") as f:
            rows = list(csv.DictReader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        fail(f"{csv_path}: cannot be read: {e}")
    if not rows:
        fail(f"{csv_path}: no runs")
    for column in ("seed", by, "status", "fell"):
        if column not in rows[0]:
            fail(f"{csv_path}: no column '{column}' (columns: {', '.join(rows[0])})")
    outcomes, not_ok = {}, 0
    for line, r in enumerate(rows, start=2):
        if any(r[c] is None for c in ("seed", by, "status", "fell")):
            fail(f"{csv_path}: line {line}: {sum(v is not None for v in r.values())} cells, "
                 f"the header has {len(rows[0])}")
        if r[by] not in modes:
            continue
        if r["status"] != "ok":
            not_ok += 1
            continue
        if r["fell"] not in ("0", "1"):
            fail(f"{csv_path}: line {line}: fell is '{r['fell']}', not 0 or 1")
        key = (r[by], r["seed"])
        if key in outcomes:
            fail(f"{csv_path}: seed {r['seed']} twice in {by} {r[by]}: pair by seed over one "
                 "varied parameter only")
        outcomes[key] = r["fell"] == "0"
    if not label:
        label = (p if p.is_dir() else p.parent).resolve().name
    return label, outcomes, not_ok


def seed_order(seed):
    return (len(seed), seed)  # numbers in order, as strings


def table(head, rows):
    return "\n".join(["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] +
                     ["| " + " | ".join(r) + " |" for r in rows])


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweeps", nargs="+", metavar="SWEEP[=LABEL]")
    ap.add_argument("--modes", default="zero_torque,assist", help="A,B (default: %(default)s)")
    ap.add_argument("--by", default="exo.mode",
                    help="the column of the modes (default: %(default)s)")
    ap.add_argument("--against", metavar="LABEL", help="compare each sweep with that one")
    ap.add_argument("--csv", metavar="FILE", help="one row per run")
    args = ap.parse_args()
    modes = args.modes.split(",")
    if len(modes) != 2 or not all(modes) or modes[0] == modes[1]:
        fail(f"--modes '{args.modes}': two different modes, A,B")
    a, b = modes
    loaded = [load(s, args.by, modes) for s in args.sweeps]
    labels = [label for label, _, _ in loaded]
    twice = sorted({label for label in labels if labels.count(label) > 1})
    if twice:
        fail(f"two sweeps are both labelled {twice[0]}: name them SWEEP=LABEL")
    ref = None
    if args.against:
        if args.against not in labels:
            fail(f"--against {args.against}: not one of {', '.join(labels)}")
        ref = loaded[labels.index(args.against)][1]

    rows, versus = [], []
    for label, outcomes, not_ok in loaded:
        in_a = {s for m, s in outcomes if m == a}
        in_b = {s for m, s in outcomes if m == b}
        seeds = sorted(in_a & in_b, key=seed_order)
        if not seeds:
            fail(f"{label}: no seed run in both {a} and {b}")
        ra = sum(outcomes[(a, s)] for s in seeds)
        rb = sum(outcomes[(b, s)] for s in seeds)
        b_only = sum(outcomes[(b, s)] and not outcomes[(a, s)] for s in seeds)
        a_only = sum(outcomes[(a, s)] and not outcomes[(b, s)] for s in seeds)
        notes = [f"{not_ok} not ok"] if not_ok else []
        if in_a ^ in_b:
            notes.append(f"{len(in_a ^ in_b)} unpaired")
        n = str(len(seeds)) + (f" ({', '.join(notes)})" if notes else "")
        row = [label, n, str(ra), str(rb), str(b_only), str(a_only),
               f"{mcnemar_exact(b_only, a_only):.3g}"]
        if ref is not None:
            common = [k for k in outcomes if k in ref]
            row.append(f"{sum(outcomes[k] == ref[k] for k in common)} of {len(common)}")
            if label != args.against:
                for m in modes:
                    both = [k for k in common if k[0] == m]
                    here = sum(outcomes[k] and not ref[k] for k in both)
                    there = sum(ref[k] and not outcomes[k] for k in both)
                    versus.append([label, m, str(len(both)), str(here), str(there),
                                   f"{mcnemar_exact(here, there):.3g}"])
        rows.append(row)

    out = None
    if args.csv:
        try:
            out = open(args.csv, "w", newline="")
        except OSError as e:
            fail(f"--csv {args.csv}: {e}")
    head = ["sweep", "seeds", a, b, f"{b} only", f"{a} only", "p"]
    if ref is not None:
        head.append(f"as {args.against}")
    print(table(head, rows))
    if versus:
        print()
        print(table(["sweep", args.by, "seeds", "recovered only here",
                     f"only in {args.against}", "p"], versus))
    if out is not None:
        with out:
            w = csv.writer(out, lineterminator="\n")
            w.writerow(["sweep", args.by, "seed", "recovered"])
            for label, outcomes, _ in loaded:
                for (m, s), rec in sorted(outcomes.items(),
                                          key=lambda kv: (kv[0][0], seed_order(kv[0][1]))):
                    w.writerow([label, m, s, int(rec)])


if __name__ == "__main__":
    main()
