// exo_monitor's dashboard: every sample of the loop arrives over the WebSocket /ws in binary
// batches (one per topic every 20 ms); the page keeps the newest 20 s of each topic in ring
// buffers and redraws 10 times a second. Signals are addressed by their stable names
// ("sim/truth/com_m/x"), sent once in the hello.
import uPlot from "uplot";
import "uplot/dist/uPlot.min.css";
import "./style.css";
import { Scene3D, parseUrdf, ellipse, pushPoint, PUSH_HEIGHT_M, type Moment, type Pose } from "./scene3d";
import { replay, wireReplay } from "./replay";

interface TopicInfo { id: number; name: string; type: string; signals: string[] }
interface Hello {
  op: "hello"; version: number; topics: TopicInfo[];
  enums: { mode: string[]; reason: string[]; qp_status: string[]; drive_state: string[]; drive_fault: string[] };
  joints: string[]; human_joints: string[]; cuffs: string[];
  links: { human: string[]; exo: string[] };
  replay?: string;  // exo_monitor --replay DIR or FILE.mcap: the run folder's or the file's name
  replay_mcap?: boolean;  // the replay is an MCAP recording (at /replay/recording.mcap)
}

const CAPACITY = 20000;      // samples kept per topic (20 s at 1 kHz)
const WINDOW_S = 10;         // seconds shown
const MAX_POINTS = 500;      // points per series drawn (about one per pixel)
const COLOURS = ["#1c7ed6", "#e8590c", "#2b8a3e", "#ae3ec9", "#f08c00", "#0c8599", "#c2255c",
                 "#5c940d", "#364fc7", "#862e9c", "#d9480f", "#495057"];

/// The newest samples of one topic (CAPACITY; sim/poses, at 100 Hz, 2000), column by column.
class Ring {
  readonly cols: Float64Array[];
  readonly capacity: number;
  head = 0;   // next write position
  count = 0;
  total = 0;  // samples ever received (this run)
  readonly index = new Map<string, number>();
  constructor(readonly info: TopicInfo) {
    this.capacity = info.name === "sim/poses" ? 2000 : CAPACITY;
    this.cols = info.signals.map(() => new Float64Array(this.capacity));
    info.signals.forEach((s, i) => this.index.set(s, i));
  }
  push(values: Float64Array, n: number): void {
    const k = this.cols.length;
    for (let s = 0; s < k; ++s) {
      const col = this.cols[s];
      for (let i = 0; i < n; ++i) col[(this.head + i) % this.capacity] = values[s * n + i];
    }
    this.head = (this.head + n) % this.capacity;
    this.count = Math.min(this.capacity, this.count + n);
    this.total += n;
  }
  clear(): void { this.head = 0; this.count = 0; this.total = 0; }
  col(name: string): number {
    const i = this.index.get(name);
    if (i === undefined) throw new Error(`no signal ${name}`);
    return i;
  }
  /// The newest value of a signal (NaN when none).
  last(name: string): number {
    if (this.count === 0) return NaN;
    return this.cols[this.col(name)][(this.head - 1 + this.capacity) % this.capacity];
  }
  /// Positions (oldest first) of the samples of the last WINDOW_S seconds, thinned to MAX_POINTS.
  window(): number[] {
    if (this.count === 0) return [];
    const t = this.cols[this.col(`${this.info.name}/sim_time_s`)];
    const newest = t[(this.head - 1 + this.capacity) % this.capacity];
    let n = 0;
    while (n < this.count && t[(this.head - 1 - n + 2 * this.capacity) % this.capacity] >= newest - WINDOW_S) ++n;
    const stride = Math.max(1, Math.ceil(n / MAX_POINTS));
    const out: number[] = [];
    for (let i = n - 1; i >= 0; i -= stride) out.push((this.head - 1 - i + 2 * this.capacity) % this.capacity);
    return out;
  }
  series(name: string, at: number[]): number[] {
    const c = this.cols[this.col(name)];
    return at.map((i) => c[i]);
  }
}

