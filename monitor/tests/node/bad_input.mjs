// Bad input to exo_monitor's servers, while a well-behaved dashboard client counts what it gets:
// garbage instead of HTTP, malformed WebSocket frames (unmasked, reserved bits, bad opcode), an
// oversized message, unknown Foxglove subscription ids, bad push commands, a WebSocket upgrade on
// the wrong path or without the Foxglove subprotocol, a web page of another origin (or a
// DNS-rebinding one) opening either socket, pushes without the token, and a client that never
// reads. Each bad client is answered or dropped; the monitor keeps serving the good one.
// Usage: node bad_input.mjs HTTP_PORT FOXGLOVE_PORT TOKEN
import net from "node:net";
import crypto from "node:crypto";
import WebSocket from "ws";

const [httpPort, foxPort] = process.argv.slice(2, 4).map(Number);
const token = process.argv[4];
if (!token) { console.error("usage: node bad_input.mjs HTTP_PORT FOXGLOVE_PORT TOKEN"); process.exit(2); }
const fail = (why) => { console.error(`FAIL: ${why}`); process.exit(1); };
setTimeout(() => fail("timed out"), 40000).unref();
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// the good client
let frames = 0;
const good = new WebSocket(`ws://127.0.0.1:${httpPort}/ws`);
good.on("message", (data, binary) => { if (binary) frames++; });
await new Promise((r, j) => { good.on("open", r); good.on("error", j); });
const rate = async () => { const f = frames; await sleep(1000); return frames - f; };
const before = await rate();
if (before < 20) fail(`the good client gets ${before} frames/s before any bad input`);
console.log(`good client: ${before} frames/s before`);

/// A raw TCP connection: sends bytes, collects what comes back, resolves when the server closes.
function raw(port, ...chunks) {
  return new Promise((resolve) => {
    const s = net.connect(port, "127.0.0.1");
    let got = Buffer.alloc(0);
    s.on("data", (d) => { got = Buffer.concat([got, d]); });
    s.on("close", () => resolve({ got, closed: true }));
    s.on("error", () => {});
    s.on("connect", async () => {
      for (const c of chunks) { s.write(c); await sleep(50); }
    });
    setTimeout(() => { s.destroy(); resolve({ got, closed: false }); }, 4000);
  });
}
const upgrade = (path, extra = "") =>
  `GET ${path} HTTP/1.1\r\nHost: 127.0.0.1\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n` +
  `Sec-WebSocket-Key: ${crypto.randomBytes(16).toString("base64")}\r\nSec-WebSocket-Version: 13\r\n${extra}\r\n`;
const masked = (opcode, payload, first = 0x80) => {
  const mask = crypto.randomBytes(4);
  const p = Buffer.from(payload);
  let head;
  if (p.length < 126) {
    head = Buffer.from([first | opcode, 0x80 | p.length]);
  } else if (p.length < 65536) {
    head = Buffer.from([first | opcode, 0x80 | 126, p.length >> 8, p.length & 0xff]);
  } else {
    head = Buffer.alloc(10);
    head[0] = first | opcode; head[1] = 0x80 | 127; head.writeBigUInt64BE(BigInt(p.length), 2);
  }
  return Buffer.concat([head, mask, p.map((b, i) => b ^ mask[i % 4])]);
};

const cases = [
  ["garbage instead of HTTP", httpPort, ["\x16\x03\x01 this is not HTTP\r\n\r\n"], (r) => r.got.toString().startsWith("HTTP/1.1 400")],
  ["a header over 16 KiB", httpPort, [`GET / HTTP/1.1\r\nX: ${"a".repeat(20000)}\r\n\r\n`], (r) => r.got.toString().startsWith("HTTP/1.1 400")],
  ["WebSocket on a wrong path", httpPort, [upgrade("/nope")], (r) => r.got.toString().startsWith("HTTP/1.1 404")],
  ["an unmasked frame", httpPort, [upgrade("/ws"), Buffer.from([0x81, 0x02, 0x68, 0x69])], (r) => r.closed],
  ["reserved bits set", httpPort, [upgrade("/ws"), masked(0x1, "hi", 0xf0)], (r) => r.closed],
  ["an unknown opcode", httpPort, [upgrade("/ws"), masked(0x3, "hi")], (r) => r.closed],
  ["a 1 MiB message (limit 64 KiB)", httpPort, [upgrade("/ws"), masked(0x1, "x".repeat(1 << 20))], (r) => r.closed],
  ["Foxglove port without the subprotocol", foxPort, [upgrade("/")], (r) => r.got.toString().startsWith("HTTP/1.1 400")],
  ["a page of another origin on the dashboard's socket", httpPort,
    [upgrade("/ws", "Origin: http://evil.example\r\n")], (r) => r.got.toString().startsWith("HTTP/1.1 403")],
  ["a page of another origin on the Foxglove port", foxPort,
    [upgrade("/", "Origin: http://evil.example\r\nSec-WebSocket-Protocol: foxglove.websocket.v1\r\n")],
    (r) => r.got.toString().startsWith("HTTP/1.1 403")],
  ["a DNS-rebinding page (its own origin, a Host not loopback)", httpPort,
    [`GET / HTTP/1.1\r\nHost: evil.example:${httpPort}\r\n\r\n`], (r) => r.got.toString().startsWith("HTTP/1.1 403")],
  ["a 1 MiB Foxglove message (limit 64 KiB)", foxPort,
    [upgrade("/", "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n"), masked(0x1, JSON.stringify({ op: "subscribe", pad: "x".repeat(1 << 20) }))], (r) => r.closed],
];
for (const [name, port, chunks, ok] of cases) {
  const r = await raw(port, ...chunks);
  if (!ok(r)) fail(`${name}: got ${JSON.stringify(r.got.toString().slice(0, 80))}, closed ${r.closed}`);
  console.log(`ok: ${name}: ${r.closed ? "closed" : "answered"} (${r.got.toString().split("\r\n")[0].slice(0, 40) || "no bytes"})`);
}

