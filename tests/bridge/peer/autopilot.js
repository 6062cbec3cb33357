// The independent half of bridge_mavlink_autopilot: node-mavlink plays an ArduSub/PX4 autopilot
// over UDP on 127.0.0.1 for mavlink_autopilot_driver (the bridge's MAVLink device).
//   node autopilot.js STEPS.json
// Prints "port N" (the UDP port it bound) on stdout, learns the device's address from its first
// datagram (udpin), reads STEPS.json (written by the driver before its first frame) and then
//   - decodes EVERY frame the device sends: node-mavlink's CRC check, sysid/compid, sequence +1
//     (wrapping), HEARTBEAT fields, and each set-point against its step (values within 1e-6);
//   - answers each set-point with HEARTBEAT and SERVO_OUTPUT_RAW (the step's outputs; the
//     misreport step twice, with thruster 1's output wrong), and each HEARTBEAT with its own;
//   - after the last step sends a corrupted frame, a frame from a wrong sysid and a replay of an
//     old frame (old sequence number), then is silent: it answers nothing more but keeps checking.
// When its stdin closes (the driver finished) it checks the totals and exits: 0 when every frame
// was right, 1 otherwise (each problem on stderr).
'use strict';
const dgram = require('dgram');
const fs = require('fs');
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = require('node-mavlink');

const [stepsFile] = process.argv.slice(2);
if (!stepsFile) {
  console.error('usage: node autopilot.js STEPS.json');
  process.exit(2);
}
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const problems = [];
const expect = (ok, what) => { if (!ok && problems.length < 50) problems.push(what); return ok; };
const near = (got, want) => Math.abs(Number(got) - want) <= 1e-6;

let script = null;      // STEPS.json, read at the device's first frame
let remote = null;      // the device's address
let ourSeq = 0;         // our (the autopilot's) sequence number
let theirSeq = null;    // the device's last sequence number
let commands = 0;       // set-points checked
let heartbeats = [];    // arrival times of the device's HEARTBEATs (ms)
let silent = false;     // after the bad frames: answer nothing
let frames = 0;
const sentReplies = []; // our SERVO_OUTPUT_RAW datagrams, for the replay
const autopilot = new MavLinkProtocolV2(1, 1);  // sysid 1, MAV_COMP_ID_AUTOPILOT1

const sock = dgram.createSocket('udp4');
const split = new MavLinkPacketSplitter();
const parser = split.pipe(new MavLinkPacketParser());

function send(buf) { sock.send(buf, remote.port, remote.address); return buf; }
function serialize(msg, proto = autopilot) {
  const buf = proto.serialize(msg, ourSeq);
  ourSeq = (ourSeq + 1) & 0xff;
  return buf;
}
function heartbeat() {
  const hb = new minimal.Heartbeat();
  hb.type = minimal.MavType.SUBMARINE;
  hb.autopilot = minimal.MavAutopilot.ARDUPILOTMEGA;
  hb.baseMode = 0x81;  // armed, custom mode
  hb.customMode = 19;  // ArduSub MANUAL
  hb.systemStatus = minimal.MavState.ACTIVE;
  hb.mavlinkVersion = 3;
  return hb;
}
function servoOutput(servo, timeUsec) {
  const s = new common.ServoOutputRaw();
  s.timeUsec = timeUsec;
  s.port = 0;
  servo.forEach((v, i) => { s[`servo${i + 1}Raw`] = v; });
  return s;
}

function checkCommand(p, data) {
  const k = commands++;
  const step = script.steps[k];
  if (!expect(step !== undefined, `set-point ${k}: more set-points than the ${script.steps.length} steps`)) return null;
  const at = `set-point ${k} (seq ${p.header.seq})`;
  expect(data.targetSystem === script.target_sysid && data.targetComponent === script.target_compid,
    `${at}: target ${data.targetSystem}/${data.targetComponent}, expected ${script.target_sysid}/${script.target_compid}`);
  if (script.msgid === 70) {
    step.chan.forEach((want, i) => expect(near(data[`chan${i + 1}Raw`], want),
      `${at}: chan${i + 1}_raw = ${data[`chan${i + 1}Raw`]}, expected ${want}`));
  } else {
    expect(data.groupMlx === 0, `${at}: group_mlx ${data.groupMlx}, expected 0`);
    step.controls.forEach((want, i) => expect(near(data.controls[i], want),
      `${at}: controls[${i}] = ${data.controls[i]}, expected ${want}`));
  }
  return step;
}

