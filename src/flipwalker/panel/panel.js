// FlipWalker panel: the same page on `flipwalker serve` and on the ESP32. Relative URLs only;
// the API is protocol.ROUTES. The token is asked once and kept in sessionStorage.
"use strict";
const $ = (id) => document.getElementById(id);
const KEY = "flipwalker-token";
const LEASE_KEY = "flipwalker-lease";
const REFRESH_MS = 200;   // a held drive is re-sent this often, and a keepalive while a motion runs ...
const DRIVE_S = 0.5;      // ... each copy lasting this long: let go (or lose the link) and it stops
let token = sessionStorage.getItem(KEY);
// The control lease: the first motion (or clear) takes it and its answer carries "lease"; every command
// then carries it. The robot stops a motion 0.6 s after its holder's last sign of life (a command or a
// keepalive), so the panel sends one every REFRESH_MS while a motion it follows runs.
let lease = sessionStorage.getItem(LEASE_KEY);
let following = 0;   // motions this tab follows to their outcome
function setLease(id) {
  lease = id;
  if (id) sessionStorage.setItem(LEASE_KEY, id); else sessionStorage.removeItem(LEASE_KEY);
}

const hash = location.hash.match(/token=([^&]+)/);
if (hash) {
  token = decodeURIComponent(hash[1]);
  sessionStorage.setItem(KEY, token);
  history.replaceState(null, "", location.pathname + location.search);
}

// The API's 401 text is for programs ("send 'Authorization: Bearer <token>'"); a person is told what to paste.
function tokenHint(error) {
  const paste = "paste the token printed by flipwalker serve (the robot's: by flipwalker firmware build)";
  if ((error || "").startsWith("wrong token")) return "Wrong token: " + paste + ".";
  return error ? "Token needed: " + paste + "." : "Token (printed by flipwalker serve):";
}

function askToken(error) {
  token = null;
  sessionStorage.removeItem(KEY);
  $("loginmsg").textContent = tokenHint(error);
  if (!$("login").open) $("login").showModal();
}

$("login").addEventListener("close", () => {
  token = $("token").value.trim();
  sessionStorage.setItem(KEY, token);
  connect();
});

