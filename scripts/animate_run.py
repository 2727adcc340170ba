#!/usr/bin/python3
"""Animations of runs (exo_scenario or exo_record: the same files), as MP4 with ffmpeg.

usage: /usr/bin/python3 scripts/animate_run.py [--fps F] [--no-compare | --compare-only]
           RUN_DIR [RUN_DIR ...]

Writes into each RUN_DIR animation.mp4: the side view (x forward, z up) and the front view (seen
from in front of the person: their left on the right) of both bodies, drawn from the run's
poses.csv (100 Hz) and its URDFs (human.urdf, exo.urdf); y grows to the right in the front view,
as a person facing them sees them:
  the person      dark blue: the legs' segments between the joints, the trunk and head from
                  Winter's proportions of the subject's height, the feet as their boxes
  the exoskeleton orange: its segments between its joints, over the person's (strapped to them),
                  and its back module
  the push        a red arrow at its point of application (the trunk, the scenario's height above
                  the hips), 0.1 m per 100 N, while it acts
  the steps       the controller's planned step (orange x, while it plans one) and the person's
                  landed steps (black rings, from their touchdown), on the floor
  the time        and the run's mode; at the end whether the person fell
With several RUN_DIRs (and without --no-compare), also compare.mp4 in the folder that holds the
first (a report folder of scripts/run.sh): the runs side by side, in sync at their first push; --compare-only makes only that, of the runs'
animation.mp4 already made (scripts/run.sh animates each run as it ends).
--fps F   frames per second (default 25). Needs matplotlib (Debian's python3-matplotlib, hence
/usr/bin/python3) and ffmpeg. Exit 0 when every animation was written, 1 when one failed, 2 on bad
arguments.
"""
import json
import math
import os
import subprocess
import sys
import time
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from exoplot import plt  # noqa: E402

WIDTH, HEIGHT, DPI = 1280, 540, 100
HUMAN, EXO, PUSH, PLAN = "#1f3b73", "#e07b00", "#c62828", "#e07b00"


class Body:
    """A URDF's links (names, parent of each, collision boxes) and their poses over time."""

    def __init__(self, urdf_path):
        root = ET.parse(urdf_path).getroot()
        self.parent = {}
        for j in root.findall("joint"):
            self.parent[j.find("child").get("link")] = j.find("parent").get("link")
        self.boxes = {}  # link -> [(centre in the link frame, size)]
        self.com = {}    # link -> centre of mass in the link frame
        for link in root.findall("link"):
            name = link.get("name")
            o = link.find("inertial/origin")
            self.com[name] = [float(v) for v in o.get("xyz", "0 0 0").split()] if o is not None else [0, 0, 0]
            for c in link.findall("collision"):
                box = c.find("geometry/box")
                if box is None:
                    continue
                origin = c.find("origin")
                xyz = [float(v) for v in origin.get("xyz", "0 0 0").split()] if origin is not None else [0, 0, 0]
                self.boxes.setdefault(name, []).append((xyz, [float(v) for v in box.get("size").split()]))


def rotate(q, v):
    """v rotated by the unit quaternion q = (x, y, z, w)."""
    x, y, z, w = q
    # v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    cx, cy, cz = y * v[2] - z * v[1], z * v[0] - x * v[2], x * v[1] - y * v[0]
    ddx, ddy, ddz = y * cz - z * cy, z * cx - x * cz, x * cy - y * cx
    return (v[0] + 2 * (w * cx + ddx), v[1] + 2 * (w * cy + ddy), v[2] + 2 * (w * cz + ddz))


def in_world(pose, local):
    p, q = pose
    r = rotate(q, local)
    return (p[0] + r[0], p[1] + r[1], p[2] + r[2])


BOX_EDGES = [(0, 1), (1, 3), (3, 2), (2, 0), (4, 5), (5, 7), (7, 6), (6, 4), (0, 4), (1, 5), (2, 6), (3, 7)]


