// The field link's MAVLink codec (engine/mavlink) against an independent implementation,
// node-mavlink with the official definitions (mavlink-mappings), on every message the link
// sends or receives: the same fields give the same bytes (field order, CRC_EXTRA, trailing
// zeros cut), node-mavlink reads Lakewatch's frames with a good checksum, and Lakewatch reads
// node-mavlink's.   Usage: node --test codec_crosscheck.mjs   (CODEC_VECTORS: the C++ peer)
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { dirname, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '../../..');
const require = createRequire(resolve(root, 'scripts/fake-rover/package.json'));
const {
  MavLinkProtocolV2,
  MavLinkPacketSplitter,
  MavLinkPacketParser,
  minimal,
  common,
} = require('node-mavlink');
const registry = { ...minimal.REGISTRY, ...common.REGISTRY };
const peer = process.env.CODEC_VECTORS || resolve(root, 'build/tests/codec_vectors');

const vectors = execFileSync(peer, ['encode'])
  .toString()
  .trim()
  .split('\n')
  .map((l) => JSON.parse(l));

// A node-mavlink message from fields named as in the definitions (the class's `source`).
function nodeMessage(id, fields) {
  const clazz = registry[id];
  assert.ok(clazz, `node-mavlink has no message ${id}`);
  const m = new clazz();
  for (const f of clazz.FIELDS) {
    const v = fields[f.source];
    if (v === undefined)
      m[f.name] = f.type.startsWith('char') ? '' : f.length ? new Array(f.length).fill(0) : 0;
    else m[f.name] = v;
  }
  return m;
}

// node-mavlink's reading of frames: each packet with its checksum checked against its own
// CRC_EXTRA table, or counted as a checksum error.
async function nodeRead(bytes) {
  let crcErrors = 0;
  const splitter = new MavLinkPacketSplitter({}, { onCrcError: () => crcErrors++ });
  const parser = new MavLinkPacketParser();
  const packets = [];
  splitter.pipe(parser);
  parser.on('data', (p) => packets.push(p));
  const ended = new Promise((ok) => parser.on('end', ok));
  splitter.end(bytes);
  await ended;
  return { packets, crcErrors };
}

// Fields as node-mavlink decoded them, named as in the definitions.
function nodeFields(packet) {
  const clazz = registry[packet.header.msgid];
  const data = packet.protocol.data(packet.payload, clazz);
  const out = {};
  for (const f of clazz.FIELDS)
    out[f.source] = typeof data[f.name] === 'bigint' ? Number(data[f.name]) : data[f.name];
  return out;
}

test('the link codes every message it uses: 15 messages, each full and truncated', () => {
  const names = new Set(vectors.map((v) => v.message));
  assert.deepEqual([...names].sort(), [
    'COMMAND_ACK',
    'COMMAND_LONG',
    'GLOBAL_POSITION_INT',
    'HEARTBEAT',
    'MISSION_ACK',
    'MISSION_CLEAR_ALL',
    'MISSION_COUNT',
    'MISSION_CURRENT',
    'MISSION_ITEM_INT',
    'MISSION_ITEM_REACHED',
    'MISSION_REQUEST',
    'MISSION_REQUEST_INT',
    'MISSION_REQUEST_LIST',
    'NAMED_VALUE_FLOAT',
    'SYS_STATUS',
  ]);
  // The truncated twin of each message is shorter than its full frame.
  for (const name of names) {
    const [full, cut] = vectors.filter((v) => v.message === name);
    assert.ok(cut.hex.length < full.hex.length, `${name}: its trailing zeros were not cut`);
  }
});

test("node-mavlink's bytes for the same fields are Lakewatch's, byte for byte", () => {
  let allZero = 0;
  for (const v of vectors) {
    const bytes = new MavLinkProtocolV2(v.system, v.component).serialize(
      nodeMessage(v.id, v.fields),
      v.sequence,
    );
    if (Object.values(v.fields).every((x) => x === 0)) {
      // An all-zero payload: MAVLink's serialization rule keeps its first byte (as the
      // reference C library's trim does); node-mavlink cuts it to none. Each reads the other's.
      allZero++;
      assert.equal(bytes[1], 0, `${v.message}: node-mavlink kept ${bytes[1]} bytes`);
      assert.equal(v.hex.slice(2, 4), '01', `${v.message}: Lakewatch's length byte`);
      assert.equal(v.hex.slice(20, 22), '00', `${v.message}: the byte kept`);
      continue;
    }
    assert.equal(bytes.toString('hex'), v.hex, `${v.message} ${JSON.stringify(v.fields)}`);
  }
  assert.equal(allZero, 2); // SYS_STATUS and MISSION_ITEM_REACHED with seq 0
});

test("node-mavlink reads Lakewatch's frames: checksums good, every field as sent", async () => {
  const { packets, crcErrors } = await nodeRead(Buffer.concat(vectors.map((v) => Buffer.from(v.hex, 'hex'))));
  assert.equal(crcErrors, 0);
  assert.equal(packets.length, vectors.length);
  packets.forEach((p, k) => {
    const v = vectors[k];
    assert.equal(p.header.msgid, v.id);
    assert.equal(p.header.seq, v.sequence);
    assert.equal(p.header.sysid, v.system);
    assert.equal(p.header.compid, v.component);
    const got = nodeFields(p);
    for (const [name, value] of Object.entries(v.fields))
      assert.deepEqual(got[name], value, `${v.message}.${name}`);
  });
});

test("Lakewatch reads node-mavlink's frames, every field as node-mavlink sent it", () => {
  // Other values than Lakewatch's own vectors: each number changed, so no echo can pass.
  const changed = vectors.map((v) => {
    const fields = {};
    for (const [name, value] of Object.entries(v.fields))
      fields[name] =
        typeof value === 'string'
          ? value.slice(0, 4).toUpperCase() || 'X'
          : value === 0
            ? 0
            : Math.trunc(value / 2) || value;
    return { ...v, fields, sequence: (v.sequence + 100) % 256 };
  });
  const frames = changed.map((v) =>
    new MavLinkProtocolV2(1, 1).serialize(nodeMessage(v.id, v.fields), v.sequence).toString('hex'),
  );
  const decoded = execFileSync(peer, ['decode'], { input: frames.join('\n') + '\n' })
    .toString()
    .trim()
    .split('\n')
    .map((l) => JSON.parse(l));
  assert.equal(decoded.length, changed.length);
  decoded.forEach((d, k) => {
    const v = changed[k];
    assert.equal(d.error, undefined, `${v.message}: ${d.error}`);
    assert.equal(d.message, v.message);
    assert.equal(d.sequence, v.sequence);
    assert.deepEqual(d.fields, v.fields, v.message);
  });
  // A frame with one payload bit flipped is refused on its checksum.
  const bad = Buffer.from(frames[0], 'hex');
  bad[12] ^= 0x01;
  const refused = JSON.parse(
    execFileSync(peer, ['decode'], { input: bad.toString('hex') + '\n' }).toString(),
  );
  assert.match(refused.error, /bad checksum/);
});