function answer(step, k) {
  if (silent) return;
  send(serialize(heartbeat()));
  if (!step) return;
  const servo = [...step.servo];
  const times = step.misreport ? 2 : 1;
  if (step.misreport) servo[script.misreport_servo - 1] = script.misreport_us;
  for (let i = 0; i < times; ++i) sentReplies.push(send(serialize(servoOutput(servo, 1000 * k + i + 1))));
  if (k === script.steps.length - 1) sendBadFrames();
}

// The three frames the device must count and ignore; each would change its outputs if used.
function sendBadFrames() {
  const bogus = new Array(16).fill(1234);
  // Corrupted: a good frame with its checksum broken. No other 0xFD byte in it, so the device's
  // parser sees exactly one false start (one bad CRC, nothing cut short).
  let corrupted;
  for (let t = 7; ; ++t) {
    if (ourSeq === 0xfd) ourSeq = (ourSeq + 1) & 0xff;
    corrupted = serialize(servoOutput(bogus, t));
    corrupted[corrupted.length - 1] ^= 0x5a;
    if (corrupted.indexOf(0xfd, 1) === -1) break;
  }
  send(corrupted);
  send(new MavLinkProtocolV2(42, 1).serialize(servoOutput(bogus, 8), ourSeq));  // wrong sysid
  send(sentReplies[sentReplies.length - 2]);  // the step before last's reply: an old sequence number
  silent = true;
}

function onPacket(p) {
  frames++;
  if (!script) script = JSON.parse(fs.readFileSync(stepsFile, 'utf8'));
  const h = p.header;
  const at = `frame ${frames} (msgid ${h.msgid}, seq ${h.seq})`;
  expect(h.magic === 0xfd, `${at}: not MAVLink 2`);
  expect(h.sysid === script.sysid && h.compid === script.compid,
    `${at}: from ${h.sysid}/${h.compid}, expected ${script.sysid}/${script.compid}`);
  if (theirSeq !== null) expect(h.seq === ((theirSeq + 1) & 0xff), `${at}: sequence ${h.seq} after ${theirSeq}`);
  theirSeq = h.seq;
  const clazz = REGISTRY[h.msgid];
  if (!expect(clazz && (h.msgid === 0 || h.msgid === script.msgid), `${at}: unexpected message`)) return;
  const data = p.protocol.data(p.payload, clazz);
  if (h.msgid === 0) {
    expect(data.type === 18 && data.autopilot === 8 && data.systemStatus === 4 && data.mavlinkVersion === 3,
      `${at}: HEARTBEAT type ${data.type} autopilot ${data.autopilot} status ${data.systemStatus} version ${data.mavlinkVersion}`);
    heartbeats.push(Number(process.hrtime.bigint() / 1000000n));
    answer(null);
  } else {
    const k = commands;
    answer(checkCommand(p, data), k);
  }
}

function finish() {
  expect(split.invalidPackages === 0, `${split.invalidPackages} frames failed node-mavlink's CRC check`);
  expect(split.unknownPackagesCount === 0, `${split.unknownPackagesCount} frames of ids node-mavlink does not know`);
  expect(script !== null, 'the device sent nothing');
  if (script) expect(commands === script.steps.length, `${commands} set-points, expected ${script.steps.length}`);
  expect(heartbeats.length >= 2, `${heartbeats.length} HEARTBEATs from the device, expected at least 2`);
  for (let i = 1; i < heartbeats.length; ++i) {
    const gap = (heartbeats[i] - heartbeats[i - 1]) / 1000;
    expect(gap >= 0.9 && gap <= 2.0, `HEARTBEAT ${i}: ${gap} s after the previous one (1 Hz expected)`);
  }
  expect(silent, 'the bad frames were never sent (the last step was not reached)');
  for (const p of problems) console.error(`autopilot: ${p}`);
  console.error(`autopilot: node-mavlink decoded ${frames} frames of the device (${commands} set-points, ` +
    `${heartbeats.length} HEARTBEATs, ${split.invalidPackages} bad CRC), ${problems.length} problems`);
  process.exit(problems.length === 0 ? 0 : 1);
}

parser.on('data', (p) => {
  try { onPacket(p); } catch (e) { expect(false, `exception: ${e.stack || e}`); }
});
sock.on('message', (buf, rinfo) => {
  if (!remote) remote = rinfo;
  if (rinfo.port !== remote.port || rinfo.address !== remote.address) {
    expect(false, `a datagram from ${rinfo.address}:${rinfo.port}, not the device`);
    return;
  }
  split.write(buf);
});
sock.on('error', (e) => { console.error(`autopilot: socket: ${e}`); process.exit(1); });
sock.bind(0, '127.0.0.1', () => { process.stdout.write(`port ${sock.address().port}\n`); });
process.stdin.on('end', finish);
process.stdin.resume();
