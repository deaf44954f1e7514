// The operator's tablet: draws what the operator's side sends over the websocket (/ws).
// Plain JS, no library, nothing fetched from elsewhere. Map messages carry zlib-compressed
// layer codes (bodyguards/tablet/snapshot.py); colours follow the mission figures
// (bodyguards/viz/figures.py: matplotlib's tab: palette).
"use strict";

const LAYERS = [  // index = layer code (snapshot.py UNKNOWN..RISK)
  { name: "unknown", rgb: [200, 200, 200] },
  { name: "known free, not yet safe", rgb: [226, 234, 242] },
  { name: "safe to walk", rgb: [255, 255, 255] },
  { name: "occupied", rgb: [26, 26, 26] },
  { name: "potential risk zone", rgb: [255, 204, 158] },
  { name: "known risk region", rgb: [255, 179, 179] },
];
const ROBOT_COLORS = ["#1f77b4", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#bcbd22", "#17becf"];
const GREEN = "#2ca02c", RED = "#ff0000", GOLD = "#ffd700", BLUE = "#1f77b4";
const RECONNECT_MIN_MS = 300, RECONNECT_MAX_MS = 3000;
const VIEW_KEY = "bodyguards.tablet.view";

const tablet = {  // page state; window.tablet for the browser test
  state: null, map: null, mapVersion: -1, connected: false, connects: 0, messages: 0,
  disconnectedSince: null, errors: [], view: null,
};
window.tablet = tablet;

const canvas = document.getElementById("map");
const ctx = canvas.getContext("2d");
const mapImage = document.createElement("canvas");  // one pixel per cell, north up
const mapCtx = mapImage.getContext("2d");
const key = new URLSearchParams(location.search).get("key");

// ---- websocket with reconnect ---------------------------------------------------------
let socket = null, retryMs = RECONNECT_MIN_MS, mapChain = Promise.resolve();

function connect() {
  const url = (location.protocol === "https:" ? "wss://" : "ws://") + location.host + "/ws" +
    (key ? "?key=" + encodeURIComponent(key) : "");
  socket = new WebSocket(url);
  socket.onopen = () => {
    tablet.connected = true; tablet.connects += 1; tablet.disconnectedSince = null; retryMs = RECONNECT_MIN_MS;
    document.body.dataset.conn = "open";
    showBanner();
  };
  socket.onmessage = (ev) => {
    tablet.messages += 1;
    let msg;
    try { msg = JSON.parse(ev.data); } catch (e) { return; }
    if (msg.type === "map") mapChain = mapChain.then(() => applyMap(msg)).catch((e) => tablet.errors.push(String(e)));
    else if (msg.type === "state") { tablet.state = msg; renderPanel(); draw(); }
    else if (msg.type === "error") tablet.errors.push(msg.reason);
  };
  socket.onclose = () => {
    if (tablet.connected || tablet.disconnectedSince === null) tablet.disconnectedSince = new Date();
    tablet.connected = false;
    document.body.dataset.conn = "closed";
    showBanner();
    setTimeout(connect, retryMs);
    retryMs = Math.min(RECONNECT_MAX_MS, retryMs * 2);
  };
}

function send(command) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(command));
}

function showBanner() {
  const banner = document.getElementById("banner");
  if (tablet.connected) { banner.classList.add("hidden"); return; }
  if (!tablet.disconnectedSince) return;
  const since = tablet.disconnectedSince;
  const secs = Math.round((Date.now() - since.getTime()) / 1000);
  banner.textContent = `disconnected since ${since.toLocaleTimeString()} (${secs} s) — reconnecting…`;
  banner.classList.remove("hidden");
}
setInterval(showBanner, 1000);

// ---- map ------------------------------------------------------------------------------
async function inflate(b64) {
  const bytes = Uint8Array.from(atob(b64), (c) => c.charCodeAt(0));
  const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("deflate"));
  return new Uint8Array(await new Response(stream).arrayBuffer());
}

