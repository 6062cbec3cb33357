// The independent half of the MAVLink peer test: node-mavlink decodes the frames our encoder wrote
// (CRC through its own CRC_EXTRA table, ids, sequence numbers, payload lengths after truncation,
// every field's value) and encodes the frames our decoder must read back.
//   node peer.js OURS.bin VECTORS.json THEIRS.bin
// Exit status 0 when every frame of OURS.bin is as VECTORS.json says, 1 otherwise.
'use strict';
const fs = require('fs');
const { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } = require('node-mavlink');

const [oursFile, vectorsFile, theirsFile] = process.argv.slice(2);
if (!theirsFile) {
  console.error('usage: node peer.js OURS.bin VECTORS.json THEIRS.bin');
  process.exit(2);
}
const vectors = JSON.parse(fs.readFileSync(vectorsFile, 'utf8'));
const REGISTRY = { ...minimal.REGISTRY, ...common.REGISTRY };
const camel = (s) => s.replace(/_([a-z0-9])/g, (_, c) => c.toUpperCase());
const problems = [];
const expect = (ok, what) => { if (!ok) problems.push(what); };

function sameValue(got, want) {
  const g = typeof got === 'bigint' ? Number(got) : got;
  return Number.isInteger(want) ? g === want : Math.abs(g - want) <= 1e-6;
}

function checkFrame(p, v, i) {
  const at = `frame ${i} (${v.name})`;
  const h = p.header;
  expect(h.magic === 0xfd, `${at}: not MAVLink 2 (magic ${h.magic})`);
  expect(h.msgid === v.msgid, `${at}: msgid ${h.msgid}, expected ${v.msgid}`);
  expect(h.sysid === v.sysid && h.compid === v.compid, `${at}: sysid/compid ${h.sysid}/${h.compid}, expected ${v.sysid}/${v.compid}`);
  expect(h.seq === v.seq, `${at}: seq ${h.seq}, expected ${v.seq}`);
  expect(h.payloadLength === v.len, `${at}: payload length ${h.payloadLength}, expected ${v.len}`);
  const clazz = REGISTRY[h.msgid];
  if (!clazz) return expect(false, `${at}: node-mavlink does not know msgid ${h.msgid}`);
  const data = p.protocol.data(p.payload, clazz);
  // node-mavlink's own encoding of what it decoded must be our frame, byte for byte (truncation).
  const again = new MavLinkProtocolV2(h.sysid, h.compid).serialize(data, h.seq);
  expect(Buffer.compare(again, p.buffer) === 0,
    `${at}: node-mavlink encodes it as ${again.toString('hex')}, we sent ${p.buffer.toString('hex')}`);
  for (const [name, want] of Object.entries(v.fields)) {
    const got = data[camel(name)];
    if (Array.isArray(want)) {
      expect(Array.isArray(got) && got.length === want.length && want.every((w, k) => sameValue(got[k], w)),
        `${at}: ${name} = ${JSON.stringify(got)}, expected ${JSON.stringify(want)}`);
    } else {
      expect(sameValue(got, want), `${at}: ${name} = ${got}, expected ${want}`);
    }
  }
}

function encode(v) {
  const clazz = REGISTRY[v.msgid];
  const msg = new clazz();
  for (const [name, value] of Object.entries(v.fields)) {
    const field = clazz.FIELDS.find((f) => f.source === name);
    if (!field) throw new Error(`${v.name}: node-mavlink has no field ${name}`);
    msg[field.name] = field.type.startsWith('uint64') ? BigInt(value) : value;
  }
  return new MavLinkProtocolV2(v.sysid, v.compid).serialize(msg, v.seq);
}

async function main() {
  const split = new MavLinkPacketSplitter();
  const parser = split.pipe(new MavLinkPacketParser());
  const packets = [];
  parser.on('data', (p) => packets.push(p));
  const done = new Promise((resolve) => parser.on('end', resolve));
  split.end(fs.readFileSync(oursFile));
  await done;
  expect(split.invalidPackages === 0, `${split.invalidPackages} frames failed node-mavlink's CRC check`);
  expect(split.unknownPackagesCount === 0, `${split.unknownPackagesCount} frames of ids node-mavlink does not know`);
  expect(packets.length === vectors.ours.length, `decoded ${packets.length} frames, expected ${vectors.ours.length}`);
  packets.forEach((p, i) => { if (i < vectors.ours.length) checkFrame(p, vectors.ours[i], i); });

  fs.writeFileSync(theirsFile, Buffer.concat(vectors.theirs.map(encode)));
  for (const p of problems) console.error(`peer: ${p}`);
  console.log(`peer: node-mavlink decoded ${packets.length} of our frames (${problems.length} problems), ` +
    `encoded ${vectors.theirs.length} for us`);
  process.exit(problems.length === 0 ? 0 : 1);
}
main().catch((e) => { console.error(`peer: ${e.stack || e}`); process.exit(1); });
