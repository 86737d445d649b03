// The Analysis view: the thesis analyses for the console's configuration now, from
// GET /api/analysis, drawn with uPlot. Modes (chapter 9) as a table and the spine's mode shapes;
// chapter 10's step comparison; the chapter 8 power and compliance ellipses at the endpoint in
// the i_R–i_β plane (uPlot's x/y mode, equal scales on both axes); the chapter 4 statics margins
// over the workspace. Refetched after a settings change and every 5 s while the view is shown.
// Same-origin requests carry the spar_token cookie that the printed URL set.
import uPlot from "/vendor/uPlot.esm.js";
import { PLOT_COLORS } from "/web/plots.js";

const $ = (id) => document.getElementById(id);
const REFRESH_MS = 5000;
const AXIS = { stroke: "#8b98a5", grid: { stroke: "#2a333c" }, ticks: { stroke: "#2a333c" } };
const TEXT = "#e6ebef";
const PANEL = "#181e24";
const DASHES = [undefined, [8, 4], [2, 3], [10, 3, 2, 3], [4, 4], [1, 5]];
const deg = (rad) => (rad * 180) / Math.PI;
const fixed = (v, d) => (v === null || v === undefined || !Number.isFinite(v) ? "–" : v.toFixed(d));

const view = {
  visible: false, data: null, charts: {}, signatures: {}, inFlight: false, again: false,
  renders: 0, timer: null, error: null,
};

// ------------------------------------------------------------------ chart helpers
// Write each series' short tag beside one of its points (``tagAt``: an index, "peak" or, by
// default, the last point), so that lines are told apart without colour.
function tagIndex(s, ys) {
  if (Number.isInteger(s.tagAt)) return s.tagAt;
  if (s.tagAt === "peak") return ys.reduce((best, v, k) => (v > ys[best] ? k : best), 0);
  let k = ys.length - 1;
  while (k >= 0 && (ys[k] === null || ys[k] === undefined)) k -= 1;
  return k;
}

function endLabels() {
  return {
    hooks: {
      draw: [(u) => {
        const { ctx } = u;
        ctx.save();
        ctx.font = `${11 * devicePixelRatio}px system-ui, sans-serif`;
        ctx.fillStyle = TEXT;
        ctx.textBaseline = "middle";
        const line = 13 * devicePixelRatio;
        const placed = []; // [left, top, right, bottom] of the tags drawn so far
        const free = (box) => placed.every((b) => box[2] < b[0] || box[0] > b[2] || box[3] < b[1] || box[1] > b[3]);
        u.series.forEach((s, i) => {
          if (i === 0 || !s.show || !s.tag) return;
          const ys = u.data[i];
          const k = tagIndex(s, ys);
          if (k < 0 || ys[k] === null || ys[k] === undefined) return;
          const x = u.valToPos(u.data[0][k], "x", true);
          const y = u.valToPos(ys[k], s.scale, true);
          const last = k === ys.length - 1;
          const width = ctx.measureText(s.tag).width;
          const left = last ? x - 6 * devicePixelRatio - width : x + 6 * devicePixelRatio;
          // above the point (below it for ``tagBelow``), moved on until it overlaps no other tag
          const step = s.tagBelow ? line : -line;
          let top = y + (s.tagBelow ? 0.7 : -0.7) * line;
          for (let tries = 0; tries < 6 && !free([left, top - line / 2, left + width, top + line / 2]); tries += 1) {
            top += step;
          }
          placed.push([left, top - line / 2, left + width, top + line / 2]);
          ctx.textAlign = "left";
          ctx.fillText(s.tag, left, top);
        });
        ctx.restore();
      }],
    },
  };
}

