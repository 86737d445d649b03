// Streaming time plots with uPlot: a fixed-size ring per plot, redrawn at most every 100 ms.
// Pausing a plot freezes what is drawn; its ring keeps filling from the stream.
import uPlot from "/vendor/uPlot.esm.js";

const COLORS = ["#4fb3ff", "#54d18a", "#f2b233", "#ff5a4f", "#c792ea", "#9aa5b1"];

export class StreamPlot {
  constructor(element, { title, unit, series, capacity = 30000, markers = [] }) {
    this.names = series;
    this.capacity = capacity;
    this.data = [[], ...series.map(() => [])];
    this.markers = markers; // constant horizontal lines: [{label, value}]
    this.windowS = 10;
    this.paused = false;
    this.dirty = false;
    this.points = 0;
    const width = Math.max(element.clientWidth || 420, 280);
    const opts = {
      title: `${title} [${unit}]`,
      width,
      height: 150,
      scales: { x: { time: false } },
      axes: [{ stroke: "#8b98a5", grid: { stroke: "#2a333c" } },
             { stroke: "#8b98a5", grid: { stroke: "#2a333c" }, size: 56 }],
      legend: { live: false },
      series: [
        { label: "t [s]" },
        ...series.map((name, k) => ({
          label: name, stroke: COLORS[k % COLORS.length], width: 1.5,
          dash: name.includes("cmd") || name.includes("limit") || name.includes("max") ? [6, 4] : undefined,
        })),
        ...markers.map((m) => ({ label: m.label, stroke: "#9aa5b1", dash: [2, 4], width: 1 })),
      ],
    };
    this.plot = new uPlot(opts, [[], ...series.map(() => []), ...markers.map(() => [])], element);
    new ResizeObserver(() => {
      const w = Math.max(element.clientWidth, 280);
      if (Math.abs(w - this.plot.width) > 4) this.plot.setSize({ width: w, height: 150 });
    }).observe(element);
  }

  push(t, values) {
    this.data[0].push(t);
    values.forEach((v, k) => this.data[k + 1].push(v));
    if (this.data[0].length > this.capacity) this.data.forEach((column) => column.shift());
    this.points += 1;
    this.dirty = true;
  }

  draw() {
    if (this.paused || !this.dirty || this.data[0].length === 0) return;
    const t = this.data[0];
    const end = t[t.length - 1];
    let first = t.length - 1;
    while (first > 0 && t[first - 1] >= end - this.windowS) first -= 1;
    const window = this.data.map((column) => column.slice(first));
    const lines = this.markers.map((m) => window[0].map(() => m.value));
    this.plot.setData([...window, ...lines]);
    this.dirty = false;
  }
}

export const PLOT_COLORS = COLORS;
