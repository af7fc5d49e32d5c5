// The uPlot prototype of a beamlab live figure (benchmark only: benchmarks/charting.py).
//
// uplot_figure.py prepends uPlot's IIFE build (uPlot.iife.min.js, v1.6.32, MIT), which
// defines `uPlot` in this module's scope. The protocol is beamlab.live's, mirrored:
//   browser -> kernel  {type: "control", name, value, seq} | {type: "sync"}
//   kernel -> browser  {type: "update", full, series, titles, text, status, values, seq, ack,
//                       kernel_ms} + one float32 buffer (beamlab.live.packed_series)
// with at most one control request in flight (values arriving meanwhile replace each other).
// Each panel of the figure is its own uPlot chart in "mode 2" (each series its own x and y:
// an s-plane locus is not ordered in x), so an update redraws only the panels whose series
// changed. uPlot draws ordered lines itself; what it lacks is drawn here on its canvas, from
// `paths` functions (marker kinds: its points are circles only; lines broken by gaps whose
// x is not in order) and from its hooks (the
// horizontal/vertical lines, the stripes (hspan) and the text at data points). The read-out is
// a nearest-point search in uPlot's setCursor hook (mode 2 has no live legend), the zoom is
// uPlot's own drag-select (double-click restores).
// After every chart an update touched has fired its "draw" hook, the root's data-frame is
// incremented (the benchmark awaits that, then the next animation frame, as for beamlab.live),
// and data-draw-ms says how long the message's handling and uPlot's drawing took.

const FONT = '"DejaVu Serif", "Bitstream Vera Serif", Georgia, "Times New Roman", serif';

function unpack(series, buffers) {
  if (!buffers || !buffers.length) return;
  const b = buffers[0];
  const bytes = b instanceof ArrayBuffer ? b : b.buffer.slice(b.byteOffset, b.byteOffset + b.byteLength);
  const all = new Float32Array(bytes);
  for (const s of Object.values(series)) {
    for (const key of ["x", "y", "x2", "y2"]) {
      const ref = s[key];
      if (ref && ref.f32) s[key] = all.subarray(ref.f32[0], ref.f32[0] + ref.f32[1]);
    }
  }
}

// uPlot breaks a line only at null (a NaN would be skipped, joining across the gap): plain
// arrays with null for NaN.
function column(a) {
  const n = a ? a.length : 0, out = new Array(n);
  for (let i = 0; i < n; i++) { const v = a[i]; out[i] = Number.isFinite(v) ? v : null; }
  return out;
}

// A `paths` builder for markers of one kind ("o", "D", "s", "x"), in canvas pixels.
function markerPaths(kind, sizeCss) {
  return (u, si) => {
    const [xs, ys] = u.data[si];
    const r = sizeCss * devicePixelRatio, p = new Path2D();
    for (let i = 0; i < xs.length; i++) {
      if (xs[i] == null || ys[i] == null) continue;
      const X = u.valToPos(xs[i], "x", true), Y = u.valToPos(ys[i], "y", true);
      if (kind === "D") { p.moveTo(X, Y - r); p.lineTo(X + r, Y); p.lineTo(X, Y + r); p.lineTo(X - r, Y); p.closePath(); }
      else if (kind === "s") p.rect(X - r, Y - r, 2 * r, 2 * r);
      else if (kind === "x") { p.moveTo(X - r, Y - r); p.lineTo(X + r, Y + r); p.moveTo(X - r, Y + r); p.lineTo(X + r, Y - r); }
      else { p.moveTo(X + r, Y); p.arc(X, Y, r, 0, 2 * Math.PI); }
    }
    return { stroke: p, fill: kind === "x" ? null : p, clip: null, flags: 3 };
  };
}