const state = {
  hello: null as Hello | null,
  rings: [] as Ring[],
  byName: new Map<string, Ring>(),
  run: 0,
  frames: 0,
  connected: false,
  modeLog: [] as { t: number; mode: string; reason: string }[],
  pushes: [] as { t: number; text: string }[],
  landed: [] as { x: number; y: number; leg: number }[],
  lastContact: [1, 1],
  lastMode: -1,
  lastPushId: -1,
  dirty: false,
  drawMs: 0,        // time of the last redraw
  plots: [] as { u: uPlot }[],
};
// for tests and the curious: window.exohil
(window as unknown as { exohil: unknown }).exohil = state;

function ring(topic: string): Ring {
  const r = state.byName.get(topic);
  if (!r) throw new Error(`no topic ${topic}`);
  return r;
}

// ---------- plots ----------

interface Line { label: string; get: (at: number[]) => number[]; dash?: boolean; colour?: string }
interface Plot { u: uPlot; topic: string; lines: Line[]; yUnit: string; yTicks: string[] }

/// Tick labels with as many decimals as the tick spacing needs (0.005 rad steps read 0.005, 0.010,
/// ..., not "0 / 0 / -0"), no thousands separators (1500, not "1,500"), and never "-0".
function tickLabels(splits: number[]): string[] {
  const finite = splits.filter((v) => Number.isFinite(v));
  let step = Infinity;
  for (let i = 1; i < finite.length; ++i) step = Math.min(step, Math.abs(finite[i] - finite[i - 1]));
  if (!Number.isFinite(step) || step === 0) step = Math.abs(finite[0] ?? 1) || 1;
  const decimals = Math.min(9, Math.max(0, Math.ceil(-Math.log10(step) - 1e-9)));
  return splits.map((v) => {
    if (!Number.isFinite(v)) return "";
    const t = Math.abs(v) < step * 1e-6 ? 0 : v;
    return (Object.is(t, -0) ? 0 : t).toFixed(decimals).replace(/^-(0\.?0*)$/, "$1");
  });
}
const plots: Plot[] = [];
state.plots = plots;

Object.assign(state, { tickLabels });  // for the browser test

function addPlot(parent: HTMLElement, title: string, topic: string, lines: Line[], yUnit: string,
                 height = 150, yRange?: [number, number]): Plot {
  const el = document.createElement("div");
  parent.appendChild(el);
  const width = Math.max(240, el.clientWidth || parent.clientWidth || 400);
  const p: Plot = { u: undefined as unknown as uPlot, topic, lines, yUnit, yTicks: [] };
  const u = new uPlot({
    title, width, height,
    scales: { x: { time: false }, ...(yRange ? { y: { auto: false, range: yRange } } : {}) },
    legend: { live: false },
    series: [{ label: "t (s)" }, ...lines.map((l, i) => ({
      label: l.label, stroke: l.colour ?? COLOURS[i % COLOURS.length], width: 1.3,
      dash: l.dash ? [6, 4] : undefined, points: { show: false },
    }))],
    axes: [
      { size: 40, label: "t (s)", labelSize: 14, values: (_u, splits) => tickLabels(splits) },
      { size: 52, label: yUnit, labelSize: 14, values: (_u, splits) => (p.yTicks = tickLabels(splits)) },
    ],
  }, [[], ...lines.map(() => [])], el);
  p.u = u;
  plots.push(p);
  return p;
}

function col(topic: string, name: string): (at: number[]) => number[] {
  return (at) => ring(topic).series(name, at);
}

function magnitude(topic: string, prefix: string): (at: number[]) => number[] {
  return (at) => {
    const r = ring(topic);
    const x = r.series(`${prefix}/x`, at), y = r.series(`${prefix}/y`, at), z = r.series(`${prefix}/z`, at);
    return x.map((v, i) => Math.hypot(v, y[i], z[i]));
  };
}

