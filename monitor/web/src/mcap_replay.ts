// A recorded MCAP file (exo_monitor --mcap, exo_record --mcap) as runs the 3D view replays: read
// with the official reader (@mcap/core), the CDR messages decoded with Foxglove's reader for the
// omgidl schema the file carries (@foxglove/omgidl-serialization), into the tables a run folder's
// CSV files give (replay.ts). A file holds one run per start of the simulator (its tick starts
// over); the balance-loss ellipse, which the CSV logs do not hold, comes from exo/status. A file
// without its summary (a recorder killed) is read from its start up to its last whole chunk.
import { McapIndexedReader, McapStreamReader, hasMcapPrefix } from "@mcap/core";
import { parseIDL } from "@foxglove/omgidl-parser";
import { MessageReader } from "@foxglove/omgidl-serialization";

export interface Table { head: Map<string, number>; rows: Float64Array[] }

/// A recorded run as replay.ts replays it (the fields of a run folder's files it uses).
export interface RecordedRun {
  poses: Table; truth: Table; ctl: Table | null;
  summary: {
    origin_m: [number, number];
    steps: { landed_position_m: [number, number]; touchdown_time_s: number }[];
    pushes: { height_m: number }[];
    exo_mode?: string;
  };
  nHuman: number; nExo: number;
}

const TRUTH = ["time_s", "left_foot_contact", "right_foot_contact", "cop_x_m", "cop_y_m", "dcm_x_m", "dcm_y_m",
               "push_force_x_n", "push_force_y_n", "push_force_z_n"];
const CTL = ["time_s", "step_active", "step_duration_s", "cop_target_x_m", "cop_target_y_m",
             "support_centre_x_m", "support_centre_y_m", "balance_mean_x_m", "balance_mean_y_m",
             "balance_covariance_xx_m2", "balance_covariance_xy_m2", "balance_covariance_yy_m2", "balance_threshold"];

/* eslint-disable @typescript-eslint/no-explicit-any */
interface Channel { topic: string; schemaName: string; schemaEncoding: string; schema: Uint8Array; messageEncoding: string }
interface Message { channel: Channel; channelId: number; logTime: bigint; data: Uint8Array }

/// Every message of the wanted topics in the file's order: through its index when it has one; a
/// file without its summary (the recorder was killed, or is still recording) record by record
/// from its start, up to its last whole chunk.
async function* messages(size: number, read: (offset: number, length: number) => Promise<Uint8Array>,
                         wanted: string[]): AsyncGenerator<Message> {
  let indexed: McapIndexedReader | null = null;
  try {
    indexed = await McapIndexedReader.Initialize({
      readable: { size: async () => BigInt(size), read: async (o: bigint, n: bigint) => read(Number(o), Number(n)) },
    });
  } catch { /* no summary: read it as a stream below */ }
  if (indexed) {
    const channels = new Map<number, Channel>();
    for (const ch of indexed.channelsById.values()) {
      const schema = indexed.schemasById.get(ch.schemaId);
      channels.set(ch.id, { topic: ch.topic, schemaName: schema?.name ?? "", schemaEncoding: schema?.encoding ?? "",
                            schema: schema?.data ?? new Uint8Array(), messageEncoding: ch.messageEncoding });
    }
    for await (const m of indexed.readMessages({ topics: wanted }))
      yield { channel: channels.get(m.channelId)!, channelId: m.channelId, logTime: m.logTime, data: m.data };
    return;
  }
  const bytes = await read(0, size);
  if (!hasMcapPrefix(new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength))) throw new Error("not an MCAP file (no MCAP magic at its start)");
  const stream = new McapStreamReader({ validateCrcs: true });
  stream.append(bytes);
  const schemas = new Map<number, { name: string; encoding: string; data: Uint8Array }>();
  const channels = new Map<number, Channel>();
  for (let rec; (rec = stream.nextRecord()); ) {
    if (rec.type === "Schema") schemas.set(rec.id, { name: rec.name, encoding: rec.encoding, data: rec.data });
    else if (rec.type === "Channel") {
      const schema = schemas.get(rec.schemaId);
      channels.set(rec.id, { topic: rec.topic, schemaName: schema?.name ?? "", schemaEncoding: schema?.encoding ?? "",
                             schema: schema?.data ?? new Uint8Array(), messageEncoding: rec.messageEncoding });
    } else if (rec.type === "Message") {
      const channel = channels.get(rec.channelId);
      if (channel && wanted.includes(channel.topic)) yield { channel, channelId: rec.channelId, logTime: rec.logTime, data: rec.data };
    }
  }
}

/// One topic's part of a run: its rows from the log time it started at.
interface Part<T> { start: bigint; lastTick: number; rows: Float64Array[]; extra: T }

/// The part of `parts` that started nearest to `start` (each topic's runs are told apart by their
/// ticks, then matched to the simulator's by time, not by count).
function nearest<T>(parts: Part<T>[], start: bigint): Part<T> | null {
  let best: Part<T> | null = null;
  for (const p of parts) {
    const d = p.start > start ? p.start - start : start - p.start;
    if (!best || d < (best.start > start ? best.start - start : start - best.start)) best = p;
  }
  return best;
}