// uPlot's own line builder breaks a line at null by clipping x ranges, which only works
// for x in order: an s-plane locus (unordered, broken where a branch leaves the view) would
// be joined across its gaps. Such lines get a plain polyline instead.
const LINEAR = uPlot.paths.linear();
function polyline(u, si) {
  const [xs, ys] = u.data[si], p = new Path2D();
  let pen = false;
  for (let i = 0; i < xs.length; i++) {
    if (xs[i] == null || ys[i] == null) { pen = false; continue; }
    const X = u.valToPos(xs[i], "x", true), Y = u.valToPos(ys[i], "y", true);
    if (pen) p.lineTo(X, Y); else { p.moveTo(X, Y); pen = true; }
  }
  return { stroke: p, fill: null, clip: null, flags: 0 };
}
function linePaths(u, si, i0, i1) {
  const [xs, ys] = u.data[si];
  if (xs.length && (xs[0] == null || ys[0] == null)) return polyline(u, si);
  for (let i = 1; i < xs.length; i++) {
    if (xs[i] == null || ys[i] == null || xs[i] < xs[i - 1]) return polyline(u, si);
  }
  return LINEAR(u, si, i0, i1);
}

function uSeries(s) {
  const common = { label: s.label || "", alpha: s.alpha ?? 1, points: { show: false },
    facets: [{ scale: "x", auto: false }, { scale: "y", auto: false }] };
  if (s.kind === "scatter") {
    return Object.assign(common, { stroke: s.edge || s.color || "#222", fill: s.markerfill || s.color || "#222",
      width: 1, paths: markerPaths(s.marker || "o", s.size ?? 4) });
  }
  return Object.assign(common, { stroke: s.color || "#222", width: s.width ?? 1.6, dash: s.dash || undefined,
    paths: s.marker ? markerPaths(s.marker, s.size ?? 4) : linePaths });
}

const DRAWN = ["line", "scatter"];

// The series uPlot cannot draw, on its canvas: below the data (hspan, hline, vline) or above (text).
function drawExtras(u, list, above) {
  const ctx = u.ctx, { left, top, width, height } = u.bbox, dpr = devicePixelRatio;
  ctx.save();
  ctx.beginPath(); ctx.rect(left, top, width, height); ctx.clip();
  for (const s of list) {
    ctx.globalAlpha = s.alpha ?? 1;
    ctx.strokeStyle = s.color || "#333"; ctx.fillStyle = s.fill || s.color || "#333";
    ctx.lineWidth = (s.width ?? 1) * dpr; ctx.setLineDash((s.dash || []).map(d => d * dpr));
    if (!above && s.kind === "hspan") {
      for (let i = 0; i < s.y.length; i++) {
        const a = u.valToPos(s.y[i], "y", true), b = u.valToPos(s.y2[i], "y", true);
        ctx.fillRect(left, Math.min(a, b), width, Math.abs(b - a));
      }
    } else if (!above && s.kind === "hline") {
      for (const v of s.y) { const Y = u.valToPos(v, "y", true); ctx.beginPath(); ctx.moveTo(left, Y); ctx.lineTo(left + width, Y); ctx.stroke(); }
    } else if (!above && s.kind === "vline") {
      for (const v of s.x) { const X = u.valToPos(v, "x", true); ctx.beginPath(); ctx.moveTo(X, top); ctx.lineTo(X, top + height); ctx.stroke(); }
    } else if (above && s.kind === "text") {
      ctx.globalAlpha = 1; ctx.font = `${(s.size ?? 11) * dpr}px ${FONT}`;
      ctx.textAlign = s.align || "left"; ctx.textBaseline = "middle";
      for (let i = 0; i < s.x.length; i++) {
        ctx.fillText((s.text || [])[i] ?? "", u.valToPos(s.x[i], "x", true) + (s.dx ?? 0) * dpr,
          u.valToPos(s.y[i], "y", true) + (s.dy ?? 0) * dpr);
      }
    }
  }
  ctx.restore();
}

function axisOpts(axis, side) {
  const out = { label: axis.label || "", font: `11px ${FONT}`, labelFont: `12px ${FONT}`,
    grid: { stroke: "rgba(0,0,0,0.12)", width: 1 }, ticks: { stroke: "#222", width: 1, size: 4 },
    stroke: "#222", side };
  if (axis.ticks) {
    out.splits = () => axis.ticks.map(t => t[0]);
    out.values = () => axis.ticks.map(t => t[1]);
  }
  return out;
}