/// A series of another topic at the times of this one's samples (the newest sample at or before
/// each tick), so desired and measured share one x axis.
function other(topic: string, otherTopic: string, name: string): (at: number[]) => number[] {
  return (at) => {
    const mine = ring(topic), theirs = ring(otherTopic);
    const ticks = mine.series(`${topic}/tick`, at);
    const tw = theirs.window();
    if (tw.length === 0) return ticks.map(() => NaN);
    const tt = theirs.series(`${otherTopic}/tick`, tw), v = theirs.series(name, tw);
    let j = 0;
    return ticks.map((k) => {
      while (j + 1 < tt.length && tt[j + 1] <= k) ++j;
      return tt[j] <= k ? v[j] : NaN;
    });
  };
}

function buildPlots(h: Hello): void {
  const angles = document.getElementById("angles")!;
  const torques = document.getElementById("torques")!;
  h.joints.forEach((j) => {
    addPlot(angles, j, "exo/sensors", [
      { label: "desired", get: other("exo/sensors", "exo/status", `exo/status/q_desired_rad/${j}`), dash: true, colour: "#868e96" },
      { label: "measured", get: col("exo/sensors", `exo/sensors/q_rad/${j}`), colour: "#1c7ed6" },
    ], "angle (rad)", 130);
    addPlot(torques, j, "sim/truth", [
      { label: "desired", get: other("sim/truth", "exo/status", `exo/status/tau_desired_nm/${j}`), dash: true, colour: "#868e96" },
      { label: "commanded", get: col("sim/truth", `sim/truth/exo_command_nm/${j}`), colour: "#f08c00" },
      { label: "applied", get: col("sim/truth", `sim/truth/exo_torque_nm/${j}`), colour: "#e8590c" },
    ], "torque (N m)", 130);
  });
  addPlot(document.getElementById("cuff-force")!, "|F| (N)", "sim/truth",
    h.cuffs.map((c) => ({ label: c, get: magnitude("sim/truth", `sim/truth/cuff_force_n/${c}`) })),
    "force (N)");
  addPlot(document.getElementById("cuff-torque")!, "|T| (Nm)", "sim/truth",
    h.cuffs.map((c) => ({ label: c, get: magnitude("sim/truth", `sim/truth/cuff_torque_nm/${c}`) })),
    "torque (N m)");
  for (const side of ["left", "right"]) {
    addPlot(document.getElementById(`muscle-${side}`)!, `${side} leg`, "sim/truth",
      h.human_joints.filter((j) => j.startsWith(side)).map((j) => ({
        label: j.slice(side.length + 1), get: col("sim/truth", `sim/truth/muscle_torque_nm/${j}`),
      })), "torque (N m)");
  }
  addPlot(document.getElementById("mode-plot")!, "", "exo/status", [
    { label: "mode", get: col("exo/status", "exo/status/mode"), colour: "#c2255c" },
    { label: "step active", get: col("exo/status", "exo/status/step_active"), colour: "#1c7ed6" },
    { label: "push |F| / 100 N", colour: "#e8590c", get: (at) => {
      const f = ["x", "y", "z"].map((a) => other("exo/status", "sim/truth", `sim/truth/push_force_n/${a}`)(at));
      return f[0].map((x, i) => Math.hypot(x, f[1][i], f[2][i]) / 100);
    } },
  ], "mode, step, push (100 N)", 140, [-0.1, 3.5]);
  addPlot(document.getElementById("timing-plot")!, "", "sim/timing", [
    { label: "sim period", get: col("sim/timing", "sim/timing/period_us") },
    { label: "controller period", get: other("sim/timing", "exo/timing", "exo/timing/period_us") },
    { label: "controller compute", get: other("sim/timing", "exo/status", "exo/status/tick_compute_us") },
    { label: "sim DDS writes", get: col("sim/timing", "sim/timing/publish_us") },
    { label: "controller DDS writes", get: other("sim/timing", "exo/timing", "exo/timing/publish_us") },
  ], "time (us)", 160);
  buildCustom(h);
}

