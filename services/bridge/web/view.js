// gustguard's live view: a Foxglove WebSocket client (foxglove.websocket.v1, JSON messages) of
// the bridge that served this page, drawing the newest WINDOW_S seconds of simulated time with
// uPlot. window.ggView holds what the browser test reads: message counts, points on each chart
// and the latency from a state's publication to its drawing on the pitch chart.
"use strict";
(function () {
  const WINDOW_S = 10;  // [s] of simulated time shown
  // What the page asks the bridge for (subscription fields gustguard_max_rate_hz and
  // gustguard_max_age_ms, foxglove_server.hpp): the plant's 1 kHz states at 250 Hz, still four
  // points per pixel of a chart (decoding and drawing every one cost a loaded machine more than
  // the millisecond between two, and a backlog of them became seconds of delay); the newest plan
  // 20 times a second (only its first step is drawn); and nothing that waited in the bridge
  // longer than MAX_AGE_MS: a live view shows the newest sample, not a queue of old ones.
  const RATE_HZ = { "gustguard/state": 250, "gustguard/plan": 20 };
  const MAX_AGE_MS = 100;
  const REDRAW_MS = 100;  // [ms] between two redraws: the time between them goes to the messages
  const LIMIT_DEG = 20;  // nominal |alpha| limit (libs/nmpc tightened_bounds.hpp: limit_rad)
  const DEG = 180 / Math.PI;
  const WANTED = ["gustguard/state", "gustguard/plan", "gustguard/command", "gustguard/bound"];
  const STATES = ["starting", "ready", "running", "finished", "failed"];
  const view = (window.ggView = {
    counts: {}, points: {}, latencies_ms: [], arrival_ms: [], draw_ms: [], connected: false,
    charts: {},
  });

  // Columns of one chart: x (simulated time [s]) and its series, appended row by row.
  class Cols {
    constructor(n) { this.c = Array.from({ length: n }, () => []); this.dirty = false; }
    push(row) { row.forEach((v, i) => this.c[i].push(v)); this.dirty = true; }
    trim() {
      const x = this.c[0];
      if (x.length === 0) return;
      const t0 = x[x.length - 1] - WINDOW_S;
      let k = 0;
      while (k < x.length && x[k] < t0) ++k;
      if (k > 0) this.c.forEach((a) => a.splice(0, k));
    }
    clear() { this.c.forEach((a) => (a.length = 0)); this.dirty = true; }
  }
  const data = {
    pitch: new Cols(6), plunge: new Cols(2), flap: new Cols(3), plan: new Cols(3), wbar: new Cols(2),
  };
  // The newest plan and indi status, carried onto the rows of the faster topics. A plan is a
  // JSON object of about 300 numbers, 100 of them a second: only the newest is decoded, at most
  // every PLAN_DECODE_MS, when a row needs it (decoding each cost the page more than the rest).
  const PLAN_DECODE_MS = 50;
  let planBytes = null, planDecodedAt = 0;
  const decodePlan = () => {
    const now = performance.now();
    if (planBytes && (plan === null || now - planDecodedAt >= PLAN_DECODE_MS)) {
      plan = JSON.parse(new TextDecoder().decode(planBytes));
      planBytes = null;
      planDecodedAt = now;
    }
  };
  let plan = null, indiMisses = null, lastSeq = -1, newestStateMs = 0, drawnStateMs = 0;
  const status = {};
  const decoder = new TextDecoder();

  if (typeof uPlot === "undefined") {
    document.getElementById("missing").hidden = false;
    return;
  }
  const width = () => Math.max(400, document.querySelector("main").clientWidth - 20);
  const axes = (label) => [{ label: "t [s]" }, { label }];
  const mk = (id, key, series, extra = {}) => {
    const u = new uPlot({
      width: width(), height: 170, scales: { x: { time: false } }, legend: { live: false },
      series: [{ label: "t [s]" }, ...series], axes: axes(""), ...extra,
    }, data[key].c, document.getElementById(id));
    view.charts[key] = u;
    return u;
  };
  mk("c-pitch", "pitch", [
    { label: "alpha", stroke: "#1f5fbf", width: 1.5 },
    { label: "+20 deg", stroke: "#b00020", dash: [6, 4] },
    { label: "-20 deg", stroke: "#b00020", dash: [6, 4] },
    { label: "tightened hi", stroke: "#e08a00", width: 2, dash: [2, 3] },
    { label: "tightened lo", stroke: "#e08a00", width: 2, dash: [2, 3] },
  ], {
    hooks: {
      draw: [() => {
        if (drawnStateMs > 0) {
          // Publication (the sample's stamp, CLOCK_REALTIME) to this drawing, on one host.
          const now = performance.timeOrigin + performance.now();
          view.latencies_ms.push(now - drawnStateMs);
          if (view.latencies_ms.length > 20000) view.latencies_ms.splice(0, 10000);
          drawnStateMs = 0;
        }
      }],
    },
  });
  mk("c-plunge", "plunge", [{ label: "h", stroke: "#1f5fbf", width: 1.5 }]);
  mk("c-flap", "flap", [
    { label: "beta_c", stroke: "#1f5fbf", width: 1.5 },
    { label: "plan u*_0", stroke: "#2a9d5b" },
  ]);
  mk("c-plan", "plan", [
    { label: "plan age [ticks]", stroke: "#1f5fbf", width: 1.5 },
    { label: "plan deadline misses", stroke: "#b00020", scale: "misses" },
  ], { axes: [{ label: "t [s]" }, { label: "age" }, { side: 1, scale: "misses", label: "misses" }] });
  mk("c-wbar", "wbar", [{ label: "wbar", stroke: "#8e44ad", width: 1.5 }]);

  function onMessage(topic, logMs, bytes) {
    view.counts[topic] = (view.counts[topic] || 0) + 1;
    if (topic === "gustguard/plan") {
      planBytes = bytes;
      return;
    }
    const m = JSON.parse(decoder.decode(bytes));
    const t = m.sim_time_s;
    switch (topic) {
      case "gustguard/state":
        if (m.seq < lastSeq) Object.values(data).forEach((d) => d.clear());  // a new run
        lastSeq = m.seq;
        decodePlan();
        data.pitch.push([t, m.alpha * DEG, LIMIT_DEG, -LIMIT_DEG,
                         plan ? plan.alpha_hi_1 * DEG : null, plan ? plan.alpha_lo_1 * DEG : null]);
        data.plunge.push([t, m.h * 1000]);
        newestStateMs = logMs;
        // Publication to this handler, every 12th state drawn: what of the latency is delivery.
        if (view.counts[topic] % 12 === 0) {
          view.arrival_ms.push(performance.timeOrigin + performance.now() - logMs);
          if (view.arrival_ms.length > 20000) view.arrival_ms.splice(0, 10000);
        }
        break;
      case "gustguard/command":
        decodePlan();
        data.flap.push([t, m.beta_c * DEG, plan ? plan.u_0 * DEG : null]);
        data.plan.push([t, m.plan_age, indiMisses]);
        break;
      case "gustguard/bound":
        data.wbar.push([t, m.wbar]);
        break;
      default:
        if (topic.startsWith("gustguard/status/")) {
          const svc = topic.slice("gustguard/status/".length);
          status[svc] = { m, at: Date.now() };
          if (svc === "indi") indiMisses = m.plan_deadline_misses;
        }
    }
  }

  let lastDraw = 0;
  function frame(now) {
    requestAnimationFrame(frame);
    if (now - lastDraw < REDRAW_MS) return;
    lastDraw = now;
    const t0 = performance.now();
    let drew = false;
    for (const [k, d] of Object.entries(data)) {
      if (!d.dirty) continue;
      d.trim();
      d.dirty = false;
      if (k === "pitch") drawnStateMs = newestStateMs;
      view.charts[k].setData(d.c);
      view.points[k] = d.c[0].length;
      drew = true;
    }
    if (drew) view.draw_ms.push(performance.now() - t0);
    if (view.draw_ms.length > 20000) view.draw_ms.splice(0, 10000);
  }
  requestAnimationFrame(frame);

  function statusTable() {
    const body = document.querySelector("#status tbody");
    body.replaceChildren(...Object.keys(status).sort().map((svc) => {
      const { m, at } = status[svc];
      const extra = svc === "indi" ? `plan deadline misses ${m.plan_deadline_misses}`
        : svc === "nmpc" || svc === "standby" ? `solve ${m.solve_ms_last.toFixed(2)} ms, ${m.solves} solves`
        : svc === "bound" ? `wbar ${m.wbar.toPrecision(3)}`
        : svc === "plant" ? `overruns ${m.overruns}`
        : svc === "logger" ? `rows ${m.rows}` : "";
      const tr = document.createElement("tr");
      for (const v of [svc, STATES[m.service_state] || "?", m.last_seq, m.samples_in, m.samples_out,
                       m.rejected, m.deadline_misses, m.fallbacks, extra,
                       ((Date.now() - at) / 1000).toFixed(1)]) {
        const td = document.createElement("td");
        td.textContent = v;
        tr.appendChild(td);
      }
      if (m.service_state === 4) tr.className = "bad";
      return tr;
    }));
    const q = view.latencies_ms.slice(-200).sort((a, b) => a - b);
    if (q.length) {
      document.getElementById("latency").textContent =
        `publication to chart: median ${q[Math.floor(q.length / 2)].toFixed(0)} ms`;
    }
    if (lastSeq >= 0) document.getElementById("run").textContent = `seq ${lastSeq}`;
  }
  setInterval(statusTable, 500);

  function connect() {
    const conn = document.getElementById("conn");
    const ws = new WebSocket(`ws://${location.host}/`, ["foxglove.websocket.v1"]);
    ws.binaryType = "arraybuffer";
    const topics = new Map();  // subscription id -> topic
    ws.onopen = () => { conn.textContent = "connected"; conn.className = "ok"; view.connected = true; };
    ws.onclose = () => {
      conn.textContent = "disconnected (retrying)"; conn.className = "bad"; view.connected = false;
      setTimeout(connect, 1000);
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === "string") {
        const msg = JSON.parse(ev.data);
        if (msg.op !== "advertise") return;
        const subscriptions = [];
        for (const ch of msg.channels) {
          if (!WANTED.includes(ch.topic) && !ch.topic.startsWith("gustguard/status/")) continue;
          topics.set(ch.id, ch.topic);  // subscription id = channel id
          const sub = { id: ch.id, channelId: ch.id, gustguard_max_age_ms: MAX_AGE_MS };
          if (RATE_HZ[ch.topic]) sub.gustguard_max_rate_hz = RATE_HZ[ch.topic];
          subscriptions.push(sub);
        }
        ws.send(JSON.stringify({ op: "subscribe", subscriptions }));
        return;
      }
      const dv = new DataView(ev.data);
      if (dv.getUint8(0) !== 1) return;  // MESSAGE_DATA
      const topic = topics.get(dv.getUint32(1, true));
      const logMs = Number(dv.getBigUint64(5, true)) / 1e6;
      onMessage(topic, logMs, new Uint8Array(ev.data, 13));
    };
  }
  connect();
  window.addEventListener("resize", () => {
    for (const u of Object.values(view.charts)) u.setSize({ width: width(), height: 170 });
  });
})();
