// The Spar console page: four command sliders (the thesis' four potentiometers), e-stop, live
// plots from /ws/telemetry, the Viser 3D view, alarms, trajectories, recordings and settings;
// the Analysis view (analysis.js) shows the thesis analyses for the configuration now.
// Every request carries the spar_token cookie the printed URL set; the server checks them all.
import { axisBounds, clamp } from "/web/workspace.js";
import { StreamPlot } from "/web/plots.js";
import { initAnalysis } from "/web/analysis.js";

const $ = (id) => document.getElementById(id);
const fmt = (v, d = 3) => (v === null || v === undefined ? "–" : Number(v).toFixed(d));
const vec = (v, d = 3) => v.map((x) => fmt(x, d)).join(", ");
const TELEOP_MAX_HZ = 50;
const HEARTBEAT_MS = 100;

const state = {
  config: null, sample: null, holdsLease: false, client: `page-${Math.random().toString(16).slice(2, 8)}`,
  target: null, dragging: false, lastSent: 0, pending: null, trajectoryId: null, alarms: new Map(),
};

async function api(method, path, body, contentType = "application/json") {
  const options = { method, headers: {} };
  if (body !== undefined) {
    options.headers["content-type"] = contentType;
    options.body = contentType === "application/json" ? JSON.stringify(body) : body;
  }
  const reply = await fetch(path, options);
  const text = await reply.text();
  const data = text ? JSON.parse(text) : null;
  return { ok: reply.ok, status: reply.status, data };
}

function wsUrl(path) {
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  return `${scheme}://${location.host}${path}`;
}

// ------------------------------------------------------------------ plots
const plots = {};
function makePlots(config) {
  const limitA = config.current_limit_a;
  plots.tension = new StreamPlot($("plot-tension"), {
    title: "Cable tension (slack = 0)", unit: "N", series: ["T1", "T2", "T3", "slack"],
  });
  plots.spine = new StreamPlot($("plot-spine"), {
    title: "Spine force", unit: "N", series: ["spine cmd", "spine"],
  });
  plots.error = new StreamPlot($("plot-error"), {
    title: "Endpoint error", unit: "mm", series: ["|error|"],
  });
  plots.current = new StreamPlot($("plot-current"), {
    title: "Motor current", unit: "A", series: ["I1", "I2", "I3"],
    markers: [{ label: "amp limit", value: limitA },
              { label: "motor continuous", value: config.motor_continuous_current_a }],
  });
  plots.temp = new StreamPlot($("plot-temp"), {
    title: "Winding temperature", unit: "°C", series: ["T1", "T2", "T3"],
    markers: [{ label: "fault", value: config.winding_temp_fault_c },
              { label: "max", value: config.winding_temp_max_c }],
  });
  plots.length = new StreamPlot($("plot-length"), {
    title: "Cable length", unit: "m", series: ["L1 cmd", "L1", "L2 cmd", "L2", "L3 cmd", "L3"],
  });
  setInterval(() => Object.values(plots).forEach((p) => p.draw()), 100);
  window.sparPlots = plots; // for the browser tests: how many points each plot has taken
  $("window").addEventListener("change", (e) => {
    Object.values(plots).forEach((p) => { p.windowS = Number(e.target.value); p.dirty = true; });
  });
  $("pause-plots").addEventListener("click", (e) => {
    const paused = e.target.getAttribute("aria-pressed") !== "true";
    e.target.setAttribute("aria-pressed", String(paused));
    e.target.textContent = paused ? "Resume" : "Pause";
    Object.values(plots).forEach((p) => { p.paused = paused; p.dirty = true; });
  });
}

function plotSample(s) {
  const t = s.t_s;
  const slack = s.cable_slack.some((x) => x) ? 0 : null;
  plots.tension.push(t, [...s.cable_tension_n, slack]);
  plots.spine.push(t, [s.spine_force_cmd_n, s.spine_force_n]);
  plots.error.push(t, [1000 * s.endpoint_error_m]);
  plots.current.push(t, s.motor_current_a);
  plots.temp.push(t, s.motor_temp_c);
  plots.length.push(t, [0, 1, 2].flatMap((i) => [s.cable_length_cmd_m[i], s.cable_length_m[i]]));
}

// ------------------------------------------------------------------ telemetry and alarms
const ALARM_TEXT = {
  slack: "slack cable", amplifier_saturation: "amplifier saturation", thermal_warning: "thermal warning",
  thermal_fault: "thermal fault",
};

