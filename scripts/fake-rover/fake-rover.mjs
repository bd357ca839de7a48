#!/usr/bin/env node
// Fake ArduPilot Rover boats for Lakewatch's field link (docs/field-link.md): each boat is a
// MAVLink 2 endpoint on a UDP port of loopback, written with node-mavlink (an implementation
// independent of Lakewatch's own codec). A boat sends HEARTBEAT, SYS_STATUS, GLOBAL_POSITION_INT
// and its sensor as NAMED_VALUE_FLOAT (the lake's ground truth where it is, plus its sensor's
// noise), answers the mission protocol for missions and fences as ArduPilot does (item 0 kept
// as its home; an upload past its capacity refused with MAV_MISSION_NO_SPACE, or taken with
// its last slot overwritten, as some versions do), follows its mission
// in AUTO at a set speed (a new upload lets the leg under way finish first), reports
// MISSION_CURRENT and MISSION_ITEM_REACHED, obeys DO_SET_MODE (HOLD, AUTO, RTL), and can lose,
// duplicate, delay and reorder packets, or drop its link for a while.
//
//   node scripts/fake-rover/fake-rover.mjs --lake LAKE.json [--port 14600] [--speed 10] ...
// LAKE.json: `lakewatch field-sim --write-lake LAKE.json` (the lake and the mission's vehicles).
import dgram from 'node:dgram';
import fs from 'node:fs';
import { MavLinkPacketSplitter, MavLinkPacketParser, MavLinkProtocolV2, minimal, common } from 'node-mavlink';

const HELP = `usage: fake-rover.mjs --lake FILE [flags]
  --lake FILE          the lake: lakewatch field-sim --write-lake FILE
  --host IP            address the boats listen on (127.0.0.1)
  --port P             the first boat's UDP port; boat i listens on P+i (14600)
  --boats N            how many of the lake's vehicles to sail (all)
  --speed M/S          cruise speed (10)
  --reading-hz HZ      sensor readings a second (2)
  --sensor NAME        the NAMED_VALUE_FLOAT name of the sensor (CONC)
  --capacity N         mission items a boat holds (200)
  --over-capacity HOW  refuse (MAV_MISSION_NO_SPACE, as ArduPilot 4.x) or overwrite (take it,
                       its last item in the last slot) an upload past the capacity (refuse)
  --loss P             chance a packet is lost, each way (0)
  --duplicate P        chance a packet is sent twice (0)
  --reorder P          chance a packet is held back 20-80 ms, so later ones pass it (0)
  --delay-ms MS        latency each way (0)
  --drop-link B:AT:FOR boat B (index or name) goes silent AT s after start for FOR s; its
                       uplink still works (a radio that only loses one way); repeatable
  --seed S             the noise's and the impairments' seed (1)
  --seconds S          stop after S seconds (run until SIGTERM)
On exit it prints one JSON line: each boat's position, mode, readings, items reached, uploads.`;

function parseArgs(argv) {
  const o = {
    host: '127.0.0.1',
    port: 14600,
    speed: 10,
    readingHz: 2,
    sensor: 'CONC',
    capacity: 200,
    overCapacity: 'refuse',
    loss: 0,
    duplicate: 0,
    reorder: 0,
    delayMs: 0,
    drops: [],
    seed: 1,
    seconds: 0,
    boats: 0,
  };
  const num = (name, v, lo, hi) => {
    const x = Number(v);
    if (!Number.isFinite(x) || x < lo || x > hi)
      throw new Error(`${name}: expected a number in [${lo}, ${hi}], got "${v}"`);
    return x;
  };
  for (let i = 2; i < argv.length; i++) {
    const flag = argv[i];
    const value = () => {
      if (i + 1 >= argv.length) throw new Error(`${flag}: needs a value`);
      return argv[++i];
    };
    switch (flag) {
      case '--help':
      case '-h':
        console.log(HELP);
        process.exit(0);
        break;
      case '--lake':
        o.lake = value();
        break;
      case '--host':
        o.host = value();
        break;
      case '--port':
        o.port = num(flag, value(), 1, 65535);
        break;
      case '--boats':
        o.boats = num(flag, value(), 1, 64);
        break;
      case '--speed':
        o.speed = num(flag, value(), 0.01, 1000);
        break;
      case '--reading-hz':
        o.readingHz = num(flag, value(), 0.01, 100);
        break;
      case '--sensor':
        o.sensor = value().slice(0, 10);
        break;
      case '--capacity':
        o.capacity = num(flag, value(), 2, 65535);
        break;
      case '--over-capacity':
        o.overCapacity = value();
        if (!['refuse', 'overwrite'].includes(o.overCapacity))
          throw new Error(`--over-capacity: refuse or overwrite, not "${o.overCapacity}"`);
        break;
      case '--loss':
        o.loss = num(flag, value(), 0, 1);
        break;
      case '--duplicate':
        o.duplicate = num(flag, value(), 0, 1);
        break;
      case '--reorder':
        o.reorder = num(flag, value(), 0, 1);
        break;
      case '--delay-ms':
        o.delayMs = num(flag, value(), 0, 10000);
        break;
      case '--seed':
        o.seed = num(flag, value(), 0, 2 ** 31);
        break;
      case '--seconds':
        o.seconds = num(flag, value(), 0, 1e6);
        break;
      case '--drop-link': {
        const [boat, at, dur] = value().split(':');
        o.drops.push({
          boat,
          at: num('--drop-link AT', at, 0, 1e6),
          for: num('--drop-link FOR', dur, 0, 1e6),
        });
        break;
      }
      default:
        throw new Error(`unknown flag ${flag} (see --help)`);
    }
  }
  if (!o.lake) throw new Error('--lake FILE is required (lakewatch field-sim --write-lake FILE)');
  return o;
}

