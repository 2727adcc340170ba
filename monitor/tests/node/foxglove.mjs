// The Foxglove bridge with the official client (@foxglove/ws-protocol over ws): it lists every
// exohil topic with an omgidl schema, a subscription receives messages that decode with
// Foxglove's own CDR reader for that schema (@foxglove/omgidl-serialization) to plausible values,
// an unsubscribe stops them, and a wrong subscribe or unsubscribe is answered with a status.
// The 3D panel's channels: sim/frames (foxglove.FrameTransforms) and sim/scene
// (foxglove.SceneUpdate) are JSON with the JSON Schemas of @foxglove/schemas, their messages follow
// them, the frames are the links of the URDFs served at /models/ and place the person standing, and
// the scene holds the support polygon around the CoP.
// Usage: node foxglove.mjs ws://127.0.0.1:PORT http://127.0.0.1:HTTP_PORT
import wsProtocol from "@foxglove/ws-protocol";
import { createRequire } from "node:module";
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
const { parseIDL } = omgidlParser;
const { MessageReader } = omgidlSerialization;

const [url, http] = process.argv.slice(2);
const foxgloveSchemas = createRequire(import.meta.url)("@foxglove/schemas/jsonschema");
const topics = ["exo/sensors", "exo/command", "exo/status", "sim/truth", "sim/timing", "exo/timing",
                "sim/perturbation"];
const fail = (why) => { console.error(`FAIL: ${why}`); process.exit(1); };
setTimeout(() => fail("timed out"), 30000).unref();

const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const statuses = [];
client.on("status", (s) => statuses.push(s));
client.on("error", (e) => fail(`client error ${e}`));
const infoP = new Promise((res) => client.on("serverInfo", res));
const channelsP = new Promise((res) => client.on("advertise", res));
const info = await infoP;
console.log(`server ${info.name}`);
const channels = await channelsP;
const byTopic = new Map(channels.map((c) => [c.topic, c]));
for (const t of topics) {
  const c = byTopic.get(t);
  if (!c) fail(`topic ${t} not advertised`);
  if (c.encoding !== "cdr" || c.schemaEncoding !== "omgidl" || !c.schema.includes("module exo"))
    fail(`${t}: encoding ${c.encoding}, schema encoding ${c.schemaEncoding}`);
}
console.log(`advertised ${channels.length} channels: ${channels.map((c) => c.topic).join(", ")}`);
const scene3d = { "sim/frames": "FrameTransforms", "sim/scene": "SceneUpdate" };
for (const [t, name] of Object.entries(scene3d)) {
  const c = byTopic.get(t);
  if (!c) fail(`topic ${t} not advertised`);
  if (c.encoding !== "json" || c.schemaEncoding !== "jsonschema" || c.schemaName !== `foxglove.${name}`)
    fail(`${t}: encoding ${c.encoding}, schema ${c.schemaName} (${c.schemaEncoding})`);
  if (JSON.stringify(JSON.parse(c.schema)) !== JSON.stringify(foxgloveSchemas[name]))
    fail(`${t}: the schema is not @foxglove/schemas' ${name}`);
}

/// Where a value breaks a JSON Schema ("" when not): type, properties (an unknown key is a
/// break: Foxglove ignores a misspelt field), items, required, minimum, maximum, oneOf consts
function violation(schema, v, at) {
  if (schema.oneOf) return schema.oneOf.some((o) => o.const === v) ? "" : `${at}: ${v} is none of the constants`;
  switch (schema.type) {
    case "object":
      if (typeof v !== "object" || v === null || Array.isArray(v)) return `${at}: not an object`;
      for (const [k, x] of Object.entries(v)) {
        if (!schema.properties?.[k]) return `${at}.${k}: not in the schema`;
        const why = violation(schema.properties[k], x, `${at}.${k}`);
        if (why) return why;
      }
      for (const r of schema.required ?? []) if (!(r in v)) return `${at}: no ${r}`;
      return "";
    case "array":
      if (!Array.isArray(v)) return `${at}: not an array`;
      for (let i = 0; i < v.length; ++i) { const why = violation(schema.items, v[i], `${at}[${i}]`); if (why) return why; }
      return "";
    case "integer": case "number":
      if (typeof v !== "number" || (schema.type === "integer" && !Number.isInteger(v))) return `${at}: not a ${schema.type}`;
      if (schema.minimum !== undefined && v < schema.minimum) return `${at}: below ${schema.minimum}`;
      if (schema.maximum !== undefined && v > schema.maximum) return `${at}: above ${schema.maximum}`;
      return "";
    case "string": return typeof v === "string" ? "" : `${at}: not a string`;
    case "boolean": return typeof v === "boolean" ? "" : `${at}: not a boolean`;
    default: return "";
  }
}