function updateAlarms(s, linkUp) {
  const active = new Map();
  for (const w of [...s.warnings, ...s.faults]) {
    const [kind, where] = w.split(":");
    active.set(w, { text: `${ALARM_TEXT[kind] || kind} (${where})`, bad: kind.endsWith("fault") });
  }
  if (state.clampedAt && performance.now() - state.clampedAt < 3000) {
    active.set("clamp", { text: "workspace clamp: the command was held at the workspace edge", bad: false });
  }
  if (s.gate_reason) active.set("refused", { text: `infeasible command: ${s.gate_reason}`, bad: false });
  // overruns are a count since start: alarm while it has grown within the last five seconds
  if (state.overruns === undefined || s.loop_overruns > state.overruns) {
    if (state.overruns !== undefined) state.overrunAt = performance.now();
    state.overruns = s.loop_overruns;
  }
  if (state.overrunAt && performance.now() - state.overrunAt < 5000) {
    active.set("overrun", { text: `loop overruns (${s.loop_overruns} so far)`, bad: false });
  }
  if (s.estop) active.set("estop", { text: `e-stop: ${s.estop_reason}`, bad: true });
  if (!linkUp) active.set("link", { text: "link to the robot lost", bad: true });
  for (const key of [...state.alarms.keys()]) if (!active.has(key)) state.alarms.delete(key);
  for (const [key, alarm] of active) {
    if (!state.alarms.has(key)) state.alarms.set(key, { ...alarm, since: new Date() });
  }
  const box = $("alarms");
  box.replaceChildren(...[...state.alarms.values()].map((a) => {
    const el = document.createElement("span");
    el.className = a.bad ? "alarm bad" : "alarm";
    el.textContent = `${a.text} — since ${a.since.toLocaleTimeString()}`;
    return el;
  }));
}

function showSample(s) {
  state.sample = s;
  $("mode").textContent = s.mode;
  $("mode").dataset.mode = s.mode;
  document.body.classList.toggle("estopped", s.estop);
  $("reset").disabled = !s.estop;
  $("readout-endpoint").textContent = `${vec(s.endpoint_m)} m`;
  $("readout-setpoint").textContent = `${vec(s.setpoint_m)} m`;
  $("readout-error").textContent = `${fmt(1000 * s.endpoint_error_m, 1)} mm`;
  $("readout-spine").textContent = `${fmt(s.spine_force_n, 1)} N (${s.spine_mode})`;
  const mine = s.lease_holder === state.client;
  state.holdsLease = mine;
  $("lease").textContent = mine ? "you" : s.lease_holder ? `held by ${s.lease_holder}` : "free";
  $("take-lease").textContent = mine ? "Release control" : "Take control";
  $("progress").value = s.trajectory_progress ?? 0;
  $("pause").disabled = !s.trajectory_id;
  $("pause").textContent = s.trajectory_paused ? "Resume" : "Pause";
  $("pause").setAttribute("aria-pressed", String(Boolean(s.trajectory_paused)));
  if (!state.target) syncSliders(s.setpoint_m);
}

function connectTelemetry() {
  const ws = new WebSocket(wsUrl("/ws/telemetry?rate_hz=50"));
  let last = performance.now();
  ws.onopen = () => { $("link").textContent = "live"; };
  ws.onmessage = (event) => {
    const s = JSON.parse(event.data);
    last = performance.now();
    showSample(s);
    plotSample(s);
    updateAlarms(s, true);
  };
  const watchdog = setInterval(() => {
    if (performance.now() - last > 1000 && state.sample) updateAlarms(state.sample, false);
  }, 500);
  ws.onclose = () => {
    clearInterval(watchdog);
    $("link").textContent = "lost — reconnecting";
    if (state.sample) updateAlarms(state.sample, false);
    setTimeout(connectTelemetry, 1000);
  };
}

// ------------------------------------------------------------------ teleop
let teleop = null;
function connectTeleop() {
  teleop = new WebSocket(wsUrl(`/ws/teleop?client=${state.client}`));
  teleop.onmessage = (event) => {
    const reply = JSON.parse(event.data);
    if (reply.type === "error") {
      state.alarms.set("teleop", { text: `command refused: ${reply.detail}`, bad: false, since: new Date() });
    } else if (reply.type === "lease") {
      state.holdsLease = reply.yours;
    }
  };
  teleop.onclose = () => setTimeout(connectTeleop, 1000);
  setInterval(() => {
    if (teleop.readyState === WebSocket.OPEN && state.holdsLease) {
      teleop.send(JSON.stringify({ type: "heartbeat" }));
    }
  }, HEARTBEAT_MS);
}

