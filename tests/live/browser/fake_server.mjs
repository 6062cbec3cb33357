// A stand-in for auv-live in the dashboard's browser test: @foxglove/ws-protocol's FoxgloveServer
// (the reference implementation) on a node http server that also serves the dashboard folder, on
// one port. It advertises the stack's six topics with auv-live's metadata and, DELAY seconds after
// the first subscription, publishes synthetic but plausible samples of each (a helix path whose
// errors decay, thrusters, Ê converging to the true effectiveness) at 100 Hz of simulated time.
// A client publication {"fault": NAME} on auv_FaultRequest is answered with a status ("fault NAME
// injected …" at level 0, or level 2 for an unknown name) and changes the synthetic effectiveness.
//
//   node fake_server.mjs --static DIR --port-file FILE [--port N] [--delay S] [--speed X]
//
// Modules come from NODE_PATH (tests/live/browser/install.sh). One JSON line per event on stdout:
// {"event":"listening","port":N}, {"event":"client"}, {"event":"fault","name":…,"ok":…}.
// SIGUSR1 starts a new run on the same server and session (the stack restarted behind auv-live):
// simulated time starts again at 0, effectiveness back to 1, and every channel is unadvertised and
// advertised again under a new id, so a client must subscribe again ({"event":"new-run"}).
// SIGTERM/SIGINT close every connection and exit 0.
import {createRequire} from 'node:module';
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';

const require = createRequire(import.meta.url);  // resolves through NODE_PATH
const {FoxgloveServer} = require('@foxglove/ws-protocol');
const {WebSocketServer} = require('ws');

function parseArgs(argv) {
  const o = {port: 0, delay: 2, speed: 1, static: null, portFile: null};
  for (let i = 0; i < argv.length; i += 2) {
    const [k, v] = [argv[i], argv[i + 1]];
    if (v === undefined) usage(`${k} needs a value`);
    if (k === '--port') o.port = Number(v);
    else if (k === '--delay') o.delay = Number(v);
    else if (k === '--speed') o.speed = Number(v);
    else if (k === '--static') o.static = path.resolve(v);
    else if (k === '--port-file') o.portFile = v;
    else usage(`unknown option ${k}`);
  }
  if (!o.static || !o.portFile) usage('--static and --port-file are required');
  if (!(Number.isInteger(o.port) && o.port >= 0 && o.port < 65536)) usage('--port must be 0..65535');
  if (!(o.delay >= 0) || !(o.speed > 0)) usage('--delay must be >= 0 and --speed > 0');
  return o;
}
function usage(why) {
  console.error(`fake_server.mjs: ${why}\nusage: node fake_server.mjs --static DIR --port-file FILE [--port N] [--delay S] [--speed X]`);
  process.exit(2);
}
const opt = parseArgs(process.argv.slice(2));
const say = (o) => process.stdout.write(JSON.stringify(o) + '\n');

// ---- what auv-live advertises --------------------------------------------------------------------
const kThrusters = 8;
const kFaults = [
  {name: 'fault1', description: 'T1 and T3 at 17 % effectiveness from now'},
  {name: 'fault2', description: 'T5 lost (0 %) from now'},
];
const kFaultEffect = {fault1: {1: 0.17, 3: 0.17}, fault2: {5: 0.0}};
// The alarm names, bit i the i-th: read from the one list auv-live takes them from (dds::kAlarmNames).
const kConversionHpp =
    path.resolve(path.dirname(new URL(import.meta.url).pathname), '../../../idl/include/auv/dds/conversion.hpp');
const kAlarmNames = (() => {
  const m = fs.readFileSync(kConversionHpp, 'utf8').match(/kAlarmNames\[kAlarmCount\]\s*=\s*\{([^}]*)\}/);
  if (!m) throw new Error(`${kConversionHpp}: no kAlarmNames list`);
  return [...m[1].matchAll(/"([^"]+)"/g)].map((x) => x[1]);
})();
const alarmBits = Object.fromEntries(kAlarmNames.map((n, i) => [String(1 << i), n]));

const server = new FoxgloveServer({
  name: 'fake auv-live (tests/live/browser)',
  capabilities: ['clientPublish'],
  supportedEncodings: ['json'],
  metadata: {
    'auv.vehicle_id': '1', 'auv.mode': 'lockstep', 'auv.thrust_limit_n': '150', 'auv.pose_band': '0.01',
    'auv.velocity_band': '0.01', 'auv.alarm_bits': JSON.stringify(alarmBits), 'auv.faults': JSON.stringify(kFaults),
  },
  sessionId: `fake-${process.pid}-${Date.now()}`,
});
const topics = ['VehicleState', 'ThrusterCommand', 'ThrusterStatus', 'ControllerStatus', 'HealthStatus', 'FaultCommand'];
const channel = {};
function advertiseAll() {
  for (const t of topics) {
    if (channel[t] !== undefined) server.removeChannel(channel[t]);  // unadvertise; the new one gets a new id
    channel[t] = server.addChannel({topic: `auv_${t}`, encoding: 'json', schemaName: `auv_msgs::${t}`,
                                   schema: JSON.stringify({type: 'object', title: `auv_msgs::${t}`}), schemaEncoding: 'jsonschema'});
  }
}
advertiseAll();

