// The satsim console's page (docs/console.md). It speaks the console's own subprotocol satsim.console.v1
// (JSON: hello, samples, events, status, playback, reset, uplink_result) on the page's own address; the
// console derives every figure it shows (figures.h), so this file only draws.
"use strict";

const S = {
  hello: null,
  latest: new Map(),      // "topic|sc" -> item {topic, sc, t, v}
  columns: new Map(),     // topic -> Set of numeric columns
  plots: [],              // {topic, column, sc, label, chart, points}
  tracks: new Map(),      // sc -> [[lon, lat], ...]
  tcs: new Map(),         // "sc|seq" -> row state
  health: new Map(),      // "sc|device" -> {health, t, note}
  events: 0,
  dirtyPlots: false,
};
const MAX_POINTS = 4000, MAX_TRACK = 3000, MAX_EVENTS = 300;
const $ = (id) => document.getElementById(id);

function connect() {
  const ws = new WebSocket(`ws://${location.host}/`, ["satsim.console.v1"]);
  S.ws = ws;
  ws.onopen = () => { $("link").textContent = "connected"; };
  ws.onclose = () => { $("link").textContent = "disconnected (the console has stopped?)"; setTimeout(connect, 2000); };
  ws.onmessage = (e) => {
    const m = JSON.parse(e.data);
    switch (m.op) {
      case "hello": onHello(m); break;
      case "samples": m.items.forEach(onSample); break;
      case "events": m.items.forEach(onEvent); break;
      case "status": onStatus(m); break;
      case "playback": onPlayback(m); break;
      case "reset": onReset(m); break;
      case "uplink_result": $("uplink-result").textContent = (m.ok ? "✓ " : "✗ ") + m.message; break;
      case "error": addEventLine(`console: ${m.message}`); break;
    }
  };
}

function scName(id) {
  const s = (S.hello.spacecraft || []).find((c) => c.id === id);
  return s ? s.name : `#${id}`;
}

function onHello(m) {
  const first = S.hello === null;
  S.hello = m;
  $("scenario").textContent = m.scenario;
  $("mode").textContent = m.mode === "recording" ? `recording ${m.file}` : `live run ${m.run_id || ""}`;
  $("foxglove-url").textContent = `ws://${location.host}/`;
  $("playback").hidden = m.mode !== "recording";
  if (m.mode === "recording") {
    $("time-slider").min = m.t0_s; $("time-slider").max = m.t1_s;
  }
  if (!first) return;
  const sel = $("uplink-sc"), psel = $("plot-sc");
  for (const c of m.spacecraft) {
    sel.add(new Option(c.name, c.id)); psel.add(new Option(c.name, c.id));
    addSpacecraftPanel(c);
  }
  for (const tc of m.telecommands || []) $("uplink-command").add(new Option(tc.name, tc.id));
  if (m.mode === "recording") $("uplink").hidden = true;
  for (const c of m.spacecraft) {
    for (const f of m.figures) addPlot(f.topic, f.column, c.id, `${f.label} — ${c.name}`);
  }
  for (const t of m.topics) $("plot-topic").add(new Option(t.topic, t.topic));
  $("plot-topic").add(new Option("satsim/console/figures", "satsim/console/figures"));
  refreshColumns();
}

function addSpacecraftPanel(c) {
  const div = document.createElement("div");
  div.className = "sc";
  div.innerHTML = `<h2>${c.name} (id ${c.id})</h2>
    <canvas id="view-${c.id}" class="view3d" width="260" height="220"></canvas>
    <canvas id="map-${c.id}" class="map" width="400" height="200"></canvas>
    <div class="values" id="values-${c.id}"></div>`;
  $("spacecraft").appendChild(div);
}

function onSample(item) {
  const key = `${item.topic}|${item.sc}`;
  S.latest.set(key, item);
  if (!S.columns.has(item.topic)) S.columns.set(item.topic, new Set());
  const cols = S.columns.get(item.topic);
  for (const [k, v] of Object.entries(item.v)) if (typeof v === "number") cols.add(k);
  for (const p of S.plots) {
    if (p.topic !== item.topic || p.sc !== item.sc) continue;
    const y = item.v[p.column];
    if (typeof y !== "number") continue;
    const pts = p.chart.data.datasets[0].data;
    if (pts.length && item.t <= pts[pts.length - 1].x) {
      if (item.t < pts[pts.length - 1].x) continue;   // (the same sample again)
      pts[pts.length - 1].y = y;
    } else {
      pts.push({ x: item.t, y });
    }
    if (pts.length > MAX_POINTS) p.chart.data.datasets[0].data = pts.filter((_, i) => i % 2 === 0);
    S.dirtyPlots = true;
  }
  if (item.topic === "satsim/console/figures") {
    const v = item.v;
    if (typeof v.lat_deg === "number") {
      if (!S.tracks.has(item.sc)) S.tracks.set(item.sc, []);
      const tr = S.tracks.get(item.sc);
      tr.push([v.lon_deg, v.lat_deg]);
      if (tr.length > MAX_TRACK) tr.splice(0, tr.length - MAX_TRACK);
    }
    drawView(item.sc); drawMap(item.sc); showValues(item.sc);
  }
  if (item.topic === "satsim/fsw/status") showValues(item.sc);
}