// A small seeded generator (mulberry32) and a normal draw, so a run can be repeated.
function makeRandom(seed) {
  let a = seed >>> 0;
  const uniform = () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  const normal = () => Math.sqrt(-2 * Math.log(1 - uniform())) * Math.cos(2 * Math.PI * uniform());
  return { uniform, normal };
}

// The lake's projection (Lakewatch's GeoReference): east = R cos(lat0) (lon - lon0),
// south = R (lat0 - lat), radians, R = 6371008.8 m, from the north-west corner of cell (0, 0).
const R = 6371008.8;
const RAD = Math.PI / 180;
function makeProjection(g) {
  const k = R * Math.cos(g.origin_lat * RAD);
  return {
    toMetres: (lon, lat) => ({ e: k * (lon - g.origin_lon) * RAD, s: R * (g.origin_lat - lat) * RAD }),
    toLonLat: (e, s) => ({ lon: g.origin_lon + e / k / RAD, lat: g.origin_lat - s / R / RAD }),
    cellOf: (e, s) => ({ row: Math.floor(s / g.cell_size_m), col: Math.floor(e / g.cell_size_m) }),
  };
}

const MODE = { MANUAL: 0, HOLD: 4, AUTO: 10, RTL: 11, GUIDED: 15 };
const CMD = { WAYPOINT: 16, RTL: 20, DO_SET_MODE: 176 };
const MISSION = 0;
const FENCE = 1;

class Boat {
  constructor(index, name, start, sd, ctx) {
    Object.assign(this, { index, name, sd, ctx });
    this.system = index + 1;
    this.protocol = new MavLinkProtocolV2(this.system, 1);
    this.seq = 0;
    this.pos = ctx.proj.toMetres(start.lon, start.lat);
    this.home = { ...this.pos };
    this.mode = MODE.AUTO; // the crew armed it and set AUTO; Lakewatch never does
    this.missions = { [MISSION]: [], [FENCE]: [] };
    this.current = 0;
    this.leg = null; // the target the boat is on its way to, kept through a new upload
    this.incoming = null; // an upload under way: {type, count, items, at (last item), asked}
    this.gcs = null;
    this.stats = { readings: 0, reached: 0, uploads: 0, sent: 0, received: 0, dropped: 0 };
    this.battery = 100;
    this.socket = dgram.createSocket('udp4');
    const splitter = new MavLinkPacketSplitter();
    const parser = new MavLinkPacketParser();
    splitter.pipe(parser);
    parser.on('data', (packet) => this.onPacket(packet));
    this.socket.on('message', (msg, rinfo) => {
      if (this.ctx.impair.lose()) return;
      this.gcs = { address: rinfo.address, port: rinfo.port };
      this.stats.received++;
      this.ctx.impair.later(() => splitter.write(msg));
    });
  }

  silent() {
    const t = (Date.now() - this.ctx.started) / 1000;
    return this.ctx.drops.some(
      (d) => (d.boat === this.name || Number(d.boat) === this.index) && t >= d.at && t < d.at + d.for,
    );
  }

