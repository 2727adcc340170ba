// The Foxglove bridge with the official client (@foxglove/ws-protocol over ws): it lists every
// exohil topic with an omgidl schema, a subscription receives messages that decode with
// Foxglove's own CDR reader for that schema (@foxglove/omgidl-serialization) to plausible values,
// an unsubscribe stops them, and a wrong subscribe or unsubscribe is answered with a status.
// Usage: node foxglove.mjs ws://127.0.0.1:PORT
import wsProtocol from "@foxglove/ws-protocol";
import omgidlParser from "@foxglove/omgidl-parser";
import omgidlSerialization from "@foxglove/omgidl-serialization";
import WebSocket from "ws";

const { FoxgloveClient } = wsProtocol;
const { parseIDL } = omgidlParser;
const { MessageReader } = omgidlSerialization;

const [url] = process.argv.slice(2);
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

const readers = new Map();
const got = new Map();
for (const t of ["sim/truth", "exo/status", "exo/sensors"]) {
  const c = byTopic.get(t);
  const defs = parseIDL(c.schema);
  readers.set(c.id, new MessageReader(c.schemaName, defs));
}
const subs = new Map();
for (const t of ["sim/truth", "exo/status", "exo/sensors"]) subs.set(client.subscribe(byTopic.get(t).id), t);
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const t = subs.get(subscriptionId);
  if (!t) fail(`a message on subscription ${subscriptionId}, which is not ours (or unsubscribed)`);
  const m = readers.get(byTopic.get(t).id).readMessage(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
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
