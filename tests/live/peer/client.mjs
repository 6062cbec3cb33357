// The reference Foxglove client (@foxglove/ws-protocol, pinned in package-lock.json) against
// live_test_server: run by run_peer.sh.
//   node client.mjs NODE_MODULES_DIR PORT MESSAGES_PER_CHANNEL [--lossy]
// Checks: serverInfo (capabilities, encodings, metadata), every advertised channel (JSON + JSON
// Schema), a subscription to each, every payload decoded and valid against its schema's required
// properties and types, sequence numbers in order and the log time matching them; exact counts
// (or, --lossy, the newest message of each channel arriving last); then a client channel is
// advertised and a message published, which the server must acknowledge with a status naming it;
// and "/" fetched over HTTP. Prints "PEER OK ..." and exits 0, or prints what failed and exits 1.
import { createRequire } from "node:module";
import { checkSchema } from "./schema_check.mjs";

const [modules, portText, perChannelText, ...flags] = process.argv.slice(2);
const require = createRequire(`${modules}/`);
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");

const port = Number(portText);
const perChannel = Number(perChannelText);
const lossy = flags.includes("--lossy");
const failures = [];
const fail = (what) => {
  if (failures.length < 20) console.error(`FAIL: ${what}`);
  failures.push(what);
};


const decoder = new TextDecoder();
const channels = new Map(); // channel id → {topic, schema}
const bySubscription = new Map(); // subscription id → channel id
const received = new Map(); // channel id → {count, lastSeq}
let serverInfo = null;
let firstMessageAt = 0;
let lastMessageAt = 0;
let totalMessages = 0;
let published = false;
const token = `tok-${process.pid}-${Date.now()}`;

const ws = new WebSocket(`ws://127.0.0.1:${port}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
const client = new FoxgloveClient({ ws });
const deadline = setTimeout(() => finish("timed out"), 60000);

client.on("error", (e) => fail(`client error: ${e?.message ?? e}`));
client.on("close", () => { if (!done) finish("the server closed the connection"); });
client.on("serverInfo", (info) => {
  serverInfo = info;
  if (!info.capabilities.includes("clientPublish")) fail("serverInfo without clientPublish");
  if (!(info.supportedEncodings ?? []).includes("json")) fail("serverInfo without the json encoding");
  if (info.metadata?.["auv.faults"] !== "thruster_3_lost") fail(`serverInfo metadata ${JSON.stringify(info.metadata)}`);
  if (typeof info.sessionId !== "string") fail("serverInfo without a sessionId");
});
client.on("advertise", (list) => {
  for (const ch of list) {
    if (ch.encoding !== "json" || ch.schemaEncoding !== "jsonschema" || !ch.schemaName) fail(`channel ${JSON.stringify(ch)}`);
    let schema;
    try {
      schema = JSON.parse(ch.schema);
    } catch (e) {
      fail(`channel ${ch.topic}: schema is not JSON: ${e.message}`);
      continue;
    }
    channels.set(ch.id, { topic: ch.topic, schema });
    received.set(ch.id, { count: 0, lastSeq: -1 });
    bySubscription.set(client.subscribe(ch.id), ch.id);
  }
});
client.on("status", (status) => {
  if (status.level === 0 && status.message === `received ${JSON.stringify({ cmd: "hold", token })}`) finish(null);
  else if (status.level >= 1) fail(`status from the server: ${status.message}`);
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const channelId = bySubscription.get(subscriptionId);
  if (channelId === undefined) return fail(`message for unknown subscription ${subscriptionId}`);
  const ch = channels.get(channelId);
  const now = performance.now();
  if (totalMessages++ === 0) firstMessageAt = now;
  lastMessageAt = now;
  let value;
  try {
    value = JSON.parse(decoder.decode(data));
  } catch (e) {
    return fail(`${ch.topic}: payload is not JSON: ${e.message}`);
  }
  const errors = [];
  checkSchema(ch.schema, value, ch.topic, errors);
  errors.forEach(fail);
  const r = received.get(channelId);
  if (!(value.seq > r.lastSeq)) fail(`${ch.topic}: seq ${value.seq} after ${r.lastSeq}`);
  if (!lossy && value.seq !== r.lastSeq + 1) fail(`${ch.topic}: seq ${value.seq} after ${r.lastSeq} (a gap)`);
  if (timestamp !== BigInt(value.seq) * 10000000n) fail(`${ch.topic}: log time ${timestamp} for seq ${value.seq}`);
  r.count++;
  r.lastSeq = value.seq;
  if (!published && channels.size === 3 && [...received.values()].every((x) => x.lastSeq === perChannel - 1)) publish();
});

function publish() {
  published = true;
  const id = client.advertise({ topic: "/auv/command", encoding: "json", schemaName: "auv_msgs::Command" });
  client.sendMessage(id, new TextEncoder().encode(JSON.stringify({ cmd: "hold", token })));
}

let done = false;
async function finish(error) {
  if (done) return;
  done = true;
  clearTimeout(deadline);
  if (error) fail(error);
  try {
    const res = await fetch(`http://127.0.0.1:${port}/`);
    const body = await res.text();
    if (res.status !== 200 || !res.headers.get("content-type")?.startsWith("text/html") || !body.includes("auv-live static test page"))
      fail(`GET / gave ${res.status} ${res.headers.get("content-type")}: ${body.slice(0, 80)}`);
    const missing = await fetch(`http://127.0.0.1:${port}/no-such-file.js`);
    if (missing.status !== 404) fail(`GET /no-such-file.js gave ${missing.status}`);
  } catch (e) {
    fail(`HTTP: ${e.message}`);
  }
  if (!serverInfo) fail("no serverInfo");
  if (channels.size !== 3) fail(`${channels.size} channels advertised, expected 3`);
  for (const [id, r] of received) {
    const topic = channels.get(id).topic;
    if (!lossy && r.count !== perChannel) fail(`${topic}: ${r.count} messages, expected ${perChannel}`);
    if (r.lastSeq !== perChannel - 1) fail(`${topic}: the last message was seq ${r.lastSeq}, expected ${perChannel - 1}`);
  }
  const seconds = (lastMessageAt - firstMessageAt) / 1000;
  const rate = seconds > 0 ? Math.round(totalMessages / seconds) : 0;
  client.close();
  if (failures.length > 0) {
    console.error(`PEER FAILED: ${failures.length} problem(s)`);
    process.exit(1);
  }
  console.log(`PEER OK ${totalMessages} messages on ${channels.size} channels in ${seconds.toFixed(3)} s (${rate} messages/s); ` +
              `client message acknowledged (${token}); HTTP ok`);
  process.exit(0);
}