function fmt(x, d = 3) { return typeof x === "number" ? x.toFixed(d) : (x === undefined ? "–" : String(x)); }

function showValues(sc) {
  const el = $(`values-${sc}`);
  if (!el) return;
  const f = (S.latest.get(`satsim/console/figures|${sc}`) || { v: {} }).v;
  const fsw = (S.latest.get(`satsim/fsw/status|${sc}`) || { v: {} }).v;
  const lines = [];
  if (fsw.mode !== undefined) lines.push(`FSW ${fsw.mode} stage ${fmt(fsw.stage, 0)} orbit ${fmt(fsw.orbit_number, 0)}`);
  if (f.phi_sp_deg !== undefined) lines.push(`φ_s^p ${fmt(f.phi_sp_deg, 2)}° γ ${fmt(f.gamma_deg, 1)}°`);
  if (f.Psi !== undefined) lines.push(`Ψ ${fmt(f.Psi, 4)} Δ ${fmt(f.Delta, 4)}`);
  if (f.h_pi_km !== undefined) lines.push(`h_π ${fmt(f.h_pi_km, 1)} km h_α ${fmt(f.h_a_km, 1)} km`);
  if (f.lat_deg !== undefined) lines.push(`lat ${fmt(f.lat_deg, 2)}° lon ${fmt(f.lon_deg, 2)}° alt ${fmt(f.alt_km, 1)} km`);
  el.innerHTML = lines.join("<br>");
}

// The body (a unit cube), its panel (about body z, normal (-sin γ, cos γ, 0)), the Sun (yellow) and the field
// (cyan) in body axes, seen from a fixed direction of the body frame.
function drawView(sc) {
  const cv = $(`view-${sc}`);
  if (!cv) return;
  const g = cv.getContext("2d"), W = cv.width, H = cv.height;
  const f = (S.latest.get(`satsim/console/figures|${sc}`) || { v: {} }).v;
  g.clearRect(0, 0, W, H);
  // Orthographic view: the camera's right and up axes in body coordinates.
  const az = 0.7, el = 0.45;
  const right = [-Math.sin(az), Math.cos(az), 0];
  const up = [-Math.cos(az) * Math.sin(el), -Math.sin(az) * Math.sin(el), Math.cos(el)];
  const sc2 = 45;
  const P = (p) => [W / 2 + sc2 * (p[0] * right[0] + p[1] * right[1] + p[2] * right[2]),
    H / 2 - sc2 * (p[0] * up[0] + p[1] * up[1] + p[2] * up[2])];
  const line = (a, b, color, w = 1) => {
    const A = P(a), B = P(b);
    g.strokeStyle = color; g.lineWidth = w; g.beginPath(); g.moveTo(A[0], A[1]); g.lineTo(B[0], B[1]); g.stroke();
  };
  const poly = (pts, fill, stroke) => {
    g.beginPath(); pts.map(P).forEach((p, i) => (i ? g.lineTo(p[0], p[1]) : g.moveTo(p[0], p[1])));
    g.closePath(); g.fillStyle = fill; g.fill(); g.strokeStyle = stroke; g.stroke();
  };
  const h = 0.5;
  const cube = [[-h, -h, -h], [h, -h, -h], [h, h, -h], [-h, h, -h], [-h, -h, h], [h, -h, h], [h, h, h], [-h, h, h]];
  for (const [a, b] of [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]]) {
    line(cube[a], cube[b], "#8896a8");
  }
  const gam = (f.gamma_deg || 0) * Math.PI / 180;
  const along = [Math.cos(gam), Math.sin(gam), 0];   // in the panel's plane, with body z
  const o = [-along[0] * h, -along[1] * h, 0];
  const far = (k) => [o[0] - along[0] * k, o[1] - along[1] * k, 0];
  poly([[...far(0).slice(0, 2), -0.45], [...far(1.6).slice(0, 2), -0.45], [...far(1.6).slice(0, 2), 0.45],
    [...far(0).slice(0, 2), 0.45]], "rgba(60,110,200,0.55)", "#6fa0ff");
  const n = [-Math.sin(gam), Math.cos(gam), 0];
  const mid = far(0.8);
  line(mid, [mid[0] + n[0] * 0.7, mid[1] + n[1] * 0.7, 0], "#6fa0ff", 2);
  line([0, 0, 0], [1.1, 0, 0], "#ff6060"); line([0, 0, 0], [0, 1.1, 0], "#60ff60"); line([0, 0, 0], [0, 0, 1.1], "#6080ff");
  const vec = (name) => [f[`${name}[0]`], f[`${name}[1]`], f[`${name}[2]`]];
  const s = vec("s_B");
  if (typeof s[0] === "number") line([0, 0, 0], s.map((x) => x * 1.9), "#ffd36b", 3);
  const b = vec("b_B");
  if (typeof b[0] === "number") {
    const nb = Math.hypot(...b) || 1;
    line([0, 0, 0], b.map((x) => x / nb * 1.6), "#40e0e0", 2);
  }
  g.fillStyle = "#b7c4d1"; g.font = "10px DejaVu Sans";
  g.fillText("x y z: red green blue · Sun: yellow · B: cyan · panel normal: blue", 4, H - 4);
}

