// The reference Foxglove client (@foxglove/ws-protocol, pinned in peer/package-lock.json) against
// auv-live in front of real stack runs: run by live_stack.sh.
//   node stack_client.mjs NODE_MODULES_DIR PORT RESULT_JSON [--fault NAME --fault-after S] [--runs N]
//        [--ready FILE (written once every channel is subscribed)] [--timeout S] [--vehicle K]
// Checks: every channel of a run's recording is advertised (topics and schema names), each is
// subscribed, every payload decodes and is valid against its channel's JSON Schema; in the first
// run, once simulated time passes --fault-after, a fault request is published on auv_FaultRequest
// and must be answered "fault NAME injected" and then seen in the plant's ThrusterStatus (the true
// effectiveness of the faulted thruster at 0 for a dead one); the stack may stop and start again
// (simulated time going back is a new run): --runs runs must be seen; with --vehicle K (a fleet's
// auv-live for vehicle K) every message that names a vehicle must name K. Writes what it saw to
// RESULT_JSON, prints it, exits 0; or prints what failed and exits 1.
import { createRequire } from "node:module";
import { writeFileSync } from "node:fs";
import { checkSchema } from "./peer/schema_check.mjs";

const [modules, portText, resultFile, ...flags] = process.argv.slice(2);
const require = createRequire(`${modules}/`);
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const WebSocket = require("ws");
const flag = (name, fallback) => { const i = flags.indexOf(name); return i >= 0 ? flags[i + 1] : fallback; };
const faultName = flag("--fault", "");
const faultAfter = Number(flag("--fault-after", "20"));
const runsWanted = Number(flag("--runs", "2"));
const timeoutS = Number(flag("--timeout", "240"));
const readyFile = flag("--ready", "");
const vehicle = flag("--vehicle", "");
const expectedTopics = ["auv_VehicleState", "auv_ThrusterCommand", "auv_ThrusterStatus", "auv_ControllerStatus",
                        "auv_FaultCommand", "auv_HealthStatus"];

const failures = [];
const fail = (what) => { if (failures.length < 20) console.error(`FAIL: ${what}`); failures.push(what); };
const seen = { advertised: [], messages: {}, schemaErrors: 0, runs: 0, statesPerRun: [], fault: null, vehicles: [] };
const channels = new Map();   // channel id → {topic, schema}
const subs = new Map();       // subscription id → channel
let lastSimTime = null, requested = false, faultChannel = null, metadata = {};

const client = new FoxgloveClient({ ws: new WebSocket(`ws://127.0.0.1:${portText}`, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
client.on("serverInfo", (info) => { metadata = info.metadata ?? {}; });
client.on("advertise", (chs) => {
  for (const ch of chs) {
    if (channels.has(ch.id)) continue;
    channels.set(ch.id, { topic: ch.topic, schema: JSON.parse(ch.schema), schemaName: ch.schemaName });
    seen.advertised.push(ch.topic);
    if (ch.encoding !== "json" || ch.schemaEncoding !== "jsonschema") fail(`${ch.topic}: ${ch.encoding}/${ch.schemaEncoding}`);
    if (ch.schemaName !== `auv_msgs::${ch.topic.replace(/^auv_/, "")}`) fail(`${ch.topic}: schema name ${ch.schemaName}`);
    subs.set(client.subscribe(ch.id), ch.id);
  }
  if (readyFile && expectedTopics.every((t) => seen.advertised.includes(t))) writeFileSync(readyFile, "subscribed\n");
});
client.on("status", (s) => {
  if (!requested || seen.fault?.answer) return;
  if (s.level === 0 && s.message.startsWith(`fault ${faultName} injected`)) seen.fault.answer = s.message;
  else if (s.level === 2) fail(`fault request refused: ${s.message}`);
});
client.on("message", ({ subscriptionId, data }) => {
  const ch = channels.get(subs.get(subscriptionId));
  if (!ch) return fail(`a message on unknown subscription ${subscriptionId}`);
  const text = new TextDecoder().decode(new Uint8Array(data.buffer, data.byteOffset, data.byteLength));
  let value;
  try { value = JSON.parse(text); } catch (e) { return fail(`${ch.topic}: not JSON: ${text.slice(0, 80)}`); }
  const errors = [];
  checkSchema(ch.schema, value, ch.topic, errors);
  if (errors.length) { seen.schemaErrors += errors.length; fail(errors[0]); }
  seen.messages[ch.topic] = (seen.messages[ch.topic] ?? 0) + 1;
  if (value.vehicle_id !== undefined && !seen.vehicles.includes(value.vehicle_id)) {
    seen.vehicles.push(value.vehicle_id);
    if (vehicle && value.vehicle_id !== Number(vehicle)) fail(`${ch.topic}: a message of vehicle ${value.vehicle_id}, not ${vehicle}`);
  }
  if (ch.topic === "auv_VehicleState") {
    if (lastSimTime === null || value.sim_time < lastSimTime - 1.0) { seen.runs += 1; seen.statesPerRun.push(0); }
    lastSimTime = value.sim_time;
    seen.statesPerRun[seen.statesPerRun.length - 1] += 1;
    if (faultName && seen.runs === 1 && !requested && value.sim_time >= faultAfter) request(value.sim_time);
  }
  if (ch.topic === "auv_ThrusterStatus" && seen.fault?.answer && !seen.fault.reachedAt && seen.runs === 1 &&
      value.effectiveness && value.effectiveness.some((e) => e === 0)) {
    seen.fault.reachedAt = value.sim_time;
    seen.fault.effectiveness = value.effectiveness;
  }
  if (seen.runs >= runsWanted && seen.statesPerRun[runsWanted - 1] >= 100 && (!faultName || seen.fault?.reachedAt !== undefined)) finish();
});

function request(simTime) {
  const menu = JSON.parse(metadata["auv.faults"] ?? "[]").map((f) => f.name);
  if (!menu.includes(faultName)) return fail(`auv.faults does not offer ${faultName}: ${menu.join(", ")}`);
  requested = true;
  seen.fault = { name: faultName, requestedAt: simTime };
  faultChannel = client.advertise({ topic: "auv_FaultRequest", encoding: "json", schemaName: "auv_msgs::FaultRequest" });
  client.sendMessage(faultChannel, new TextEncoder().encode(JSON.stringify({ fault: faultName })));
}

let finished = false;
function finish() {
  if (finished) return;
  finished = true;
  const missing = expectedTopics.filter((t) => !seen.advertised.includes(t));
  if (missing.length) fail(`not advertised: ${missing.join(", ")}`);
  for (const t of ["auv_VehicleState", "auv_ThrusterCommand", "auv_ThrusterStatus", "auv_ControllerStatus", "auv_HealthStatus"])
    if (!seen.messages[t]) fail(`no ${t} message received`);
  writeFileSync(resultFile, JSON.stringify(seen, null, 1));
  console.log(JSON.stringify(seen));
  client.close();
  process.exit(failures.length ? 1 : 0);
}
setTimeout(() => { fail(`timed out after ${timeoutS} s: ${JSON.stringify(seen)}`); finish(); }, timeoutS * 1000);