async function api(path, body) {
  const init = { headers: { Authorization: "Bearer " + token } };
  if (body) {
    init.method = "POST";
    init.headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  const response = await fetch(path, init);
  let data = {};
  try { data = await response.json(); } catch (e) { /* not JSON */ }
  if (response.status === 401) askToken(data.error);
  return { ok: response.ok, status: response.status, data };
}

// -- commands and their outcomes -----------------------------------------------------------------
function log(text, cls) {
  const item = document.createElement("li");
  item.textContent = text;
  if (cls) item.className = cls;
  $("log").prepend(item);
  while ($("log").children.length > 8) $("log").lastChild.remove();
  return item;
}

async function post(command) {
  const body = lease ? Object.assign({ lease }, command) : command;
  let result = await api("api/command", body);
  if (result.status === 409 && lease && /has ended/.test(result.data.reason || "")) {
    setLease(null);   // ours ran out (idle, released, a restart): ask again without it, once
    result = await api("api/command", command);
  }
  const held = result.status === 409 && lease && /lease held by .*\(tag (\w+),/.exec(result.data.reason || "");
  if (held && held[1] !== lease.slice(0, 4)) setLease(null);   // another's lease is live: ours has ended
  if (result.data && result.data.lease) setLease(result.data.lease);
  return result;
}

async function send(command, quiet) {
  let result;
  try {
    result = await post(command);
  } catch (e) {
    log(command.cmd + ": no link (" + e.message + ")", "bad");
    return null;
  }
  const r = result.data;
  const phase = () => r.phases && r.phases.length ? ", after " + r.phases[r.phases.length - 1][0] + " at "
    + r.phases[r.phases.length - 1][2] + " s" : "";   // a maneuver's timeline so far
  const text = () => command.cmd + " #" + r.id + ": " + r.status + phase() + (r.reason ? " (" + r.reason + ")" : "");
  if (!result.ok) { log(r.id ? text() : command.cmd + ": " + (r.error || result.status), "bad"); return r; }
  if (quiet) return r;
  const item = log(text());
  following++;
  try {
    while (r.status === "queued" || r.status === "running") {   // follow it to its one outcome
      await new Promise((ok) => setTimeout(ok, 400));
      const next = await api("api/command/" + r.id);
      if (!next.ok) break;
      Object.assign(r, next.data);
      item.textContent = text();
    }
  } finally {
    following--;
  }
  item.className = r.status === "done" ? "" : "bad";
  return r;
}

// a sign of life while a motion runs (a held drive is its own: it is re-sent)
setInterval(() => {
  if (lease && following > 0 && !held) api("api/command", { cmd: "keepalive", lease }).catch(() => {});
}, REFRESH_MS);
// leaving says goodbye: the lease is free for the next one at once
window.addEventListener("pagehide", () => {
  if (!lease || !token) return;
  fetch("api/command", { method: "POST", keepalive: true, body: JSON.stringify({ cmd: "release", lease }),
    headers: { Authorization: "Bearer " + token, "Content-Type": "application/json" } }).catch(() => {});
});

// -- who drives ------------------------------------------------------------------------------------
let estopped = false;
function showLease(t) {
  const l = t.lease, mine = !!(l && lease && l.tag === lease.slice(0, 4));
  estopped = !!t.estop;
  $("lease").textContent = mine ? "you drive" : l ? "driven by " + (l.holder || "another client") + " (free in "
    + Math.ceil(l.expires_s) + " s unless it goes on)" : "nobody drives";
  $("lease").className = "badge " + (mine ? "" : l ? "busy" : "idle");
  $("takeover").hidden = mine;
  $("takeover").disabled = !!l;
  $("takeover").textContent = estopped ? "Clear e-stop & take over" : "Take over";
}
$("takeover").addEventListener("click", () => send({ cmd: "clear" }));

function commandOf(button) {
  const cmd = { cmd: button.dataset.cmd };
  if (cmd.cmd.startsWith("flip")) cmd.steps = Number($("steps").value);
  if (cmd.cmd === "travel") cmd.distance = Number($("distance").value);
  if (cmd.cmd === "goto") { cmd.x = Number($("goto_x").value); cmd.y = Number($("goto_y").value); }
  if (button.dataset.direction) cmd.direction = button.dataset.direction;
  if (button.dataset.segment) { cmd.segment = button.dataset.segment; cmd.angle = Number($("angle").value); }
  return cmd;
}

document.querySelectorAll("button[data-cmd]").forEach((button) =>
  button.addEventListener("click", () => send(commandOf(button))));

// -- hold-to-drive with the deadman --------------------------------------------------------------
let held = null;
function driveCommand(where) {
  const d = Number($("duty").value);
  if (where === "left" || where === "right") return { cmd: "turn", speed: where === "left" ? d : -d, duration: DRIVE_S };
  const s = where === "up" ? d : -d;
  return { cmd: "drive", left: s, right: s, duration: DRIVE_S };
}
function hold(where) {
  if (held && held.where === where) return;
  release();
  const command = driveCommand(where);
  held = { where, timer: setInterval(() => send(command, true), REFRESH_MS) };
  send(command, true);
}
function release() {
  if (!held) return;
  clearInterval(held.timer);
  held = null;
  send({ cmd: "drive", left: 0, right: 0, duration: 0 }, true);
}
document.querySelectorAll("button[data-drive]").forEach((button) => {
  button.addEventListener("pointerdown", (e) => { e.preventDefault(); hold(button.dataset.drive); });
  ["pointerup", "pointerleave", "pointercancel"].forEach((t) => button.addEventListener(t, release));
  button.addEventListener("contextmenu", (e) => e.preventDefault());   // a long press on a phone
});
window.addEventListener("blur", release);

const ARROWS = { ArrowUp: "up", ArrowDown: "down", ArrowLeft: "left", ArrowRight: "right" };
const KEYS = { " ": "stop", Escape: "estop", f: "flip_forward", b: "flip_backward", c: "clear" };
document.addEventListener("keydown", (e) => {
  if (e.target.tagName === "INPUT" || e.ctrlKey || e.metaKey || e.altKey) return;
  const k = e.key.length === 1 ? e.key.toLowerCase() : e.key;
  if (ARROWS[k]) { e.preventDefault(); if (!e.repeat) hold(ARROWS[k]); return; }
  if (e.repeat) return;
  if (KEYS[k]) { e.preventDefault(); send(commandOf({ dataset: { cmd: KEYS[k] } })); }
  if (k === "n" || k === "m") send({ cmd: "step", direction: k === "n" ? "forward" : "backward" });
});
document.addEventListener("keyup", (e) => { if (held && ARROWS[e.key] === held.where) release(); });

// -- telemetry: readout and drawing ----------------------------------------------------------------
const fmt = (v) => (typeof v === "number" ? v.toFixed(2) : v === null || v === undefined ? "-" : v);
function show(t) {
  showLease(t);
  $("mode").textContent = t.estop ? "E-STOP latched" : t.mode;
  $("mode").className = "badge " + (t.estop || t.mode === "error" ? "bad" : t.mode === "idle" ? "" : "busy");
  const c = t.config || {};
  const rows = [
    ["pose", c.pose + (c.top ? ", " + c.top + " on top" : "") + (c.lead ? ", " + c.lead + " leads" : "")],
    ["progress", Math.round(100 * (c.progress || 0)) + " %"],
    ["legs a / b", fmt(t.legs.a) + "° / " + fmt(t.legs.b) + "°"],
    ["wheels", fmt(t.wheels.left) + " / " + fmt(t.wheels.right) + " rad/s"],
    ["battery", fmt(t.battery.v) + " V " + fmt(t.battery.i) + " A " + fmt(t.battery.p) + " W"],
    ["odometry", t.odom ? fmt(t.odom.x) + ", " + fmt(t.odom.y) + " m, " + fmt(t.odom.yaw * 180 / Math.PI) + "°" : "-"],
    ["queue / running", t.queue + " / " + (t.current === null ? "-" : "#" + t.current)],
    ["uptime", fmt(t.uptime) + " s"],
    ["last error", t.last_error || "-"],
  ];
  $("tele").replaceChildren(...rows.flatMap(([k, v]) => {
    const dt = document.createElement("dt"), dd = document.createElement("dd");
    dt.textContent = k; dd.textContent = v;
    return [dt, dd];
  }));
  draw(t);
  record(t);
}

// Side view, mm. Each segment's pitch comes from its accelerometer (about (0,0,+g) flat, (0,0,-g) upside
// down). The segment nearer upright is the base; the other is turned `psi` degrees clockwise about one of
// the base's edges: 0 lying behind it, 180 upside down on top, 360 lying in front; below 0 or above 360
// it droops behind or in front (the joint lifted). psi is tracked from frame to frame, so a flip reads
// as one continuous turn, and set from `lead` whenever the robot lies flat.
const SEG = 250, THICK = 32, SERVO = 27, LEG = 174;   // Model L: one segment, t = r + R, d, L
const rad = Math.PI / 180;
let view = null;   // {base, psi} of the last drawing
const still = { a: 0, b: 0 };   // pitch estimate of each segment, degrees
let lastUptime = null;           // uptime of the last telemetry record
function pitches(t) {   // accelerometer when it feels only gravity; while it swings, the gyro carries on
  const dt = lastUptime === null ? 0 : Math.max(0, Math.min(0.5, t.uptime - lastUptime));
  lastUptime = t.uptime;
  for (const s of ["a", "b"]) {
    const imu = t.imu && t.imu[s];
    if (!imu) continue;
    if (Math.abs(Math.hypot(...imu.acc) - 9.81) < 1.5) still[s] = Math.atan2(-imu.acc[0], imu.acc[2]) / rad;
    else still[s] += (imu.gyro[1] * dt) / rad;
  }
  return { a: still.a, b: still.b };
}
function rotate([x, y], deg, [px, py]) {
  const a = -deg * rad, c = Math.cos(a), s = Math.sin(a);
  return [px + c * (x - px) - s * (y - py), py + s * (x - px) + c * (y - py)];
}
function place(id, corners, servo, tip) {
  const g = $("seg-" + id), flip = (p) => p[0].toFixed(1) + "," + (-p[1]).toFixed(1);
  g.querySelector("polygon").setAttribute("points", corners.map(flip).join(" "));
  const leg = g.querySelector(".leg");
  [["x1", servo[0]], ["y1", -servo[1]], ["x2", tip[0]], ["y2", -tip[1]]].forEach(([k, v]) => leg.setAttribute(k, v.toFixed(1)));
  const mid = corners.reduce((m, p) => [m[0] + p[0] / 4, m[1] + p[1] / 4], [0, 0]);
  g.querySelector("text").setAttribute("x", mid[0].toFixed(1));
  g.querySelector("text").setAttribute("y", (-mid[1] + 5).toFixed(1));
}
function turnOf(c, th) {
  const up = (s) => Math.cos(th[s] * rad), swap = (s) => (s === "a" ? "b" : "a");
  let base = view ? view.base : "a", psi = view ? view.psi : null;
  const next = c.top ? swap(c.top) : up(swap(base)) > up(base) + 0.3 ? swap(base) : base;
  if (next !== base && psi !== null) psi = 360 - psi;   // the same picture seen from the other segment
  base = next;
  const other = swap(base), fold = (((th[other] - th[base]) % 360) + 360) % 360;
  let near = psi === null ? 0 : psi;
  if (c.pose === "flat" && c.lead) near = c.lead === other ? 360 : 0;
  psi = [fold - 360, fold, fold + 360].reduce((best, x) => (Math.abs(x - near) < Math.abs(best - near) ? x : best));
  view = { base, psi: Math.max(-180, Math.min(540, psi)) };
  return view;
}
function draw(t) {
  const c = t.config || {}, th = pitches(t);
  const { base, psi } = turnOf(c, th), other = base === "a" ? "b" : "a";
  // boxes list corners rear-bottom, front-bottom, front-top, rear-top in the segment's own frame
  const baseBox = [[0, 0], [SEG, 0], [SEG, THICK], [0, THICK]];
  const behind = [[-SEG, 0], [0, 0], [0, THICK], [-SEG, THICK]];
  const [pivot, start, turn] = psi < 0 ? [[0, 0], behind, psi]
    : psi <= 180 ? [[0, THICK], behind, psi]
      : psi <= 360 ? [[SEG, THICK], [[SEG, 2 * THICK], [0, 2 * THICK], [0, THICK], [SEG, THICK]], psi - 180]
        : [[SEG, 0], [[SEG, 0], [2 * SEG, 0], [2 * SEG, THICK], [SEG, THICK]], psi - 360];
  const otherBox = start.map((p) => rotate(p, turn, pivot));
  const tilt = (p) => rotate(p, th[base], [SEG / 2, 0]);
  const legOf = (box, deg) => {   // servo SERVO mm behind the front end; at 0 the leg folds to the rear
    const [p0, p1, , p3] = box;
    const u = [(p1[0] - p0[0]) / SEG, (p1[1] - p0[1]) / SEG], n = [(p0[0] - p3[0]) / THICK, (p0[1] - p3[1]) / THICK];
    const s = [p1[0] - u[0] * SERVO - n[0] * THICK / 2, p1[1] - u[1] * SERVO - n[1] * THICK / 2];
    const a = (deg || 0) * rad;
    return [s, [s[0] + LEG * (Math.sin(a) * n[0] - Math.cos(a) * u[0]), s[1] + LEG * (Math.sin(a) * n[1] - Math.cos(a) * u[1])]];
  };
  const parts = [[base, baseBox], [other, otherBox]].map(([id, box]) => {
    const [s, tip] = legOf(box, t.legs[id]);
    return [id, box.map(tilt), tilt(s), tilt(tip)];
  });
  // rest the drawing on the ground: its lowest corner or leg tip touches the ground line
  const low = Math.min(...parts.flatMap(([, box, , tip]) => box.concat([tip]).map((p) => p[1])));
  const lift = (p) => [p[0], p[1] - low];
  parts.forEach(([id, box, s, tip]) => place(id, box.map(lift), lift(s), lift(tip)));
  $("pose").textContent = (c.pose || "unknown") + " | a " + th.a.toFixed(0) + "°, b " + th.b.toFixed(0) + "°";
}

// -- live plot: battery power and leg angles over the last 30 s, on the body's own clock (uptime) ----------
const PLOT_S = 30;
const LEG_MAX = 135;   // degrees either side of folded: the servo's range
const samples = [];    // [uptime s, battery W, leg a deg, leg b deg]
// the path: the odometry's x, y (m) and, over the twin, the truth in its frame (/api/twin: the robot has none)
const path = { odom: [], truth: [] };
let plotting = "time";
function trace(list, x, y) {
  const last = list[list.length - 1];
  if (typeof x === "number" && !(last && Math.hypot(x - last[0], y - last[1]) < 0.005)) list.push([x, y]);
  if (list.length > 2000) list.shift();
}
function record(t) {
  if (typeof t.uptime !== "number") return;
  const o = t.odom, last = path.odom[path.odom.length - 1];
  if (samples.length && t.uptime < samples[samples.length - 1][0]) samples.length = path.odom.length = 0;   // the body restarted
  if (o && !o.x && !o.y && !o.yaw && last && (last[0] || last[1])) path.odom.length = path.truth.length = 0;   // reset
  if (o) trace(path.odom, o.x, o.y);
  samples.push([t.uptime, Number(t.battery.p) || 0, Number(t.legs.a) || 0, Number(t.legs.b) || 0]);
  while (samples[0][0] < t.uptime - PLOT_S) samples.shift();
  plot();
}
function line(g, points, colour, width = 2) {
  g.strokeStyle = colour;
  g.lineWidth = width;
  g.beginPath();
  points.forEach(([x, y], i) => (i ? g.lineTo(x, y) : g.moveTo(x, y)));
  g.stroke();
}
function plot() {
  const canvas = $("plot"), g = canvas.getContext("2d"), w = canvas.width, h = canvas.height, half = h / 2, pad = 6;
  g.clearRect(0, 0, w, h);
  g.font = "12px system-ui, sans-serif";
  if (plotting === "path") return drawPath(canvas, g, w, h);
  const now = samples.length ? samples[samples.length - 1][0] : 0;
  const top = 1.15 * Math.max(1, ...samples.map((s) => s[1]));   // W at the top of the upper band
  const y = [null, (v) => half - pad - (v / top) * (half - 2 * pad),   // upper band: power, 0 at its foot
    (v) => 1.5 * half - (v / LEG_MAX) * (half / 2 - pad)];            // lower band: legs, 0 in its middle
  g.strokeStyle = "#2f3640";
  g.lineWidth = 1;
  g.beginPath();
  g.moveTo(0, half); g.lineTo(w, half);
  g.moveTo(0, y[2](0)); g.lineTo(w, y[2](0));
  for (let s = 5; s < PLOT_S; s += 5) { const x = w - (s / PLOT_S) * w; g.moveTo(x, 0); g.lineTo(x, h); }
  g.stroke();
  [[1, "#34a853", y[1]], [2, "#1a73e8", y[2]], [3, "#e37400", y[2]]].forEach(([k, colour, at]) =>
    line(g, samples.map((s) => [w - ((now - s[0]) / PLOT_S) * w, at(s[k])]), colour));
  g.fillStyle = "#9aa0a6";
  g.fillText(top.toFixed(1) + " W", 4, 14);
  g.fillText("0 W", 4, half - 4);
  g.fillText("+" + LEG_MAX + "°", 4, half + 14);
  g.fillText("-" + LEG_MAX + "°", 4, h - 4);
  for (let s = 10; s < PLOT_S; s += 10) g.fillText("-" + s + " s", w - (s / PLOT_S) * w + 3, 14);
  canvas.dataset.samples = samples.length;
}
function drawPath(canvas, g, w, h) {   // x (forward at the start) right, y up, one scale, the origin in view
  const all = [[0, 0], ...path.odom, ...path.truth], lo = [0, 1].map((i) => Math.min(...all.map((p) => p[i])));
  const hi = [0, 1].map((i) => Math.max(...all.map((p) => p[i])));
  const k = Math.min((w - 24) / Math.max(0.2, hi[0] - lo[0]), (h - 24) / Math.max(0.2, hi[1] - lo[1]));   // px/m
  const at = ([x, y]) => [w / 2 + (x - (lo[0] + hi[0]) / 2) * k, h / 2 - (y - (lo[1] + hi[1]) / 2) * k];
  const grid = [0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10].find((m) => m * k >= 30) || 20;
  g.strokeStyle = "#2f3640";
  g.lineWidth = 1;
  g.beginPath();
  for (let i = -60; i <= 60; i++) {   // through the origin, every `grid` m
    const [x, y] = at([i * grid, i * grid]);
    g.moveTo(x, 0); g.lineTo(x, h); g.moveTo(0, y); g.lineTo(w, y);
  }
  g.stroke();
  line(g, path.truth.map(at), "#34a853", 6);   // under the odometry's, wider: seen where they meet
  line(g, path.odom.map(at), "#1a73e8");
  g.fillStyle = "#1a73e8";
  const [x, y] = at(path.odom[path.odom.length - 1] || [0, 0]);
  g.fillRect(x - 3, y - 3, 6, 6);
  g.fillStyle = "#9aa0a6";
  g.fillText("grid " + grid + " m", 4, 14);
  Object.assign(canvas.dataset, { odom: path.odom.length, truth: path.truth.length });
}
document.querySelectorAll("button[data-plot]").forEach((button) => button.addEventListener("click", () => {
  plotting = button.dataset.plot;
  document.querySelectorAll("button[data-plot]").forEach((b) => b.classList.toggle("on", b === button));
  $("key-time").hidden = !($("key-path").hidden = plotting === "time");
  plot();
}));
let truthPoll = null;
function followTruth(twin) {
  clearInterval(truthPoll);
  $("key-truth").hidden = !twin;
  if (twin) truthPoll = setInterval(() => api("api/twin").then((r) => {
    if (r.ok) trace(path.truth, r.data.true_odom.x, r.data.true_odom.y);
  }).catch(() => {}), 300);
}

// -- live links: telemetry (SSE, polling as fallback) and camera -----------------------------------
let events = null, poller = null;
function link(ok) {
  $("link").textContent = ok ? "online" : "offline";
  $("link").className = "badge " + (ok ? "" : "bad");
}
function poll() {
  clearInterval(poller);
  poller = setInterval(async () => {
    try { const r = await api("api/status"); link(r.ok); if (r.ok) show(r.data); } catch (e) { link(false); }
  }, 500);
}
function connect() {
  if (!token) { askToken(); return; }
  const q = "?token=" + encodeURIComponent(token);
  if (events) events.close();
  clearInterval(poller);
  let heard = false;
  events = new EventSource("api/events" + q);
  events.onmessage = (e) => { heard = true; link(true); show(JSON.parse(e.data)); };
  events.onerror = () => {
    link(false);
    if (!heard) { events.close(); poll(); }   // no SSE on this body (or a bad token): poll instead
  };
  api("api/status").then((r) => { if (r.ok) show(r.data); }).catch(() => link(false));
  // the chase camera is a view from outside the robot: only the twin's server has it (/api/twin says so)
  // and its truth, which the path plot draws beside the odometry
  api("api/twin").then((r) => { offerChase(r.ok); followTruth(r.ok); }).catch(() => offerChase(false));
  api("api/robots").then((r) => offerRobots(r.ok ? r.data : null)).catch(() => offerRobots(null));
  const camera = $("camera");
  camera.onerror = () => { $("camnote").textContent = "camera: no stream, retrying"; setTimeout(() => { camera.src = streamURL() + "&t=" + Date.now(); }, 3000); };
  camera.onload = () => { $("camnote").textContent = viewing + " camera"; };
  camera.src = streamURL();
}

// -- which robot: a server of several (serve --robots N) serves each one's API and panel under /<name>/ ------
function offerRobots(data) {
  const select = $("robots");
  select.hidden = !(data && data.robots && data.robots.length > 1);
  if (select.hidden) return;
  select.replaceChildren(...data.robots.map((name) => new Option("robot " + name, name, false, name === data.this)));
}
// relative: from / or /r2/ alike, ../r1/ is /r1/
$("robots").addEventListener("change", (e) => { location.href = "../" + e.target.value + "/" + location.hash; });

// -- which camera: the robot's own, or (over the twin) the chase camera behind and above it ----------------
let viewing = "onboard";
function streamURL() {
  return "stream?token=" + encodeURIComponent(token) + (viewing === "onboard" ? "" : "&camera=" + viewing);
}
function offerChase(twin) {
  const chase = $("view-chase");
  chase.disabled = !twin;
  chase.textContent = twin ? "chase" : "chase: twin only";
  if (!twin && viewing !== "onboard") showCamera("onboard");
}
function showCamera(name) {
  viewing = name;
  document.querySelectorAll("button[data-camera]").forEach((b) => b.classList.toggle("on", b.dataset.camera === name));
  $("camera").alt = name + " camera";
  $("camera").src = streamURL();
}
document.querySelectorAll("button[data-camera]").forEach((button) =>
  button.addEventListener("click", () => showCamera(button.dataset.camera)));
connect();