async function applyMap(msg) {
  const cells = await inflate(msg.cells);
  if (cells.length !== msg.w * msg.h) throw new Error("map window of the wrong size");
  if (msg.full || !tablet.map || tablet.map.width !== msg.width || tablet.map.height !== msg.height) {
    if (!msg.full) throw new Error("map delta before a full frame");
    tablet.map = { width: msg.width, height: msg.height, resolution: msg.resolution, origin: msg.origin };
    mapImage.width = msg.width; mapImage.height = msg.height;
    if (!tablet.view) resetView();
  }
  const img = mapCtx.createImageData(msg.w, msg.h);
  for (let r = 0; r < msg.h; r++) {          // row 0 of the grid is south: flip to north up
    const dst = (msg.h - 1 - r) * msg.w;
    for (let c = 0; c < msg.w; c++) {
      const rgb = (LAYERS[cells[r * msg.w + c]] || LAYERS[0]).rgb, k = 4 * (dst + c);
      img.data[k] = rgb[0]; img.data[k + 1] = rgb[1]; img.data[k + 2] = rgb[2]; img.data[k + 3] = 255;
    }
  }
  mapCtx.putImageData(img, msg.x0, msg.height - msg.y0 - msg.h);
  tablet.mapVersion = msg.version;
  document.body.dataset.mapVersion = String(msg.version);
  draw();
}

// ---- view: centre [m] and scale [px/m], kept across reconnects and reloads -------------
function resetView() {
  const m = tablet.map;
  if (!m) return;
  const w = m.width * m.resolution, h = m.height * m.resolution;
  const scale = Math.min(canvas.clientWidth / w, canvas.clientHeight / h) * 0.95;
  tablet.view = { cx: m.origin[0] + w / 2, cy: m.origin[1] + h / 2, scale: scale > 0 ? scale : 1 };
  saveView(); draw();
}
function saveView() { try { sessionStorage.setItem(VIEW_KEY, JSON.stringify(tablet.view)); } catch (e) { /* private mode */ } }
function loadView() {
  try { const v = JSON.parse(sessionStorage.getItem(VIEW_KEY)); if (v && v.scale > 0) tablet.view = v; } catch (e) { /* none */ }
}
function zoom(factor, sx, sy) {
  const v = tablet.view;
  if (!v) return;
  const [wx, wy] = toWorld(sx, sy);
  v.scale = Math.max(0.5, Math.min(400, v.scale * factor));
  const [nx, ny] = toWorld(sx, sy);
  v.cx += wx - nx; v.cy += wy - ny;
  saveView(); draw();
}
function toScreen(x, y) {
  const v = tablet.view;
  return [canvas.width / 2 + (x - v.cx) * v.scale, canvas.height / 2 - (y - v.cy) * v.scale];
}
function toWorld(sx, sy) {
  const v = tablet.view;
  return [v.cx + (sx - canvas.width / 2) / v.scale, v.cy - (sy - canvas.height / 2) / v.scale];
}

// Pointer input: one finger pans, two pinch; the wheel zooms at the cursor.
const pointers = new Map();
canvas.addEventListener("pointerdown", (e) => { canvas.setPointerCapture(e.pointerId); pointers.set(e.pointerId, [e.offsetX, e.offsetY]); });
canvas.addEventListener("pointerup", (e) => pointers.delete(e.pointerId));
canvas.addEventListener("pointercancel", (e) => pointers.delete(e.pointerId));
canvas.addEventListener("pointermove", (e) => {
  if (!pointers.has(e.pointerId) || !tablet.view) return;
  const before = [...pointers.values()];
  pointers.set(e.pointerId, [e.offsetX, e.offsetY]);
  const after = [...pointers.values()];
  const dpr = window.devicePixelRatio || 1;
  if (after.length === 1) {
    tablet.view.cx -= (after[0][0] - before[0][0]) * dpr / tablet.view.scale;
    tablet.view.cy += (after[0][1] - before[0][1]) * dpr / tablet.view.scale;
    saveView(); draw();
  } else if (after.length === 2) {
    const d0 = Math.hypot(before[0][0] - before[1][0], before[0][1] - before[1][1]);
    const d1 = Math.hypot(after[0][0] - after[1][0], after[0][1] - after[1][1]);
    if (d0 > 0) zoom(d1 / d0, (after[0][0] + after[1][0]) / 2 * dpr, (after[0][1] + after[1][1]) / 2 * dpr);
  }
});
canvas.addEventListener("wheel", (e) => {
  e.preventDefault();
  const dpr = window.devicePixelRatio || 1;
  zoom(e.deltaY < 0 ? 1.2 : 1 / 1.2, e.offsetX * dpr, e.offsetY * dpr);
}, { passive: false });
document.getElementById("zoom-in").onclick = () => zoom(1.5, canvas.width / 2, canvas.height / 2);
document.getElementById("zoom-out").onclick = () => zoom(1 / 1.5, canvas.width / 2, canvas.height / 2);
document.getElementById("reset-view").onclick = resetView;
document.getElementById("pause").onclick = () => {
  if (tablet.state) send({ type: tablet.state.paused ? "resume" : "pause" });
};