// ---- the synthetic run ---------------------------------------------------------------------------
const dt = 0.01;             // s of simulated time per step (100 Hz)
const sim = {t: 0, seq: 0, kickT: 0, eTrue: new Array(kThrusters).fill(1), eHat: new Array(kThrusters).fill(1), kick: 0,
             events: 0, beta: 0.2};
const desired = (t) => {
  const w = 0.2, R = 3;
  return [R * Math.sin(w * t), R * (1 - Math.cos(w * t)), 0.05 * t, 0, 0, w * t];
};
const desiredVel = () => [0.6, 0, 0.05, 0, 0, 0.2];
function step() {
  const t = sim.t, seq = ++sim.seq;
  // A fault pushes the vehicle off its path within about a second, then the controller recovers.
  const since = Math.max(0, t - sim.kickT);
  const decay = Math.exp(-t / 4) + sim.kick * (1 - Math.exp(-since / 0.4)) * Math.exp(-since / 3);
  const err = [0.4 * decay + 0.004 * Math.sin(3.1 * t), -0.3 * decay + 0.003 * Math.sin(2.3 * t), 0.2 * decay,
               0.05 * decay * Math.sin(1.7 * t), -0.04 * decay, 0.1 * decay + 0.002 * Math.sin(1.3 * t)];
  const nuErr = err.map((e, i) => -e / 4 + 0.003 * Math.cos((i + 2) * t));
  const eta = desired(t).map((d, i) => d + err[i]);
  const nu = desiredVel().map((d, i) => d + nuErr[i]);
  const u = Array.from({length: kThrusters}, (_, i) => 60 * Math.sin(0.5 * t + i) + 200 * err[i % 3] * (i % 2 ? -1 : 1));
  const saturated = u.map((x) => Math.abs(x) > 150);
  const uc = u.map((x) => Math.max(-150, Math.min(150, x)));
  const logNs = BigInt(Math.round(t * 1e9));
  const stamp = Date.now() * 1e6;
  const pub = (topic, msg) => server.sendMessage(channel[topic], logNs, new TextEncoder().encode(JSON.stringify(msg)));
  pub('VehicleState', {vehicle_id: 1, seq, stamp_ns: stamp, sim_time: t, eta, nu, source_id: 1});
  pub('ThrusterCommand', {vehicle_id: 1, seq, state_seq: seq, u: uc, saturated, mode: 'ADAPTIVE', status: 'OK', stamp_ns: stamp});
  pub('ThrusterStatus', {vehicle_id: 1, seq, sim_time: t, commanded: uc, thrust: uc.map((x, i) => x * sim.eTrue[i]), rpm: null,
                         current: null, thruster_alive: sim.eTrue.map((e) => e > 0), fault_code: new Array(kThrusters).fill(0),
                         applied: uc.map((x, i) => x * sim.eTrue[i]), effectiveness: sim.eTrue.slice(), device_state: 'running',
                         failsafe: false, commands_rejected: 0, stamp_ns: stamp});
  sim.beta += dt * 0.02 * (1 + 10 * Math.abs(err[0]));
  const period = 10e6 + Math.round(2e5 * Math.sin(7 * t));
  pub('ControllerStatus', {vehicle_id: 1, seq, sim_time: t, eta_err: err, nu_err: nuErr, s: err.map((e, i) => e + nuErr[i]),
                           beta_hat: sim.beta, tau_model: new Array(6).fill(0), tau_pi: new Array(6).fill(0),
                           tau_switch: new Array(6).fill(0), tau_nn: new Array(6).fill(0), tau_reach: new Array(6).fill(0),
                           compute_time_ns: 45000 + Math.round(5000 * Math.sin(t)), period_mean_ns: 10e6, period_max_ns: period,
                           period_jitter_ns: Math.abs(period - 10e6), deadline_misses: 0, stale_rejected: 0, nonfinite_rejected: 0,
                           zero_thrust_failsafe: false, loop_overruns: 0, source_rejected: 0});
  if (seq % 10 === 0) {
    sim.eHat = sim.eHat.map((e, i) => e + 0.05 * (sim.eTrue[i] - e));  // Ê follows the truth within seconds
    const tracking = Math.abs(err[0]) > 0.05;
    pub('HealthStatus', {vehicle_id: 1, seq: seq / 10, stamp_ns: stamp, controller_alive: true, plant_alive: true, faults_alive: true,
                         deadline_misses: 0, alarms: (tracking ? 16 : 0) | (saturated.some(Boolean) ? 32 : 0),
                         message: tracking ? 'tracking error beyond its bound' : '', effectiveness_estimate: sim.eHat.slice()});
  }
  sim.t = Math.round((t + dt) * 1e6) / 1e6;
}