/// The unit of signals from their field's suffix (topic/field/...: the IDL's fields carry their
/// units), or "value" when they differ or have none.
function unitOf(names: string[]): string {
  const units: [string, string][] = [["_mps2", "m/s^2"], ["_radps", "rad/s"], ["_mps", "m/s"],
    ["_rad", "rad"], ["_nm", "N m"], ["_us", "us"], ["_m", "m"], ["_n", "N"], ["_s", "s"], ["_a", "A"]];
  const found = new Set(names.map((n) => {
    const field = n.split("/")[2] ?? "";
    return units.find(([k]) => field.endsWith(k))?.[1] ?? "value";
  }));
  return found.size === 1 ? [...found][0] : "value";
}

let customPlot: Plot | null = null;
function buildCustom(h: Hello): void {
  const input = document.getElementById("custom-signals") as HTMLInputElement;
  const list = document.getElementById("signal-names")!;
  for (const t of h.topics) for (const s of t.signals) {
    const o = document.createElement("option"); o.value = s; list.appendChild(o);
  }
  input.setAttribute("list", "signal-names");
  input.value = localStorage.getItem("exohil.custom") ?? "sim/truth/com_m/x, sim/truth/dcm_m/x, exo/status/dcm_m/x";
  const make = () => {
    const names = input.value.split(",").map((s) => s.trim()).filter((s) => s.length > 0);
    const known = names.filter((n) => h.topics.some((t) => t.signals.includes(n)));
    const topic = known.length > 0 ? known[0].split("/").slice(0, 2).join("/") : "sim/truth";
    if (customPlot) { customPlot.u.destroy(); plots.splice(plots.indexOf(customPlot), 1); }
    const el = document.getElementById("custom-plot")!;
    el.innerHTML = "";
    customPlot = addPlot(el, known.length < names.length ? "unknown names left out" : "", topic,
      known.map((n) => {
        const t = n.split("/").slice(0, 2).join("/");
        return { label: n, get: t === topic ? col(topic, n) : other(topic, t, n) };
      }), unitOf(known), 160);
    localStorage.setItem("exohil.custom", input.value);
  };
  input.addEventListener("change", make);
  make();
}

// ---------- top view ----------

