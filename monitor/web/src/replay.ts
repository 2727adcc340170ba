// The dashboard's replay of a recorded run in its 3D view: a run folder's poses.csv, truth.csv,
// controller.csv and summary.json (served by exo_monitor --replay DIR at /replay/, or picked in
// the page), or an MCAP recording (exo_monitor --replay FILE.mcap, or picked: mcap_replay.ts),
// with a time slider, play / pause and speed.
import { type Moment, type Pose, PUSH_HEIGHT_M, Scene3D, ellipse, pushPoint } from "./scene3d";
import { type Table, loadMcap } from "./mcap_replay";

function parseCsv(text: string): Table {
  const lines = text.split("\n").filter((l) => l.length > 0);
  const head = new Map(lines[0].split(",").map((n, i) => [n, i] as [string, number]));
  const rows = lines.slice(1).map((l) => Float64Array.from(l.split(","), (v) => { const x = Number(v); return Number.isFinite(x) ? x : NaN; }));
  return { head, rows };
}

interface Run3d {
  poses: Table; truth: Table; ctl: Table | null;
  // eslint-disable-next-line @typescript-eslint/no-explicit-any
  summary: any;
  nHuman: number; nExo: number;
}
export const replay = { run: null as Run3d | null, t: 0, playing: false, speed: 1, last: 0 };
let view: () => Scene3D | null = () => null;

/// The row at time t of a table sampled from its first time on (binary search on time_s).
function rowAt(t: Table, time: number): Float64Array {
  const c = t.head.get("time_s")!;
  let lo = 0, hi = t.rows.length - 1;
  while (lo < hi) { const mid = (lo + hi) >> 1; if (t.rows[mid][c] < time) lo = mid + 1; else hi = mid; }
  return t.rows[lo];
}

function replayMoment(r: Run3d, time: number): Moment {
  const pr = rowAt(r.poses, time), tr = rowAt(r.truth, time), th = r.truth.head;
  const pose = (k: number): Pose => ({ p: [pr[1 + 7 * k], pr[2 + 7 * k], pr[3 + 7 * k]], q: [pr[4 + 7 * k], pr[5 + 7 * k], pr[6 + 7 * k], pr[7 + 7 * k]] });
  const human = Array.from({ length: r.nHuman }, (_, k) => pose(k));
  const exo = Array.from({ length: r.nExo }, (_, k) => pose(r.nHuman + k));
  const [ox, oy] = r.summary.origin_m ?? [0, 0];
  const v = (name: string) => tr[th.get(name) ?? -1] ?? NaN;
  const m: Moment = {
    human, exo,
    contact: [v("left_foot_contact") > 0.5, v("right_foot_contact") > 0.5],
    cop: [v("cop_x_m"), v("cop_y_m")], dcm: [v("dcm_x_m"), v("dcm_y_m")],
    // eslint-disable-next-line @typescript-eslint/no-explicit-any
    landed: (r.summary.steps ?? []).filter((s: any) => s.landed_position_m && s.touchdown_time_s <= time)
      // eslint-disable-next-line @typescript-eslint/no-explicit-any
      .map((s: any) => [s.landed_position_m[0] + ox, s.landed_position_m[1] + oy]),
  };
  const f: [number, number, number] = [v("push_force_x_n"), v("push_force_y_n"), v("push_force_z_n")];
  if (Math.hypot(...f) > 1) {
    m.push = { at: pushPoint(human[0], r.summary.pushes?.[0]?.height_m ?? PUSH_HEIGHT_M), force: f };
  }
  if (r.ctl) {
    const cr = rowAt(r.ctl, time), ch = r.ctl.head;
    const c = (name: string) => cr[ch.get(name) ?? -1] ?? NaN;
    if (c("step_active") > 0.5 && c("step_duration_s") > 0) m.plan = [c("cop_target_x_m") + ox, c("cop_target_y_m") + oy];
    // the balance-loss ellipse: in an MCAP recording's exo/status, not in controller.csv
    if (ch.has("balance_threshold"))
      m.ellipse = ellipse(c("support_centre_x_m") + c("balance_mean_x_m") + ox, c("support_centre_y_m") + c("balance_mean_y_m") + oy,
                          c("balance_covariance_xx_m2"), c("balance_covariance_xy_m2"), c("balance_covariance_yy_m2"), c("balance_threshold"));
  }
  return m;
}

/// Loads a run folder's files (read: name -> text, or null when missing).
async function loadRun(read: (name: string) => Promise<string | null>, links: { human: string[]; exo: string[] }): Promise<Run3d> {
  const need = async (name: string) => {
    const t = await read(name);
    if (t === null) throw new Error(`no ${name} in the run folder (a run of exo_scenario run or exo_record)`);
    return t;
  };
  const poses = parseCsv(await need("poses.csv"));
  const summary = JSON.parse(await need("summary.json"));
  const truth = parseCsv(await need("truth.csv"));
  const ctlText = await read("controller.csv");
  const nLinks = (poses.head.size - 1) / 7;
  const nExo = Math.min(links.exo.length, Math.max(0, nLinks - links.human.length));
  return { poses, truth, ctl: ctlText ? parseCsv(ctlText) : null, summary, nHuman: links.human.length, nExo };
}