let timer = null;
function startData() {
  if (timer) return;
  const tickMs = 20;
  let owed = 0;
  timer = setInterval(() => {
    owed += (tickMs / 1000) * opt.speed / dt;
    for (; owed >= 1; --owed) step();
  }, tickMs);
}
server.on('subscribe', () => { if (!timer) setTimeout(startData, opt.delay * 1000); });
server.on('error', (e) => console.error(`fake_server: ${e.message}`));
server.on('message', ({client, channel: ch, data}) => {
  if (ch.topic !== 'auv_FaultRequest') return;
  let name = null;
  try { name = JSON.parse(new TextDecoder().decode(data)).fault; } catch (e) { /* answered below */ }
  const effect = kFaultEffect[name];
  if (!effect) {
    server.sendStatus({level: 2, message: `unknown fault ${JSON.stringify(name)}`}, client.connection);
    say({event: 'fault', name, ok: false});
    return;
  }
  for (const [k, e] of Object.entries(effect)) sim.eTrue[Number(k) - 1] = e;
  sim.kick = 1; sim.kickT = sim.t;
  const id = ++sim.events, first = Number(Object.keys(effect)[0]);
  const msg = {vehicle_id: 1, event_id: id, thruster: first, kind: 'LOSS', value: effect[first], start_s: sim.t, ramp_s: 0,
               duration_s: 0, period_s: 0, announced: false, timeline_size: 1};
  server.sendMessage(channel.FaultCommand, BigInt(Math.round(sim.t * 1e9)), new TextEncoder().encode(JSON.stringify(msg)));
  server.sendStatus({level: 0, message: `fault ${name} injected at t = ${sim.t.toFixed(2)} s (event ${id})`}, client.connection);
  say({event: 'fault', name, ok: true, sim_time: sim.t});
});

// ---- HTTP (the dashboard folder) and the WebSocket on one port ------------------------------------
const kTypes = {'.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8', '.css': 'text/css; charset=utf-8',
                '.png': 'image/png', '.svg': 'image/svg+xml'};
const httpServer = http.createServer((req, res) => {
  const rel = decodeURIComponent(new URL(req.url, 'http://x').pathname).replace(/^\/+/, '') || 'index.html';
  const file = path.resolve(opt.static, rel);
  if (req.method !== 'GET' || !file.startsWith(opt.static + path.sep)) { res.writeHead(404).end(); return; }
  fs.readFile(file, (err, body) => {
    if (err) { res.writeHead(404).end(); return; }
    res.writeHead(200, {'Content-Type': kTypes[path.extname(file)] || 'application/octet-stream', 'Cache-Control': 'no-store'});
    res.end(body);
  });
});
const wss = new WebSocketServer({server: httpServer, handleProtocols: (protocols) => server.handleProtocols(protocols)});
wss.on('connection', (conn, req) => { say({event: 'client'}); server.handleConnection(conn, `${req.socket.remoteAddress}:${req.socket.remotePort}`); });
httpServer.on('error', (e) => { console.error(`fake_server: cannot listen on 127.0.0.1:${opt.port}: ${e.message}`); process.exit(1); });
httpServer.listen(opt.port, '127.0.0.1', () => {
  const port = httpServer.address().port;
  fs.writeFileSync(opt.portFile + '.tmp', `${port}\n`);
  fs.renameSync(opt.portFile + '.tmp', opt.portFile);  // whole or absent for whoever waits on it
  say({event: 'listening', port});
});
function shutdown() {
  clearInterval(timer);
  for (const c of wss.clients) c.terminate();
  wss.close();
  httpServer.close(() => process.exit(0));
  httpServer.closeAllConnections();
}
process.on('SIGUSR1', () => {
  Object.assign(sim, {t: 0, seq: 0, kick: 0, kickT: 0, beta: 0.2});
  sim.eTrue.fill(1); sim.eHat.fill(1);
  advertiseAll();  // as auv-live would if the new run's topics came back as new channels
  say({event: 'new-run'});
});
process.on('SIGTERM', shutdown);
process.on('SIGINT', shutdown);
