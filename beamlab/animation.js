// The slew animation of beamlab.animation: draws precomputed beam shapes on a canvas.
// Left: the beam seen from above (deflection magnified by a stated factor, "to scale" only at
// x1); right: the deflection from the hub's line w - x*theta (mm), its vertical stretch
// stated. Series differ in colour and dash, with a legend. Play/pause, a time scrubber, the
// playback speed (slow motion for the residual ringing) and the scale (the whole step, or
// following the bending as it decays). No kernel, no libraries.
function beamlabSlew(id, d) {
  const root = document.getElementById(id);
  if (!root) return;
  root.innerHTML = "";
  const floats = b64 => {
    const s = atob(b64), u = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) u[i] = s.charCodeAt(i);
    return new Float32Array(u.buffer);
  };
  const n = d.n_frames, S = d.n_stations, L = d.length_mm;
  const xs = Array.from({length: S}, (_, i) => L * i / (S - 1));
  const series = d.series.map(s => {
    const hub = floats(s.hub_deg), c = floats(s.coef), sh = floats(s.shape), r = s.rank;
    const B = new Float32Array(n * S);
    for (let k = 0; k < n; k++)
      for (let i = 0; i < S; i++) {
        let v = 0;
        for (let j = 0; j < r; j++) v += c[k * r + j] * sh[j * S + i];
        B[k * S + i] = v;
      }
    return {label: s.label, colour: s.colour, dash: s.dash, hub, B};
  });
  // The largest |bending| of any series within +-0.25 s of each frame (the "follow" scale).
  const frameMax = new Float32Array(n);
  for (let k = 0; k < n; k++) {
    let m = 0;
    for (const s of series) for (let i = 0; i < S; i++) m = Math.max(m, Math.abs(s.B[k * S + i]));
    frameMax[k] = m;
  }
  const half = Math.max(1, Math.round(0.25 / d.dt_s));
  const localMax = k => {
    let m = 0;
    for (let j = Math.max(0, k - half); j <= Math.min(n - 1, k + half); j++) m = Math.max(m, frameMax[j]);
    return m || d.peak_mm || 1;
  };
  const niceUp = x => {            // the 1-2-5 number at or above x
    const e = Math.pow(10, Math.floor(Math.log10(x)));
    for (const m of [1, 2, 5, 10]) if (m * e >= x * (1 - 1e-9)) return m * e;
    return 10 * e;
  };
  const nice = x => {              // the 1-2-5 number nearest x
    const e = Math.pow(10, Math.floor(Math.log10(x)));
    return e * [1, 2, 5, 10].reduce((a, b) => Math.abs(x / e - b) < Math.abs(x / e - a) ? b : a);
  };
  const fmt = (v, step) => {
    const dec = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return (Math.abs(v) < step * 1e-6 ? 0 : v).toFixed(dec);
  };

  const W = 900, H = 390, dpr = window.devicePixelRatio || 1;
  const canvas = document.createElement("canvas");
  canvas.width = W * dpr; canvas.height = H * dpr;
  canvas.style.width = W + "px"; canvas.style.height = H + "px";
  canvas.style.maxWidth = "100%";
  const ctx = canvas.getContext("2d");
  ctx.scale(dpr, dpr);
  const bar = document.createElement("div");
  bar.style.cssText = "display:flex;align-items:center;gap:10px;margin:4px 0 0 40px;flex-wrap:wrap";
  const play = document.createElement("button");
  play.textContent = "▶ play"; play.className = "beamlab-anim-play";
  const scrub = document.createElement("input");
  scrub.type = "range"; scrub.min = 0; scrub.max = n - 1; scrub.value = 0;
  scrub.style.width = "360px"; scrub.className = "beamlab-anim-scrub";
  const clock = document.createElement("span");
  clock.style.cssText = "min-width:70px";
  const select = (cls, label, options, value) => {
    const wrap = document.createElement("label"), sel = document.createElement("select");
    sel.className = cls;
    for (const [v, text] of options) {
      const o = document.createElement("option"); o.value = v; o.textContent = text; sel.append(o);
    }
    sel.value = value; wrap.append(label + " ", sel);
    return [wrap, sel];
  };
  const [speedWrap, speed] = select("beamlab-anim-speed", "speed", [["1", "real time"],
    ["0.2", "1/5"], ["0.05", "1/20"], ["0.02", "1/50"]], "0.2");
  const [scaleWrap, scale] = select("beamlab-anim-scale", "scale", [["step", "the whole step"],
    ["follow", "follow the bending"]], "step");
  bar.append(play, scrub, clock, speedWrap, scaleWrap);
  root.append(canvas, bar);

  // Plan view box: x from -0.15 L to 1.12 L, y from -0.2 L to L, equal scale.
  const P = {x0: 50, y0: 40, w: 330, h: 290};
  const sP = Math.min(P.w / (1.27 * L), P.h / (1.2 * L));
  const px = x => P.x0 + (x + 0.15 * L) * sP, py = y => P.y0 + P.h - (y + 0.2 * L) * sP;
  // Deflection box.
  const B = {x0: 490, y0: 40, w: 380, h: 270};
  const bx = x => B.x0 + x / L * B.w;

  function frame(k) {
    const follow = scale.value === "follow";
    const peak = follow ? localMax(k) : d.peak_mm;
    const ymax = niceUp(1.1 * peak);
    const mag = follow ? Math.max(d.magnify, nice(0.12 * L / peak)) : d.magnify;
    const by = v => B.y0 + B.h / 2 - v / ymax * B.h / 2;
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, W, H);
    ctx.font = "13px serif"; ctx.fillStyle = "#222"; ctx.textAlign = "center";
    ctx.fillText(mag === 1 ? "seen from above, to scale"
                           : "seen from above, deflection magnified ×" + mag, P.x0 + P.w / 2, 18);
    const stretch = (B.h / (2 * ymax)) / (B.w / L);
    const st = String(Number(stretch.toPrecision(2)));
    ctx.fillText("deflection from the hub's line, w − xθ" +
                 (Math.abs(stretch - 1) < 0.005 ? " (to scale)" : " (vertical ×" + st + ")"),
                 B.x0 + B.w / 2, 18);
    ctx.font = "12px serif";
    ctx.fillText("distance from the hub x (m)", B.x0 + B.w / 2, B.y0 + B.h + 34);
    ctx.save(); ctx.translate(B.x0 - 48, B.y0 + B.h / 2); ctx.rotate(-Math.PI / 2);
    ctx.fillText("w − xθ (mm)", 0, 0); ctx.restore();
    ctx.strokeStyle = "#999"; ctx.lineWidth = 1; ctx.setLineDash([]);
    ctx.strokeRect(B.x0, B.y0, B.w, B.h);
    // Round ticks: ymax is a 1-2-5 number, the step half of it or a fifth.
    const step = niceUp(ymax / 2.5), top = Math.floor(ymax / step + 1e-9) * step;
    ctx.textAlign = "right";
    for (let v = -top; v <= top * (1 + 1e-9); v += step) {
      ctx.beginPath(); ctx.moveTo(B.x0 - 4, by(v)); ctx.lineTo(B.x0, by(v)); ctx.stroke();
      ctx.fillText(fmt(v, step), B.x0 - 6, by(v) + 4);
    }
    ctx.textAlign = "center";
    for (let x = 0; x <= L + 1e-6; x += 200) {   // ticks every 0.2 m
      ctx.beginPath(); ctx.moveTo(bx(x), B.y0 + B.h); ctx.lineTo(bx(x), B.y0 + B.h + 4); ctx.stroke();
      ctx.fillText((x / 1000).toFixed(1), bx(x), B.y0 + B.h + 17);
    }
    ctx.strokeStyle = "#bbb"; ctx.beginPath(); ctx.moveTo(B.x0, by(0)); ctx.lineTo(B.x0 + B.w, by(0)); ctx.stroke();
    // Plan view: start and target lines, hub, tick marks every 0.2 m along x and y.
    const a = d.step_deg * Math.PI / 180;
    ctx.strokeStyle = "#999"; ctx.setLineDash([2, 3]);
    ctx.beginPath(); ctx.moveTo(px(0), py(0)); ctx.lineTo(px(L), py(0)); ctx.stroke();
    ctx.setLineDash([6, 4]);
    ctx.beginPath(); ctx.moveTo(px(0), py(0)); ctx.lineTo(px(L * Math.cos(a)), py(L * Math.sin(a))); ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = "#555"; ctx.textAlign = "left";
    ctx.fillText("start 0°", px(L) - 30, py(0) + 16);
    ctx.fillText("target " + d.step_deg + "°", px(L * Math.cos(a)) + 6, py(L * Math.sin(a)));
    ctx.fillStyle = "#333"; ctx.beginPath(); ctx.arc(px(0), py(0), 7, 0, 2 * Math.PI); ctx.fill();
    // The beams and the legend.
    series.forEach((s, j) => {
      const th = s.hub[k] * Math.PI / 180, c = Math.cos(th), sn = Math.sin(th);
      ctx.strokeStyle = s.colour; ctx.setLineDash(s.dash); ctx.lineWidth = 2.4;
      ctx.beginPath();
      for (let i = 0; i < S; i++) {
        const across = mag * s.B[k * S + i];
        const X = xs[i] * c - across * sn, Y = xs[i] * sn + across * c;
        i ? ctx.lineTo(px(X), py(Y)) : ctx.moveTo(px(X), py(Y));
      }
      ctx.stroke();
      ctx.lineWidth = 2.0; ctx.beginPath();
      for (let i = 0; i < S; i++) {
        const v = Math.max(-1.05 * ymax, Math.min(1.05 * ymax, s.B[k * S + i]));
        i ? ctx.lineTo(bx(xs[i]), by(v)) : ctx.moveTo(bx(xs[i]), by(v));
      }
      ctx.stroke();
      const ly = B.y0 + 16 + 16 * j;
      ctx.beginPath(); ctx.moveTo(B.x0 + 8, ly - 4); ctx.lineTo(B.x0 + 38, ly - 4); ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = s.colour; ctx.font = "12px serif"; ctx.textAlign = "left";
      ctx.fillText(s.label + ": hub " + s.hub[k].toFixed(2) + "°, tip " +
                   s.B[k * S + S - 1].toPrecision(2) + " mm off the hub's line", B.x0 + 44, ly);
    });
    clock.textContent = "t = " + (k * d.dt_s).toFixed(3) + " s";
    root.dataset.frame = k;
  }
  let k = 0, running = false, tSim = 0, last = 0;
  function stop() { running = false; play.textContent = "▶ play"; }
  function tick(now) {
    if (!running) return;
    // a frame may be stamped before the click that started it: never run backwards
    tSim += Math.max(0, now - last) / 1000 * parseFloat(speed.value); last = Math.max(last, now);
    k = Math.min(n - 1, Math.round(tSim / d.dt_s));
    scrub.value = k; frame(k);
    if (k >= n - 1) { stop(); return; }
    requestAnimationFrame(tick);
  }
  play.onclick = () => {
    if (running) { stop(); return; }
    if (k >= n - 1) k = 0;
    tSim = k * d.dt_s; last = performance.now(); running = true;
    play.textContent = "❚❚ pause";
    requestAnimationFrame(tick);
  };
  scrub.oninput = () => { stop(); k = +scrub.value; frame(k); };
  scale.onchange = () => frame(k);
  frame(0);
}