function drawMap(sc) {
  const cv = $(`map-${sc}`);
  if (!cv) return;
  const g = cv.getContext("2d"), W = cv.width, H = cv.height;
  g.clearRect(0, 0, W, H);
  const X = (lon) => (lon + 180) / 360 * W, Y = (lat) => (90 - lat) / 180 * H;
  g.strokeStyle = "#263242"; g.lineWidth = 1;
  for (let lon = -180; lon <= 180; lon += 30) { g.beginPath(); g.moveTo(X(lon), 0); g.lineTo(X(lon), H); g.stroke(); }
  for (let lat = -90; lat <= 90; lat += 30) { g.beginPath(); g.moveTo(0, Y(lat)); g.lineTo(W, Y(lat)); g.stroke(); }
  g.strokeStyle = "#3b4c63"; g.beginPath(); g.moveTo(0, Y(0)); g.lineTo(W, Y(0)); g.stroke();
  const tr = S.tracks.get(sc) || [];
  g.fillStyle = "#7fd0ff";
  for (const [lon, lat] of tr) g.fillRect(X(lon) - 0.5, Y(lat) - 0.5, 1.5, 1.5);
  if (tr.length) {
    const [lon, lat] = tr[tr.length - 1];
    g.fillStyle = "#ffd36b"; g.beginPath(); g.arc(X(lon), Y(lat), 4, 0, 2 * Math.PI); g.fill();
  }
  g.fillStyle = "#6f8193"; g.font = "10px DejaVu Sans"; g.fillText("ground track (geocentric latitude, longitude)", 4, H - 4);
}

function addPlot(topic, column, sc, label) {
  const div = document.createElement("div");
  div.className = "plot";
  const canvas = document.createElement("canvas");
  div.appendChild(canvas);
  const close = document.createElement("button");
  close.textContent = "×";
  div.appendChild(close);
  $("plots").appendChild(div);
  const chart = new Chart(canvas.getContext("2d"), {
    type: "line",
    data: { datasets: [{ label: label || `${column} — ${topic} (${scName(sc)})`, data: [], borderColor: "#7fd0ff",
      borderWidth: 1, pointRadius: 0 }] },
    options: { animation: false, parsing: false, normalized: true, responsive: true, maintainAspectRatio: false,
      scales: { x: { type: "linear", title: { display: true, text: "sim time [s]" }, ticks: { color: "#8fa3b8" } },
        y: { ticks: { color: "#8fa3b8" } } },
      plugins: { legend: { labels: { color: "#dde3ea" } } } },
  });
  const p = { topic, column, sc, chart, div };
  close.onclick = () => { chart.destroy(); div.remove(); S.plots = S.plots.filter((q) => q !== p); };
  S.plots.push(p);
  const item = S.latest.get(`${topic}|${sc}`);
  if (item) onSample(item);
  return p;
}

function refreshColumns() {
  const topic = $("plot-topic").value, sel = $("plot-column");
  sel.innerHTML = "";
  for (const c of [...(S.columns.get(topic) || [])].sort()) sel.add(new Option(c, c));
}