function render({ model, el }) {
  el.classList.add("charting-uplot");
  el.dataset.lmSuppressShortcuts = "true";
  const controlsBox = document.createElement("div");
  controlsBox.className = "charting-controls";
  controlsBox.addEventListener("keydown", e => e.stopPropagation());
  const textLine = document.createElement("div");
  textLine.className = "charting-text";
  const figureBox = document.createElement("div");
  figureBox.className = "charting-figure";
  const statusBox = document.createElement("div");
  statusBox.className = "charting-status";
  const readout = document.createElement("div");
  readout.className = "charting-readout";
  readout.hidden = true;
  el.append(controlsBox, textLine, figureBox);
  figureBox.append(statusBox, readout);

  const state = { series: {}, titles: {}, text: "", status: "", values: {}, seq: 0, kernel_ms: 0 };
  let inFlight = false, pending = null, sentAt = 0, seqSent = 0, frame = 0, shownText = null;
  function send(name, value) {
    seqSent += 1; inFlight = true; sentAt = performance.now();
    model.send({ type: "control", name, value, seq: seqSent });
  }
  function onValue(name, value) {
    if (inFlight && performance.now() - sentAt < 3000) { pending = { name, value }; return; }
    send(name, value);
  }
  const inputs = {};
  for (const spec of model.get("controls")) {
    if (spec.kind !== "slider" && spec.kind !== "logslider") continue;
    const wrap = document.createElement("label");
    wrap.className = "charting-control";
    wrap.dataset.control = spec.name; wrap.dataset.kind = spec.kind;
    const name = document.createElement("span"); name.textContent = spec.label;
    const input = document.createElement("input"); input.type = "range";
    const log = spec.kind === "logslider";
    const toPos = v => log ? Math.log10(v) : v, fromPos = p => log ? Math.pow(10, p) : p;
    input.min = toPos(spec.min); input.max = toPos(spec.max); input.step = spec.step ?? "any";
    input.value = toPos(spec.value);
    const shown = document.createElement("span");
    const fmt = v => Number(v).toPrecision(spec.digits ?? 3) + (spec.unit ? " " + spec.unit : "");
    shown.textContent = fmt(spec.value);
    input.addEventListener("input", () => { const v = fromPos(Number(input.value)); shown.textContent = fmt(v); onValue(spec.name, v); });
    input._set = v => { input.value = toPos(v); shown.textContent = fmt(v); };
    inputs[spec.name] = input;
    wrap.append(name, input, shown);
    controlsBox.appendChild(wrap);
  }

  const spec = model.get("figure");
  const W = spec.width || 760, H = spec.height || 320;
  figureBox.style.width = W + "px"; figureBox.style.height = H + "px";
  const panels = spec.panels || [];
  const charts = [];          // per panel: {u, ids, extras, wrap}
  el.chartingCharts = charts; // for profiling from the page
  let waiting = new Set(), tMsg = 0;

  function allSeries() { return Object.assign({}, model.get("base_series"), state.series); }

  // Converted once per series object (an update replaces only the series that changed).
  const columns = new WeakMap();
  function panelData(ids, series) {
    return [null, ...ids.map(id => {
      const s = series[id];
      if (!columns.has(s)) columns.set(s, [column(s.x), column(s.y)]);
      return columns.get(s);
    })];
  }

  function nearest(u, ids, series) {
    const cx = u.cursor.left, cy = u.cursor.top;
    if (cx == null || cx < 0) return null;
    let best = null, bestD = Infinity;
    ids.forEach((id, j) => {
      const [xs, ys] = u.data[j + 1];
      for (let i = 0; i < xs.length; i++) {
        if (xs[i] == null || ys[i] == null) continue;
        const X = u.valToPos(xs[i], "x"), Y = u.valToPos(ys[i], "y");
        const d = (X - cx) * (X - cx) + (Y - cy) * (Y - cy);
        if (d < bestD) { bestD = d; best = { s: series[id], x: xs[i], y: ys[i], X, Y }; }
      }
    });
    return best;
  }

  function build(index, series) {
    const panel = panels[index];
    const ids = Object.keys(series).filter(id => (series[id].panel ?? 0) === index && DRAWN.includes(series[id].kind))
      .sort((a, b) => (series[a].z ?? 0) - (series[b].z ?? 0));
    const extras = () => { const all = allSeries(); return Object.values(all).filter(s => (s.panel ?? 0) === index && !DRAWN.includes(s.kind)); };
    const [fx0, fy0, fx1, fy1] = panel.rect || [0, 0, 1, 1];
    const wrap = document.createElement("div");
    wrap.className = "charting-panel";
    Object.assign(wrap.style, { left: fx0 * W + "px", top: fy0 * H + "px" });
    figureBox.appendChild(wrap);
    const x = panel.x || {}, y = panel.y || {};
    const scale = a => Object.assign({ auto: false, time: false, distr: a.scale === "log" ? 3 : 1 },
      a.lim ? { range: (u, lo, hi) => (lo == null ? a.lim : [lo, hi]), min: a.lim[0], max: a.lim[1] } : {});
    const title = (state.titles || {})[index] ?? panel.title;
    const chart = { ids, wrap };
    const opts = {
      mode: 2, width: (fx1 - fx0) * W, height: (fy1 - fy0) * H - (title ? 20 : 0), title: title || undefined,
      legend: { show: false }, pxAlign: 0,
      scales: { x: scale(x), y: scale(y) },
      axes: [axisOpts(x, 2), axisOpts(y, 3)],
      cursor: { drag: { x: true, y: true, setScale: true }, points: { show: false } },
      series: [{}, ...ids.map(id => uSeries(series[id]))],
      hooks: {
        drawClear: [u => drawExtras(u, extras(), false)],
        draw: [u => {
          drawExtras(u, extras(), true);
          if (waiting.delete(index) && waiting.size === 0) drawn();
        }],
        setCursor: [u => {
          const hit = nearest(u, chart.ids, allSeries());
          if (!hit) { readout.hidden = true; return; }
          const name = l => (l || "").replace(/\s*\([^()]*\)$/, ""), unit = l => ((/\(([^()]*)\)$/.exec(l || "") || [])[1] || "");
          readout.textContent = `${hit.s.label ? hit.s.label + ": " : ""}${name(x.label)} = ${hit.x.toPrecision(4)} ${unit(x.label)}, ${name(y.label)} = ${hit.y.toPrecision(4)} ${unit(y.label)}`;
          readout.hidden = false;
          readout.style.left = (fx0 * W + u.bbox.left / devicePixelRatio + hit.X + 12) + "px";
          readout.style.top = (fy0 * H + u.bbox.top / devicePixelRatio + hit.Y - 24) + "px";
        }],
      },
    };
    chart.u = new uPlot(opts, panelData(ids, series), wrap);
    charts[index] = chart;
  }

  function drawn() {
    frame += 1;
    if (shownText !== state.text) { textLine.innerHTML = state.text; shownText = state.text; }
    statusBox.textContent = state.status || ""; statusBox.hidden = !state.status;
    el.dataset.drawMs = (performance.now() - tMsg).toFixed(2);
    el.dataset.frame = String(frame);
    el.dataset.seq = String(state.seq);
    el.dataset.status = state.status || "";
    el.dataset.kernelMs = String(state.kernel_ms);
  }

  model.on("msg:custom", (msg, buffers) => {
    if (!msg || msg.type !== "update") return;
    tMsg = performance.now();
    unpack(msg.series, buffers);
    state.series = msg.full ? msg.series : Object.assign({}, state.series, msg.series);
    const oldTitles = state.titles || {};
    for (const key of ["titles", "text", "status", "values", "kernel_ms"]) state[key] = msg[key];
    state.seq = msg.seq;
    for (const [k, v] of Object.entries(state.values || {})) {
      if (inputs[k] && document.activeElement !== inputs[k]) inputs[k]._set(v);
    }
    if (msg.ack !== null && msg.ack === seqSent && inFlight) {
      el.dataset.roundTripMs = (performance.now() - sentAt).toFixed(1);
      inFlight = false;
      if (pending) { const p = pending; pending = null; send(p.name, p.value); }
    }
    const series = allSeries();
    const touched = new Set(Object.values(msg.series).map(s => s.panel ?? 0));
    waiting = new Set();
    panels.forEach((panel, index) => {
      const t = (state.titles || {})[index];
      if (!charts[index]) { waiting.add(index); build(index, series); return; }
      const c = charts[index];
      if (t !== undefined && t !== oldTitles[index]) {
        const node = c.u.root.querySelector(".u-title"); if (node) node.textContent = t;
      }
      if (msg.full || touched.has(index)) { waiting.add(index); c.u.setData(panelData(c.ids, series)); }
    });
    if (!waiting.size) drawn();
  });
  model.send({ type: "sync" });
}

export default { render };