// ---- drawing --------------------------------------------------------------------------
function fitCanvas() {
  const dpr = window.devicePixelRatio || 1;
  const w = Math.round(canvas.clientWidth * dpr), h = Math.round(canvas.clientHeight * dpr);
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
}
window.addEventListener("resize", () => { fitCanvas(); draw(); });

function polyline(points, color, width, dash) {
  if (!points || points.length < 1) return;
  ctx.beginPath();
  points.forEach(([x, y], i) => { const [sx, sy] = toScreen(x, y); if (i) ctx.lineTo(sx, sy); else ctx.moveTo(sx, sy); });
  ctx.strokeStyle = color; ctx.lineWidth = width; ctx.setLineDash(dash || []); ctx.stroke(); ctx.setLineDash([]);
}
function dot(x, y, r, fill, stroke) {
  const [sx, sy] = toScreen(x, y);
  ctx.beginPath(); ctx.arc(sx, sy, r, 0, 2 * Math.PI);
  ctx.fillStyle = fill; ctx.fill();
  if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = 1.5; ctx.stroke(); }
}
function star(x, y, r, fill) {
  const [sx, sy] = toScreen(x, y);
  ctx.beginPath();
  for (let i = 0; i < 10; i++) {
    const a = -Math.PI / 2 + i * Math.PI / 5, rr = i % 2 ? r * 0.45 : r;
    ctx.lineTo(sx + rr * Math.cos(a), sy + rr * Math.sin(a));
  }
  ctx.closePath(); ctx.fillStyle = fill; ctx.fill(); ctx.strokeStyle = "#000"; ctx.lineWidth = 1; ctx.stroke();
}
function cross(x, y, r, color) {
  const [sx, sy] = toScreen(x, y);
  ctx.beginPath(); ctx.moveTo(sx - r, sy - r); ctx.lineTo(sx + r, sy + r); ctx.moveTo(sx + r, sy - r); ctx.lineTo(sx - r, sy + r);
  ctx.strokeStyle = color; ctx.lineWidth = 3; ctx.stroke();
}

function draw() {
  fitCanvas();
  ctx.setTransform(1, 0, 0, 1, 0, 0);
  ctx.fillStyle = "#c8c8c8"; ctx.fillRect(0, 0, canvas.width, canvas.height);
  const m = tablet.map, s = tablet.state, v = tablet.view;
  if (!m || !v) return;
  const [left, top] = toScreen(m.origin[0], m.origin[1] + m.height * m.resolution);
  ctx.imageSmoothingEnabled = false;
  ctx.drawImage(mapImage, left, top, m.width * m.resolution * v.scale, m.height * m.resolution * v.scale);
  const dpr = window.devicePixelRatio || 1, px = (n) => n * dpr;
  if (s) {
    for (const a of s.adversaries) {
      const [sx, sy] = toScreen(a.x, a.y);
      ctx.beginPath(); ctx.arc(sx, sy, a.r * v.scale, 0, 2 * Math.PI);
      ctx.strokeStyle = "rgba(255,0,0,0.6)"; ctx.lineWidth = px(1.5); ctx.setLineDash([px(6), px(4)]); ctx.stroke(); ctx.setLineDash([]);
      cross(a.x, a.y, px(7), RED);
    }
    for (const e of s.events) {
      if (!e.at) continue;
      if (e.kind === "return") star(e.at[0], e.at[1], px(7), GOLD);
      else if (e.kind === "meeting") dot(e.at[0], e.at[1], px(4), BLUE, "#000");
    }
    s.robots.forEach((r, i) => {
      const color = ROBOT_COLORS[robotIndex(r.name, i) % ROBOT_COLORS.length];
      polyline([[r.x, r.y], ...r.path], color, px(1.5), [px(5), px(4)]);
      dot(r.x, r.y, px(7), color, r.link ? "#000" : "#fff");
    });
    polyline([[s.operator.x, s.operator.y], ...s.path], GREEN, px(3));
    if (s.target) { const [tx, ty] = toScreen(...s.target); ctx.beginPath(); ctx.arc(tx, ty, px(9), 0, 2 * Math.PI); ctx.strokeStyle = GREEN; ctx.lineWidth = px(3); ctx.stroke(); }
    if (s.goal) star(s.goal[0], s.goal[1], px(13), GREEN);
    dot(s.operator.x, s.operator.y, px(9), GREEN, "#000");
  }
  scaleBar(px);
}
function robotIndex(name, fallback) { const m = /(\d+)$/.exec(name); return m ? Number(m[1]) : fallback; }

