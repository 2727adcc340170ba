// Reads an exohil MCAP file with the official reader (@mcap/core): every channel and its schema,
// the message counts (as the writer printed them), log times that never go back, every chunk's
// CRC; then the same file cut at seeded random bytes: read with the stream reader up to the cut,
// it gives the messages of every chunk finished before it, and no error.
// usage: node read_mcap.mjs FILE "topic count" ...
import { readFileSync } from "node:fs";
import { McapIndexedReader, McapStreamReader } from "@mcap/core";

const [file, ...expect] = process.argv.slice(2);
const bytes = new Uint8Array(readFileSync(file));
const want = Object.fromEntries(expect.map((e) => e.split(" ")).map(([t, n]) => [t, Number(n)]));
const fail = (msg) => {
  console.error("FAIL: " + msg);
  process.exit(1);
};

const readable = {
  size: async () => BigInt(bytes.length),
  read: async (offset, length) => bytes.subarray(Number(offset), Number(offset + length)),
};
const reader = await McapIndexedReader.Initialize({ readable });
const topics = {};
// the DDS topics: CDR with their omgidl schema; exo_monitor's Foxglove 3D channels: JSON with the
// JSON Schema its name says (@foxglove/schemas), every message parsed
const jsonChannels = new Set();
for (const ch of reader.channelsById.values()) {
  const schema = reader.schemasById.get(ch.schemaId);
  if (schema?.encoding === "jsonschema") {
    const title = JSON.parse(new TextDecoder().decode(schema.data)).title;
    if (ch.messageEncoding !== "json" || title !== schema.name || !title.startsWith("foxglove."))
      fail(`channel ${ch.topic}: encoding ${ch.messageEncoding}, schema ${schema.name} titled ${title}`);
    jsonChannels.add(ch.id);
  } else {
    if (!schema || schema.encoding !== "omgidl" || schema.data.length === 0)
      fail(`channel ${ch.topic}: no omgidl schema`);
    if (ch.messageEncoding !== "cdr") fail(`channel ${ch.topic}: encoding ${ch.messageEncoding}`);
  }
  topics[ch.id] = ch.topic;
}
const counts = {};
const times = [];
let last = -1n;
for await (const m of reader.readMessages()) {
  if (m.logTime < last) fail(`log time went back at ${m.logTime}`);
  last = m.logTime;
  times.push(m.logTime);
  if (jsonChannels.has(m.channelId)) {
    try { JSON.parse(new TextDecoder().decode(m.data)); } catch (e) { fail(`${topics[m.channelId]}: a message that is not JSON (${e})`); }
  }
  counts[topics[m.channelId]] = (counts[topics[m.channelId]] ?? 0) + 1;
}
for (const [t, n] of Object.entries(want))
  if (counts[t] !== n) fail(`${t}: ${counts[t]} messages read, ${n} written`);
const stats = reader.statistics;
const read = Object.values(counts).reduce((a, b) => a + b, 0);
if (!stats || Number(stats.messageCount) !== read)
  fail(`statistics say ${stats?.messageCount} messages, ${read} read`);
for (const [id, n] of stats.channelMessageCounts)
  if (Number(n) !== (counts[topics[id]] ?? 0)) fail(`statistics of ${topics[id]}: ${n}`);
console.log(`ok: ${reader.chunkIndexes.length} chunks, ${stats.messageCount} messages, ` +
            `topics ${JSON.stringify(counts)}, schemas omgidl` + (jsonChannels.size ? ` and jsonschema (${jsonChannels.size} channels)` : ""));

// TICKS_OF=topic: that topic's runs as the ticks in its messages (the first field of every exohil
// message, a u64 after the 4-byte CDR header) show them: [first, last, messages] per run
if (process.env.TICKS_OF) {
  const runs = [];
  for await (const m of reader.readMessages({ topics: [process.env.TICKS_OF] })) {
    const tick = Number(new DataView(m.data.buffer, m.data.byteOffset, m.data.byteLength).getBigUint64(4, true));
    const run = runs.at(-1);
    if (!run || tick <= run[1]) runs.push([tick, tick, 1]);
    else { run[1] = tick; run[2]++; }
  }
  console.log(`ticks of ${process.env.TICKS_OF}: ${JSON.stringify(runs)}`);
}

// whole file through the stream reader (it checks each chunk's CRC)
const streamCount = (data) => {
  const r = new McapStreamReader({ validateCrcs: true });
  r.append(data);
  let n = 0;
  for (let rec; (rec = r.nextRecord()); ) if (rec.type === "Message") n++;
  return n;
};
const total = streamCount(bytes);
if (total !== Number(stats.messageCount)) fail(`stream reader: ${total} messages`);
// cuts at seeded random bytes
let seed = 12345;
const rand = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
const ends = reader.chunkIndexes.map((c) => [Number(c.chunkStartOffset + c.chunkLength), c.messageEndTime]);
for (let i = 0; i < 20; i++) {
  const cut = 16 + Math.floor(rand() * (bytes.length - 16));
  const n = streamCount(bytes.subarray(0, cut));
  // at least the messages of every chunk that ends before the cut: log times never go back, so
  // every message older than the last finished chunk's newest is in one of them (messages with
  // that very time may be in the next chunk: exo_monitor stamps a poll's samples alike)
  const done = ends.filter(([end]) => end <= cut);
  const lastTime = done.length ? done[done.length - 1][1] : -1n;
  const expected = times.filter((t) => t < lastTime).length;
  if (n < expected) fail(`cut at ${cut}: ${n} messages, the ${done.length} finished chunks hold ${expected}`);
  if (n > total) fail(`cut at ${cut}: ${n} messages`);
  if (i < 3) console.log(`cut at byte ${cut} of ${bytes.length}: ${n} messages (${done.length} chunks finished: ${expected})`);
}
console.log("ok: cut files readable up to their last finished chunk");