function topView(): void {
  const cv = document.getElementById("top") as HTMLCanvasElement;
  const g = cv.getContext("2d")!;
  const W = cv.width, H = cv.height, scale = 420; // px per m
  g.clearRect(0, 0, W, H);
  const truth = ring("sim/truth"), status = ring("exo/status");
  if (truth.count === 0) return;
  const ox = truth.last("sim/truth/origin_m/x"), oy = truth.last("sim/truth/origin_m/y");
  // the frame of the plans and the feet: origin at the support centre at t = 0, x forward (up), y left
  const P = (x: number, y: number): [number, number] => [W / 2 - y * scale, H * 0.62 - x * scale];
  g.strokeStyle = "#eef0f3"; g.lineWidth = 1;
  for (let m = -1; m <= 1.0001; m += 0.1) {
    const [a, b] = P(m, -1), [c, d] = P(m, 1); g.beginPath(); g.moveTo(a, b); g.lineTo(c, d); g.stroke();
    const [e, f] = P(-1, m), [k, l] = P(1, m); g.beginPath(); g.moveTo(e, f); g.lineTo(k, l); g.stroke();
  }
  const foot = (x: number, y: number, fill: string | null, stroke: string) => {
    const [cx, cy] = P(x, y);
    g.beginPath(); g.rect(cx - 0.045 * scale, cy - 0.11 * scale, 0.09 * scale, 0.22 * scale);
    if (fill) { g.fillStyle = fill; g.fill(); }
    g.strokeStyle = stroke; g.lineWidth = 1.5; g.stroke();
  };
  state.landed.slice(-8).forEach((s, i) => {
    foot(s.x, s.y, null, "#adb5bd");
    const [cx, cy] = P(s.x, s.y); g.fillStyle = "#868e96"; g.font = "11px sans-serif"; g.fillText(String(i + 1), cx - 3, cy + 4);
  });
  for (const [f, side] of [[0, "left"], [1, "right"]] as [number, string][]) {
    const x = truth.last(`sim/truth/foot_centre_x_m/${side}`), y = truth.last(`sim/truth/foot_centre_y_m/${side}`);
    const contact = truth.last(`sim/truth/foot_contact/${side}`) > 0.5;
    foot(x, y, contact ? (f === 0 ? "#d0ebff" : "#ffe8cc") : null, f === 0 ? "#1c7ed6" : "#e8590c");
  }
  const dot = (x: number, y: number, colour: string, r: number, hollow = false) => {
    const [cx, cy] = P(x, y); g.beginPath(); g.arc(cx, cy, r, 0, 2 * Math.PI);
    if (hollow) { g.strokeStyle = colour; g.lineWidth = 2; g.stroke(); } else { g.fillStyle = colour; g.fill(); }
  };
  if (status.count > 0) {
    // balance-loss ellipse: (x - c - mean)^T cov^-1 (x - c - mean) = threshold
    const cx = status.last("exo/status/support_centre_m/x") + status.last("exo/status/balance_mean_m/x");
    const cy = status.last("exo/status/support_centre_m/y") + status.last("exo/status/balance_mean_m/y");
    const a = status.last("exo/status/balance_covariance_m2/xx"), b = status.last("exo/status/balance_covariance_m2/xy");
    const d = status.last("exo/status/balance_covariance_m2/yy"), thr = status.last("exo/status/balance_threshold");
    const outline = ellipse(cx, cy, a, b, d, thr);
    if (outline) {
      g.beginPath();
      outline.forEach(([x, y], k) => { const [px, py] = P(x, y); if (k === 0) g.moveTo(px, py); else g.lineTo(px, py); });
      g.closePath();
      g.strokeStyle = "#c92a2a"; g.lineWidth = 1.5; g.setLineDash([4, 3]); g.stroke(); g.setLineDash([]);
    }
    if (status.last("exo/status/step_active") > 0.5) {
      const [px, py] = P(status.last("exo/status/cop_target_m/x"), status.last("exo/status/cop_target_m/y"));
      g.strokeStyle = "#2b8a3e"; g.lineWidth = 3;
      g.beginPath(); g.moveTo(px - 8, py - 8); g.lineTo(px + 8, py + 8); g.moveTo(px + 8, py - 8); g.lineTo(px - 8, py + 8); g.stroke();
    }
    dot(status.last("exo/status/dcm_m/x"), status.last("exo/status/dcm_m/y"), "#ae3ec9", 6, true);
  }
  // the DCM's path over the last 2 s
  const at = truth.window().slice(-240);
  const dx = truth.series("sim/truth/dcm_m/x", at), dy = truth.series("sim/truth/dcm_m/y", at);
  g.beginPath();
  dx.forEach((x, i) => { const [px, py] = P(x - ox, dy[i] - oy); if (i === 0) g.moveTo(px, py); else g.lineTo(px, py); });
  g.strokeStyle = "rgba(174,62,201,0.35)"; g.lineWidth = 1; g.stroke();
  dot(truth.last("sim/truth/cop_m/x") - ox, truth.last("sim/truth/cop_m/y") - oy, "#f08c00", 4);
  dot(truth.last("sim/truth/com_m/x") - ox, truth.last("sim/truth/com_m/y") - oy, "#1d2733", 5);
  dot(truth.last("sim/truth/dcm_m/x") - ox, truth.last("sim/truth/dcm_m/y") - oy, "#ae3ec9", 5);
}

function legend(): void {
  const items: [string, string][] = [["CoM", "#1d2733"], ["DCM", "#ae3ec9"], ["DCM (controller, ring)", "#ae3ec9"],
    ["CoP", "#f08c00"], ["balance-loss ellipse", "#c92a2a"], ["planned step", "#2b8a3e"], ["landed steps", "#adb5bd"],
    ["left foot", "#1c7ed6"], ["right foot", "#e8590c"]];
  document.getElementById("top-legend")!.innerHTML =
    items.map(([n, c]) => `<span><i style="background:${c}"></i>${n}</span>`).join("");
}

// ---------- 3D view ----------

let view3d: Scene3D | null = null;
(state as unknown as { replay: typeof replay }).replay = replay;  // for the browser test