function scaleBar(px) {
  const target = px(120) / tablet.view.scale;  // metres in about 120 px
  const pow = Math.pow(10, Math.floor(Math.log10(target)));
  const metres = [5, 2, 1].map((k) => k * pow).find((l) => l <= target) || pow;
  const len = metres * tablet.view.scale, x = px(16), y = canvas.height - px(20);
  ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(x - px(6), y - px(24), len + px(12), px(32));
  ctx.fillStyle = "#000"; ctx.fillRect(x, y, len, px(5));
  ctx.font = `${px(15)}px system-ui, sans-serif`; ctx.fillText(`${metres >= 1 ? metres : metres.toFixed(1)} m`, x, y - px(6));
}

// ---- panel ----------------------------------------------------------------------------
function text(id, value) { document.getElementById(id).textContent = value; }

function renderPanel() {
  const s = tablet.state;
  const live = s.status === "running" || s.status === "replay";
  const status = live ? (s.paused ? `${s.status}: paused` : s.status) : s.status;
  text("mission-status", status);
  document.getElementById("mission-status").dataset.status = status;
  text("mission-time", `t = ${s.t.toFixed(1)} s`);
  text("estimate", s.estimate === null ? "–" : `${s.estimate.toFixed(1)} m`);
  text("pace", s.pace === undefined ? "" : s.pace === null ? "as fast as it can" : `pace ×${s.pace}`);
  const pause = document.getElementById("pause");
  pause.disabled = !live;
  pause.textContent = s.paused ? "Resume" : "Pause";
  pause.classList.toggle("paused", s.paused);
  if (s.replay) {
    document.getElementById("replay").classList.remove("hidden");
    slider.min = s.replay.start; slider.max = s.replay.end;
    if (!sliding) slider.value = s.t;
    text("slider-start", `${s.replay.start.toFixed(0)} s`); text("slider-end", `${s.replay.end.toFixed(0)} s`);
  }
  const rows = s.robots.map((r, i) => {
    const color = ROBOT_COLORS[robotIndex(r.name, i) % ROBOT_COLORS.length];
    const link = r.link ? "link up" : "<span class=down>link down</span>";
    return `<tr data-robot="${escapeHtml(r.name)}" data-ago="${r.ago.toFixed(1)}"><td><span class=swatch style="background:${color}"></span> ${escapeHtml(r.name)}</td>` +
      `<td>${escapeHtml(r.mode)}</td><td>${link}</td><td class=ago>heard ${Math.round(r.ago)} s ago</td></tr>`;
  });
  document.querySelector("#robots tbody").innerHTML = rows.join("");
  document.getElementById("alerts").innerHTML = s.alerts.map((a) =>
    `<div class=alert data-alert="${a.id}"><span>⚠ t=${a.t.toFixed(0)} s: ${escapeHtml(a.text)}</span><button data-ack="${a.id}">OK</button></div>`).join("");
  document.getElementById("events").innerHTML = s.events.slice().reverse().map((e) =>
    `<li>t=${e.t.toFixed(0)} s · ${escapeHtml(e.text)}</li>`).join("");
  text("footer", `${s.method || ""} · map v${s.map_version} · ${tablet.connects} connection(s)`);
}
const slider = document.getElementById("slider");
let sliding = false;
slider.addEventListener("input", () => { sliding = true; });
slider.addEventListener("change", () => { sliding = false; send({ type: "seek", t: Number(slider.value) }); });
document.getElementById("alerts").addEventListener("click", (e) => {
  const id = e.target.dataset && e.target.dataset.ack;
  if (id !== undefined) send({ type: "ack", id: Number(id) });
});
function escapeHtml(s) { return String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]); }

document.getElementById("legend").innerHTML = LAYERS.map((l) =>
  `<li><span class=swatch style="background:rgb(${l.rgb})"></span>${l.name}</li>`).join("") +
  `<li><span class=swatch style="background:${GREEN}"></span>operator, path, goal</li>` +
  `<li><span class=swatch style="background:${RED}"></span>adversary, risk disc</li>` +
  `<li><span class=swatch style="background:${GOLD}"></span>return events</li>` +
  `<li><span class=swatch style="background:${BLUE}"></span>meetings</li>`;

loadView();
fitCanvas();
draw();
connect();