// Label each point of x/y (mode 2) series that carry ``pointTags``.
function pointLabels() {
  return {
    hooks: {
      draw: [(u) => {
        const { ctx } = u;
        ctx.save();
        ctx.font = `${11 * devicePixelRatio}px system-ui, sans-serif`;
        ctx.fillStyle = TEXT;
        const gap = 9 * devicePixelRatio;
        u.series.forEach((s, i) => {
          if (i === 0 || !s.pointTags) return;
          const [xs, ys] = u.data[i];
          xs.forEach((xv, k) => {
            const x = u.valToPos(xv, "x", true);
            const y = u.valToPos(ys[k], "y", true);
            // beside a point on the horizontal axis, above or below one on the vertical axis
            if (Math.abs(xv) >= Math.abs(ys[k])) {
              ctx.textAlign = xv < 0 ? "right" : "left";
              ctx.textBaseline = "bottom";
              ctx.fillText(s.pointTags[k], x + (xv < 0 ? -gap : gap), y - 2);
            } else {
              ctx.textAlign = "left";
              ctx.textBaseline = ys[k] < 0 ? "top" : "bottom";
              ctx.fillText(s.pointTags[k], x + gap / 2, y + (ys[k] < 0 ? gap : -gap) / 2);
            }
          });
        });
        ctx.restore();
      }],
    },
  };
}

function widthOf(element, fallback) {
  return Math.max(element.clientWidth || fallback, 240);
}

// A uPlot chart in ``element``, rebuilt when its series change, else given the new data.
function chart(key, element, signature, build, data, height = 220) {
  const old = view.charts[key];
  if (old && view.signatures[key] === signature) {
    old.setData(data);
    return old;
  }
  if (old) old.destroy();
  const plot = new uPlot({ ...build(), width: widthOf(element, 420), height }, data, element);
  view.charts[key] = plot;
  view.signatures[key] = signature;
  return plot;
}

// Equal units per pixel on x and y, centred on 0, holding every point (for the ellipses).
function fitEqual(plot) {
  let extent = 0;
  for (let i = 1; i < plot.data.length; i += 1) {
    const [xs, ys] = plot.data[i];
    xs.forEach((x, k) => { extent = Math.max(extent, Math.abs(x), Math.abs(ys[k])); });
  }
  extent = (extent || 1) * 1.15;
  const { width, height } = plot.bbox;
  const wide = width / Math.max(height, 1);
  const x = extent * Math.max(1, wide);
  const y = extent * Math.max(1, 1 / wide);
  const same = (scale, half) => Math.abs(scale.max - half) <= 1e-9 * half && Math.abs(scale.min + half) <= 1e-9 * half;
  if (same(plot.scales.x, x) && same(plot.scales.y, y)) return; // settled (this runs on setSize)
  plot.batch(() => {
    plot.setScale("x", { min: -x, max: x });
    plot.setScale("y", { min: -y, max: y });
  });
}

// The legend's swatch shows the line's dash as well as its colour.
function legendDash(u, i) {
  const { dash } = u.series[i];
  if (!dash || !dash.length) return "solid";
  return dash[0] <= 2 ? "dotted" : "dashed";
}

function xyOptions({ xLabel, yLabel, series }) {
  return {
    mode: 2,
    scales: { x: { time: false, auto: false }, y: { auto: false } },
    axes: [{ ...AXIS, label: xLabel, labelSize: 22 }, { ...AXIS, label: yLabel, labelSize: 22, size: 48 }],
    legend: { live: false, markers: { dash: legendDash } },
    cursor: { show: false },
    series: [{}, ...series],
    plugins: [pointLabels()],
    // the plotting area's final size is known here (also after every resize)
    hooks: { setSize: [(u) => fitEqual(u)] },
  };
}

function lineOptions({ xLabel, yLabel, series, yRange }) {
  return {
    scales: { x: { time: false }, y: yRange ? { range: yRange } : {} },
    axes: [{ ...AXIS, label: xLabel, labelSize: 22 }, { ...AXIS, label: yLabel, labelSize: 22, size: 56 }],
    legend: { live: false, markers: { dash: legendDash } },
    cursor: { show: false },
    series: [{ label: xLabel }, ...series],
    plugins: [endLabels()],
  };
}

function cell(row, text, header = false) {
  const el = document.createElement(header ? "th" : "td");
  el.textContent = text;
  if (header) el.scope = "row";
  row.append(el);
  return el;
}

