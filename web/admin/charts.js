// Small inline-SVG charts for the learning curves: lines against dialogues, and appraisal bars.

const NS = "http://www.w3.org/2000/svg";
const W = 360;
const H = 190;
const PAD = { l: 40, r: 10, t: 12, b: 30 };

function el(name, attrs = {}, text) {
  const e = document.createElementNS(NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (text !== undefined) e.textContent = text;
  return e;
}

/** Trailing mean over the last `w` values (fewer at the start). */
export function movingAverage(values, w) {
  const out = [];
  let sum = 0;
  for (let i = 0; i < values.length; i++) {
    sum += values[i];
    if (i >= w) sum -= values[i - w];
    out.push(sum / Math.min(i + 1, w));
  }
  return out;
}

function niceTicks(min, max, count = 4) {
  if (!(max > min)) return [min];
  const raw = (max - min) / count;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((m) => m * mag).find((s) => s >= raw) || raw;
  const ticks = [];
  for (let v = Math.ceil(min / step) * step; v <= max + 1e-9; v += step) ticks.push(+v.toFixed(10));
  return ticks;
}

function frame(svg, { xMax, yMin, yMax, yFormat, xLabel }) {
  const pw = W - PAD.l - PAD.r;
  const ph = H - PAD.t - PAD.b;
  const x = (v) => PAD.l + (xMax > 1 ? ((v - 1) / (xMax - 1)) * pw : pw / 2);
  const y = (v) => PAD.t + ph - ((v - yMin) / (yMax - yMin || 1)) * ph;
  const g = el("g", { class: "axis" });
  for (const t of niceTicks(yMin, yMax)) {
    g.append(el("line", { x1: PAD.l, x2: W - PAD.r, y1: y(t), y2: y(t), class: t === 0 ? "zero" : "grid" }));
    g.append(el("text", { x: PAD.l - 6, y: y(t) + 4, "text-anchor": "end" }, yFormat(t)));
  }
  const xt = xMax <= 1 ? [1] : [...new Set([1, ...niceTicks(1, xMax, 4).filter((v) => v >= 1 && Number.isInteger(v)), xMax])];
  for (const t of xt) {
    if (t !== xMax && xMax - t < xMax * 0.08) continue;
    g.append(el("text", { x: x(t), y: H - PAD.b + 16, "text-anchor": "middle" }, String(t)));
  }
  g.append(el("text", { x: W - PAD.r, y: H - 2, "text-anchor": "end", class: "label" }, xLabel));
  svg.append(g);
  return { x, y };
}

function svgRoot(label) {
  const svg = el("svg", { viewBox: `0 0 ${W} ${H}`, role: "img", "aria-label": label, class: "chart" });
  svg.append(el("title", {}, label));
  return svg;
}

/**
 * A line chart: raw values as faint dots, their moving average as a line.
 * values: numbers per dialogue (dialogue 1..n).
 */
export function curveChart({ label, values, window, yMin, yMax, yFormat = String, className = "" }) {
  const svg = svgRoot(label);
  if (className) svg.classList.add(className);
  const n = values.length;
  if (yMin === undefined) yMin = Math.min(0, ...values);
  if (yMax === undefined) yMax = Math.max(1, ...values);
  if (yMax === yMin) yMax = yMin + 1;
  const { x, y } = frame(svg, { xMax: Math.max(n, 1), yMin, yMax, yFormat, xLabel: "dialogue" });
  if (!n) {
    svg.append(el("text", { x: W / 2, y: H / 2, "text-anchor": "middle", class: "empty" }, "No ended dialogues yet"));
    return svg;
  }
  const dots = el("g", { class: "raw" });
  values.forEach((v, i) => dots.append(el("circle", { cx: x(i + 1), cy: y(v), r: 1.6 })));
  svg.append(dots);
  const avg = movingAverage(values, window);
  const d = avg.map((v, i) => `${i ? "L" : "M"}${x(i + 1).toFixed(1)},${y(v).toFixed(1)}`).join("");
  svg.append(el("path", { d, class: "line" }));
  return svg;
}

/** Appraisals per dialogue: thumbs up as bars above the axis, thumbs down below. */
export function appraisalChart({ label, pos, neg }) {
  const svg = svgRoot(label);
  svg.classList.add("appraisals");
  const n = pos.length;
  const top = Math.max(1, ...pos);
  const bottom = Math.max(1, ...neg);
  const { x, y } = frame(svg, { xMax: Math.max(n, 1), yMin: -bottom, yMax: top, yFormat: (v) => String(Math.abs(v)), xLabel: "dialogue" });
  if (!n) {
    svg.append(el("text", { x: W / 2, y: H / 2, "text-anchor": "middle", class: "empty" }, "No ended dialogues yet"));
    return svg;
  }
  const bw = Math.max(1, (W - PAD.l - PAD.r) / n - 1);
  const g = el("g");
  for (let i = 0; i < n; i++) {
    const cx = x(i + 1) - bw / 2;
    if (pos[i]) g.append(el("rect", { x: cx, y: y(pos[i]), width: bw, height: y(0) - y(pos[i]), class: "pos" }));
    if (neg[i]) g.append(el("rect", { x: cx, y: y(0), width: bw, height: y(-neg[i]) - y(0), class: "neg" }));
  }
  svg.append(g);
  return svg;
}