  send(message) {
    if (!this.gcs) return;
    const bytes = this.protocol.serialize(message, this.seq);
    this.seq = (this.seq + 1) & 0xff;
    if (this.silent()) {
      this.stats.dropped++;
      return;
    }
    const copies = this.ctx.impair.copies();
    for (let i = 0; i < copies; i++) {
      this.ctx.impair.later(() => {
        this.socket.send(bytes, this.gcs.port, this.gcs.address);
        this.stats.sent++;
      });
    }
  }

  onPacket(packet) {
    const clazz = this.ctx.registry[packet.header.msgid];
    if (!clazz) return;
    const m = packet.protocol.data(packet.payload, clazz);
    switch (clazz.MSG_ID) {
      case common.MissionCount.MSG_ID:
        return this.onCount(m);
      case common.MissionItemInt.MSG_ID:
        return this.onItem(m);
      // Read-back is refused while an upload is under way (MAV_MISSION_DENIED), as ArduPilot does.
      case common.MissionRequestList.MSG_ID:
        return this.incoming ? this.ack(m.missionType, 14) : this.onRequestList(m);
      case common.MissionRequestInt.MSG_ID:
        return this.incoming ? this.ack(m.missionType, 14) : this.onRequest(m);
      case common.MissionAck.MSG_ID:
        return; // the end of a read-back
      case common.CommandLong.MSG_ID:
        return this.onCommand(m);
      default:
        return;
    }
  }

  request(type, seq) {
    const r = new common.MissionRequestInt();
    Object.assign(r, { targetSystem: 255, targetComponent: 190, seq, missionType: type });
    this.send(r);
  }

  ack(type, result) {
    const a = new common.MissionAck();
    Object.assign(a, { targetSystem: 255, targetComponent: 190, type: result, missionType: type });
    this.send(a);
  }

  onCount(m) {
    if (m.count > this.ctx.o.capacity && this.ctx.o.overCapacity === 'refuse') {
      this.incoming = null;
      return this.ack(m.missionType, 4); // MAV_MISSION_NO_SPACE
    }
    this.incoming = { type: m.missionType, count: m.count, items: [], at: Date.now(), asked: Date.now() };
    if (m.count === 0) return this.finishUpload();
    this.request(m.missionType, 0);
  }

  // As ArduPilot (MissionItemProtocol): an item not the one asked for is answered
  // MAV_MISSION_INVALID_SEQUENCE; the next is asked for at once.
  onItem(m) {
    const up = this.incoming;
    if (!up || m.missionType !== up.type) return;
    if (m.seq !== up.items.length) return this.ack(up.type, 13); // MAV_MISSION_INVALID_SEQUENCE
    up.items.push(m);
    up.at = up.asked = Date.now();
    if (up.items.length < up.count) this.request(up.type, up.items.length);
    else this.finishUpload();
  }

  // An upload under way: the item awaited asked for again after 1 s of silence, the upload
  // cancelled after 8 s (MAV_MISSION_OPERATION_CANCELLED), as ArduPilot does.
  uploadTick() {
    const up = this.incoming;
    if (!up) return;
    const now = Date.now();
    if (now - up.at > 8000) {
      this.incoming = null;
      return this.ack(up.type, 15);
    }
    if (now - up.asked > 1000) {
      up.asked = now;
      this.request(up.type, up.items.length);
    }
  }

  finishUpload() {
    const up = this.incoming;
    this.incoming = null;
    let items = up.items;
    if (items.length > this.ctx.o.capacity) {
      // ArduPilot takes it and writes the items past its room into its last slot.
      const kept = items.slice(0, this.ctx.o.capacity);
      kept[kept.length - 1] = items[items.length - 1];
      items = kept;
    }
    if (up.type === MISSION) {
      if (items.length > 0) {
        const home = this.ctx.proj.toLonLat(this.home.e, this.home.s);
        items[0] = Object.assign(new common.MissionItemInt(), items[0], {
          x: Math.round(home.lat * 1e7),
          y: Math.round(home.lon * 1e7),
        });
      }
      // In AUTO the leg under way is finished first; then the new mission from item 1.
      if (this.mode === MODE.AUTO && this.current > 0 && this.current < this.missions[MISSION].length)
        this.leg = this.target(this.missions[MISSION][this.current]);
      this.current = items.length > 1 ? 1 : 0;
    }
    this.missions[up.type] = items;
    this.stats.uploads++;
    this.ack(up.type, 0);
    this.sendCurrent();
  }