def box_lines(pose, centre, size):
    """The 12 edges of a box as (a, b) world points."""
    corners = []
    for sx in (-0.5, 0.5):
        for sy in (-0.5, 0.5):
            for sz in (-0.5, 0.5):
                corners.append(in_world(pose, (centre[0] + sx * size[0], centre[1] + sy * size[1],
                                               centre[2] + sz * size[2])))
    return [(corners[a], corners[b]) for a, b in BOX_EDGES]


class Run:
    def __init__(self, d):
        self.dir = d
        self.summary = json.load(open(os.path.join(d, "summary.json")))
        for f in ("poses.csv", "human.urdf", "truth.csv"):
            if not os.path.exists(os.path.join(d, f)):
                raise RuntimeError("%s: no %s (a run of exo_scenario run or exo_record, with its CSV logs)" % (d, f))
        self.human = Body(os.path.join(d, "human.urdf"))
        self.exo = Body(os.path.join(d, "exo.urdf")) if os.path.exists(os.path.join(d, "exo.urdf")) else None
        with open(os.path.join(d, "poses.csv")) as f:
            head = f.readline().strip().split(",")
            rows = [[float(v) for v in line.split(",")] for line in f if line.strip()]
        if not rows:
            raise RuntimeError("%s: poses.csv has no rows" % d)
        self.links = [head[i][:-2] for i in range(1, len(head), 7)]
        if any(head[1 + 7 * k + 6] != self.links[k] + ".qw" for k in range(len(self.links))):
            raise RuntimeError("%s: poses.csv: columns not x, y, z, qx, qy, qz, qw per link" % d)
        self.t = [r[0] for r in rows]
        self.rows = rows
        self.index = {name: k for k, name in enumerate(self.links)}
        self.origin = self.summary.get("origin_m", [0.0, 0.0])
        height = self.summary["subject"]["height_m"]
        # Winter: hip 0.530 H, shoulder 0.818 H, chin 0.870 H, top of the head 1.0 H
        self.trunk_len, self.head_r = 0.288 * height, 0.065 * height
        self.pushes = self.summary.get("pushes", [])
        self.push_start = min((p["start_s"] for p in self.pushes), default=0.0)
        truth = read_columns(os.path.join(d, "truth.csv"), ["time_s", "push_force_x_n", "push_force_y_n", "push_force_z_n"])
        self.truth_t, self.push = truth[0], list(zip(truth[1], truth[2], truth[3]))
        ctl_path = os.path.join(d, "controller.csv")
        self.plan = None
        if os.path.exists(ctl_path):
            c = read_columns(ctl_path, ["time_s", "step_active", "cop_target_x_m", "cop_target_y_m",
                                        "step_duration_s"])
            self.plan = c
        self.landed = [(s["touchdown_time_s"], s["landed_position_m"]) for s in self.summary.get("steps", [])
                       if s.get("landed_position_m") and s.get("touchdown_time_s") is not None]

    def push_height(self, t):
        """The height above the hips of the push acting at t (0.3 m, the default, if none is)."""
        for p in self.pushes:
            if p["start_s"] - 0.002 <= t <= p["start_s"] + p["duration_s"] + 0.002:
                return p.get("height_m", 0.3)
        return 0.3

    def pose(self, row, name):
        k = 1 + 7 * self.index[name]
        r = self.rows[row]
        return (r[k:k + 3], r[k + 3:k + 7])

    def row_at(self, t):
        """The poses' row nearest t (they are at 100 Hz)."""
        lo, hi = 0, len(self.t) - 1
        while lo < hi:
            mid = (lo + hi) // 2
            if self.t[mid] < t:
                lo = mid + 1
            else:
                hi = mid
        return lo - 1 if lo > 0 and abs(self.t[lo - 1] - t) < abs(self.t[lo] - t) else lo

    def truth_at(self, t):
        """The truth's row at t (a row per control tick, the first at one tick)."""
        return min(len(self.truth_t) - 1, max(0, int(round(t / max(1e-6, self.truth_t[0]))) - 1))


def read_columns(path, names):
    with open(path) as f:
        head = f.readline().strip().split(",")
        idx = [head.index(n) for n in names]
        cols = [[] for _ in names]
        for line in f:
            v = line.split(",")
            for c, i in zip(cols, idx):
                c.append(float(v[i]))
    return cols