function sendSetpoint() {
  if (!teleop || teleop.readyState !== WebSocket.OPEN || !state.target) return;
  const now = performance.now();
  const wait = 1000 / TELEOP_MAX_HZ - (now - state.lastSent);
  if (wait > 0) {
    if (!state.pending) state.pending = setTimeout(() => { state.pending = null; sendSetpoint(); }, wait);
    return;
  }
  state.lastSent = now;
  teleop.send(JSON.stringify({ type: "setpoint", position_m: state.target }));
}

const AXES = [["slider-x", "entry-x"], ["slider-y", "entry-y"], ["slider-z", "entry-z"]];
function syncSliders(point) {
  if (!state.config) return;
  AXES.forEach(([sliderId, entryId], axis) => {
    const [low, high] = axisBounds(state.config.geometry, point, axis);
    const slider = $(sliderId);
    slider.min = low.toFixed(3);
    slider.max = high.toFixed(3);
    // never overwrite what the operator is dragging or typing
    if (document.activeElement !== slider) slider.value = point[axis].toFixed(3);
    if (document.activeElement !== $(entryId)) $(entryId).value = point[axis].toFixed(3);
  });
}

function moveAxis(axis, value) {
  const base = state.target ?? [...state.sample.setpoint_m];
  const point = [...base];
  point[axis] = clamp(value, axisBounds(state.config.geometry, point, axis));
  if (Math.abs(point[axis] - value) > 1e-9) state.clampedAt = performance.now();
  state.target = point;
  syncSliders(point);
  sendSetpoint();
}

function wireSliders() {
  AXES.forEach(([sliderId, entryId], axis) => {
    $(sliderId).addEventListener("input", (e) => moveAxis(axis, Number(e.target.value)));
    $(entryId).addEventListener("change", (e) => moveAxis(axis, Number(e.target.value)));
  });
  const force = (value) => {
    if (!teleop || teleop.readyState !== WebSocket.OPEN) return;
    const point = state.target ?? [...state.sample.setpoint_m];
    teleop.send(JSON.stringify({ type: "setpoint", position_m: point, spine_force_n: value }));
    $("slider-f").value = value;
    $("entry-f").value = value;
  };
  $("slider-f").addEventListener("input", (e) => force(Number(e.target.value)));
  $("entry-f").addEventListener("change", (e) => force(Number(e.target.value)));
  $("take-lease").addEventListener("click", () => {
    const action = state.holdsLease ? "release" : "acquire";
    teleop.send(JSON.stringify({ type: "lease", action }));
    if (action === "release") state.target = null;
  });
}

// ------------------------------------------------------------------ e-stop
function wireEstop() {
  const estop = () => {
    if (teleop && teleop.readyState === WebSocket.OPEN) teleop.send(JSON.stringify({ type: "estop" }));
    api("POST", "/api/estop");
    state.target = null;
  };
  $("estop").addEventListener("click", estop);
  document.addEventListener("keydown", (e) => { if (e.key === "Escape") { e.preventDefault(); estop(); } });
  $("reset").addEventListener("click", () => { $("reset-confirm").hidden = false; });
  $("reset-confirm").addEventListener("click", async () => {
    $("reset-confirm").hidden = true;
    await api("POST", "/api/estop/reset");
  });
}

// ------------------------------------------------------------------ trajectories
function trajectorySpec() {
  const center = [...(state.sample?.setpoint_m ?? [0, 0, 1.4])];
  const shape = $("shape").value;
  const common = { name: shape, center_m: center, plane: $("plane").value };
  const radius = Number($("radius").value);
  const frequency = Number($("frequency").value);
  const revolutions = Number($("revolutions").value);
  const ft = 0.3048;
  if (shape === "circle") return { ...common, kind: "circle", radius_m: radius, frequency_hz: frequency, revolutions };
  if (shape === "flat_spiral") {
    return { ...common, kind: "flat_spiral", radius_start_m: radius / 9, radius_end_m: radius, frequency_hz: frequency, revolutions };
  }
  if (shape === "longitudinal_spiral") {
    return { ...common, kind: "longitudinal_spiral", radius_m: radius, length_m: 1.27, frequency_hz: frequency, revolutions };
  }
  const speed = shape === "box_fast" ? 2 * ft : 0.8 * ft;
  return { name: shape, kind: "box", center_m: center, size_m: [4 * ft, 4 * ft, 2 * ft], speed_m_s: speed };
}