  onRequestList(m) {
    const c = new common.MissionCount();
    Object.assign(c, {
      targetSystem: 255,
      targetComponent: 190,
      count: this.missions[m.missionType]?.length ?? 0,
      missionType: m.missionType,
    });
    this.send(c);
  }

  onRequest(m) {
    const item = this.missions[m.missionType]?.[m.seq];
    if (!item) return this.ack(m.missionType, 13); // MAV_MISSION_INVALID_SEQUENCE
    const copy = Object.assign(new common.MissionItemInt(), item, {
      targetSystem: 255,
      targetComponent: 190,
      seq: m.seq,
      missionType: m.missionType,
    });
    this.send(copy);
  }

  onCommand(m) {
    const a = new common.CommandAck();
    a.command = m.command;
    a.targetSystem = 255;
    a.targetComponent = 190;
    if (
      m.command === CMD.DO_SET_MODE &&
      Object.values(MODE).includes(m._param2) &&
      m._param2 !== MODE.GUIDED
    ) {
      this.mode = m._param2;
      if (this.mode === MODE.AUTO && this.current === 0 && this.missions[MISSION].length > 1)
        this.current = 1;
      a.result = 0; // MAV_RESULT_ACCEPTED
    } else {
      a.result = 3; // MAV_RESULT_UNSUPPORTED
    }
    this.send(a);
  }

  target(item) {
    if (item.command === CMD.RTL) return { ...this.home, rtl: true };
    return this.ctx.proj.toMetres(item.y / 1e7, item.x / 1e7);
  }

  sendCurrent() {
    const c = new common.MissionCurrent();
    const n = this.missions[MISSION].length;
    Object.assign(c, {
      seq: this.current,
      total: Math.max(0, n - 1),
      missionState: this.current >= n || n <= 1 ? 5 : 3,
      missionMode: this.mode === MODE.AUTO ? 1 : 2,
    });
    this.send(c);
  }

  // Moves for dt seconds: towards the leg under way, else the current item in AUTO, or home in RTL.
  move(dt) {
    let goal = null;
    if (this.mode === MODE.RTL) goal = this.home;
    else if (this.mode === MODE.AUTO) {
      if (this.leg) goal = this.leg;
      else if (this.current > 0 && this.current < this.missions[MISSION].length)
        goal = this.target(this.missions[MISSION][this.current]);
    }
    if (!goal) return;
    const de = goal.e - this.pos.e;
    const ds = goal.s - this.pos.s;
    const d = Math.hypot(de, ds);
    const step = this.ctx.o.speed * dt;
    this.heading = (Math.atan2(de, -ds) / RAD + 360) % 360;
    if (d > step) {
      this.pos = { e: this.pos.e + (de / d) * step, s: this.pos.s + (ds / d) * step };
      return;
    }
    this.pos = { e: goal.e, s: goal.s };
    if (this.mode === MODE.RTL) {
      this.mode = MODE.HOLD;
      return;
    }
    if (this.leg) {
      // A waypoint of the mission before, reached: counted, though no item of this one is.
      this.leg = null;
      this.stats.reached++;
      return;
    }
    const reached = new common.MissionItemReached();
    reached.seq = this.current;
    this.send(reached);
    this.stats.reached++;
    if (this.target(this.missions[MISSION][this.current]).rtl) this.mode = MODE.HOLD;
    this.current++;
    this.sendCurrent();
  }

  heartbeat() {
    const hb = new minimal.Heartbeat();
    Object.assign(hb, {
      type: 11,
      autopilot: 3,
      baseMode: 1 | 128,
      customMode: this.mode,
      systemStatus: 4,
      mavlinkVersion: 3,
    });
    this.send(hb);
    this.battery = Math.max(0, this.battery - 0.05);
    const s = new common.SysStatus();
    Object.assign(s, {
      voltageBattery: Math.round(11000 + 16 * this.battery),
      currentBattery: 450,
      batteryRemaining: Math.round(this.battery),
    });
    this.send(s);
    this.sendCurrent();
  }

  position() {
    const p = this.ctx.proj.toLonLat(this.pos.e, this.pos.s);
    const g = new common.GlobalPositionInt();
    Object.assign(g, {
      timeBootMs: (Date.now() - this.ctx.started) >>> 0,
      lat: Math.round(p.lat * 1e7),
      lon: Math.round(p.lon * 1e7),
      alt: 0,
      relativeAlt: 0,
      vx: 0,
      vy: 0,
      vz: 0,
      hdg: Math.round((this.heading ?? 0) * 100),
    });
    this.send(g);
  }