def segments(run, body, row):
    """The world segments of one body: parent joint -> child joint, and (exo) joint -> bar."""
    out = []
    for child, parent in body.parent.items():
        if child not in run.index or parent not in run.index:
            continue
        a, b = run.pose(row, parent)[0], run.pose(row, child)[0]
        if math.dist(a, b) > 1e-3:
            out.append((a, b))
    return out


class Frame:
    """One figure drawn frame after frame: fixed axes around the whole motion, artists updated."""

    def __init__(self, run, fps):
        self.run = run
        self.fig = plt.figure(figsize=(WIDTH / DPI, HEIGHT / DPI), dpi=DPI)
        self.side = self.fig.add_axes([0.05, 0.1, 0.43, 0.8])
        self.front = self.fig.add_axes([0.55, 0.1, 0.43, 0.8])
        s = run.summary
        self.fig.suptitle("%s  (%s)" % (s["scenario"], s["exo_mode"]), fontsize=11, x=0.6)
        pelvis = [run.pose(i, run.links[0])[0] for i in range(len(run.t))]
        xs, ys = [p[0] for p in pelvis], [p[1] for p in pelvis]
        # one scale for both views, the whole motion and the standing person (2 m) in sight
        box_w, box_h = 0.43 * WIDTH, 0.8 * HEIGHT
        half = max(1.0 * box_w / box_h, (max(xs) - min(xs)) / 2 + 0.6, (max(ys) - min(ys)) / 2 + 0.6)
        for ax, lo, hi, label in ((self.side, min(xs), max(xs), "x (forward), m"),
                                  (self.front, min(ys), max(ys), "y (left), m")):
            mid = (lo + hi) / 2
            ax.set_xlim(mid - half, mid + half)
            ax.set_ylim(-0.05, -0.05 + 2 * half * box_h / box_w)
            ax.set_aspect("equal", adjustable="box")
            ax.axhline(0.0, color="0.5", lw=1)
            ax.set_xlabel(label)
        self.side.set_title("side", fontsize=10)
        self.front.set_title("front", fontsize=10)
        # the moving parts, made once and updated frame after frame (drawn over the background)
        from matplotlib.collections import LineCollection
        self.views = []
        for ax in (self.side, self.front):
            v = {
                "human": LineCollection([], colors=HUMAN, linewidths=5, capstyle="round"),
                "boxes": LineCollection([], colors=HUMAN, linewidths=1),
                "exo": LineCollection([], colors=EXO, linewidths=2, capstyle="round"),
                "head": plt.Circle((0, 0), run.head_r, color=HUMAN, fill=False, lw=2),
                "push": LineCollection([], colors=PUSH, linewidths=3),
                "plan": ax.plot([], [], "x", color=PLAN, ms=10, mew=2.5)[0],
                "landed": ax.plot([], [], "o", color="k", ms=8, mfc="none")[0],
            }
            for k in ("human", "boxes", "exo", "push"):
                ax.add_collection(v[k])
            ax.add_patch(v["head"])
            for a in v.values():
                a.set_animated(True)
            self.views.append((ax, v))
        self.text = self.fig.text(0.01, 0.955, "", fontsize=11, family="monospace", animated=True)
        self.fig.canvas.draw()
        self.background = self.fig.canvas.copy_from_bbox(self.fig.bbox)
        self.fps = fps

    def draw(self, t, end_text=None):
        run = self.run
        self.fig.canvas.restore_region(self.background)
        row = run.row_at(t)
        human_segs = segments(run, run.human, row)
        pelvis = run.pose(row, run.links[0])
        shoulder = in_world(pelvis, (0, 0, run.trunk_len))
        head = in_world(pelvis, (0, 0, run.trunk_len + 0.05 * run.summary["subject"]["height_m"] + run.head_r))
        human_segs.append((pelvis[0], shoulder))
        boxes = []
        for name, shapes in run.human.boxes.items():
            if name in run.index and name != run.links[0]:
                for centre, size in shapes:
                    boxes += box_lines(run.pose(row, name), centre, size)
        exo_segs = []
        if run.exo is not None:
            exo_segs = segments(run, run.exo, row)
            back = run.links[len(run.human.com)] if len(run.links) > len(run.human.com) else None
            if back is not None:  # the back module: from its frame through its centre of mass
                p, com = run.pose(row, back), run.exo.com.get(back, [0, 0, 0])
                exo_segs.append((p[0], in_world(p, (2 * com[0], 2 * com[1], 2 * com[2]))))
        i = run.truth_at(t)
        f = run.push[i]
        push = None
        if math.hypot(*f) > 1.0:
            at = in_world(pelvis, (0, 0, run.push_height(t)))
            push = (at, tuple(0.001 * c for c in f))
        plan = None
        if run.plan is not None:
            k = min(len(run.plan[0]) - 1, i)
            if run.plan[1][k] > 0.5 and run.plan[4][k] > 0.0:  # a step planned (not only asked for)
                plan = (run.plan[2][k] + run.origin[0], run.plan[3][k] + run.origin[1])
        landed = [(p[0] + run.origin[0], p[1] + run.origin[1]) for td, p in run.landed if td <= t]
        for ax, v in self.views:
            h = 0 if ax is self.side else 1
            flat = lambda segs: [((a[h], a[2]), (b[h], b[2])) for a, b in segs]  # noqa: E731
            v["human"].set_segments(flat(human_segs))
            v["boxes"].set_segments(flat(boxes))
            v["exo"].set_segments(flat(exo_segs))
            v["head"].center = (head[h], head[2])
            arrow = []
            if push is not None:
                at, d = push
                tail = (at[h] - d[h], at[2] - d[2])
                # the shaft and a head of two strokes, 0.05 m long, at the point of application
                n = math.hypot(d[h], d[2]) or 1.0
                ux, uz = d[h] / n, d[2] / n
                arrow = [(tail, (at[h], at[2])),
                         ((at[h], at[2]), (at[h] - 0.05 * ux - 0.03 * uz, at[2] - 0.05 * uz + 0.03 * ux)),
                         ((at[h], at[2]), (at[h] - 0.05 * ux + 0.03 * uz, at[2] - 0.05 * uz - 0.03 * ux))]
            v["push"].set_segments(arrow)
            v["plan"].set_data([plan[h]] if plan else [], [0.0] if plan else [])
            v["landed"].set_data([p[h] for p in landed], [0.0] * len(landed))
            for a in v.values():
                ax.draw_artist(a)
        text = "t = %5.2f s" % t
        if push is not None:
            text += "   push %.0f N" % (1000 * math.hypot(*push[1]))
        if end_text:
            text += "   " + end_text
        self.text.set_text(text)
        self.fig.draw_artist(self.text)
        return self.fig.canvas.buffer_rgba()