function onEvent(item) {
  const v = item.v, t = item.t;
  switch (item.topic) {
    case "satsim/tc": case "satsim/ground/uplink": case "satsim/ground/uplink/immediate": {
      const key = `${item.sc}|${v.sequence_number}`;
      const row = S.tcs.get(key) || { seq: v.sequence_number, sc: item.sc, state: "sent", reason: "" };
      row.command = v.command; row.exec = v.exec_time_ns * 1e-9;
      if (item.topic === "satsim/tc" && row.state === "sent") row.state = "uplinked";
      S.tcs.set(key, row); drawTcs(); break;
    }
    case "satsim/tc/ack": {
      const key = `${item.sc}|${v.sequence_number}`;
      const row = S.tcs.get(key) || { seq: v.sequence_number, sc: item.sc, command: "?", exec: NaN, reason: "" };
      if (v.executed) row.state = "executed";
      else if (!v.accepted) row.state = "NACK";
      else if (v.reason) row.state = "not executed";
      else if (row.state !== "executed") row.state = "ACK";
      row.reason = v.reason || row.reason;
      S.tcs.set(key, row); drawTcs(); break;
    }
    case "satsim/ground/uplink/status": {   // the ground station's decision on an operator's telecommand
      const key = `${item.sc}|${v.sequence_number}`;
      const row = S.tcs.get(key) || { seq: v.sequence_number, sc: item.sc, command: "?", exec: NaN, reason: "" };
      if (v.disposition === "UPLINK_REFUSED") { row.state = "refused"; row.reason = v.reason; }
      else if (v.disposition === "UPLINK_EXPIRED") { row.state = "expired"; row.reason = v.reason; }
      else if (v.disposition === "UPLINK_QUEUED" && row.state === "sent") row.state = "waiting for contact";
      S.tcs.set(key, row); drawTcs(); break;
    }
    case "satsim/dev/failure/status":
      S.health.set(`${item.sc}|${v.device}`, { health: v.health, t, note: v.accepted ? v.reason : `refused: ${v.reason}` });
      drawHealth(); break;
    case "satsim/ground/plan": drawPlan(item); break;
  }
  addEventLine(`t=${fmt(t, 1)} s ${item.topic} ${scName(item.sc)}: ${summary(item)}`);
}

function summary(item) {
  const v = item.v;
  switch (item.topic) {
    case "satsim/tc": case "satsim/ground/uplink": case "satsim/ground/uplink/immediate":
      return `#${v.sequence_number} ${v.command} at ${fmt(v.exec_time_ns * 1e-9, 1)} s`;
    case "satsim/ground/uplink/status":
      return `#${v.sequence_number} ${v.disposition}${v.next_contact_ns >= 0 ? ` (next contact ${fmt(v.next_contact_ns * 1e-9, 1)} s)` : ""} ${v.reason}`;
    case "satsim/tc/ack": return `#${v.sequence_number} ${v.executed ? "executed" : v.accepted ? "ACK" : "NACK"} ${v.reason}`;
    case "satsim/dev/failure": return `${v.device} → ${v.health}`;
    case "satsim/dev/failure/status": return `${v.device} ${v.health} ${v.accepted ? "" : "refused"} ${v.reason}`;
    case "satsim/plant/event": return `${v.kind}`;
    case "satsim/ground/plan": return `plan ${v.plan_id}: Δv ${fmt(v.total_dv, 3)} m/s`;
    case "satsim/ground/contact": return `contact ${v.contact_id} ${v.event} elev ${fmt(v.elevation * 180 / Math.PI, 1)}°`;
  }
  return "";
}

function addEventLine(text) {
  const li = document.createElement("li");
  li.textContent = text;
  const ol = $("events");
  ol.insertBefore(li, ol.firstChild);
  while (ol.children.length > MAX_EVENTS) ol.removeChild(ol.lastChild);
}

function drawTcs() {
  const body = $("tc-list").tBodies[0];
  const rows = [...S.tcs.values()].sort((a, b) => b.seq - a.seq).slice(0, 200);
  body.innerHTML = rows.map((r) => {
    const cls = r.state === "NACK" ? "nack" : r.state === "executed" ? "exec" : r.state === "ACK" ? "ack" : "wait";
    return `<tr class="${cls}"><td>${r.seq}</td><td>${scName(r.sc)}</td><td>${r.command}</td><td>${fmt(r.exec, 1)}</td>` +
      `<td>${r.state}</td><td>${escapeHtml(r.reason)}</td></tr>`;
  }).join("");
}