const readers = new Map();
const got = new Map();
for (const t of ["sim/truth", "exo/status", "exo/sensors"]) {
  const c = byTopic.get(t);
  const defs = parseIDL(c.schema);
  readers.set(c.id, new MessageReader(c.schemaName, defs));
}
const subs = new Map();
for (const t of ["sim/truth", "exo/status", "exo/sensors", "sim/frames", "sim/scene"]) subs.set(client.subscribe(byTopic.get(t).id), t);
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const t = subs.get(subscriptionId);
  if (!t) fail(`a message on subscription ${subscriptionId}, which is not ours (or unsubscribed)`);
  const bytes = new Uint8Array(data.buffer, data.byteOffset, data.byteLength);
  const m = scene3d[t] ? JSON.parse(new TextDecoder().decode(bytes)) : readers.get(byTopic.get(t).id).readMessage(bytes);
  const list = got.get(t) ?? [];
  list.push({ m, timestamp });
  got.set(t, list);
});
await new Promise((r) => setTimeout(r, 2000));
for (const t of ["sim/truth", "exo/status", "exo/sensors"]) {
  const list = got.get(t) ?? [];
  if (list.length < 500) fail(`${t}: ${list.length} messages in 2 s`);
  const ticks = list.map((x) => Number(x.m.header.tick));
  // the simulator's topics carry a new tick each; the controller repeats its last tick in the
  // status it sends while it has no fresh sensor frame (its watchdog), so never back
  const strict = t !== "exo/status";
  for (let i = 1; i < ticks.length; ++i)
    if (strict ? !(ticks[i] > ticks[i - 1]) : ticks[i] < ticks[i - 1]) fail(`${t}: tick ${ticks[i]} after ${ticks[i - 1]}`);
  const last = list[list.length - 1].m;
  if (Math.abs(last.header.sim_time_s - ticks[ticks.length - 1] / 1000) > 1e-6)
    fail(`${t}: sim_time_s ${last.header.sim_time_s} for tick ${ticks[ticks.length - 1]}`);
  console.log(`${t}: ${list.length} messages in 2 s, ticks ${ticks[0]}..${ticks[ticks.length - 1]}`);
}

// the 3D panel's messages: @foxglove/schemas' shapes, 100 Hz (sim/poses' rate)
for (const [t, name] of Object.entries(scene3d)) {
  const list = got.get(t) ?? [];
  if (list.length < 150) fail(`${t}: ${list.length} messages in 2 s`);
  for (const { m } of list) { const why = violation(foxgloveSchemas[name], m, name); if (why) fail(`${t}: ${why}`); }
  console.log(`${t}: ${list.length} messages in 2 s, each a valid foxglove.${name}`);
}
// the frames: every link of the served URDFs, a tree from "world" that stands the person up
const urdfLinks = async (body) => {
  const r = await fetch(`${http}/models/${body}.urdf`);
  if (!r.ok) fail(`/models/${body}.urdf: HTTP ${r.status}`);
  const text = await r.text();
  if (!text.includes("<visual>")) fail(`/models/${body}.urdf has no visuals for Foxglove's URDF layer to draw`);
  if (r.headers.get("access-control-allow-origin") !== "*") fail(`/models/${body}.urdf: not readable by a page of another origin (Foxglove's web app)`);
  return [...text.matchAll(/<link name='([^']+)'/g)].map((x) => x[1]);
};
const links = [...await urdfLinks("human"), ...await urdfLinks("exo")];
const frames = got.get("sim/frames").at(-1).m.transforms;
const tf = new Map(frames.map((f) => [f.child_frame_id, f]));
if (frames.length !== links.length || !links.every((l) => tf.has(l)))
  fail(`sim/frames: frames ${[...tf.keys()]} against the URDFs' links ${links}`);
