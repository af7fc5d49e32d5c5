// beamlab LiveFigure: controls and a canvas figure drawn in the browser.
//
// The kernel computes; this file only draws. The protocol (beamlab/live/__init__.py):
//   browser -> kernel  {type: "control", name, value, seq}   one control's new value
//                      {type: "sync"}                        a new view asks for everything
//   kernel -> browser  {type: "update", full, series, titles, text, status, values,
//                       disabled, seq, ack, kernel_ms} + one float32 buffer of the series'
//                       numbers; `series` holds only the series that changed (all if full),
//                       `ack` the browser seq it answers (null if the kernel moved by itself).
// At most one control request is in flight: values arriving meanwhile replace each other, so
// rapid dragging never queues up stale work (the latest value is sent when the kernel
// acknowledges the previous one). The redraw after an update runs in a microtask, once per
// message; after drawing, the root element's data-frame attribute is incremented (tests and
// the benchmark watch it; data-draw-ms and data-hover-ms say what a draw and a read-out's
// frame cost).
//
// The figure's own interactions never reach the kernel: the cursor read-out (hit-tested
// once per animation frame, only while the pointer moves over the figure, and drawn on an
// overlay canvas, so the figure itself is not redrawn), drag-to-zoom (a per-panel override
// of the limits, kept across updates until a double-click or "reset"), and the PNG export.

const FONT = '"DejaVu Serif", "Bitstream Vera Serif", Georgia, "Times New Roman", serif';
const SUPERSCRIPT = { "-": "\u207b", "0": "\u2070", "1": "\u00b9", "2": "\u00b2", "3": "\u00b3",
  "4": "\u2074", "5": "\u2075", "6": "\u2076", "7": "\u2077", "8": "\u2078", "9": "\u2079" };

function niceStep(range, target) {
  const raw = range / Math.max(target, 1);
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const f = raw / mag;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * mag;
}

function fmtTick(v, step) {
  if (Math.abs(v) < step * 1e-6) return "0";
  const decimals = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  const a = Math.abs(v);
  if (a >= 1e5 || a < 1e-4) return v.toExponential(1).replace("e+", "e");
  return v.toFixed(Math.min(decimals, 6)).replace("-", "\u2212");
}

function ticksFor(axis, lo, hi, px, zoomed) {
  if (axis.ticks) {
    const given = axis.ticks.map(([v, label]) => ({ v, label }));
    // Zoomed in between the given ticks: automatic ones instead, so the axis stays readable.
    if (!zoomed || given.filter(t => t.v >= lo && t.v <= hi).length >= 2) return given;
  }
  if (axis.scale === "log" && Math.log10(hi / lo) >= 0.3) {
    const out = [];
    const a = Math.floor(Math.log10(lo)), b = Math.ceil(Math.log10(hi));
    const decades = Math.log10(hi / lo);
    const every = Math.max(1, Math.ceil((b - a) / Math.max(2, px / 55)));
    // Few decades: label 1, 2 and 5 of each decade too (else a panel may show one tick).
    const mantissas = decades < 1.2 ? [1, 2, 3, 5, 7] : decades < 2.5 ? [1, 2, 5] : [1];
    for (let e = a; e <= b; e += every) {
      for (const mnt of mantissas) {
        const v = mnt * Math.pow(10, e);
        if (v < lo * 0.999 || v > hi * 1.001) continue;
        const label = mnt === 1 && (e < -2 || e > 3)
          ? "10" + String(e).split("").map(c => SUPERSCRIPT[c]).join("")
          : fmtTick(v, Math.pow(10, Math.min(e, 0)));
        out.push({ v, label });
      }
    }
    return out;
  }
  const step = niceStep(hi - lo, Math.max(2, Math.floor(px / 70)));
  const out = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
    out.push({ v, label: fmtTick(v, step) });
  }
  return out;
}

function scaler(axis, lo, hi, p0, p1) {
  if (axis.scale === "log") {
    const l0 = Math.log10(lo), l1 = Math.log10(hi);
    return v => p0 + (Math.log10(v) - l0) / (l1 - l0) * (p1 - p0);
  }
  return v => p0 + (v - lo) / (hi - lo) * (p1 - p0);
}

// The inverse of scaler: pixel -> data value (for the zoom rectangle).
function unscaler(axis, lo, hi, p0, p1) {
  if (axis.scale === "log") {
    const l0 = Math.log10(lo), l1 = Math.log10(hi);
    return p => Math.pow(10, l0 + (p - p0) / (p1 - p0) * (l1 - l0));
  }
  return p => lo + (p - p0) / (p1 - p0) * (hi - lo);
}