function showReplay(): void {
  const r = replay.run;
  const v = view();
  if (!r || !v) return;
  const end = r.poses.rows[r.poses.rows.length - 1][0];
  replay.t = Math.min(Math.max(replay.t, 0), end);
  v.show(replayMoment(r, replay.t));
  (document.getElementById("replay-time") as HTMLInputElement).value = String(replay.t);
  document.getElementById("replay-clock")!.textContent = `${replay.t.toFixed(2)} / ${end.toFixed(2)} s`;
}

function startReplay(run: Run3d, name: string): void {
  replay.run = run;
  replay.t = 0;
  const bar = document.getElementById("replay-bar")!;
  bar.hidden = false;
  const about = [run.summary.exo_mode, run.summary.fell ? "fell" : ""].filter((x) => x).join(", ");
  document.getElementById("replay-name")!.textContent = `replay: ${name}${about ? ` (${about})` : ""}`;
  const slider = document.getElementById("replay-time") as HTMLInputElement;
  slider.max = String(run.poses.rows[run.poses.rows.length - 1][0]);
  showReplay();
}

/// One frame of a replay that plays (animation frames only while it plays: a page that asks for
/// them all the time costs a browser without a GPU its CPU).
function tickReplay(now: number): void {
  if (!replay.playing || !replay.run) return;
  const dt = replay.last ? (now - replay.last) / 1000 : 0;
  replay.last = now;
  replay.t += dt * replay.speed;
  const end = replay.run.poses.rows[replay.run.poses.rows.length - 1][0];
  if (replay.t >= end) { replay.t = end; replay.playing = false; (document.getElementById("replay-play") as HTMLButtonElement).textContent = "play"; }
  showReplay();
  if (replay.playing) requestAnimationFrame(tickReplay);
}

/// The runs of an MCAP file: the first started, the others offered in a list.
function startMcap(runs: Run3d[], name: string): void {
  const pick = document.getElementById("replay-run") as HTMLSelectElement;
  pick.replaceChildren(...runs.map((_, i) => new Option(`run ${i + 1} of ${runs.length}`, String(i))));
  pick.hidden = runs.length < 2;
  pick.onchange = () => { replay.playing = false; startReplay(runs[Number(pick.value)], name); };
  startReplay(runs[0], name);
}

const note = (err: unknown) => {
  document.getElementById("scene3d-note")!.textContent = `replay: ${err instanceof Error ? err.message : String(err)}`;
};

export function wireReplay(h: { links: { human: string[]; exo: string[] }; replay?: string; replay_mcap?: boolean },
                           view3d: () => Scene3D | null): void {
  view = view3d;
  const play = document.getElementById("replay-play") as HTMLButtonElement;
  play.addEventListener("click", () => {
    if (!replay.run) return;
    const end = replay.run.poses.rows[replay.run.poses.rows.length - 1][0];
    if (!replay.playing && replay.t >= end) replay.t = 0;
    replay.playing = !replay.playing;
    play.textContent = replay.playing ? "pause" : "play";
    if (replay.playing) { replay.last = 0; requestAnimationFrame(tickReplay); }
  });
  document.getElementById("replay-time")!.addEventListener("input", (e) => {
    replay.t = Number((e.target as HTMLInputElement).value); showReplay();
  });
  document.getElementById("replay-speed")!.addEventListener("change", (e) => {
    replay.speed = Number((e.target as HTMLSelectElement).value);
  });
  // a run folder from this computer
  document.getElementById("replay-open")!.addEventListener("change", async (e) => {
    const files = Array.from((e.target as HTMLInputElement).files ?? []);
    const byName = new Map(files.map((f) => [f.name, f]));
    const folder = files[0]?.webkitRelativePath.split("/")[0] ?? "run";
    try {
      startReplay(await loadRun(async (n) => (byName.has(n) ? byName.get(n)!.text() : null), h.links), folder);
    } catch (err) {
      note(err);
    }
  });
  // an MCAP recording from this computer
  document.getElementById("replay-mcap")!.addEventListener("change", async (e) => {
    const file = (e.target as HTMLInputElement).files?.[0];
    if (!file) return;
    try {
      startMcap(await loadMcap(file.size, async (o, n) => new Uint8Array(await file.slice(o, o + n).arrayBuffer()), h.links), file.name);
    } catch (err) {
      note(`${file.name}: ${err instanceof Error ? err.message : String(err)}`);
    }
  });
  if (h.replay && h.replay_mcap) {
    fetch("/replay/recording.mcap")
      .then(async (r) => { if (!r.ok) throw new Error(`/replay/recording.mcap: HTTP ${r.status}`); return new Uint8Array(await r.arrayBuffer()); })
      .then((bytes) => loadMcap(bytes.length, async (o, n) => bytes.subarray(o, o + n), h.links))
      .then((runs) => startMcap(runs, h.replay!))
      .catch((err) => note(`${h.replay}: ${err instanceof Error ? err.message : String(err)}`));
  } else if (h.replay) {
    loadRun(async (n) => { const r = await fetch(`/replay/${n}`); return r.ok ? r.text() : null; }, h.links)
      .then((run) => startReplay(run, h.replay!))
      .catch((err) => { document.getElementById("scene3d-note")!.textContent = `replay: ${err}`; });
  }
}