// ------------------------------------------------------------------ the four sections
function drawModes(modes) {
  const rows = Math.max(modes.parallel.length, modes.serial.length);
  const body = $("modes-table").querySelector("tbody");
  body.replaceChildren();
  for (let k = 0; k < rows; k += 1) {
    const row = document.createElement("tr");
    const p = modes.parallel[k];
    const s = modes.serial[k];
    cell(row, `${k + 1}`, true);
    cell(row, p ? fixed(p.frequency_hz, 2) : "–").className = "parallel-f";
    cell(row, p ? fixed(p.damping_ratio, 3) : "–").className = "parallel-z";
    cell(row, s ? fixed(s.frequency_hz, 2) : "–").className = "serial-f";
    cell(row, s ? fixed(s.damping_ratio, 3) : "–").className = "serial-z";
    body.append(row);
  }
  $("modes-note").textContent =
    `At spine length ${fixed(modes.spine_length_m, 2)} m, load ${fixed(modes.load_kg, 2)} kg` +
    `${modes.rate_feedback ? "" : ", tachometer off"}. ${modes.model_note}`;
  const series = [
    ...modes.parallel.map((m, k) => ({
      label: `parallel mode ${k + 1} (${fixed(m.frequency_hz, 1)} Hz)`, tag: `P${k + 1}`, tagAt: 1,
      stroke: PLOT_COLORS[k % PLOT_COLORS.length], width: 2,
      points: { show: true, size: 8, fill: PLOT_COLORS[k % PLOT_COLORS.length] },
    })),
    ...modes.serial.map((m, k) => ({
      label: `serial mode ${k + 1} (${fixed(m.frequency_hz, 1)} Hz)`, tag: `S${k + 1}`, tagAt: 1,
      stroke: PLOT_COLORS[(k + 3) % PLOT_COLORS.length], width: 2, dash: [8, 4],
      points: { show: true, size: 8, fill: PANEL, width: 2 },
    })),
  ];
  const data = [modes.shape_stations_m, ...[...modes.parallel, ...modes.serial].map((m) => m.spine_deflection)];
  chart("modes", $("chart-modes"), `${modes.parallel.length}/${modes.serial.length}`, () => lineOptions({
    xLabel: "distance from the pivot along the spine [m]",
    yLabel: "deflection [–]",
    series, yRange: [-1.1, 1.1],
  }), data);
}

function drawStep(step) {
  const p = step.parallel;
  const s = step.serial;
  const norm = (values, by) => values.map((v) => v / by);
  const data = [p.t_s, norm(p.theta1e_rad, p.step_rad), norm(p.theta1_rad, p.step_rad),
    norm(s.theta1e_rad, s.step_rad), norm(s.theta1_rad, s.step_rad), p.t_s.map(() => 1)];
  chart("step", $("chart-step"), "5", () => lineOptions({
    xLabel: "time after the step [s]",
    yLabel: "angle / step Δθ [–]",
    series: [
      { label: "parallel θ1e (endpoint)", tag: "P θ1e", tagAt: "peak", stroke: PLOT_COLORS[0], width: 2.5 },
      { label: "parallel θ1 (base)", tag: "P θ1", tagAt: "peak", tagBelow: true, stroke: PLOT_COLORS[0], width: 1, dash: [2, 3] },
      { label: "serial θ1e (endpoint)", tag: "S θ1e", tagAt: "peak", stroke: PLOT_COLORS[2], width: 2.5, dash: [8, 4] },
      { label: "serial θ1 (base)", tag: "S θ1", tagAt: "peak", tagBelow: true, stroke: PLOT_COLORS[2], width: 1, dash: [10, 3, 2, 3] },
      { label: "the step", stroke: "#9aa5b1", width: 1, dash: [1, 4] },
    ],
  }), data);
  const body = $("step-table").querySelector("tbody");
  body.replaceChildren(...[p, s].map((r) => {
    const row = document.createElement("tr");
    cell(row, r.robot, true);
    cell(row, fixed(r.endpoint_magnitude, 3));
    cell(row, fixed(r.base_magnitude, 3));
    return row;
  }));
  const ratio = p.endpoint_magnitude / s.endpoint_magnitude;
  $("step-note").textContent =
    `Step Δθ = ${fixed(p.step_rad, 4)} rad at ${fixed(step.spine_length_m, 2)} m, prefilter ` +
    `${fixed(step.prefilter_rad_s, 1)} rad/s; endpoint magnitude parallel / serial = ` +
    `${fixed(ratio, 2)}. ${step.model_note}`;
}