def ffmpeg(out, fps, size):
    return subprocess.Popen(
        ["ffmpeg", "-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgba", "-s", "%dx%d" % size,
         "-r", str(fps), "-i", "-", "-c:v", "libx264", "-preset", "ultrafast", "-crf", "28",
         "-pix_fmt", "yuv420p", "-movflags", "+faststart", out],
        stdin=subprocess.PIPE)


def animate(run, fps):
    frame = Frame(run, fps)
    out = os.path.join(run.dir, "animation.mp4")
    tmp = out + ".tmp.mp4"
    enc = ffmpeg(tmp, fps, (WIDTH, HEIGHT))
    n = int(math.floor(run.t[-1] * fps)) + 1
    fell = run.summary.get("fall_time_s")
    try:
        for k in range(n):
            t = k / fps
            end = None
            if fell is not None and t >= fell:
                end = "FELL at %.2f s" % fell
            elif k == n - 1 and fell is None:
                end = "recovered" if run.summary.get("pushes") else ""
            enc.stdin.write(bytes(frame.draw(t, end)))
        enc.stdin.close()
    except BrokenPipeError:
        pass
    rc = enc.wait()
    plt.close(frame.fig)
    if rc != 0:
        raise RuntimeError("ffmpeg failed (exit %d) writing %s" % (rc, out))
    os.replace(tmp, out)
    return out, n