/// The 3D view, once the models are here; without WebGL (a browser without a GPU or SwiftShader)
/// it says so and the rest of the page goes on.
async function build3d(h: Hello): Promise<void> {
  const note = document.getElementById("scene3d-note")!;
  // asked first: three.js says a context it cannot make as a console error
  if (!document.createElement("canvas").getContext("webgl2")) {
    note.textContent = "no 3D view: this browser has no WebGL 2 (no GPU, no SwiftShader)";
    return;
  }
  try {
    const get = async (path: string) => {
      const r = await fetch(path);
      if (!r.ok) throw new Error(`${path}: ${r.status}`);
      return r.text();
    };
    const human = parseUrdf(await get("/models/human.urdf"));
    const exo = h.links.exo.length > 0 ? parseUrdf(await get("/models/exo.urdf")) : null;
    view3d = new Scene3D(document.getElementById("scene3d") as HTMLCanvasElement, human, exo,
                         h.links.human, h.links.exo);
    (state as unknown as { view3d: Scene3D }).view3d = view3d;
    note.textContent = "";
  } catch (e) {
    note.textContent = `no 3D view: ${e instanceof Error ? e.message : String(e)}`;
  }
}

/// A body's poses from the newest sim/poses sample.
function livePoses(r: Ring, body: "human" | "exo", n: number): Pose[] {
  const out: Pose[] = [];
  for (let i = 0; i < n; ++i) {
    const v = (k: string) => r.last(`sim/poses/${body}/${i}/${k}`);
    out.push({ p: [v("x"), v("y"), v("z")], q: [v("qx"), v("qy"), v("qz"), v("qw")] });
  }
  return out;
}

function liveMoment(): Moment | null {
  const h = state.hello!, poses = ring("sim/poses"), truth = ring("sim/truth"), status = ring("exo/status");
  if (poses.count === 0 || truth.count === 0) return null;
  const ox = truth.last("sim/truth/origin_m/x"), oy = truth.last("sim/truth/origin_m/y");
  const human = livePoses(poses, "human", Math.min(h.links.human.length, poses.last("sim/poses/human_links")));
  const exo = livePoses(poses, "exo", Math.min(h.links.exo.length, poses.last("sim/poses/exo_links")));
  const m: Moment = {
    human, exo,
    contact: [truth.last("sim/truth/foot_contact/left") > 0.5, truth.last("sim/truth/foot_contact/right") > 0.5],
    cop: [truth.last("sim/truth/cop_m/x"), truth.last("sim/truth/cop_m/y")],
    dcm: [truth.last("sim/truth/dcm_m/x"), truth.last("sim/truth/dcm_m/y")],
    landed: state.landed.slice(-8).map((s) => [s.x + ox, s.y + oy]),
  };
  const f: [number, number, number] = [truth.last("sim/truth/push_force_n/x"), truth.last("sim/truth/push_force_n/y"), truth.last("sim/truth/push_force_n/z")];
  if (human.length > 0 && Math.hypot(...f) > 1) {
    m.push = { at: pushPoint(human[0], PUSH_HEIGHT_M), force: f };
  }
  if (status.count > 0) {
    const sx = status.last("exo/status/support_centre_m/x") + status.last("exo/status/balance_mean_m/x") + ox;
    const sy = status.last("exo/status/support_centre_m/y") + status.last("exo/status/balance_mean_m/y") + oy;
    m.ellipse = ellipse(sx, sy, status.last("exo/status/balance_covariance_m2/xx"), status.last("exo/status/balance_covariance_m2/xy"),
                        status.last("exo/status/balance_covariance_m2/yy"), status.last("exo/status/balance_threshold"));
    if (status.last("exo/status/step_active") > 0.5 && status.last("exo/status/step_duration_s") > 0)
      m.plan = [status.last("exo/status/cop_target_m/x") + ox, status.last("exo/status/cop_target_m/y") + oy];
  }
  return m;
}

// ---------- events from the samples ----------

