// An independent reader of our MCAP files: the @mcap TypeScript packages (pinned in package.json),
// through the INDEXED reader, so the summary, the chunk indexes and the message indexes must be right.
//   node read_mcap.mjs FILE        (MCAP_PEER_DIR: the folder install.sh filled; default: beside this file)
// Prints one JSON object: header, schemas (a JSON Schema's text too), channels, per-channel counts and first and last payloads (from
// reading every message with CRC checks), whether log_time is monotonic per channel, the statistics,
// the chunk, attachment and metadata indexes; and the count of messages a stream reader found. Exit 1 when the file cannot be opened indexed.
import { createRequire } from "node:module";
import { open, readFile } from "node:fs/promises";
import path from "node:path";
import { fileURLToPath } from "node:url";

const file = process.argv[2];
if (!file) {
  console.error("usage: node read_mcap.mjs FILE");
  process.exit(2);
}
const peerDir = process.env.MCAP_PEER_DIR ?? path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(peerDir, "package.json"));
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const { loadDecompressHandlers } = require("@mcap/support");
const { FileHandleReadable } = require("@mcap/nodejs");

const handle = await open(file, "r");
let reader;
try {
  reader = await McapIndexedReader.Initialize({
    readable: new FileHandleReadable(handle),
    decompressHandlers: await loadDecompressHandlers(),
  });
} catch (error) {
  console.error(`read_mcap: ${file} cannot be opened indexed: ${error?.message ?? error}`);
  process.exit(1);
}
if (reader.chunkIndexes.length === 0 && reader.statistics?.messageCount > 0n) {
  console.error(`read_mcap: ${file} has messages but no chunk index`);
  process.exit(1);
}

const counts = {}, firstPayloads = {}, lastPayloads = {}, monotonic = {}, lastTime = {};
const decoder = new TextDecoder("utf-8", { fatal: true });
for await (const m of reader.readMessages({ validateCrcs: true })) {
  const id = String(m.channelId);
  counts[id] = (counts[id] ?? 0) + 1;
  if (!(id in firstPayloads)) firstPayloads[id] = decoder.decode(m.data);
  lastPayloads[id] = m.data;
  if (id in lastTime && m.logTime < lastTime[id]) monotonic[id] = false;
  else if (!(id in monotonic)) monotonic[id] = true;
  lastTime[id] = m.logTime;
}
const metadata = [];
for await (const m of reader.readMetadata()) metadata.push({ name: m.name, values: Object.fromEntries(m.metadata) });
const attachments = [];
for await (const a of reader.readAttachments({ validateCrcs: true }))
  attachments.push({ name: a.name, mediaType: a.mediaType, size: a.data.length });
await handle.close();

// The same file streamed (no index): every record parses, chunk CRCs check, the footer is reached.
const stream = new McapStreamReader({ decompressHandlers: await loadDecompressHandlers(), validateCrcs: true });
stream.append(await readFile(file));
let streamedMessages = 0;
for (let r; (r = stream.nextRecord()); ) if (r.type === "Message") streamedMessages++;
if (!stream.done()) {
  console.error(`read_mcap: ${file}: the stream reader did not reach the footer`);
  process.exit(1);
}

const s = reader.statistics;
console.log(JSON.stringify({
  profile: reader.header.profile,
  library: reader.header.library,
  schemas: [...reader.schemasById.values()].map((x) => ({
    id: x.id, name: x.name, encoding: x.encoding, data: x.encoding === "jsonschema" ? decoder.decode(x.data) : undefined,
  })),
  channels: [...reader.channelsById.values()].map((c) => ({
    id: c.id, topic: c.topic, schemaId: c.schemaId, messageEncoding: c.messageEncoding,
  })),
  messageCounts: counts,
  monotonic,
  firstPayloads,
  lastPayloads: Object.fromEntries(Object.entries(lastPayloads).map(([k, v]) => [k, decoder.decode(v)])),
  statistics: s && {
    messageCount: Number(s.messageCount),
    chunkCount: s.chunkCount,
    channelMessageCounts: Object.fromEntries([...s.channelMessageCounts].map(([k, v]) => [String(k), Number(v)])),
  },
  chunkCount: reader.chunkIndexes.length,
  streamedMessages,
  attachments,
  metadata,
}));
// Exit now (stdout is a file here, so the object is already written). The hang node 20 showed after this point is
// its exit deadlock, which run_peer.sh's --single-threaded avoids.
process.exit(0);