class Animated:
    """A run whose animation.mp4 is made: what compare() needs of it."""

    def __init__(self, d):
        self.dir = d
        pushes = json.load(open(os.path.join(d, "summary.json"))).get("pushes", [])
        self.push_start = min((p["start_s"] for p in pushes), default=0.0)


def compare(runs, out):
    """The runs' animations side by side, each started so that the first pushes coincide."""
    first = min(r.push_start for r in runs)
    w = WIDTH if len(runs) <= 2 else 2 * (2 * WIDTH // len(runs) // 2)
    args = ["ffmpeg", "-y", "-loglevel", "error"]
    for r in runs:
        args += ["-ss", "%.3f" % (r.push_start - first), "-i", os.path.join(r.dir, "animation.mp4")]
    chains = "".join("[%d:v]scale=%d:-2,setpts=PTS-STARTPTS[v%d];" % (i, w, i) for i in range(len(runs)))
    chains += "".join("[v%d]" % i for i in range(len(runs))) + "hstack=inputs=%d[v]" % len(runs)
    tmp = out + ".tmp.mp4"
    args += ["-filter_complex", chains, "-map", "[v]", "-c:v", "libx264", "-preset", "ultrafast", "-crf", "28",
             "-pix_fmt", "yuv420p", "-movflags", "+faststart", tmp]
    rc = subprocess.call(args)
    if rc != 0:
        raise RuntimeError("ffmpeg failed (exit %d) writing %s" % (rc, out))
    os.replace(tmp, out)


def main(argv):
    args = argv[1:]
    if args in (["-h"], ["--help"]):
        print(__doc__)
        return 0
    fps, do_compare, only_compare, dirs = 25, True, False, []
    while args:
        a = args.pop(0)
        if a == "--fps":
            try:
                fps = int(args.pop(0))
                assert 1 <= fps <= 120
            except (IndexError, ValueError, AssertionError):
                print("animate_run.py: --fps needs a whole number of frames per second, 1 to 120", file=sys.stderr)
                return 2
        elif a == "--no-compare":
            do_compare = False
        elif a == "--compare-only":
            only_compare = True
        elif a.startswith("-"):
            print("animate_run.py: unknown option %s (--help)" % a, file=sys.stderr)
            return 2
        else:
            dirs.append(a)
    if not dirs:
        print(__doc__.split("\n\n")[1], file=sys.stderr)
        return 2
    for d in dirs:
        if not os.path.isfile(os.path.join(d, "summary.json")):
            print("animate_run.py: %s: not a run folder (no summary.json)" % d, file=sys.stderr)
            return 2
    if only_compare and (not do_compare or len(dirs) < 2):
        print("animate_run.py: --compare-only takes two runs or more (and not --no-compare)", file=sys.stderr)
        return 2
    failed, done = 0, []
    for d in dirs:
        t0 = time.monotonic()
        try:
            if only_compare:
                if not os.path.isfile(os.path.join(d, "animation.mp4")):
                    raise RuntimeError("no animation.mp4 to compare (animate it first)")
                done.append(Animated(d))
                continue
            run = Run(d)
            out, n = animate(run, fps)
            done.append(run)
            print("animate_run.py: %s: %d frames (%.1f s of run) in %.1f s" % (out, n, run.t[-1], time.monotonic() - t0),
                  file=sys.stderr)
        except (RuntimeError, OSError, ValueError, KeyError, ET.ParseError) as e:
            print("animate_run.py: %s: %s" % (d, e), file=sys.stderr)
            failed = 1
    if do_compare and len(done) > 1:
        out = os.path.join(os.path.dirname(os.path.abspath(dirs[0])), "compare.mp4")
        try:
            compare(done, out)
            print("animate_run.py: %s: the %d runs side by side" % (out, len(done)), file=sys.stderr)
        except (RuntimeError, OSError) as e:
            print("animate_run.py: %s" % e, file=sys.stderr)
            failed = 1
    return failed


if __name__ == "__main__":
    sys.exit(main(sys.argv))