/// The runs of an MCAP file (size and read: its bytes, e.g. of a File), oldest first; an Error
/// naming what is missing when it is not an exohil recording with poses.
export async function loadMcap(size: number, read: (offset: number, length: number) => Promise<Uint8Array>,
                               links: { human: string[]; exo: string[] }): Promise<RecordedRun[]> {
  const wanted = ["sim/poses", "sim/truth", "exo/status", "sim/perturbation"];
  const decoders = new Map<number, MessageReader>();
  const poses: Part<{ nHuman: number; nExo: number }>[] = [];
  const truth: Part<{ origin: [number, number]; steps: RecordedRun["summary"]["steps"]; contact: boolean[] }>[] = [];
  const status: Part<null>[] = [];
  const pushes: { time: bigint; height: number }[] = [];
  // a message's run part: a new one where its tick starts over
  const part = <T>(parts: Part<T>[], tick: number, time: bigint, extra: () => T): Part<T> => {
    const last = parts.at(-1);
    if (last && tick > last.lastTick) { last.lastTick = tick; return last; }
    parts.push({ start: time, lastTick: tick, rows: [], extra: extra() });
    return parts.at(-1)!;
  };
  try {
    for await (const rec of messages(size, read, wanted)) {
      let decoder = decoders.get(rec.channelId);
      if (!decoder) {
        const c = rec.channel;
        if (c.schemaEncoding !== "omgidl" || c.messageEncoding !== "cdr") throw new Error(`${c.topic}: not CDR with an omgidl schema`);
        decoder = new MessageReader(c.schemaName, parseIDL(new TextDecoder().decode(c.schema)));
        decoders.set(rec.channelId, decoder);
      }
      const m = decoder.readMessage(rec.data) as any;
      const topic = rec.channel.topic;
      if (topic === "sim/perturbation") { pushes.push({ time: rec.logTime, height: m.height_m }); continue; }
      const tick = Number(m.header.tick), time = m.header.sim_time_s;
      if (topic === "sim/poses") {
        const p = part(poses, tick, rec.logTime, () => ({ nHuman: Math.min(links.human.length, m.human_links), nExo: Math.min(links.exo.length, m.exo_links) }));
        const { nHuman, nExo } = p.extra;
        const row = new Float64Array(1 + 7 * (nHuman + nExo));
        row[0] = time;
        const put = (l: any, k: number) => { row.set(l.position_m, 1 + 7 * k); row.set(l.orientation_xyzw, 4 + 7 * k); };
        for (let k = 0; k < nHuman; ++k) put(m.human[k], k);
        for (let k = 0; k < nExo; ++k) put(m.exo[k], nHuman + k);
        p.rows.push(row);
      } else if (topic === "sim/truth") {
        const p = part(truth, tick, rec.logTime, () => ({ origin: [m.origin_m[0], m.origin_m[1]] as [number, number], steps: [], contact: [true, true] }));
        p.rows.push(Float64Array.from([time, +m.foot_contact[0], +m.foot_contact[1], m.cop_m[0], m.cop_m[1], m.dcm_m[0], m.dcm_m[1],
                                       m.push_force_n[0], m.push_force_n[1], m.push_force_n[2]]));
        for (let f = 0; f < 2; ++f) {  // a touchdown: a landed step
          if (m.foot_contact[f] && !p.extra.contact[f])
            p.extra.steps.push({ landed_position_m: [m.foot_centre_x_m[f], m.foot_centre_y_m[f]], touchdown_time_s: time });
          p.extra.contact[f] = m.foot_contact[f];
        }
      } else {
        part(status, tick, rec.logTime, () => null).rows.push(Float64Array.from([
          time, +m.step_active, m.step_duration_s, m.cop_target_m[0], m.cop_target_m[1],
          m.support_centre_m[0], m.support_centre_m[1], m.balance_mean_m[0], m.balance_mean_m[1],
          m.balance_covariance_m2[0], m.balance_covariance_m2[1], m.balance_covariance_m2[2], m.balance_threshold]));
      }
    }
  } catch (e) {
    throw new Error(`not a readable exohil MCAP recording (${e instanceof Error ? e.message : String(e)})`);
  }
  if (truth.length === 0) throw new Error("no sim/truth messages in the recording");
  if (poses.length === 0) throw new Error("no sim/poses messages in the recording (exo_monitor --mcap and exo_record --mcap record them; an older file has none)");
  const out: RecordedRun[] = [];
  for (const t of truth) {
    const p = nearest(poses, t.start);
    if (!p || p.rows.length === 0) continue;
    const s = nearest(status, t.start);
    const table = (names: string[], rows: Float64Array[]): Table => ({ head: new Map(names.map((n, i) => [n, i] as [string, number])), rows });
    out.push({
      poses: table(["time_s"], p.rows), truth: table(TRUTH, t.rows), ctl: s ? table(CTL, s.rows) : null,
      summary: { origin_m: t.extra.origin, steps: t.extra.steps, pushes: [] },
      nHuman: p.extra.nHuman, nExo: p.extra.nExo,
    });
  }
  // each push's height, in the run under way when it was sent (by log time)
  for (const push of pushes) {
    let r = -1;
    while (r + 1 < truth.length && truth[r + 1].start <= push.time) ++r;
    out[Math.max(0, r)]?.summary.pushes.push({ height_m: push.height });
  }
  return out;
}