function dataRange(series, key, scale) {
  let lo = Infinity, hi = -Infinity;
  for (const s of series) {
    for (const k of (key === "x" ? ["x"] : ["y", "y2"])) {
      const arr = s[k];
      if (!arr) continue;
      for (const v of arr) {
        if (v === null || !Number.isFinite(v) || (scale === "log" && v <= 0)) continue;
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
  }
  if (!Number.isFinite(lo)) return scale === "log" ? [1, 10] : [0, 1];
  if (lo === hi) { lo = scale === "log" ? lo / 2 : lo - 1; hi = scale === "log" ? hi * 2 : hi + 1; }
  if (scale !== "log") { const pad = 0.05 * (hi - lo); lo -= pad; hi += pad; }
  else { const pad = Math.pow(hi / lo, 0.04); lo /= pad; hi *= pad; }
  return [lo, hi];
}

// Adds one marker's outline to the current path ("x": two strokes, no area).
function markerPath(ctx, marker, x, y, size) {
  if (marker === "D") {
    ctx.moveTo(x, y - size); ctx.lineTo(x + size, y); ctx.lineTo(x, y + size); ctx.lineTo(x - size, y);
    ctx.closePath();
  } else if (marker === "s") {
    ctx.rect(x - size, y - size, 2 * size, 2 * size);
  } else if (marker === "x") {
    ctx.moveTo(x - size, y - size); ctx.lineTo(x + size, y + size);
    ctx.moveTo(x - size, y + size); ctx.lineTo(x + size, y - size);
  } else {
    ctx.moveTo(x + size, y); ctx.arc(x, y, size, 0, 2 * Math.PI);
  }
}

function drawMarker(ctx, marker, x, y, size) {
  ctx.beginPath();
  markerPath(ctx, marker, x, y, size);
  if (marker !== "x") ctx.fill();
  ctx.stroke();
}

// All markers of a series as one path, filled and stroked once: a path per marker made
// chapter 5's 1500 locus dots the slowest thing on the page (the software rasteriser took
// 20 ms for them). Where the fill and the edge have one colour, the edge is folded into the
// fill (the outline grown by half the line width, exactly what the stroke covers), so the
// path is filled only.
function drawMarkers(ctx, marker, xs, ys, sx, sy, size, oneColour) {
  const grow = !oneColour || marker === "x" ? 0
    : marker === "D" ? ctx.lineWidth * Math.SQRT1_2 : ctx.lineWidth / 2;
  ctx.beginPath();
  for (let i = 0; i < xs.length; i++) {
    if (Number.isFinite(xs[i]) && Number.isFinite(ys[i])) markerPath(ctx, marker, sx(xs[i]), sy(ys[i]), size + grow);
  }
  if (marker === "x") { ctx.stroke(); return; }
  ctx.fill();
  if (!grow) ctx.stroke();
}

// Solid polylines are stroked in pieces of this many segments: one path of hundreds of
// segments crossing each other (a lightly damped oscillation) cost the software rasteriser
// far more than the same segments in pieces (chapter 8's figure: 18 ms against 11 ms).
// Dashed lines stay one path, so that their pattern runs on.
const STROKE_PIECE = 64;

function drawSeries(ctx, s, sx, sy, box, axes) {
  const xs = s.x || [], ys = s.y || [];
  ctx.save();
  ctx.globalAlpha = s.alpha ?? 1;
  ctx.strokeStyle = s.color || "#222";
  ctx.fillStyle = s.fill || s.color || "#222";
  ctx.lineWidth = s.width ?? 1.6;
  ctx.setLineDash(s.dash || []);
  const kind = s.kind || "line";
  if (kind === "line") {
    const piece = s.dash && s.dash.length ? Infinity : STROKE_PIECE;
    ctx.beginPath();
    let pen = false, segments = 0;
    for (let i = 0; i < xs.length; i++) {
      const ok = xs[i] !== null && ys[i] !== null && Number.isFinite(xs[i]) && Number.isFinite(ys[i]) &&
        !(axes.x.scale === "log" && xs[i] <= 0) && !(axes.y.scale === "log" && ys[i] <= 0);
      if (!ok) { pen = false; continue; }
      const X = sx(xs[i]), Y = sy(ys[i]);
      if (!pen) { ctx.moveTo(X, Y); pen = true; continue; }
      ctx.lineTo(X, Y);
      if (++segments >= piece) { ctx.stroke(); ctx.beginPath(); ctx.moveTo(X, Y); segments = 0; }
    }
    ctx.stroke();
    if (s.marker) {
      ctx.setLineDash([]);
      const fill = s.markerfill || s.color || "#222";
      ctx.fillStyle = fill;
      drawMarkers(ctx, s.marker, xs, ys, sx, sy, s.size ?? 4, fill === (s.color || "#222"));
    }
  } else if (kind === "scatter") {
    ctx.setLineDash([]);
    const fill = s.markerfill || s.color || "#222", edge = s.edge || s.color || "#222";
    ctx.fillStyle = fill;
    ctx.strokeStyle = edge;
    drawMarkers(ctx, s.marker || "o", xs, ys, sx, sy, s.size ?? 4, fill === edge);
  } else if (kind === "vline") {
    for (const v of xs) { if (!Number.isFinite(v)) continue; ctx.beginPath(); ctx.moveTo(sx(v), box.y0); ctx.lineTo(sx(v), box.y1); ctx.stroke(); }
  } else if (kind === "hline") {
    for (const v of ys) { if (!Number.isFinite(v)) continue; ctx.beginPath(); ctx.moveTo(box.x0, sy(v)); ctx.lineTo(box.x1, sy(v)); ctx.stroke(); }
  } else if (kind === "band") {           // fill between y and y2 along x
    const y2 = s.y2 || [];
    ctx.beginPath();
    for (let i = 0; i < xs.length; i++) { const X = sx(xs[i]), Y = sy(ys[i]); i ? ctx.lineTo(X, Y) : ctx.moveTo(X, Y); }
    for (let i = xs.length - 1; i >= 0; i--) ctx.lineTo(sx(xs[i]), sy(y2[i]));
    ctx.closePath(); ctx.fill();
  } else if (kind === "hspan") {          // horizontal stripes y[i]..y2[i] across the panel
    for (let i = 0; i < ys.length; i++) {
      const a = sy(ys[i]), b = sy(s.y2[i]);
      ctx.fillRect(box.x0, Math.min(a, b), box.x1 - box.x0, Math.abs(b - a));
    }
  } else if (kind === "rect") {           // boxes x[i]..x2[i] by y[i]..y2[i]
    for (let i = 0; i < xs.length; i++) {
      const a = sx(xs[i]), b = sx(s.x2[i]), c = sy(ys[i]), d = sy(s.y2[i]);
      if (![a, b, c, d].every(isFinite)) continue;
      const colour = Array.isArray(s.colors) ? s.colors[i] : null;
      if (colour) { ctx.fillStyle = colour; }
      ctx.globalAlpha = s.alpha ?? 1;
      if (s.fill !== "none") ctx.fillRect(Math.min(a, b), Math.min(c, d), Math.abs(b - a), Math.abs(d - c));
      if (s.edge) { ctx.globalAlpha = 1; ctx.strokeStyle = s.edge; ctx.strokeRect(Math.min(a, b), Math.min(c, d), Math.abs(b - a), Math.abs(d - c)); }
    }
  } else if (kind === "text") {
    ctx.globalAlpha = 1;
    ctx.font = `${s.size ?? 11}px ${FONT}`;
    ctx.textAlign = s.align || "left";
    ctx.textBaseline = s.baseline || "middle";
    const texts = s.text || [];
    for (let i = 0; i < xs.length; i++) {
      if (Number.isFinite(xs[i]) && Number.isFinite(ys[i])) ctx.fillText(texts[i] ?? "", sx(xs[i]) + (s.dx ?? 0), sy(ys[i]) + (s.dy ?? 0));
    }
  }
  ctx.restore();
}

// Draws one panel; returns its view (box, limits, scales, series) for the pointer's use.
// panel.zoom, if set, holds the user's limits {x: [lo, hi], y: [lo, hi]}.
function drawPanel(ctx, panel, series, W, H) {
  const [fx0, fy0, fx1, fy1] = panel.rect || [0, 0, 1, 1];
  const m = Object.assign({ left: 62, right: 14, top: 30, bottom: 44 }, panel.margin || {});
  const box = { x0: fx0 * W + m.left, x1: fx1 * W - m.right, y0: fy0 * H + m.top, y1: fy1 * H - m.bottom };
  const axes = { x: panel.x || {}, y: panel.y || {} };
  const own = series.filter(s => (s.panel ?? 0) === panel.index);
  const scaled = own.filter(s => s.kind !== "vline" && s.kind !== "text" && s.kind !== "hspan" && !s.nolimits);
  const zoom = panel.zoom;
  const [xlo, xhi] = zoom ? zoom.x : axes.x.lim || dataRange(scaled.filter(s => s.kind !== "hline"), "x", axes.x.scale);
  const [ylo, yhi] = zoom ? zoom.y : axes.y.lim || dataRange(scaled, "y", axes.y.scale);
  const sx = scaler(axes.x, xlo, xhi, box.x0, box.x1);
  const sy = scaler(axes.y, ylo, yhi, box.y1, box.y0);
  ctx.font = `11px ${FONT}`;
  ctx.fillStyle = "#222"; ctx.strokeStyle = "#222"; ctx.lineWidth = 1;
  // grid and ticks
  const xt = ticksFor(axes.x, xlo, xhi, box.x1 - box.x0, !!zoom);
  const yt = ticksFor(axes.y, ylo, yhi, box.y1 - box.y0, !!zoom);
  ctx.save(); ctx.strokeStyle = "rgba(0,0,0,0.12)";
  for (const t of xt) { const X = sx(t.v); if (X < box.x0 - 0.5 || X > box.x1 + 0.5) continue; if (panel.grid !== false) { ctx.beginPath(); ctx.moveTo(X, box.y0); ctx.lineTo(X, box.y1); ctx.stroke(); } }
  for (const t of yt) { const Y = sy(t.v); if (Y < box.y0 - 0.5 || Y > box.y1 + 0.5) continue; if (panel.grid !== false) { ctx.beginPath(); ctx.moveTo(box.x0, Y); ctx.lineTo(box.x1, Y); ctx.stroke(); } }
  ctx.restore();
  ctx.textAlign = "center"; ctx.textBaseline = "top";
  for (const t of xt) { const X = sx(t.v); if (X < box.x0 - 0.5 || X > box.x1 + 0.5) continue; ctx.beginPath(); ctx.moveTo(X, box.y1); ctx.lineTo(X, box.y1 + 4); ctx.stroke(); ctx.fillText(t.label, X, box.y1 + 6); }
  ctx.textAlign = "right"; ctx.textBaseline = "middle";
  for (const t of yt) { const Y = sy(t.v); if (Y < box.y0 - 0.5 || Y > box.y1 + 0.5) continue; ctx.beginPath(); ctx.moveTo(box.x0 - 4, Y); ctx.lineTo(box.x0, Y); ctx.stroke(); ctx.fillText(t.label, box.x0 - 6, Y); }
  // spines: left and bottom only, like the static figures
  ctx.beginPath(); ctx.moveTo(box.x0, box.y0); ctx.lineTo(box.x0, box.y1); ctx.lineTo(box.x1, box.y1); ctx.stroke();
  // labels and title
  ctx.font = `12px ${FONT}`; ctx.textAlign = "center"; ctx.textBaseline = "bottom";
  if (axes.x.label) ctx.fillText(axes.x.label, (box.x0 + box.x1) / 2, fy1 * H - 4);
  if (axes.y.label) { ctx.save(); ctx.translate(fx0 * W + 14, (box.y0 + box.y1) / 2); ctx.rotate(-Math.PI / 2); ctx.textBaseline = "middle"; ctx.fillText(axes.y.label, 0, 0); ctx.restore(); }
  if (panel.title) { ctx.font = `13px ${FONT}`; ctx.textBaseline = "bottom"; ctx.fillText(panel.title, (box.x0 + box.x1) / 2, box.y0 - 8); }
  // data, clipped to the axes
  ctx.save(); ctx.beginPath(); ctx.rect(box.x0, box.y0 - 1, box.x1 - box.x0 + 1, box.y1 - box.y0 + 2); ctx.clip();
  for (const s of own.slice().sort((a, b) => (a.z ?? 0) - (b.z ?? 0))) drawSeries(ctx, s, sx, sy, box, axes);
  ctx.restore();
  // legend
  const labelled = own.filter(s => s.label);
  if (labelled.length && panel.legend !== "none") {
    ctx.font = `11px ${FONT}`;
    const w = Math.max(...labelled.map(s => ctx.measureText(s.label).width)) + 34, h = 16 * labelled.length + 6;
    const where = panel.legend || "upper right";
    const lx = where.includes("left") ? box.x0 + 8 : box.x1 - w - 6;
    const ly = where.includes("lower") ? box.y1 - h - 6 : box.y0 + 4;
    ctx.fillStyle = "rgba(255,255,255,0.85)"; ctx.fillRect(lx, ly, w, h);
    labelled.forEach((s, i) => {
      const y = ly + 11 + 16 * i;
      ctx.save(); ctx.strokeStyle = s.color || "#222"; ctx.fillStyle = s.markerfill || s.fill || s.color || "#222";
      ctx.lineWidth = s.width ?? 1.6; ctx.setLineDash(s.dash || []);
      if (s.kind === "scatter") { ctx.setLineDash([]); drawMarker(ctx, s.marker || "o", lx + 14, y, Math.min(s.size ?? 4, 5)); }
      else if (s.kind === "band" || s.kind === "hspan" || s.kind === "rect") { ctx.globalAlpha = s.alpha ?? 1; ctx.fillRect(lx + 5, y - 5, 18, 10); }
      else { ctx.beginPath(); ctx.moveTo(lx + 5, y); ctx.lineTo(lx + 23, y); ctx.stroke(); if (s.marker) { ctx.setLineDash([]); drawMarker(ctx, s.marker, lx + 14, y, 3.5); } }
      ctx.restore();
      ctx.fillStyle = "#222"; ctx.textAlign = "left"; ctx.textBaseline = "middle"; ctx.fillText(s.label, lx + 29, y);
    });
  }
  const shown = (ticks, at, p0, p1) => ticks.filter(t => at(t.v) >= p0 - 0.5 && at(t.v) <= p1 + 0.5).map(t => t.label);
  return {
    index: panel.index, box, axes, own, sx, sy, xlim: [xlo, xhi], ylim: [ylo, yhi],
    fromX: unscaler(axes.x, xlo, xhi, box.x0, box.x1), fromY: unscaler(axes.y, ylo, yhi, box.y1, box.y0),
    xticks: shown(xt, sx, box.x0, box.x1), yticks: shown(yt, sy, box.y0, box.y1),
  };
}

// --- the cursor read-out ------------------------------------------------------------------

// "hub angle (deg)" -> {name: "hub angle", unit: "deg"}; a label without a trailing
// parenthesised unit (after a space: "φᵢ(x) / φᵢ(L)" has none) is all name.
// A status banner's lines: words filled greedily into maxWidth px; the last line ends with
// "…" if the text needs more than maxLines.
const STATUS_LINES = 6;
function wrapLines(ctx, text, maxWidth, maxLines) {
  const lines = [];
  let line = "";
  for (const word of String(text).split(/\s+/).filter(Boolean)) {
    const next = line ? line + " " + word : word;
    if (line && ctx.measureText(next).width > maxWidth) { lines.push(line); line = word; }
    else line = next;
  }
  if (line) lines.push(line);
  if (lines.length > maxLines) {
    const kept = lines.slice(0, maxLines);
    let last = kept[maxLines - 1] + " …";
    while (last.length > 2 && ctx.measureText(last).width > maxWidth) last = last.slice(0, -3) + " …";
    kept[maxLines - 1] = last;
    return kept;
  }
  return lines;
}

function splitLabel(label, fallback) {
  const m = /^(.*\S)\s+\(([^()]+)\)$/.exec(label || "");
  return m ? { name: m[1], unit: m[2] } : { name: label || fallback, unit: "" };
}

// 4 significant digits, without trailing zeros; powers of ten below 1e-3 and from 1e5 on;
// true minus signs: 0.02500 -> "0.025", 2.239e-5 -> "2.239e−5".
function fmtValue(v) {
  const a = Math.abs(v);
  let t = a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(3) : v.toPrecision(4);
  t = t.includes("e") ? t.replace(/\.?0+e/, "e").replace("e+", "e") : t.includes(".") ? t.replace(/\.?0+$/, "") : t;
  return t.replace(/-/g, "\u2212");
}

// The point of a line or scatter series nearest (in pixels) to (px, py), among those
// inside the panel's axes; null if none.
function nearestPoint(view, px, py) {
  const { box, sx, sy } = view;
  const logx = view.axes.x.scale === "log", logy = view.axes.y.scale === "log";
  let best = null, bestD = Infinity;
  for (const s of view.own) {
    if (s.kind !== "line" && s.kind !== "scatter") continue;
    const xs = s.x || [], ys = s.y || [];
    for (let i = 0; i < xs.length; i++) {
      const x = xs[i], y = ys[i];
      if (!Number.isFinite(x) || !Number.isFinite(y) || (logx && x <= 0) || (logy && y <= 0)) continue;
      const X = sx(x), Y = sy(y);
      if (X < box.x0 - 1 || X > box.x1 + 1 || Y < box.y0 - 1 || Y > box.y1 + 1) continue;
      const d = (X - px) * (X - px) + (Y - py) * (Y - py);
      if (d < bestD) { bestD = d; best = { s, x, y, X, Y }; }
    }
  }
  return best;
}

function readoutText(view, hit) {
  const xl = splitLabel(view.axes.x.label, "x"), yl = splitLabel(view.axes.y.label, "y");
  const part = (l, v) => `${l.name} = ${fmtValue(v)}${l.unit ? " " + l.unit : ""}`;
  return (hit.s.label ? hit.s.label + ": " : "") + part(xl, hit.x) + ", " + part(yl, hit.y);
}

// An update's number lists arrive as one float32 buffer (beamlab.live.packed_series): each
// {f32: [offset, length]} becomes a view of it (NaN where a line breaks).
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

// A slider's typed value: the number in the box, or why it cannot be one. Returns
// {value} (clamped to [min, max]) and a message ("" if the text was a number in range).
function parseTyped(text, spec) {
  const t = text.trim().replace(/\u2212/g, "-").replace(",", ".");
  const v = t === "" ? NaN : Number(t);
  const unit = spec.unit ? " " + spec.unit : "";
  const range = `${fmtValue(spec.min)} to ${fmtValue(spec.max)}${unit}`;
  if (!Number.isFinite(v)) return { value: null, message: `\u201c${text.trim()}\u201d is not a number (${range})` };
  const value = Math.min(Math.max(v, spec.min), spec.max);
  return { value, message: value === v ? "" : `${fmtValue(v)} is outside ${range}: set to ${fmtValue(value)}` };
}

function makeControl(spec, onValue) {
  const wrap = document.createElement("label");
  wrap.className = "beamlab-control";
  wrap.dataset.control = spec.name;
  wrap.dataset.kind = spec.kind;
  const name = document.createElement("span");
  name.className = "beamlab-control-label";
  name.textContent = spec.label ?? spec.name;
  wrap.appendChild(name);
  let input;
  const extras = [];
  const fmt = v => spec.format === "int" ? String(Math.round(v))
    : Number(v).toPrecision(Math.min(21, Math.max(1, spec.digits ?? 3)));
  if (spec.kind === "slider" || spec.kind === "logslider") {
    input = document.createElement("input");
    input.type = "range";
    const log = spec.kind === "logslider";
    const toPos = v => log ? Math.log10(v) : v;
    const fromPos = p => log ? Math.pow(10, p) : p;
    input.min = toPos(spec.min); input.max = toPos(spec.max); input.step = spec.step ?? "any";
    input.value = toPos(spec.value);
    // The value box: shows the value, and takes a typed one (Enter or leaving the box sets
    // it), so that a published value is reached exactly, not only to the slider's step.
    const box = document.createElement("input");
    box.type = "text"; box.className = "beamlab-value"; box.inputMode = "decimal";
    box.setAttribute("aria-label", (spec.label || spec.name) + (spec.unit ? ` (${spec.unit})` : ""));
    const unit = document.createElement("span");
    unit.className = "beamlab-unit"; unit.textContent = spec.unit || "";
    const note = document.createElement("span");
    note.className = "beamlab-value-note"; note.setAttribute("role", "status");
    extras.push(box, unit, note);
    let typed = null, shown = "";        // the last typed value (shown as typed); the box's text
    const show = v => { shown = box.value = v === typed ? String(v) : fmt(v); };
    show(spec.value);
    const commit = () => {
      if (box.value === shown) return;                    // nothing typed
      const { value, message } = parseTyped(box.value, spec);
      note.textContent = message;
      if (value === null) { box.value = shown; return; }
      typed = value;
      input.value = toPos(value);
      show(value);
      onValue(spec.name, value);
    };
    box.addEventListener("keydown", e => {
      if (e.key === "Enter") { e.preventDefault(); commit(); }
      else if (e.key === "Escape") { box.value = shown; note.textContent = ""; }
    });
    box.addEventListener("blur", commit);
    input.addEventListener("input", () => {
      const v = fromPos(Number(input.value));
      typed = null; note.textContent = "";
      show(v);
      onValue(spec.name, v);
    });
    input._set = v => {
      input.value = toPos(v);
      if (document.activeElement !== box) show(v);
    };
  } else if (spec.kind === "dropdown") {
    input = document.createElement("select");
    for (const [label, value] of spec.options) {
      const o = document.createElement("option");
      o.value = JSON.stringify(value); o.textContent = label; input.appendChild(o);
    }
    input.value = JSON.stringify(spec.value);
    input.addEventListener("change", () => onValue(spec.name, JSON.parse(input.value)));
    input._set = v => { input.value = JSON.stringify(v); };
  } else if (spec.kind === "toggle") {      // one button per option, one pressed
    input = document.createElement("span");
    input.className = "beamlab-toggle";
    const buttons = spec.options.map(([label, value]) => {
      const b = document.createElement("button");
      b.type = "button"; b.textContent = label; b.dataset.value = JSON.stringify(value);
      b.addEventListener("click", () => { setPressed(value); onValue(spec.name, value); });
      input.appendChild(b);
      return b;
    });
    const setPressed = v => buttons.forEach(b => b.classList.toggle("pressed", b.dataset.value === JSON.stringify(v)));
    setPressed(spec.value);
    input._set = setPressed;
  } else if (spec.kind === "checkbox") {
    input = document.createElement("input");
    input.type = "checkbox"; input.checked = !!spec.value;
    input.addEventListener("change", () => onValue(spec.name, input.checked));
    input._set = v => { input.checked = !!v; };
  } else if (spec.kind === "button") {
    input = document.createElement("button");
    input.type = "button"; input.textContent = spec.text ?? spec.label ?? spec.name;
    name.textContent = "";
    input.addEventListener("click", () => onValue(spec.name, (spec._clicks = (spec._clicks || 0) + 1)));
    input._set = () => {};
  }
  input.classList.add("beamlab-input");
  wrap.append(input, ...extras);
  // Disabled: greyed, and every element of it out of the tab order and deaf to the pointer.
  const setDisabled = flag => {
    wrap.classList.toggle("beamlab-disabled", flag);
    wrap.setAttribute("aria-disabled", String(flag));
    for (const c of wrap.querySelectorAll("input, select, button")) c.disabled = flag;
  };
  setDisabled(!!spec.disabled);
  return { wrap, input, setDisabled };
}

// The file name a PNG export gets: the figure's title (else its first panel's), without
// the characters file systems refuse.
function fileName(title) {
  const t = (title || "").replace(/[\\/:*?"<>|\u0000-\u001f]+/g, " ").replace(/\s+/g, " ").trim();
  return (t || "figure") + ".png";
}

function render({ model, el }) {
  el.classList.add("beamlab-live");
  const controlsBox = document.createElement("div");
  controlsBox.className = "beamlab-controls";
  const textLine = document.createElement("div");
  textLine.className = "beamlab-text";
  // The figure: the drawn canvas, an overlay canvas for the pointer's marks (zoom rectangle,
  // the read-out's point), the read-out box and the tool buttons.
  const figureBox = document.createElement("div");
  figureBox.className = "beamlab-figure";
  const canvas = document.createElement("canvas");
  canvas.className = "beamlab-canvas";
  const overlay = document.createElement("canvas");
  overlay.className = "beamlab-overlay";
  const cursorBox = document.createElement("div");
  cursorBox.className = "beamlab-cursor";
  cursorBox.hidden = true;
  const tools = document.createElement("div");
  tools.className = "beamlab-tools";
  const tool = (text, title) => {
    const b = document.createElement("button");
    b.type = "button"; b.textContent = text; b.title = title;
    tools.appendChild(b);
    return b;
  };
  const resetButton = tool("reset", "back to the panels' own limits (or double-click a panel)");
  const pngButton = tool("PNG", "download the figure as shown, as a PNG image");
  resetButton.disabled = true;
  figureBox.append(canvas, overlay, cursorBox, tools);
  el.append(controlsBox, textLine, figureBox);
  // Keys pressed on a control belong to the control, not to JupyterLab's shortcuts
  // (arrow keys would otherwise move between cells instead of moving the slider).
  el.dataset.lmSuppressShortcuts = "true";
  controlsBox.addEventListener("keydown", e => e.stopPropagation());
  const ctx = canvas.getContext("2d"), octx = overlay.getContext("2d");

  let frame = 0, scheduled = false, shownText = null;
  // The changing state arrives in "update" messages (only the series that changed).
  const state = { series: {}, titles: {}, text: "", status: "", values: {}, disabled: {}, seq: 0, kernel_ms: 0 };
  let inFlight = false, pending = null, sentAt = 0, seqSent = 0;

  function send(name, value) {
    seqSent += 1;
    inFlight = true; sentAt = performance.now();
    model.send({ type: "control", name, value, seq: seqSent });
  }
  function onValue(name, value) {
    if (inFlight && performance.now() - sentAt < 3000) { pending = { name, value }; return; }
    send(name, value);
  }
  const inputs = {}, setDisabled = {}, shownDisabled = {};
  function buildControls() {
    controlsBox.replaceChildren();
    for (const spec of model.get("controls")) {
      const control = makeControl(spec, onValue);
      inputs[spec.name] = control.input;
      setDisabled[spec.name] = control.setDisabled;
      shownDisabled[spec.name] = !!spec.disabled;
      controlsBox.appendChild(control.wrap);
    }
  }

  // Per panel: the user's zoom ({x: [lo, hi], y: [lo, hi]}), absent if none.
  const zoom = {};
  // What the last draw showed, per panel (box, limits, scales, series): the pointer's map.
  let views = [];

  function draw() {
    scheduled = false;
    const t0 = performance.now();
    const spec = model.get("figure");
    const W = spec.width || 760, H = spec.height || 320;
    const dpr = window.devicePixelRatio || 1;
    if (canvas.width !== Math.round(W * dpr) || canvas.height !== Math.round(H * dpr)) {
      for (const c of [canvas, overlay]) {
        c.width = Math.round(W * dpr); c.height = Math.round(H * dpr);
        c.style.width = W + "px"; c.style.height = H + "px";
      }
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, W, H);
    const base = model.get("base_series"), live = state.series;
    const all = Object.values(base).concat(Object.values(live));
    const titles = state.titles || {};
    views = (spec.panels || []).map((panel, index) => drawPanel(ctx,
      Object.assign({}, panel, { index, title: titles[index] ?? panel.title, zoom: zoom[index] }), all, W, H));
    const status = state.status;
    if (status) {
      // Wrapped to the figure's width (a status can be a long sentence: chapter 8's diverging
      // LQE design says what happened to each controller), at most STATUS_LINES lines.
      ctx.font = `bold 13px ${FONT}`;
      const lines = wrapLines(ctx, status, W - 48, STATUS_LINES);
      const w = Math.max(...lines.map(l => ctx.measureText(l).width)) + 24;
      ctx.fillStyle = "rgba(179, 38, 30, 0.92)";
      ctx.fillRect((W - w) / 2, 6, w, 8 + 16 * lines.length);
      ctx.fillStyle = "#fff"; ctx.textAlign = "center"; ctx.textBaseline = "middle";
      lines.forEach((line, i) => ctx.fillText(line, W / 2, 18 + 16 * i));
      el.dataset.statusLines = String(lines.length);
      el.dataset.statusWidth = w.toFixed(0);
    } else {
      el.dataset.statusLines = "0";
    }
    if (shownText !== state.text) { textLine.innerHTML = state.text; shownText = state.text; }   // else no re-parse
    frame += 1;
    // For tests: what each panel shows (limits, tick labels, zoomed or not).
    el.beamlabView = views.map(v => ({ box: v.box, xlim: v.xlim, ylim: v.ylim, xticks: v.xticks, yticks: v.yticks, zoomed: !!zoom[v.index] }));
    el.dataset.drawMs = (performance.now() - t0).toFixed(2);
    el.dataset.frame = String(frame);
    el.dataset.seq = String(state.seq);
    el.dataset.status = status || "";
    el.dataset.values = JSON.stringify(state.values);
    el.dataset.kernelMs = String(state.kernel_ms);
    // New data under a resting pointer: a new read-out, a frame later, so that it never
    // sits between an update and its paint.
    if (pointer) requestAnimationFrame(queueHover);
  }
  // All trait changes of one kernel message arrive in one task: draw once, right after them
  // (a microtask, not the next animation frame, which would add up to a frame of latency).
  function schedule() { if (!scheduled) { scheduled = true; queueMicrotask(draw); } }

  // --- pointer: read-out, zoom ------------------------------------------------------------
  let pointer = null, dragging = null, hoverQueued = false;
  const at = e => {
    const r = overlay.getBoundingClientRect(), spec = model.get("figure");
    return { x: (e.clientX - r.left) * (spec.width || 760) / r.width, y: (e.clientY - r.top) * (spec.height || 320) / r.height };
  };
  const panelAt = p => views.find(v => p.x >= v.box.x0 && p.x <= v.box.x1 && p.y >= v.box.y0 && p.y <= v.box.y1);
  function queueHover() { if (!hoverQueued) { hoverQueued = true; requestAnimationFrame(hover); } }
  // Once per frame at most: find the nearest point, place the read-out, mark the point.
  function hover() {
    hoverQueued = false;
    const t0 = performance.now();
    const view = pointer && !dragging ? panelAt(pointer) : null;
    const hit = view ? nearestPoint(view, pointer.x, pointer.y) : null;
    if (hit) {
      cursorBox.textContent = readoutText(view, hit);
      cursorBox.hidden = false;
      const W = figureBox.clientWidth, w = cursorBox.offsetWidth, h = cursorBox.offsetHeight;
      const left = hit.X + 12 + w > W ? hit.X - 12 - w : hit.X + 12;
      cursorBox.style.left = Math.max(0, left) + "px";
      cursorBox.style.top = Math.max(0, hit.Y - h - 8) + "px";
    } else {
      cursorBox.hidden = true;
    }
    drawOverlay(hit);
    el.dataset.hoverMs = (performance.now() - t0).toFixed(2);
  }
  function drawOverlay(hit) {
    const dpr = overlay.width / (model.get("figure").width || 760);
    octx.setTransform(1, 0, 0, 1, 0, 0);
    octx.clearRect(0, 0, overlay.width, overlay.height);
    octx.setTransform(dpr, 0, 0, dpr, 0, 0);
    if (dragging) {
      const { x0, y0, x1, y1 } = dragging;
      octx.fillStyle = "rgba(31, 95, 168, 0.10)"; octx.strokeStyle = "#1f5fa8"; octx.lineWidth = 1;
      octx.setLineDash([4, 3]);
      octx.fillRect(Math.min(x0, x1), Math.min(y0, y1), Math.abs(x1 - x0), Math.abs(y1 - y0));
      octx.strokeRect(Math.min(x0, x1), Math.min(y0, y1), Math.abs(x1 - x0), Math.abs(y1 - y0));
    } else if (hit) {
      octx.strokeStyle = hit.s.color || "#222"; octx.lineWidth = 1.5;
      octx.beginPath(); octx.arc(hit.X, hit.Y, 5, 0, 2 * Math.PI); octx.stroke();
    }
  }
  const clampTo = (box, p) => ({ x: Math.min(Math.max(p.x, box.x0), box.x1), y: Math.min(Math.max(p.y, box.y0), box.y1) });
  overlay.addEventListener("pointerdown", e => {
    const p = at(e), view = panelAt(p);
    if (e.button !== 0 || !view) return;
    e.preventDefault();                   // no text selection, no JupyterLab cell drag
    overlay.setPointerCapture(e.pointerId);
    dragging = { view, x0: p.x, y0: p.y, x1: p.x, y1: p.y };
    cursorBox.hidden = true;
  });
  overlay.addEventListener("pointermove", e => {
    pointer = at(e);
    if (dragging) { const q = clampTo(dragging.view.box, pointer); dragging.x1 = q.x; dragging.y1 = q.y; }
    queueHover();
  });
  overlay.addEventListener("pointerup", () => {
    if (!dragging) return;
    const { view, x0, y0, x1, y1 } = dragging;
    dragging = null;
    // A drag under 5 px along an axis keeps that axis (a flat rectangle zooms x only).
    const wide = Math.abs(x1 - x0) >= 5, tall = Math.abs(y1 - y0) >= 5;
    if (wide || tall) {
      const span = (from, a, b) => [from(a), from(b)].sort((u, v) => u - v);
      zoom[view.index] = { x: wide ? span(view.fromX, x0, x1) : view.xlim, y: tall ? span(view.fromY, y0, y1) : view.ylim };
      resetButton.disabled = false;
      schedule();
    }
    queueHover();
  });
  overlay.addEventListener("pointercancel", () => { dragging = null; queueHover(); });
  overlay.addEventListener("pointerleave", () => { pointer = null; if (!dragging) queueHover(); });
  overlay.addEventListener("dblclick", e => {
    const view = panelAt(at(e));
    if (view && zoom[view.index]) { delete zoom[view.index]; resetButton.disabled = !Object.keys(zoom).length; schedule(); }
  });
  resetButton.addEventListener("click", () => {
    for (const k of Object.keys(zoom)) delete zoom[k];
    resetButton.disabled = true;
    schedule();
  });
  // The PNG: the drawn canvas as it is (all panels, white background, device pixels).
  pngButton.addEventListener("click", () => {
    const spec = model.get("figure"), panels = spec.panels || [];
    const title = spec.title || (state.titles || {})[0] || (panels[0] && panels[0].title);
    canvas.toBlob(blob => {
      const a = document.createElement("a");
      a.href = URL.createObjectURL(blob);
      a.download = fileName(title);
      document.body.appendChild(a); a.click(); a.remove();
      setTimeout(() => URL.revokeObjectURL(a.href), 60000);
    }, "image/png");
  });

  model.on("msg:custom", (msg, buffers) => {
    if (!msg || msg.type !== "update") return;
    unpack(msg.series, buffers);
    state.series = msg.full ? msg.series : Object.assign({}, state.series, msg.series);
    for (const key of ["titles", "text", "status", "values", "disabled", "kernel_ms"]) state[key] = msg[key];
    const acknowledged = msg.ack !== null && msg.ack === seqSent;
    state.seq = msg.seq;
    for (const [k, v] of Object.entries(state.values || {})) {
      if (inputs[k] && document.activeElement !== inputs[k]) inputs[k]._set(v);
    }
    for (const [k, flag] of Object.entries(state.disabled || {})) {
      if (setDisabled[k] && shownDisabled[k] !== !!flag) { setDisabled[k](!!flag); shownDisabled[k] = !!flag; }
    }
    if (acknowledged && inFlight) {
      el.dataset.roundTripMs = (performance.now() - sentAt).toFixed(1);
      inFlight = false;
      if (pending) { const p = pending; pending = null; send(p.name, p.value); }
    }
    schedule();
  });
  model.on("change:controls", buildControls);
  for (const key of ["base_series", "figure"]) model.on("change:" + key, schedule);
  buildControls();
  draw();
  model.send({ type: "sync" });          // ask the kernel for the current state
}

export default { render };