  reading() {
    if (!this.gcs) return; // no ground station yet: nobody to tell
    const { row, col } = this.ctx.proj.cellOf(this.pos.e, this.pos.s);
    const truth = this.ctx.lake.truth[row]?.[col];
    if (truth === null || truth === undefined) return; // off the water: nothing to sample
    const value = Math.min(1, Math.max(0, truth + this.sd * this.ctx.random.normal()));
    const v = new common.NamedValueFloat();
    Object.assign(v, { timeBootMs: (Date.now() - this.ctx.started) >>> 0, name: this.ctx.o.sensor, value });
    this.send(v);
    this.stats.readings++;
  }

  summary() {
    const p = this.ctx.proj.toLonLat(this.pos.e, this.pos.s);
    return {
      name: this.name,
      port: this.ctx.o.port + this.index,
      lon: p.lon,
      lat: p.lat,
      mode: Object.keys(MODE).find((k) => MODE[k] === this.mode),
      mission_items: this.missions[MISSION].length,
      fence_items: this.missions[FENCE].length,
      current: this.current,
      ...this.stats,
    };
  }
}

function main() {
  let o;
  try {
    o = parseArgs(process.argv);
  } catch (e) {
    console.error(`fake-rover: ${e.message}`);
    process.exit(2);
  }
  let doc;
  try {
    doc = JSON.parse(fs.readFileSync(o.lake, 'utf8'));
  } catch (e) {
    console.error(`fake-rover: --lake ${o.lake}: ${e.message}`);
    process.exit(2);
  }
  const lake = doc.lake;
  const vehicles = doc.mission?.vehicles;
  if (!lake?.truth || !lake?.georeference || !Array.isArray(vehicles)) {
    console.error(
      `fake-rover: --lake ${o.lake}: not a lake file (expected {mission, lake}: lakewatch field-sim --write-lake)`,
    );
    process.exit(2);
  }
  const random = makeRandom(o.seed);
  const impair = {
    lose: () => random.uniform() < o.loss,
    copies: () => (random.uniform() < o.duplicate ? 2 : 1),
    later: (fn) => {
      const extra = random.uniform() < o.reorder ? 20 + 60 * random.uniform() : 0;
      const ms = o.delayMs + extra;
      if (ms <= 0) fn();
      else setTimeout(fn, ms);
    },
  };
  const ctx = {
    o,
    lake,
    proj: makeProjection(lake.georeference),
    random,
    impair,
    drops: o.drops,
    started: Date.now(),
    registry: { ...minimal.REGISTRY, ...common.REGISTRY },
  };
  const n = o.boats > 0 ? Math.min(o.boats, vehicles.length) : vehicles.length;
  const boats = [];
  for (let i = 0; i < n; i++) {
    const v = vehicles[i];
    if (!v.start || v.start.lon === undefined) {
      console.error(`fake-rover: vehicle ${v.name}: needs a start {lon, lat}`);
      process.exit(2);
    }
    boats.push(new Boat(i, v.name, v.start, v.sd, ctx));
  }
  let bound = 0;
  for (const b of boats) {
    b.socket.on('error', (e) => {
      console.error(`fake-rover: ${b.name}: udp ${o.host}:${o.port + b.index}: ${e.message}`);
      process.exit(1);
    });
    b.socket.bind(o.port + b.index, o.host, () => {
      if (++bound === boats.length)
        console.log(
          `fake-rover: ${boats.length} boats on udp ${o.host}:${o.port}-${o.port + boats.length - 1}`,
        );
    });
  }
  const tick = 0.05;
  let last = Date.now();
  const timers = [
    setInterval(() => {
      const now = Date.now();
      for (const b of boats) {
        b.move((now - last) / 1000);
        b.uploadTick();
      }
      last = now;
    }, tick * 1000),
    setInterval(() => boats.forEach((b) => b.heartbeat()), 1000),
    setInterval(() => boats.forEach((b) => b.position()), 200),
    setInterval(() => boats.forEach((b) => b.reading()), 1000 / o.readingHz),
  ];
  const stop = () => {
    timers.forEach(clearInterval);
    console.log(JSON.stringify({ boats: boats.map((b) => b.summary()) }));
    boats.forEach((b) => b.socket.close());
    process.exit(0);
  };
  process.on('SIGTERM', stop);
  process.on('SIGINT', stop);
  if (o.seconds > 0) setTimeout(stop, o.seconds * 1000);
}

main();