const IN_PLANE = ["+radial", "-radial", "+beta", "-beta"];
const TAGS = { "+radial": "+i_R", "-radial": "−i_R", "+beta": "+i_β", "-beta": "−i_β" };

function drawEllipses(power, compliance) {
  const split = (points) => [points.map((q) => q[0]), points.map((q) => q[1])];
  const powerData = [null, split(power.link_section), split(IN_PLANE.map((k) => power.cable_points[k]))];
  const powerChart = chart("power", $("chart-power"), "2", () => xyOptions({
    xLabel: "i_R (radial) [–]", yLabel: "i_β (spine angle) [–]",
    series: [
      { label: "link case 1/√(dᵀLCd) (eq 8.7)", stroke: PLOT_COLORS[0], width: 2, points: { show: false } },
      {
        label: "cable case, minimum-force spine (eq 8.9)", stroke: PLOT_COLORS[2], width: 0,
        paths: () => null, points: { show: true, size: 10, fill: PLOT_COLORS[2] },
        pointTags: IN_PLANE.map((k) => TAGS[k]),
      },
    ],
  }), powerData, 300);
  fitEqual(powerChart);
  const compData = [null, split(compliance.section),
    split(IN_PLANE.map((k) => compliance.directional_points[k]))];
  const compChart = chart("compliance", $("chart-compliance"), "2", () => xyOptions({
    xLabel: "i_R (radial) [–]", yLabel: "i_β (spine angle) [–]",
    series: [
      { label: "compliance ellipsoid, semi-axes eig LC (eq 8.17)", stroke: PLOT_COLORS[1], width: 2, points: { show: false } },
      {
        label: "dᵀLCd along i_R and i_β", stroke: PLOT_COLORS[1], width: 0, paths: () => null,
        points: { show: true, size: 10, fill: PANEL, width: 2 }, pointTags: IN_PLANE.map((k) => TAGS[k]),
      },
    ],
  }), compData, 300);
  fitEqual(compChart);
  const body = $("power-table").querySelector("tbody");
  body.replaceChildren(...["+radial", "-radial", "+beta", "-beta", "+alpha", "-alpha"].map((k) => {
    const row = document.createElement("tr");
    cell(row, k.replace("radial", "i_R").replace("beta", "i_β").replace("alpha", "i_α"), true);
    cell(row, fixed(power.link[k], 3));
    cell(row, fixed(power.cable[k], 3));
    cell(row, fixed(compliance.directional[k.slice(1)], 3));
    return row;
  }));
  $("power-note").textContent =
    `Eigenvalues of LC: ${power.axes.values.map((v) => fixed(v, 3)).join(", ")}. ${power.model_note} ` +
    compliance.model_note;
}

function drawStatics(statics, pose) {
  const lengths = statics.spine_length_m;
  const series = statics.curves.map((c, j) => ({
    label: `β = ${deg(c.spine_angle_rad).toFixed(0)}°`, tag: `${deg(c.spine_angle_rad).toFixed(0)}°`,
    stroke: PLOT_COLORS[j % PLOT_COLORS.length], width: 2, dash: DASHES[j % DASHES.length],
    points: { show: true, size: 5, fill: j % 2 ? PANEL : PLOT_COLORS[j % PLOT_COLORS.length] },
  }));
  const signature = statics.curves.map((c) => c.spine_angle_rad.toFixed(4)).join(",");
  chart("margin", $("chart-margin"), signature, () => lineOptions({
    xLabel: "spine length [m]", yLabel: "spine force margin [N]",
    series: [...series, { label: "slack below 0", stroke: "#ff5a4f", width: 1, dash: [3, 3], points: { show: false } }],
  }), [lengths, ...statics.curves.map((c) => c.spine_force_margin_n), lengths.map(() => 0)]);
  chart("tension", $("chart-tension"), signature, () => lineOptions({
    xLabel: "spine length [m]", yLabel: "largest cable tension [N]", series,
  }), [lengths, ...statics.curves.map((c) => c.max_tension_n)]);
  const slack = statics.curves.flatMap((c) => {
    const where = lengths.filter((_, k) => c.slack[k]);
    return where.length
      ? [`β = ${deg(c.spine_angle_rad).toFixed(0)}°: ${fixed(where[0], 2)}–${fixed(where[where.length - 1], 2)} m`]
      : [];
  });
  const spine = statics.spine_mode === "passive" ? "passive spine" :
    statics.spine_reference === "minimum" ? "active spine tracking the minimum" : "active spine";
  $("statics-summary").textContent =
    `${spine}, load ${fixed(statics.load_kg, 2)} kg, gravity ${statics.gravity ? "on" : "off"}: ` +
    `worst margin ${fixed(statics.worst_margin_n, 1)} N; ` +
    (slack.length ? `slack (margin < 0) at ${slack.join("; ")}.` : "no slack anywhere in the workspace.") +
    ` Here (R = ${fixed(pose.spine_length_m, 2)} m, β = ${fixed(deg(pose.spine_angle_rad), 1)}°): ` +
    `minimum ${fixed(pose.min_spine_force_n, 1)} N, spine ${fixed(pose.spine_force_n, 1)} N, ` +
    `margin ${fixed(pose.spine_force_margin_n, 1)} N.`;
  $("statics-summary").classList.toggle("bad", statics.slack_anywhere);
  $("statics-note").textContent = statics.model_note;
}