// the case with a real WebSocket client: a page at http://evil.example opens the socket
// to push; refused at the upgrade, so no push can be sent
const evil = new WebSocket(`ws://127.0.0.1:${httpPort}/ws`, { origin: "http://evil.example" });
const evilAnswer = await new Promise((r) => {
  evil.on("open", () => r("open"));
  evil.on("unexpected-response", (req, res) => r(res.statusCode));
  evil.on("error", () => r("error"));
});
if (evilAnswer !== 403) fail(`a page of another origin: ${evilAnswer}, not 403`);
console.log("ok: a page of another origin is refused (403) before it can push");

// a push without the token: refused, and said why
const noToken = new WebSocket(`ws://127.0.0.1:${httpPort}/ws`);
const refused = new Promise((r) => noToken.on("message", (d, binary) => {
  if (!binary) { const m = JSON.parse(d.toString()); if (m.op === "push_result") r(m); }
}));
await new Promise((r) => noToken.on("open", r));
noToken.send(JSON.stringify({ op: "push", force_n: 100, direction_deg: 0, duration_s: 0.1 }));
const noTokenAnswer = await refused;
if (noTokenAnswer.ok || !/token/.test(noTokenAnswer.message)) fail(`a push without the token: ${JSON.stringify(noTokenAnswer)}`);
console.log(`ok: a push without the token: ${noTokenAnswer.message}`);
noToken.close();

// bad pushes and unknown ops on the dashboard socket (with the token): answered, socket kept
const pushes = new WebSocket(`ws://127.0.0.1:${httpPort}/ws?token=${token}`);
const answers = [];
pushes.on("message", (d, binary) => { if (!binary) { const m = JSON.parse(d.toString()); if (m.op === "push_result") answers.push(m); } });
await new Promise((r) => pushes.on("open", r));
for (const m of [{ op: "push", force_n: "lots" }, { op: "push", force_n: 1e9 }, { op: "push", duration_s: 0 },
                 { op: "push", profile: "kick" }, { op: "launch" }, "not json at all"])
  pushes.send(typeof m === "string" ? m : JSON.stringify(m));
await sleep(500);
if (answers.length !== 6 || answers.some((a) => a.ok)) fail(`bad pushes: ${JSON.stringify(answers)}`);
console.log(`ok: 6 bad commands refused: ${answers.map((a) => a.message).join(" | ")}`);
if (pushes.readyState !== WebSocket.OPEN) fail("the dashboard socket closed after bad commands");
pushes.close();

// unknown Foxglove subscription ids: a status each, connection kept
const fox = new WebSocket(`ws://127.0.0.1:${foxPort}`, ["foxglove.websocket.v1"]);
const statuses = [];
fox.on("message", (d, binary) => { if (!binary) { const m = JSON.parse(d.toString()); if (m.op === "status") statuses.push(m.message); } });
await new Promise((r) => fox.on("open", r));
fox.send(JSON.stringify({ op: "unsubscribe", subscriptionIds: [1, 2, 99] }));
fox.send(JSON.stringify({ op: "subscribe", subscriptions: [{ id: 1, channelId: 12345 }, { id: -1, channelId: 1 }] }));
fox.send(Buffer.from([1, 2, 3]));
await sleep(500);
if (statuses.length < 6) fail(`Foxglove statuses: ${JSON.stringify(statuses)}`);
if (fox.readyState !== WebSocket.OPEN) fail("the Foxglove socket closed after unknown ids");
console.log(`ok: ${statuses.length} Foxglove statuses for unknown ids and a binary message`);
fox.close();

// a client that never reads: subscribes to everything and stops reading; it is dropped once
// its unsent data pass the queue limit, and the good client goes on
const slow = net.connect(foxPort, "127.0.0.1");
slow.on("error", () => {});
let handshake = "";
slow.on("data", (d) => { handshake += d.toString("latin1"); });
await new Promise((r) => slow.on("connect", r));
slow.write(upgrade("/", "Sec-WebSocket-Protocol: foxglove.websocket.v1\r\n"));
await sleep(300);
if (!handshake.startsWith("HTTP/1.1 101")) fail(`slow client handshake: ${handshake.slice(0, 40)}`);
slow.write(masked(0x1, JSON.stringify({ op: "subscribe", subscriptions: [1, 2, 3, 4, 5, 6].map((c) => ({ id: c, channelId: c })) })));
await sleep(100);
slow.pause();   // never reads again
let dropped = false;
for (let i = 0; i < 50 && !dropped; ++i) {
  await sleep(200);
  const s = await fetch(`http://127.0.0.1:${httpPort}/api/status`).then((r) => r.json());
  dropped = s.dropped_slow_clients >= 1;
}
if (!dropped) fail("the client that never reads was not dropped");
console.log("ok: the client that never reads was dropped");
slow.destroy();
const after = await rate();
console.log(`good client: ${after} frames/s after`);
if (after < before / 2) fail(`the good client went from ${before} to ${after} frames/s`);
const status = await fetch(`http://127.0.0.1:${httpPort}/api/status`).then((r) => r.json());
console.log(`server: ${JSON.stringify(status)}`);
good.close();
process.exit(0);
