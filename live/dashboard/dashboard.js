// The built-in dashboard: a Foxglove WebSocket protocol client (subprotocol foxglove.websocket.v1)
// that plots the stack's topics on canvases. Plain ES2020, no framework, nothing fetched at run
// time. Messages may arrive at 20 kHz (a lockstep run): arrival only updates bounded, decimated
// buffers and marks panels dirty; drawing happens in requestAnimationFrame, at most once a frame.
//
// What tests can observe without pixels (attributes of <body>, tests/live/browser/dashboard_check.mjs):
//   data-state          connecting | no-data (connected, nothing received) | live | disconnected
//   data-path-points    points of the actual path now drawn; data-path-updates, data-thruster-updates:
//                       redraws of those panels with new data (they only grow)
//   data-last-sim-time  newest VehicleState simulated time (s), "" before any
//   data-fault-status   the server's reply to the last fault request ("" until it comes);
//                       data-fault-level its level
//   data-messages, data-bad-messages  messages received / not decodable; data-draw-ms  mean frame cost
// and on each section.panel: data-has-data (false: it shows "no data yet"), data-updates.
'use strict';

(() => {
  const kSubprotocol = 'foxglove.websocket.v1';
  const kReconnectMs = 1000;          // retry period after the socket closes
  const kWindowS = 30;                // scrolling window of the error and timing plots (sim s)
  const kSeriesDtS = 0.02;            // decode the first sample of each 20 ms of log time (and the newest per frame)
  const kTrailCapacity = 4000;        // path/β̂ points kept; beyond it every other point is dropped
  const kTrailDtS = 0.05;             // initial spacing of path/β̂ points (doubles at each halving)
  const kMatchDepth = 256;            // VehicleState/ControllerStatus kept for matching by sim_time
  const kRestartBackS = 0.5;          // sim time going back this much: a new run, start over
  const kStaleMs = 3000;              // no message this long while connected: say so
  const kFrameMs = 45;                // draw at most ~20 times a second: the canvases cost ms each
  const kThrusters = 8;
  const kFaultTopic = 'auv_FaultRequest';
  const kFaultChannelId = 1;          // our one client channel
  const kTopics = ['auv_VehicleState', 'auv_ThrusterCommand', 'auv_ThrusterStatus', 'auv_ControllerStatus',
                   'auv_HealthStatus', 'auv_FaultCommand'];
  const kPoseNames = ['x̃ (m)', 'ỹ (m)', 'z̃ (m)', 'φ̃ (rad)', 'θ̃ (rad)', 'ψ̃ (rad)'];
  const kVelNames = ['ũ (m/s)', 'ṽ (m/s)', 'w̃ (m/s)', 'p̃ (rad/s)', 'q̃ (rad/s)', 'r̃ (rad/s)'];
  const kColors = ['#5aa9e6', '#f4a259', '#7fc97f', '#e377c2', '#bcbd22', '#17becf'];
  const kDesiredColor = '#f4a259';
  const kActualColor = '#5aa9e6';
  const C = {fg: '#dde3ea', dim: '#8a96a3', grid: '#2b3642', band: 'rgba(63,191,111,0.16)', bandLine: '#3fbf6f',
             bad: '#e0524a', warn: '#e0a13a'};

  const $ = (id) => document.getElementById(id);
  const body = document.body;

  // ---------------------------------------------------------------------------------------------
  // Bounded buffers

  /// A ring of (t, v[0..width)) samples, at most one per minDt of t.
  class Ring {
    constructor(capacity, width, minDt) {
      this.cap = capacity; this.width = width; this.minDt = minDt;
      this.t = new Float64Array(capacity);
      this.v = Array.from({length: width}, () => new Float64Array(capacity));
      this.clear();
    }
    clear() { this.head = 0; this.n = 0; this.lastT = -Infinity; }
    /// Adds a sample unless it comes sooner than minDt after the last one; true when added.
    push(t, values) {
      if (t - this.lastT < this.minDt) return false;
      const i = this.head;
      this.t[i] = t;
      for (let k = 0; k < this.width; ++k) this.v[k][i] = values[k];
      this.head = (i + 1) % this.cap;
      if (this.n < this.cap) ++this.n;
      this.lastT = t;
      return true;
    }
    /// Index of the i-th oldest sample.
    at(i) { return (this.head - this.n + i + this.cap) % this.cap; }
  }

  /// The whole run at a resolution that coarsens as it grows: when full, every other point goes
  /// and the spacing doubles, so memory stays bounded however long the run.
  class Trail {
    constructor(capacity, width, dt) { this.cap = capacity; this.width = width; this.dt0 = dt; this.clear(); }
    clear() { this.t = []; this.v = Array.from({length: this.width}, () => []); this.dt = this.dt0; this.lastT = -Infinity; }
    get n() { return this.t.length; }
    push(t, values) {
      if (t - this.lastT < this.dt) return false;
      if (this.t.length >= this.cap) {
        const keep = (a) => a.filter((_, i) => i % 2 === 0);
        this.t = keep(this.t);
        this.v = this.v.map(keep);
        this.dt *= 2;
      }
      this.t.push(t);
      for (let k = 0; k < this.width; ++k) this.v[k].push(values[k]);
      this.lastT = t;
      return true;
    }
  }

  // ---------------------------------------------------------------------------------------------
  // What the page knows

  const meta = {vehicleId: null, mode: null, thrustLimit: 150, poseBand: 0.01, velBand: 0.01, alarmBits: {}, faults: []};
  const data = {};
  function resetData() {
    data.newestSim = null;                      // newest VehicleState sim time (s)
    data.actual = new Trail(kTrailCapacity, 3, kTrailDtS);
    data.desired = new Trail(kTrailCapacity, 3, kTrailDtS);
    data.beta = new Trail(kTrailCapacity, 1, kTrailDtS);
    // Half the bucket width: the first sample of each bucket always passes (rounding), the ring
    // holds the whole window even then.
    const ring = (width) => new Ring(Math.ceil(kWindowS / (kSeriesDtS / 2)) + 64, width, kSeriesDtS / 2);
    data.pose = ring(6);
    data.vel = ring(6);
    data.period = ring(2);
    data.states = new Map();                    // sim time key → eta, for matching
    data.statuses = new Map();                  // sim time key → eta_err, for matching
    data.thr = null;                            // {commanded, applied, effTrue, alive, fault, saturated, from}
    data.ehat = null;
    data.timing = null;
    data.health = null;
    data.faultEvent = null;
    showFaultStatus('', '–');  // a reply of the previous server or run no longer applies
    for (const p of panels) { p.dirty = true; p.has = false; }
    pending.clear(); lastBucket.clear();  // (declared below, initialised before the first call)
  }

  const panels = ['path', 'pose', 'vel', 'thr', 'beta', 'timing', 'health'].map((name) => ({
    name, el: $('p-' + name), canvas: $('c-' + name), dirty: true, has: false, updates: 0,
  }));
  const panel = Object.fromEntries(panels.map((p) => [p.name, p]));
  function touch(p) { p.dirty = true; p.has = true; }

  const counters = {messages: 0, bad: 0, lastMessageMs: 0};

  // ---------------------------------------------------------------------------------------------
  // Message handling (no drawing here)

  const simKey = (t) => Math.round(t * 1e6);  // µs: VehicleState and ControllerStatus of one step share it
  function remember(map, key, value) {
    map.set(key, value);
    if (map.size > kMatchDepth) map.delete(map.keys().next().value);
  }
  const isNums = (a, n) => Array.isArray(a) && a.length >= n && a.slice(0, n).every((x) => typeof x === 'number' && Number.isFinite(x));

  function addDesired(t, eta, err) {
    if (data.desired.push(t, [eta[0] - err[0], eta[1] - err[1], eta[2] - err[2]])) touch(panel.path);
  }

  const handlers = {
    auv_VehicleState(m, logT) {
      if (!isNums(m.eta, 6)) throw new Error('eta');
      const t = typeof m.sim_time === 'number' ? m.sim_time : logT;
      if (data.newestSim !== null && t < data.newestSim - kRestartBackS) resetData();  // the stack restarted
      data.newestSim = t;
      if (data.actual.push(t, m.eta)) touch(panel.path);
      const key = simKey(t);
      const err = data.statuses.get(key);
      if (err) { addDesired(t, m.eta, err); data.statuses.delete(key); } else remember(data.states, key, m.eta.slice(0, 3));
    },
    auv_ControllerStatus(m, logT) {
      const t = typeof m.sim_time === 'number' ? m.sim_time : logT;
      if (isNums(m.eta_err, 6)) {
        if (data.pose.push(t, m.eta_err)) touch(panel.pose);
        const key = simKey(t);
        const eta = data.states.get(key);
        if (eta) { addDesired(t, eta, m.eta_err); data.states.delete(key); } else remember(data.statuses, key, m.eta_err.slice(0, 3));
      }
      if (isNums(m.nu_err, 6) && data.vel.push(t, m.nu_err)) touch(panel.vel);
      if (typeof m.beta_hat === 'number' && data.beta.push(t, [m.beta_hat])) touch(panel.beta);
      data.timing = m;
      if (typeof m.period_max_ns === 'number') data.period.push(t, [m.period_max_ns / 1e6, (m.period_mean_ns || 0) / 1e6]);
      touch(panel.timing);
    },
    auv_ThrusterCommand(m) {
      if (!isNums(m.u, kThrusters)) throw new Error('u');
      const thr = data.thr || (data.thr = {});
      thr.saturated = Array.isArray(m.saturated) ? m.saturated : null;
      thr.modeStatus = [m.mode, m.status].filter((x) => x !== undefined && x !== null).join(' / ');
      if (thr.from !== 'status') { thr.commanded = m.u; thr.from = 'command'; }
      touch(panel.thr);
    },
    auv_ThrusterStatus(m) {
      if (!isNums(m.commanded, kThrusters)) throw new Error('commanded');
      const thr = data.thr || (data.thr = {});
      thr.commanded = m.commanded; thr.from = 'status';
      thr.applied = isNums(m.applied, kThrusters) ? m.applied : null;
      thr.effTrue = isNums(m.effectiveness, kThrusters) ? m.effectiveness : null;
      thr.alive = Array.isArray(m.thruster_alive) ? m.thruster_alive : null;
      thr.fault = Array.isArray(m.fault_code) ? m.fault_code : null;
      thr.device = m.device_state; thr.failsafe = m.failsafe === true;
      touch(panel.thr);
    },
    auv_HealthStatus(m) {
      data.health = m;
      if (isNums(m.effectiveness_estimate, kThrusters)) { data.ehat = m.effectiveness_estimate; touch(panel.thr); }
      touch(panel.health);
    },
    auv_FaultCommand(m) { data.faultEvent = m; touch(panel.health); },
  };

  // At 20 kHz most samples are never seen: a topic's sample is decoded on arrival only when it is
  // the first of its kSeriesDtS bucket of log time (the plots' resolution; log time = sim time, in
  // the header, so this costs no parsing), and otherwise kept undecoded until the next frame, when
  // the newest one is decoded. Fault events are all decoded.
  const kEveryOne = new Set(['auv_FaultCommand']);
  const pending = new Map();   // topic → the newest undecoded sample {bytes, logT}
  const lastBucket = new Map();  // topic → log-time bucket of its last decoded sample
  const decoder = new TextDecoder();
  function decode(topic, bytes, logT) {
    try {
      handlers[topic](JSON.parse(decoder.decode(bytes)), logT);
    } catch (e) {
      ++counters.bad;
      counters.lastBad = `${topic}: ${e.message}`;
    }
  }
  function onMessageData(buffer) {
    const view = new DataView(buffer);
    if (view.byteLength < 13 || view.getUint8(0) !== 0x01) return;  // other binary ops (time, …) are not used
    const sub = subs.get(view.getUint32(1, true));
    if (!sub) return;
    const logT = Number(view.getBigUint64(5, true)) / 1e9;
    const bytes = new Uint8Array(buffer, 13);
    ++counters.messages;
    counters.lastMessageMs = performance.now();
    if (!kEveryOne.has(sub.topic)) {
      const bucket = Math.floor(logT / kSeriesDtS);
      if (bucket === lastBucket.get(sub.topic)) { pending.set(sub.topic, {bytes, logT}); return; }
      lastBucket.set(sub.topic, bucket);
      pending.delete(sub.topic);
    }
    decode(sub.topic, bytes, logT);
  }
  /// Decodes the newest held-back sample of each topic (once per frame).
  function flushPending() {
    for (const [topic, m] of pending) decode(topic, m.bytes, m.logT);
    pending.clear();
  }

  // ---------------------------------------------------------------------------------------------
  // The connection (reconnects every second; resubscribes on every advertise)

  let socket = null;
  let sessionId;                                  // undefined until a first serverInfo
  const channels = new Map();                     // channel id → channel
  const subs = new Map();                         // subscription id → {channelId, topic}
  let nextSubId = 1;
  let canPublish = false;
  let advertisedOn = null;                        // the socket our client channel was advertised on

  function setState(state, text) {
    body.dataset.state = state;
    $('conn').textContent = text;
  }
  function connect() {
    setState(body.dataset.state === 'disconnected' ? 'disconnected' : 'connecting',
             body.dataset.state === 'disconnected' ? 'disconnected — retrying' : 'connecting…');
    const ws = new WebSocket(`ws://${location.host}/`, [kSubprotocol]);
    ws.binaryType = 'arraybuffer';
    socket = ws;
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') onJson(ws, ev.data); else onMessageData(ev.data);
    };
    ws.onclose = () => {
      if (socket !== ws) return;
      socket = null; channels.clear(); subs.clear(); canPublish = false;
      setState('disconnected', 'disconnected — retrying');
      renderFaultButtons();
      setTimeout(connect, kReconnectMs);
    };
    ws.onerror = () => {};  // onclose follows and retries
  }
  function send(ws, op) { if (ws.readyState === WebSocket.OPEN) ws.send(JSON.stringify(op)); }

  function onJson(ws, text) {
    let m;
    try { m = JSON.parse(text); } catch (e) { ++counters.bad; counters.lastBad = 'bad JSON op'; return; }
    switch (m.op) {
      case 'serverInfo': onServerInfo(ws, m); break;
      case 'advertise': {
        const wanted = [], dropped = [];
        for (const ch of m.channels || []) {
          channels.set(ch.id, ch);
          // Advertised again without an unadvertise: the same topic keeps its subscription (the
          // server would refuse a second one), another topic replaces it.
          const held = [...subs].find(([, s]) => s.channelId === ch.id);
          if (held && held[1].topic === ch.topic) continue;
          if (held) { subs.delete(held[0]); dropped.push(held[0]); }
          if (kTopics.includes(ch.topic)) {
            const id = nextSubId++;
            subs.set(id, {channelId: ch.id, topic: ch.topic});
            wanted.push({id, channelId: ch.id});
          }
        }
        if (dropped.length) send(ws, {op: 'unsubscribe', subscriptionIds: dropped});
        if (wanted.length) send(ws, {op: 'subscribe', subscriptions: wanted});
        break;
      }
      case 'unadvertise':
        for (const id of m.channelIds || []) {
          channels.delete(id);
          for (const [sid, s] of subs) if (s.channelId === id) subs.delete(sid);
        }
        break;
      case 'status': onStatus(m); break;
      default: break;  // ops this page does not use
    }
  }

  function parseJsonMeta(text, fallback) {
    try { return text === undefined ? fallback : JSON.parse(text); } catch (e) { return fallback; }
  }
  function numberMeta(text, fallback) {
    const x = Number(text);
    return text !== undefined && Number.isFinite(x) && x > 0 ? x : fallback;
  }
  function onServerInfo(ws, m) {
    if (m.sessionId === undefined || m.sessionId !== sessionId) resetData();  // another server or run
    sessionId = m.sessionId;
    const md = m.metadata || {};
    meta.vehicleId = md['auv.vehicle_id'] ?? null;
    meta.mode = md['auv.mode'] ?? null;
    meta.thrustLimit = numberMeta(md['auv.thrust_limit_n'], 150);
    meta.poseBand = numberMeta(md['auv.pose_band'], 0.01);
    meta.velBand = numberMeta(md['auv.velocity_band'], 0.01);
    meta.alarmBits = parseJsonMeta(md['auv.alarm_bits'], {});
    const faults = parseJsonMeta(md['auv.faults'], []);
    meta.faults = Array.isArray(faults) ? faults.filter((f) => f && typeof f.name === 'string') : [];
    $('vehicle').textContent = meta.vehicleId ?? '–';
    $('mode').textContent = meta.mode ?? '–';
    $('server').textContent = m.name || '–';
    canPublish = Array.isArray(m.capabilities) && m.capabilities.includes('clientPublish');
    if (canPublish && advertisedOn !== ws) {  // serverInfo may come again on one connection (new metadata)
      advertisedOn = ws;
      send(ws, {op: 'advertise', channels: [{id: kFaultChannelId, topic: kFaultTopic, encoding: 'json',
                                             schemaName: 'auv_msgs::FaultRequest'}]});
    }
    renderFaultButtons();
    if (body.dataset.state !== 'live') setState('no-data', 'connected, no data yet');
  }

  // ---------------------------------------------------------------------------------------------
  // Fault injection: one button per shipped fault, an in-page confirmation, the server's reply

  let pendingFault = null;    // the fault the confirmation dialog is asking about
  let awaitingReply = false;  // a request was sent and its status has not come yet
  function renderFaultButtons() {
    const box = $('fault-buttons');
    box.textContent = '';
    for (const f of meta.faults) {
      const b = document.createElement('button');
      b.type = 'button';
      b.className = 'fault-button';
      b.dataset.fault = f.name;
      b.disabled = !canPublish;
      b.textContent = f.name;
      const d = document.createElement('span');
      d.className = 'desc';
      d.textContent = f.description || '';
      b.appendChild(d);
      b.addEventListener('click', () => askFault(f));
      box.appendChild(b);
    }
    $('p-faults').dataset.hasData = meta.faults.length > 0 ? 'true' : 'false';
    if (meta.faults.length > 0 && !canPublish && socket) showFaultStatus(1, 'the server does not accept client publications');
  }
  function askFault(f) {
    pendingFault = f.name;
    $('confirm-text').textContent = `Inject ${f.name}?`;
    $('confirm-detail').textContent = f.description || '';
    $('confirm').hidden = false;
    $('confirm-ok').focus();
  }
  function closeConfirm() { $('confirm').hidden = true; pendingFault = null; }
  $('confirm-cancel').addEventListener('click', closeConfirm);
  $('confirm-ok').addEventListener('click', () => {
    const name = pendingFault;
    closeConfirm();
    if (name === null) return;
    if (!socket || socket.readyState !== WebSocket.OPEN || !canPublish) {
      showFaultStatus(2, `fault ${name} not sent: not connected to a server that accepts it`);
      return;
    }
    const payload = new TextEncoder().encode(JSON.stringify({fault: name}));
    const frame = new Uint8Array(5 + payload.length);
    frame[0] = 0x01;
    new DataView(frame.buffer).setUint32(1, kFaultChannelId, true);
    frame.set(payload, 5);
    socket.send(frame);
    showFaultStatus(1, `fault ${name} requested, waiting for the server…`);
    body.dataset.faultStatus = '';
    awaitingReply = true;
  });
  document.addEventListener('keydown', (ev) => { if (ev.key === 'Escape' && !$('confirm').hidden) closeConfirm(); });

  function showFaultStatus(level, text) {
    const el = $('fault-status');
    el.textContent = text;
    el.dataset.level = String(level);
  }
  function onStatus(m) {
    const text = String(m.message ?? '');
    const level = Number(m.level);
    // Fault replies, and every error, go to the fault panel; the body attribute holds the reply.
    // The first fault status or error after a request is its reply (body attributes for tests).
    if (text.startsWith('fault ') || level === 2) {
      showFaultStatus(level, text);
      if (awaitingReply) {
        awaitingReply = false;
        body.dataset.faultStatus = text;
        body.dataset.faultLevel = String(level);
      }
    }
  }

  // ---------------------------------------------------------------------------------------------
  // Plot helpers (canvas 2D)

  /// Fits the canvas backing store to its CSS size; returns the context in CSS pixels.
  function prepare(canvas) {
    const dpr = window.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(canvas.clientHeight * dpr));
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    const ctx = canvas.getContext('2d');
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.clearRect(0, 0, canvas.clientWidth, canvas.clientHeight);
    ctx.font = '11px system-ui, sans-serif';
    ctx.lineWidth = 1;
    return {ctx, w: canvas.clientWidth, h: canvas.clientHeight};
  }
  /// About n round tick values covering [lo, hi].
  function ticks(lo, hi, n) {
    const span = hi - lo;
    if (!(span > 0)) return [lo];
    const raw = span / n, mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const step = [1, 2, 5, 10].map((s) => s * mag).find((s) => s >= raw) || 10 * mag;
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    return out;
  }
  function fmt(v) {
    const a = Math.abs(v);
    if (a === 0) return '0';
    if (a >= 1000 || a < 0.001) return v.toExponential(1);
    return String(Number(v.toPrecision(3)));
  }
  /// A frame with axes: r = {x, y, w, h}; maps data (xr, yr ranges) to pixels.
  function axes(ctx, r, xr, yr, opt = {}) {
    const X = (x) => r.x + (x - xr[0]) / (xr[1] - xr[0]) * r.w;
    const Y = opt.yDown ? (y) => r.y + (y - yr[0]) / (yr[1] - yr[0]) * r.h : (y) => r.y + r.h - (y - yr[0]) / (yr[1] - yr[0]) * r.h;
    ctx.strokeStyle = C.grid; ctx.fillStyle = C.dim;
    ctx.textAlign = 'right'; ctx.textBaseline = 'middle';
    for (const v of ticks(yr[0], yr[1], opt.yTicks || 4)) {
      const y = Y(v);
      ctx.beginPath(); ctx.moveTo(r.x, y); ctx.lineTo(r.x + r.w, y); ctx.stroke();
      ctx.fillText(fmt(v), r.x - 3, y);
    }
    ctx.textAlign = 'center'; ctx.textBaseline = 'top';
    for (const v of ticks(xr[0], xr[1], opt.xTicks || 5)) {
      const x = X(v);
      ctx.beginPath(); ctx.moveTo(x, r.y); ctx.lineTo(x, r.y + r.h); ctx.stroke();
      if (opt.xTickLabels !== false) ctx.fillText(fmt(v), x, r.y + r.h + 2);
    }
    ctx.strokeStyle = '#3d4b5a'; ctx.strokeRect(r.x, r.y, r.w, r.h);
    ctx.fillStyle = C.fg;
    if (opt.xLabel) { ctx.textAlign = 'center'; ctx.textBaseline = 'bottom'; ctx.fillText(opt.xLabel, r.x + r.w / 2, r.y + r.h + 28); }
    if (opt.yLabel) {
      ctx.save(); ctx.translate(r.x - 36, r.y + r.h / 2); ctx.rotate(-Math.PI / 2);
      ctx.textAlign = 'center'; ctx.textBaseline = 'middle'; ctx.fillText(opt.yLabel, 0, 0); ctx.restore();
    }
    if (opt.title) { ctx.textAlign = 'left'; ctx.textBaseline = 'bottom'; ctx.fillText(opt.title, r.x + 2, r.y - 2); }
    return {X, Y};
  }
  /// A polyline through points i0..n-1 of xs/ys (accessors), clipped to r, at most ~2 points per pixel.
  function polyline(ctx, r, n, xAt, yAt, map, color, dash) {
    if (n < 1) return;
    ctx.save();
    ctx.beginPath(); ctx.rect(r.x, r.y, r.w, r.h); ctx.clip();
    ctx.strokeStyle = color; ctx.lineWidth = 1.5; ctx.setLineDash(dash || []);
    const step = Math.max(1, Math.floor(n / (2 * r.w)));
    ctx.beginPath();
    for (let i = 0; i < n; i += step) {
      const x = map.X(xAt(i)), y = map.Y(yAt(i));
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    }
    ctx.lineTo(map.X(xAt(n - 1)), map.Y(yAt(n - 1)));
    ctx.stroke();
    ctx.restore();
  }
  function legend(ctx, x, y, items) {
    ctx.textAlign = 'left'; ctx.textBaseline = 'middle';
    for (const [label, color, dash] of items) {
      ctx.strokeStyle = color; ctx.lineWidth = 2; ctx.setLineDash(dash || []);
      ctx.beginPath(); ctx.moveTo(x, y); ctx.lineTo(x + 18, y); ctx.stroke();
      ctx.setLineDash([]); ctx.lineWidth = 1;
      ctx.fillStyle = C.fg; ctx.fillText(label, x + 22, y);
      x += 30 + ctx.measureText(label).width;
    }
  }
  /// Range of the data, padded; at least [-floor, floor] around it when symmetric.
  function range(lo, hi, minSpan) {
    if (!Number.isFinite(lo) || !Number.isFinite(hi)) return [-1, 1];
    const span = Math.max(hi - lo, minSpan);
    const mid = (hi + lo) / 2;
    return [mid - span * 0.55, mid + span * 0.55];
  }

  // ---------------------------------------------------------------------------------------------
  // Panels

  function drawPath(p) {
    const {ctx, w, h} = prepare(p.canvas);
    const a = data.actual, d = data.desired;
    if (a.n === 0) return false;
    const proj = [[0, 1, 'x (m, north)', 'y (m, east)', 'x–y (top view)'], [0, 2, 'x (m, north)', 'z (m, down)', 'x–z (side view)'],
                  [1, 2, 'y (m, east)', 'z (m, down)', 'y–z (front view)']];
    const cw = w / 3;
    proj.forEach(([i, j, xl, yl, title], k) => {
      const r = {x: k * cw + 50, y: 18, w: cw - 66, h: h - 18 - 58};
      let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
      for (const tr of [a, d]) {
        for (let n = 0; n < tr.n; ++n) {
          x0 = Math.min(x0, tr.v[i][n]); x1 = Math.max(x1, tr.v[i][n]);
          y0 = Math.min(y0, tr.v[j][n]); y1 = Math.max(y1, tr.v[j][n]);
        }
      }
      // One metre per pixel on both axes (equal aspect), so a circle looks like one.
      const scale = Math.max((x1 - x0 + 1e-3) / r.w, (y1 - y0 + 1e-3) / r.h) * 1.1;
      const xr = [(x0 + x1) / 2 - scale * r.w / 2, (x0 + x1) / 2 + scale * r.w / 2];
      const yr = [(y0 + y1) / 2 - scale * r.h / 2, (y0 + y1) / 2 + scale * r.h / 2];
      const map = axes(ctx, r, xr, yr, {xLabel: xl, yLabel: yl, title, yDown: j === 2});
      // Desired on top, dashed: once the errors are small the two lines coincide.
      polyline(ctx, r, a.n, (n) => a.v[i][n], (n) => a.v[j][n], map, kActualColor);
      polyline(ctx, r, d.n, (n) => d.v[i][n], (n) => d.v[j][n], map, kDesiredColor, [5, 4]);
      const last = a.n - 1;
      ctx.fillStyle = kActualColor;
      ctx.beginPath(); ctx.arc(map.X(a.v[i][last]), map.Y(a.v[j][last]), 3.5, 0, 2 * Math.PI); ctx.fill();
    });
    legend(ctx, 50, h - 10, [['desired η_d', kDesiredColor, [5, 4]], ['actual η', kActualColor], [`${a.n} points, t = ${a.t[a.n - 1].toFixed(1)} s`, 'transparent']]);
    body.dataset.pathPoints = String(a.n);
    return true;
  }

  /// The samples of the last kWindowS of a ring: the index of the first and the time axis, which
  /// starts at the first sample until the run is longer than the window, then scrolls.
  function lastWindow(ring) {
    const tEnd = ring.t[ring.at(ring.n - 1)];
    let first = 0;
    while (first < ring.n && ring.t[ring.at(first)] < tEnd - kWindowS) ++first;
    const t0 = Math.max(ring.t[ring.at(first)], tEnd - kWindowS);
    return {first, xr: [t0, t0 + kWindowS]};
  }

  /// Six small plots of a window ring against ±band.
  function drawErrors(p, ring, names, band) {
    const {ctx, w, h} = prepare(p.canvas);
    if (ring.n === 0) return false;
    const {first, xr} = lastWindow(ring);
    const cols = 2, rows = 3, cw = w / cols, rh = (h - 24) / rows;
    const n = ring.n - first;
    for (let k = 0; k < 6; ++k) {
      const col = k < 3 ? 0 : 1, row = k % 3;
      const r = {x: col * cw + 46, y: row * rh + 14, w: cw - 56, h: rh - 30};
      const v = ring.v[k];
      let lo = Infinity, hi = -Infinity;
      for (let i = first; i < ring.n; ++i) { const y = v[ring.at(i)]; lo = Math.min(lo, y); hi = Math.max(hi, y); }
      const yr = range(Math.min(lo, -band), Math.max(hi, band), 3 * band);
      const map = axes(ctx, r, xr, yr, {title: names[k], yTicks: 4, xTickLabels: row === rows - 1});
      ctx.fillStyle = C.band;
      const bt = Math.max(map.Y(band), r.y), bb = Math.min(map.Y(-band), r.y + r.h);
      if (bb > bt) ctx.fillRect(r.x, bt, r.w, bb - bt);
      ctx.strokeStyle = C.bandLine; ctx.setLineDash([3, 3]);
      for (const b of [band, -band]) { const y = map.Y(b); if (y >= r.y && y <= r.y + r.h) { ctx.beginPath(); ctx.moveTo(r.x, y); ctx.lineTo(r.x + r.w, y); ctx.stroke(); } }
      ctx.setLineDash([]);
      polyline(ctx, r, n, (i) => ring.t[ring.at(first + i)], (i) => v[ring.at(first + i)], map, kColors[k]);
      const now = v[ring.at(ring.n - 1)];
      ctx.fillStyle = Math.abs(now) > band ? C.warn : C.fg; ctx.textAlign = 'right'; ctx.textBaseline = 'bottom';
      ctx.fillText(fmt(now), r.x + r.w - 2, r.y - 2);
    }
    ctx.fillStyle = C.dim; ctx.textAlign = 'center'; ctx.textBaseline = 'bottom';
    ctx.fillText(`sim time (s)   ·   shaded: ±band ${fmt(band)}`, w / 2, h - 2);
    return true;
  }

  function drawThrusters(p) {
    const {ctx, w, h} = prepare(p.canvas);
    const thr = data.thr;
    if (!thr && !data.ehat) return false;
    const lim = meta.thrustLimit;
    const r = {x: 56, y: 18, w: w - 70, h: h - 18 - 92};
    const map = axes(ctx, r, [0, kThrusters], [-lim * 1.1, lim * 1.1], {yLabel: 'thrust (N)', yTicks: 4, xTicks: 0, xTickLabels: false});
    ctx.strokeStyle = C.bad; ctx.setLineDash([6, 3]);
    for (const b of [lim, -lim]) { ctx.beginPath(); ctx.moveTo(r.x, map.Y(b)); ctx.lineTo(r.x + r.w, map.Y(b)); ctx.stroke(); }
    ctx.setLineDash([]);
    ctx.fillStyle = C.bad; ctx.textAlign = 'left'; ctx.textBaseline = 'bottom';
    ctx.fillText(`±${fmt(lim)} N limit`, r.x + 4, map.Y(lim) - 1);
    const cw = r.w / kThrusters;
    const gy = r.y + r.h + 22;      // effectiveness gauges
    for (let i = 0; i < kThrusters; ++i) {
      const cx = r.x + (i + 0.5) * cw, bw = Math.min(cw * 0.45, 40);
      if (thr && thr.commanded) {
        const u = thr.commanded[i];
        const y0 = map.Y(0), y1 = map.Y(Math.max(-lim * 1.1, Math.min(lim * 1.1, u)));
        const sat = thr.saturated && thr.saturated[i];
        ctx.fillStyle = sat ? C.bad : kActualColor;
        ctx.fillRect(cx - bw / 2, Math.min(y0, y1), bw, Math.max(1, Math.abs(y1 - y0)));
        if (thr.applied) {
          const ya = map.Y(Math.max(-lim * 1.1, Math.min(lim * 1.1, thr.applied[i])));
          ctx.strokeStyle = C.warn; ctx.lineWidth = 2;
          ctx.beginPath(); ctx.moveTo(cx - bw / 2 - 4, ya); ctx.lineTo(cx + bw / 2 + 4, ya); ctx.stroke(); ctx.lineWidth = 1;
        }
        ctx.fillStyle = C.fg; ctx.textAlign = 'center'; ctx.textBaseline = 'bottom';
        ctx.fillText(u.toFixed(1), cx, r.y - 2);
      }
      ctx.fillStyle = C.fg; ctx.textAlign = 'center'; ctx.textBaseline = 'top';
      const dead = thr && thr.alive && thr.alive[i] === false, code = thr && thr.fault ? thr.fault[i] : 0;
      ctx.fillText(`T${i + 1}${dead ? ' dead' : ''}${code ? ` fault ${code}` : ''}`, cx, r.y + r.h + 3);
      gauge(ctx, cx - cw * 0.4, gy, cw * 0.8, 'Ê', data.ehat ? data.ehat[i] : null, '#7fc97f');
      gauge(ctx, cx - cw * 0.4, gy + 30, cw * 0.8, 'true', thr && thr.effTrue ? thr.effTrue[i] : null, C.dim);
    }
    const items = [['commanded', kActualColor], ['saturated', C.bad]];
    if (thr && thr.applied) items.push(['applied (true)', C.warn]);
    legend(ctx, r.x, h - 8, items);
    ctx.fillStyle = C.dim; ctx.textAlign = 'right'; ctx.textBaseline = 'middle';
    const src = !thr ? 'no thrust data yet' : thr.from === 'status' ? 'from ThrusterStatus' : 'from ThrusterCommand';
    const extra = thr ? [thr.modeStatus, thr.device, thr.failsafe ? 'FAILSAFE' : ''].filter(Boolean).join(' · ') : '';
    ctx.fillText(`${src}${extra ? ' · ' + extra : ''} · effectiveness 0…1`, w - 4, h - 8);
    return true;
  }
  function gauge(ctx, x, y, w, label, v, color) {
    const lw = 30;
    ctx.fillStyle = C.dim; ctx.textAlign = 'left'; ctx.textBaseline = 'middle';
    ctx.fillText(label, x, y + 6);
    ctx.strokeStyle = C.grid; ctx.strokeRect(x + lw, y, w - lw, 12);
    if (v === null || v === undefined) {
      ctx.fillText('–', x + lw + 4, y + 6);
      return;
    }
    ctx.fillStyle = color; ctx.fillRect(x + lw, y, (w - lw) * Math.max(0, Math.min(1, v)), 12);
    ctx.fillStyle = C.fg; ctx.textAlign = 'right';
    ctx.fillText(v.toFixed(2), x + w - 2, y + 6 + 14);
  }

  function drawTrailPlot(p, tr, k, yLabel, color) {
    const {ctx, w, h} = prepare(p.canvas);
    if (tr.n === 0) return false;
    const r = {x: 56, y: 16, w: w - 70, h: h - 16 - 34};
    let lo = Infinity, hi = -Infinity;
    for (const y of tr.v[k]) { lo = Math.min(lo, y); hi = Math.max(hi, y); }
    const xr = [tr.t[0], Math.max(tr.t[tr.n - 1], tr.t[0] + 1)];
    const map = axes(ctx, r, xr, range(lo, hi, Math.max(Math.abs(hi) * 0.1, 1e-3)), {xLabel: 'sim time (s)', yLabel});
    polyline(ctx, r, tr.n, (i) => tr.t[i], (i) => tr.v[k][i], map, color);
    ctx.fillStyle = C.fg; ctx.textAlign = 'right'; ctx.textBaseline = 'bottom';
    ctx.fillText(`now ${fmt(tr.v[k][tr.n - 1])}`, r.x + r.w - 2, r.y - 2);
    return true;
  }

  const ms = (ns) => (typeof ns === 'number' ? `${(ns / 1e6).toFixed(3)} ms` : '–');
  const num = (x) => (x === undefined || x === null ? '–' : String(x));
  function drawTiming(p) {
    const m = data.timing;
    if (!m) { prepare(p.canvas); return false; }
    $('t-mean').textContent = ms(m.period_mean_ns);
    $('t-max').textContent = ms(m.period_max_ns);
    $('t-jitter').textContent = ms(m.period_jitter_ns);
    $('t-compute').textContent = ms(m.compute_time_ns);
    $('t-misses').textContent = num(m.deadline_misses);
    $('t-overruns').textContent = num(m.loop_overruns);
    $('t-rejected').textContent = `${num(m.stale_rejected)} / ${num(m.nonfinite_rejected)} / ${num(m.source_rejected)}${m.zero_thrust_failsafe ? ' · zero-thrust failsafe' : ''}`;
    const {ctx, w, h} = prepare(p.canvas);
    const ring = data.period;
    if (ring.n === 0) return true;
    const r = {x: 56, y: 14, w: w - 70, h: h - 14 - 30};
    const {first, xr} = lastWindow(ring);
    let hi = 0;
    for (let i = first; i < ring.n; ++i) hi = Math.max(hi, ring.v[0][ring.at(i)]);
    const map = axes(ctx, r, xr, [0, Math.max(hi * 1.2, 1e-3)], {yLabel: 'ms', yTicks: 3});
    const n = ring.n - first;
    polyline(ctx, r, n, (i) => ring.t[ring.at(first + i)], (i) => ring.v[1][ring.at(first + i)], map, '#7fc97f');
    polyline(ctx, r, n, (i) => ring.t[ring.at(first + i)], (i) => ring.v[0][ring.at(first + i)], map, C.warn);
    legend(ctx, r.x, h - 6, [['period max (ms)', C.warn], ['period mean (ms)', '#7fc97f'], ['against sim time (s)', 'transparent']]);
    return true;
  }

  function lamp(id, v) { $(id).dataset.alive = v === true ? 'true' : v === false ? 'false' : ''; }
  function drawHealth() {
    const m = data.health;
    if (!m) {
      for (const id of ['l-controller', 'l-plant', 'l-faults']) lamp(id, null);
      for (const id of ['h-misses', 'h-alarms', 'h-message']) $(id).textContent = '–';
    } else {
      lamp('l-controller', m.controller_alive); lamp('l-plant', m.plant_alive); lamp('l-faults', m.faults_alive);
      $('h-misses').textContent = num(m.deadline_misses);
      const box = $('h-alarms');
      box.textContent = '';
      const bits = Number(m.alarms) >>> 0;
      if (bits === 0) box.textContent = 'none';
      for (let b = 0; b < 32; ++b) {
        const v = (1 << b) >>> 0;
        if (!(bits & v)) continue;
        const s = document.createElement('span');
        s.className = 'alarm';
        s.textContent = meta.alarmBits[String(v)] || `bit 0x${v.toString(16)}`;
        box.appendChild(s);
      }
      $('h-message').textContent = m.message ? String(m.message) : '–';
    }
    const f = data.faultEvent;
    const who = f && (f.thruster === 0 ? 'all thrusters' : `T${f.thruster}`);
    $('h-fault-event').textContent = !f ? '–'
      : `#${f.event_id} ${f.kind} ${who} value ${fmt(Number(f.value))} from ${fmt(Number(f.start_s))} s${f.announced ? '' : ' (silent)'}`;
    return Boolean(m || f);
  }

  // ---------------------------------------------------------------------------------------------
  // The frame loop: redraw what changed, at most once per animation frame

  const draw = {
    path: drawPath,
    pose: (p) => drawErrors(p, data.pose, kPoseNames, meta.poseBand),
    vel: (p) => drawErrors(p, data.vel, kVelNames, meta.velBand),
    thr: drawThrusters,
    beta: (p) => drawTrailPlot(p, data.beta, 0, 'β̂', '#e377c2'),
    timing: drawTiming,
    health: drawHealth,
  };
  let lastW = 0;
  let drawMs = 0;  // mean drawing time of the frames that drew (ms), for tests and the curious
  let lastFrameMs = -Infinity;
  function frame() {
    const t0 = performance.now();
    if (t0 - lastFrameMs < kFrameMs) { requestAnimationFrame(frame); return; }
    lastFrameMs = t0;
    flushPending();
    const resized = window.innerWidth !== lastW;
    lastW = window.innerWidth;
    let any = false;
    for (const p of panels) {
      if (!p.dirty && !resized) continue;
      const had = p.dirty && p.has;
      p.dirty = false;
      const drawn = draw[p.name](p) === true;
      p.el.dataset.hasData = drawn ? 'true' : 'false';
      if (had && drawn) { p.el.dataset.updates = String(++p.updates); any = true; }
    }
    if (any) {
      drawMs += (performance.now() - t0 - drawMs) * 0.05;
      body.dataset.drawMs = drawMs.toFixed(2);
      body.dataset.pathUpdates = panel.path.updates;
      body.dataset.thrusterUpdates = panel.thr.updates;
      body.dataset.messages = counters.messages;
    }
    if (data.newestSim !== null) {
      body.dataset.lastSimTime = String(data.newestSim);
      $('simtime').textContent = `${data.newestSim.toFixed(2)} s`;
    } else {
      body.dataset.lastSimTime = '';
      $('simtime').textContent = '–';
    }
    if (!data.actual.n) body.dataset.pathPoints = '0';
    if (socket && socket.readyState === WebSocket.OPEN && body.dataset.state !== 'connecting') {
      const has = panels.some((p) => p.has);
      if (has && body.dataset.state !== 'live') setState('live', 'live');
      if (!has && body.dataset.state !== 'no-data') setState('no-data', 'connected, no data yet');
      const quiet = has && performance.now() - counters.lastMessageMs > kStaleMs;
      $('stale').hidden = !quiet;
      if (quiet) $('stale').textContent = `no message for ${((performance.now() - counters.lastMessageMs) / 1000).toFixed(0)} s`;
    } else {
      $('stale').hidden = true;
    }
    body.dataset.badMessages = counters.bad;
    $('bad').hidden = counters.bad === 0;
    if (counters.bad) $('bad').textContent = `${counters.bad} undecodable messages (last: ${counters.lastBad})`;
    requestAnimationFrame(frame);
  }

  for (const el of document.querySelectorAll('.win')) el.textContent = String(kWindowS);
  resetData();
  connect();
  requestAnimationFrame(frame);
})();