function scanEvents(topic: string, values: Float64Array, n: number): void {
  const h = state.hello!;
  const r = ring(topic);
  const v = (name: string, i: number) => values[r.col(name) * n + i];
  if (topic === "exo/status") {
    for (let i = 0; i < n; ++i) {
      const mode = v("exo/status/mode", i);
      if (mode !== state.lastMode) {
        state.modeLog.push({ t: v("exo/status/sim_time_s", i), mode: h.enums.mode[mode] ?? String(mode),
          reason: h.enums.reason[v("exo/status/reason", i)] ?? "?" });
        state.lastMode = mode;
      }
    }
  } else if (topic === "sim/truth") {
    for (let i = 0; i < n; ++i) {
      for (const [f, side] of [[0, "left"], [1, "right"]] as [number, string][]) {
        const c = v(`sim/truth/foot_contact/${side}`, i);
        if (c > 0.5 && state.lastContact[f] < 0.5)
          state.landed.push({ x: v(`sim/truth/foot_centre_x_m/${side}`, i), y: v(`sim/truth/foot_centre_y_m/${side}`, i), leg: f });
        state.lastContact[f] = c;
      }
    }
  } else if (topic === "sim/perturbation") {
    for (let i = 0; i < n; ++i) {
      const t = ring("sim/truth").last("sim/truth/sim_time_s");
      state.pushes.push({ t, text: `push ${v("sim/perturbation/force_n", i).toFixed(0)} N at ${v("sim/perturbation/direction_deg", i).toFixed(0)}°` });
      state.modeLog.push({ t, mode: "push", reason: `${v("sim/perturbation/force_n", i).toFixed(0)} N, ${v("sim/perturbation/direction_deg", i).toFixed(0)}°, ${v("sim/perturbation/duration_s", i).toFixed(2)} s` });
    }
  }
}

function newRun(run: number): void {
  state.run = run;
  for (const r of state.rings) r.clear();
  state.modeLog = []; state.landed = []; state.pushes = []; state.lastMode = -1; state.lastContact = [1, 1];
  document.getElementById("run")!.textContent = `run ${run}`;
  state.dirty = true;
}

// ---------- drawing ----------

/// NaN (a sensor a joint does not have, another topic's sample not there yet) as a gap: uPlot
/// takes only null for one, and a series that starts with NaN leaves its plot without a y range.
function gaps(values: number[]): (number | null)[] {
  return values.map((v) => (Number.isFinite(v) ? v : null));
}

function draw(): void {
  if (!state.hello || !state.dirty) return;
  state.dirty = false;
  const started = performance.now();
  for (const p of plots) {
    const r = ring(p.topic);
    const at = r.window();
    const data = [r.series(`${p.topic}/sim_time_s`, at), ...p.lines.map((l) => gaps(l.get(at)))];
    p.u.setData(data as uPlot.AlignedData);
  }
  topView();
  if (view3d && !replay.run) {
    const m = liveMoment();
    if (m) view3d.show(m);
  }
  const log = document.getElementById("mode-log")!;
  log.innerHTML = state.modeLog.slice(-30).map((e) => `<li>${e.t.toFixed(3)} s: ${e.mode} (${e.reason})</li>`).join("");
  log.scrollTop = log.scrollHeight;
  const sim = ring("sim/timing"), ctl = ring("exo/timing"), st = ring("exo/status");
  const fig = (label: string, value: number, unit = "") =>
    `<span>${label} <b>${Number.isFinite(value) ? value.toFixed(unit ? 1 : 0) : "–"}</b>${unit}</span>`;
  document.getElementById("timing-figures")!.innerHTML = [
    fig("sim jitter", sim.last("sim/timing/jitter_us"), " µs"),
    fig("controller jitter", ctl.last("exo/timing/jitter_us"), " µs"),
    fig("controller compute", st.last("exo/status/tick_compute_us"), " µs"),
    fig("sim DDS writes", sim.last("sim/timing/publish_us"), " µs"),
    fig("controller DDS writes", ctl.last("exo/timing/publish_us"), " µs"),
    fig("sim overruns", sim.last("sim/timing/overruns")),
    fig("controller overruns", ctl.last("exo/timing/overruns")),
    fig("sensor frames missed", ctl.last("exo/timing/inputs_missed")),
    fig("commands missed", sim.last("sim/timing/inputs_missed")),
    fig("watchdog trips", sim.last("sim/timing/watchdog_trips") + (ctl.last("exo/timing/watchdog_trips") || 0)),
    fig("page redraw", state.drawMs, " ms"),
  ].join("");
  state.drawMs = performance.now() - started;
}