function showReport(reply) {
  const box = $("report");
  if (!reply.ok) {
    box.innerHTML = `<span class="bad">Refused (${reply.status}):</span> `;
    box.append(document.createTextNode(JSON.stringify(reply.data.detail)));
    $("run").disabled = true;
    return;
  }
  const { id, duration_s: duration, report } = reply.data;
  state.trajectoryId = report.feasible ? id : null;
  $("run").disabled = !report.feasible;
  const head = report.feasible
    ? `<span class="ok">Feasible</span> — ${duration.toFixed(1)} s`
    : `<span class="bad">Not feasible</span> — ${report.violations.length} violation(s)`;
  const stats = `peak tension ${report.peak_tension_n.toFixed(1)} N, min ${report.min_tension_n.toFixed(1)} N, ` +
    `peak current ${report.peak_current_a.toFixed(2)} A, peak speed ${report.peak_speed_m_s.toFixed(2)} m/s`;
  box.innerHTML = `${head}<br>${stats}`;
  if (report.violations.length) {
    const list = document.createElement("ul");
    list.id = "violations";
    for (const v of report.violations) {
      const item = document.createElement("li");
      item.textContent = `t = ${v.t_s.toFixed(2)} s: ${v.kind} — ${v.detail}`;
      list.append(item);
    }
    box.append(list);
  }
}

function wireTrajectories() {
  $("trajectory-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    showReport(await api("POST", "/api/trajectories", trajectorySpec()));
  });
  $("upload").addEventListener("change", async (e) => {
    const file = e.target.files[0];
    if (!file) return;
    const text = await file.text();
    const csv = file.name.endsWith(".csv");
    const path = csv ? `/api/trajectories?name=${encodeURIComponent(file.name)}` : "/api/trajectories";
    showReport(await api("POST", path, csv ? text : JSON.parse(text), csv ? "text/csv" : "application/json"));
  });
  $("run").addEventListener("click", async () => {
    if (!state.trajectoryId) return;
    const reply = await api("POST", `/api/trajectories/${state.trajectoryId}/run`);
    if (!reply.ok) showReport(reply);
  });
  $("stop").addEventListener("click", () => api("POST", "/api/motion/stop"));
  $("pause").addEventListener("click", async () => {
    const paused = state.sample?.trajectory_paused;
    const reply = await api("POST", paused ? "/api/motion/resume" : "/api/motion/pause");
    if (!reply.ok) showReport(reply);
  });
}

// ------------------------------------------------------------------ recordings and settings
async function listRecordings() {
  const reply = await api("GET", "/api/recordings");
  const list = $("recording-list");
  list.replaceChildren(...reply.data.map((r) => {
    const item = document.createElement("li");
    item.textContent = `${r.file} — ${r.samples} samples${r.recording ? " (recording)" : ""}`;
    if (r.recording) {
      const stop = document.createElement("button");
      stop.textContent = "Stop";
      stop.addEventListener("click", async () => { await api("POST", `/api/recordings/${r.id}/stop`); listRecordings(); });
      item.append(" ", stop);
    } else {
      for (const format of ["mcap", "csv"]) {
        const link = document.createElement("a");
        link.href = `/api/recordings/${r.id}/download?format=${format}`;
        link.textContent = format.toUpperCase();
        item.append(link);
      }
    }
    return item;
  }));
}

function wireRecordingsAndSettings() {
  $("record").addEventListener("click", async () => { await api("POST", "/api/recordings"); listRecordings(); });
  setInterval(listRecordings, 2000);
  $("settings-form").addEventListener("submit", async (e) => {
    e.preventDefault();
    const patch = { spine_mode: $("spine-mode").value, load_kg: Number($("load").value),
                    prefilter_rad_s: Number($("prefilter").value) };
    const reply = await api("PATCH", "/api/config", patch);
    $("settings-result").textContent = reply.ok ? "applied" : `refused: ${JSON.stringify(reply.data.detail)}`;
    if (reply.ok) {
      applyConfig(reply.data);
      // the Analysis view recomputes for the configuration the console now runs
      document.dispatchEvent(new CustomEvent("spar:config", { detail: reply.data }));
    }
  });
}

function applyConfig(config) {
  state.config = config;
  $("spine-mode").value = config.spine_mode;
  $("load").value = config.load_kg;
  $("prefilter").value = config.prefilter_rad_s;
  $("slider-f").max = config.spine_force_max_n;
  $("slider-f").value = config.spine_force_n;
  $("entry-f").value = config.spine_force_n.toFixed(1);
  const active = config.spine_mode === "active";
  $("slider-f").disabled = !active;
  $("entry-f").disabled = !active;
}

async function main() {
  const reply = await api("GET", "/api/config");
  applyConfig(reply.data);
  makePlots(reply.data);
  wireSliders();
  wireEstop();
  wireTrajectories();
  wireRecordingsAndSettings();
  connectTelemetry();
  connectTeleop();
  listRecordings();
  initAnalysis();
}

main();