function draw(data) {
  view.data = data;
  const pose = data.pose;
  $("analysis-pose").textContent =
    `Endpoint (${pose.endpoint_m.map((v) => fixed(v, 3)).join(", ")}) m: spine length ` +
    `${fixed(pose.spine_length_m, 3)} m, spine angle ${fixed(deg(pose.spine_angle_rad), 1)}°, ` +
    // the base angle means nothing at the vertical (the analyses take it as 0 there)
    `base angle ${pose.spine_angle_rad < 1e-3 ? "– (vertical)" : `${fixed(deg(pose.base_angle_rad), 1)}°`}` +
    ` — configuration ${data.config_version}.`;
  drawModes(data.modes);
  drawStep(data.step);
  drawEllipses(data.power, data.compliance);
  drawStatics(data.statics, pose);
  view.renders += 1;
}

// ------------------------------------------------------------------ fetching and the view
async function refresh() {
  if (!view.visible) return;
  if (view.inFlight) { view.again = true; return; }
  view.inFlight = true;
  const status = $("analysis-status");
  status.textContent = "computing…";
  try {
    const reply = await fetch("/api/analysis");
    const body = await reply.json();
    if (!reply.ok) {
      view.error = body.detail;
      status.textContent = `unavailable (${reply.status}): ${typeof body.detail === "string" ? body.detail : JSON.stringify(body.detail)}`;
    } else {
      view.error = null;
      draw(body);
      status.textContent = `updated ${new Date(body.computed_at_unix_s * 1000).toLocaleTimeString()}`;
    }
  } catch (error) {
    view.error = String(error);
    status.textContent = `unavailable: ${error}`;
  } finally {
    view.inFlight = false;
    if (view.again) { view.again = false; refresh(); }
  }
}

function show(name) {
  const analysis = name === "analysis";
  view.visible = analysis;
  document.body.dataset.view = name;
  $("analysis").hidden = !analysis;
  $("view-operate").setAttribute("aria-pressed", String(!analysis));
  $("view-analysis").setAttribute("aria-pressed", String(analysis));
  clearInterval(view.timer);
  view.timer = null;
  if (analysis) {
    refresh();
    view.timer = setInterval(() => { if (!document.hidden) refresh(); }, REFRESH_MS);
  }
}

function resize() {
  for (const plot of Object.values(view.charts)) {
    const element = plot.root.parentElement;
    const width = widthOf(element, plot.width);
    if (Math.abs(width - plot.width) > 4) plot.setSize({ width, height: plot.height });
  }
}

export function initAnalysis() {
  $("view-operate").addEventListener("click", () => show("operate"));
  $("view-analysis").addEventListener("click", () => show("analysis"));
  $("analysis-refresh").addEventListener("click", refresh);
  // app.js announces every configuration the console accepted (Settings → PATCH /api/config)
  document.addEventListener("spar:config", () => refresh());
  new ResizeObserver(resize).observe($("analysis"));
  window.sparAnalysis = view; // for the browser tests: the data, the charts and the renders
  if (location.hash === "#analysis") show("analysis");
}