// ---------- connection ----------

let socket: WebSocket | null = null;

// the token came in the address (?token=...): the server answered with it as a cookie, which the
// page's own requests and socket carry; out of the address bar, it is not in screenshots or shares
if (new URLSearchParams(location.search).has("token")) history.replaceState(null, "", location.pathname);

function connect(): void {
  const ws = new WebSocket(`ws://${location.host}/ws`);
  ws.binaryType = "arraybuffer";
  socket = ws;
  const conn = document.getElementById("conn")!;
  ws.onopen = () => { state.connected = true; conn.textContent = "connected"; conn.className = "pill ok"; };
  ws.onclose = () => {
    state.connected = false; conn.textContent = "disconnected: retrying"; conn.className = "pill bad";
    setTimeout(connect, 1000);
  };
  ws.onmessage = (ev) => {
    if (typeof ev.data === "string") { onText(JSON.parse(ev.data)); return; }
    // one frame per 20 ms: u8 kind (1), u8 sections, 6 bytes 0; per section u8 topic, 3 bytes 0,
    // u32 samples, then the values signal by signal (float64)
    const buf = ev.data as ArrayBuffer;
    const dv = new DataView(buf);
    if (dv.getUint8(0) !== 1 || !state.hello) return;
    let at = 8;
    for (let k = dv.getUint8(1); k > 0 && at + 8 <= buf.byteLength; --k) {
      const r = state.rings[dv.getUint8(at)];
      const n = dv.getUint32(at + 4, true);
      if (!r || at + 8 + 8 * n * r.cols.length > buf.byteLength) return;
      const values = new Float64Array(buf, at + 8, n * r.cols.length);
      r.push(values, n);
      scanEvents(r.info.name, values, n);
      at += 8 + 8 * n * r.cols.length;
    }
    state.frames++;
    state.dirty = true;
  };
}

// eslint-disable-next-line @typescript-eslint/no-explicit-any
function onText(m: any): void {
  if (m.op === "hello") {
    if (!state.hello) {
      state.hello = m as Hello;
      state.rings = state.hello.topics.map((t) => new Ring(t));
      for (const r of state.rings) state.byName.set(r.info.name, r);
      buildPlots(state.hello);
      legend();
      void build3d(state.hello).then(() => wireReplay(state.hello!, () => view3d));
    }
  } else if (m.op === "run") {
    if (m.run !== state.run) newRun(m.run);
  } else if (m.op === "stats") {
    const hz = m.rates_hz as Record<string, number>;
    document.getElementById("rates")!.textContent =
      `${m.simulators} simulator, ${m.controllers} controller · ` +
      Object.entries(hz).filter(([k]) => k !== "sim/perturbation").map(([k, v]) => `${k} ${v.toFixed(0)}/s`).join(" · ");
  } else if (m.op === "push_result") {
    document.getElementById("push-result")!.textContent = m.ok ? m.message : `refused: ${m.message}`;
    if (m.ok) state.lastPushId = m.id;
  }
}

function push(): void {
  const num = (id: string) => Number((document.getElementById(id) as HTMLInputElement).value);
  if (!socket || socket.readyState !== WebSocket.OPEN) {
    document.getElementById("push-result")!.textContent = "not connected";
    return;
  }
  socket.send(JSON.stringify({ op: "push", force_n: num("push-force"), direction_deg: num("push-dir"), duration_s: num("push-dur") }));
}

document.getElementById("push")!.addEventListener("submit", (e) => { e.preventDefault(); push(); });
document.addEventListener("keydown", (e) => {
  if ((e.key === "p" || e.key === "P") && !(e.target instanceof HTMLInputElement)) push();
});
setInterval(draw, 100);
connect();