const rotate = (q, v) => {  // q v q^-1
  const [x, y, z, w] = [q.x, q.y, q.z, q.w];
  const t = [2 * (y * v[2] - z * v[1]), 2 * (z * v[0] - x * v[2]), 2 * (x * v[1] - y * v[0])];
  return [v[0] + w * t[0] + y * t[2] - z * t[1], v[1] + w * t[1] + z * t[0] - x * t[2], v[2] + w * t[2] + x * t[1] - y * t[0]];
};
const worldZ = (frame) => {
  let p = [0, 0, 0];
  for (let f = tf.get(frame), depth = 0; f; f = tf.get(f.parent_frame_id), ++depth) {
    if (depth > 32) fail(`sim/frames: a cycle at ${frame}`);
    const r = rotate(f.rotation, p);
    p = [r[0] + f.translation.x, r[1] + f.translation.y, r[2] + f.translation.z];
    if (f.parent_frame_id === "world") return p[2];
  }
  fail(`sim/frames: ${frame} does not reach "world"`);
};
const hip = worldZ("pelvis"), ankle = worldZ("left_foot"), exoHip = worldZ("exo_left_thigh");
if (!(hip > 0.8 && hip < 1.0 && ankle > 0.03 && ankle < 0.12 && Math.abs(exoHip - hip) < 0.05))
  fail(`sim/frames: hips at ${hip} m, left ankle at ${ankle} m, exo hip at ${exoHip} m: not a person standing in the exo`);
console.log(`sim/frames: ${frames.length} frames, the URDFs' links; hips at ${hip.toFixed(3)} m, left ankle ${ankle.toFixed(3)} m, exo hip ${exoHip.toFixed(3)} m`);
const scene = got.get("sim/scene").at(-1).m;
const ids = scene.entities.map((e) => e.id).sort().join(",");
if (ids !== "balance_loss_ellipse,cop_dcm,landed_steps,planned_step,push,support_polygon") fail(`sim/scene: entities ${ids}`);
const polygon = scene.entities.find((e) => e.id === "support_polygon").lines[0]?.points ?? [];
const cop = scene.entities.find((e) => e.id === "cop_dcm").spheres[0]?.pose.position;
const xs = polygon.map((p) => p.x), ys = polygon.map((p) => p.y);
if (polygon.length < 4 || !cop || cop.x < Math.min(...xs) || cop.x > Math.max(...xs) || cop.y < Math.min(...ys) || cop.y > Math.max(...ys))
  fail(`sim/scene: CoP ${JSON.stringify(cop)} not within the support polygon ${JSON.stringify(polygon)}`);
if ((scene.entities.find((e) => e.id === "balance_loss_ellipse").lines[0]?.points.length ?? 0) !== 48)
  fail("sim/scene: no balance-loss ellipse while the controller runs");
console.log(`sim/scene: support polygon of ${polygon.length} corners around the CoP (${cop.x.toFixed(3)}, ${cop.y.toFixed(3)}), the balance-loss ellipse`);

const truth = got.get("sim/truth").at(-1).m;
if (!(truth.com_m.length === 3 && truth.com_m[2] > 0.7 && truth.com_m[2] < 1.3))
  fail(`sim/truth com_m ${truth.com_m}: not a standing person's CoM`);
if (truth.human_q_rad.length !== 12 || truth.cuff_force_n.length !== 21) fail("sim/truth arrays");
const sensors = got.get("exo/sensors").at(-1).m;
if (Math.abs(Math.hypot(...sensors.accel_mps2) - 9.81) > 1.0) fail(`exo/sensors accel ${sensors.accel_mps2}`);
console.log(`decoded: CoM height ${truth.com_m[2].toFixed(3)} m, |accel| ${Math.hypot(...sensors.accel_mps2).toFixed(2)} m/s^2`);

// unsubscribe: no more messages on it
const truthSub = [...subs].find(([, t]) => t === "sim/truth")[0];
client.unsubscribe(truthSub);
await new Promise((r) => setTimeout(r, 300));
subs.delete(truthSub);   // a message on it from now on fails
got.set("sim/truth", []);
await new Promise((r) => setTimeout(r, 700));
if ((got.get("exo/status") ?? []).length === 0) fail("the other subscriptions stopped too");
// wrong requests get a status, and the connection stays
ws.send(JSON.stringify({ op: "unsubscribe", subscriptionIds: [4242] }));
ws.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 77, channelId: 999 }] }));
ws.send(JSON.stringify({ op: "fly" }));
ws.send("{not json");
await new Promise((r) => setTimeout(r, 500));
const texts = statuses.map((s) => s.message);
for (const want of ["unknown subscription id 4242", "unknown channel id 999", "unsupported op", "not a JSON object"])
  if (!texts.some((t) => t.includes(want))) fail(`no status saying "${want}" (got ${JSON.stringify(texts)})`);
console.log(`statuses: ${texts.join(" | ")}`);
const n = (got.get("exo/status") ?? []).length;
await new Promise((r) => setTimeout(r, 300));
if ((got.get("exo/status") ?? []).length <= n) fail("no messages after the bad requests");
console.log("ok");
client.close();
process.exit(0);