function drawHealth() {
  const body = $("health").tBodies[0];
  body.innerHTML = [...S.health.entries()].map(([k, h]) => {
    const [sc, dev] = k.split("|");
    const cls = h.health === "HEALTH_NOMINAL" ? "ack" : "nack";
    return `<tr class="${cls}"><td>${scName(Number(sc))}</td><td>${escapeHtml(dev)}</td><td>${h.health}</td>` +
      `<td>${fmt(h.t, 1)}</td><td>${escapeHtml(h.note || "")}</td></tr>`;
  }).join("");
}

function drawPlan(item) {
  const v = item.v;
  const rows = [];
  for (let i = 0; v[`commands[${i}].command`] !== undefined; ++i) {
    const args = [];
    for (let k = 0; v[`commands[${i}].args[${k}]`] !== undefined; ++k) args.push(fmt(v[`commands[${i}].args[${k}]`], 3));
    rows.push(`<tr><td>${i + 1}</td><td>${v[`commands[${i}].command`]}</td><td>${fmt(v[`commands[${i}].exec_time_ns`] * 1e-9, 1)}</td>` +
      `<td>${args.join(", ")}</td></tr>`);
  }
  $("plan").innerHTML = `<div>plan ${v.plan_id} for ${scName(item.sc)} (t = ${fmt(item.t, 0)} s): Δv ${fmt(v.total_dv, 4)} m/s, ` +
    `propellant ${fmt(v.propellant_mass, 3)} kg</div><table><thead><tr><th>#</th><th>command</th><th>exec t [s]</th>` +
    `<th>args</th></tr></thead><tbody>${rows.join("")}</tbody></table>`;
}

function escapeHtml(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;" }[c]));
}

function onStatus(m) {
  $("sim-time").textContent = m.sim_time_s.toFixed(1);
  $("sim-utc").textContent = `(${new Date(m.utc_ns / 1e6).toISOString().replace(".000", "")})`;
  $("rtf").textContent = m.rtf >= 100 ? Math.round(m.rtf) : m.rtf.toFixed(1);
  $("step").textContent = m.step;
  $("dropped").textContent = m.dropped;
  $("clients").textContent = m.clients;
  $("published").textContent = m.published;
  $("uplink-send").disabled = m.uplink === false;
  if (m.uplink === false) $("uplink-result").textContent = "uplink not allowed for this console";
}

function onPlayback(m) {
  $("play").textContent = m.playing ? "pause" : "play";
  if (!S.dragging) $("time-slider").value = m.t_s;
  $("playback-time").textContent = `${m.t_s.toFixed(0)} / ${m.t1_s.toFixed(0)} s`;
  if (![...$("speed").options].some((o) => o.value === String(m.speed))) $("speed").add(new Option(`${m.speed}×`, m.speed));
  $("speed").value = String(m.speed);
  S.playing = m.playing;
}

function onReset(m) {
  S.latest.clear(); S.tracks.clear(); S.tcs.clear(); S.health.clear();
  for (const p of S.plots) p.chart.data.datasets[0].data = [];
  $("events").innerHTML = ""; drawTcs(); drawHealth();
  S.dirtyPlots = true;
}

function send(m) { if (S.ws && S.ws.readyState === 1) S.ws.send(JSON.stringify(m)); }

window.addEventListener("load", () => {
  connect();
  $("plot-topic").onchange = refreshColumns;
  $("plot-topic").onfocus = refreshColumns;
  $("add-plot").onsubmit = (e) => {
    e.preventDefault();
    if ($("plot-column").value) addPlot($("plot-topic").value, $("plot-column").value, Number($("plot-sc").value));
  };
  $("uplink").onsubmit = (e) => {
    e.preventDefault();
    const args = $("uplink-args").value.split(",").map((s) => s.trim()).filter((s) => s.length).map(Number);
    send({ op: "uplink", command_id: Number($("uplink-command").value), delay_s: Number($("uplink-delay").value), args,
      spacecraft_id: Number($("uplink-sc").value) });
  };
  $("play").onclick = () => send({ op: S.playing ? "pause" : "play" });
  $("speed").onchange = () => send({ op: "speed", x: Number($("speed").value) });
  const slider = $("time-slider");
  slider.oninput = () => { S.dragging = true; $("playback-time").textContent = `${Number(slider.value).toFixed(0)} s`; };
  slider.onchange = () => { S.dragging = false; send({ op: "seek", t_s: Number(slider.value) }); };
  setInterval(() => {
    if (!S.dirtyPlots) return;
    S.dirtyPlots = false;
    for (const p of S.plots) p.chart.update("none");
  }, 500);
});
