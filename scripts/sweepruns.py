"""A sweep's finished runs, for the scripts that read sweeps (exoplot and its plots,
rules_table.py). Only the standard library: runs under any python3."""
import glob
import json
import os


def runs(sweep_dir, who="plot"):
    """(values, summary, run_dir) of every finished run of a sweep, in run order; SystemExit
    naming `who` and the folder when there is none."""
    out = []
    for d in sorted(glob.glob(os.path.join(sweep_dir, "runs", "[0-9]*"))):
        if d.endswith((".tmp", ".failed")) or not os.path.exists(os.path.join(d, "summary.json")):
            continue
        with open(os.path.join(d, "point.json")) as f:
            values = json.load(f)["values"]
        with open(os.path.join(d, "summary.json")) as f:
            summary = json.load(f)
        out.append((values, summary, d))
    if not out:
        raise SystemExit(f"{who}: {sweep_dir}: no finished runs (run the sweep first)")
    return out
