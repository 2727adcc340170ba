"""What the plotting scripts share (plot_report, plot_paper, plot_capture, plot_human, plot_grid):
matplotlib without a display, figures saved alike, a sweep's finished runs, CSV logs read and
tables written, the top view's axes, and the answer to --help.

Needs matplotlib (Debian's python3-matplotlib, hence /usr/bin/python3).
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (the scripts take plt from here)

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweepruns import runs  # noqa: E402,F401  (the scripts take runs from here)

DPI = 110

__all__ = ["DPI", "fmt", "help_requested", "plt", "read_csv", "runs", "save", "top_view_axes",
           "write_csv"]


def help_requested(argv, doc):
    """-h or --help alone: the script's docstring on stdout, exit 0."""
    if len(argv) == 2 and argv[1] in ("-h", "--help"):
        print(doc)
        sys.exit(0)


def save(fig, out_dir, name):
    """The figure as out_dir/name (PNG at DPI), laid out tight, then closed."""
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, name), dpi=DPI)
    plt.close(fig)


def read_csv(path):
    """Columns of a CSV log as lists of floats (text columns kept as text)."""
    with open(path) as f:
        rows = list(csv.reader(f))
    head, data = rows[0], rows[1:]
    cols = {}
    for i, name in enumerate(head):
        vals = [r[i] for r in data]
        try:
            cols[name] = [float(v) for v in vals]
        except ValueError:
            cols[name] = vals
    return cols


def write_csv(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)


def fmt(v, digits=4):
    """A number for a table; empty for None or NaN."""
    return "" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{digits}f}"


def top_view_axes(ax, feet=True):
    """Axes seen from above facing forward: +y (left) to the left; the feet at t = 0 marked."""
    if feet:
        ax.scatter([0.09, -0.09], [0, 0], marker="s", s=120, color="k", label="feet at t = 0")
    ax.invert_xaxis()
    ax.set_xlabel("y (m, + = left)")
    ax.set_ylabel("x (m, forward)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
