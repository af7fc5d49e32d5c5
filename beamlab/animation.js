// The slew animation of beamlab.animation: draws precomputed beam shapes on a canvas.
// Left: the beam seen from above (bending magnified); right: the bending w - x*theta (mm),
// to scale. Play/pause, a time scrubber and the time. No kernel, no libraries.
function beamlabSlew(id, d) {
  const root = document.getElementById(id);
  if (!root) return;
  root.innerHTML = "";
  const W = 900, H = 360, dpr = window.devicePixelRatio || 1;
  const canvas = document.createElement("canvas");
  canvas.width = W * dpr; canvas.height = H * dpr;
  canvas.style.width = W + "px"; canvas.style.height = H + "px";
  canvas.style.maxWidth = "100%";
  const ctx = canvas.getContext("2d");
  ctx.scale(dpr, dpr);
  const bar = document.createElement("div");
  bar.style.cssText = "display:flex;align-items:center;gap:10px;margin:4px 0 0 40px";
  const play = document.createElement("button");
  play.textContent = "▶ play"; play.className = "beamlab-anim-play";
  const scrub = document.createElement("input");
  scrub.type = "range"; scrub.min = 0; scrub.max = d.t.length - 1; scrub.value = 0;
  scrub.style.width = "420px"; scrub.className = "beamlab-anim-scrub";
  const clock = document.createElement("span");
  bar.append(play, scrub, clock);
  root.append(canvas, bar);

  const L = d.length_mm, n = d.t.length;
  // Plan view box: x from -0.15 L to 1.12 L, y from -0.2 L to L, equal scale.
  const P = {x0: 50, y0: 30, w: 330, h: 290};
  const sP = Math.min(P.w / (1.27 * L), P.h / (1.2 * L));
  const px = x => P.x0 + (x + 0.15 * L) * sP, py = y => P.y0 + P.h - (y + 0.2 * L) * sP;
  // Bending box.
  const B = {x0: 480, y0: 30, w: 390, h: 270};
  const bmax = 1.1 * d.peak_mm || 1;
  const bx = x => B.x0 + x / L * B.w, by = v => B.y0 + B.h / 2 - v / bmax * B.h / 2;

  function axes() {
    ctx.fillStyle = "#fff"; ctx.fillRect(0, 0, W, H);
    ctx.font = "13px serif"; ctx.fillStyle = "#222"; ctx.textAlign = "center";
    ctx.fillText("seen from above (bending ×" + d.magnify + ")", P.x0 + P.w / 2, 18);
    ctx.fillText("bending relative to the hub's tangent, to scale", B.x0 + B.w / 2, 18);
    ctx.font = "12px serif";
    ctx.fillText("distance from the hub x (m)", B.x0 + B.w / 2, B.y0 + B.h + 34);
    ctx.save(); ctx.translate(B.x0 - 44, B.y0 + B.h / 2); ctx.rotate(-Math.PI / 2);
    ctx.fillText("bending w − xθ (mm)", 0, 0); ctx.restore();
    ctx.strokeStyle = "#999"; ctx.lineWidth = 1;
    ctx.strokeRect(B.x0, B.y0, B.w, B.h);
    ctx.textAlign = "right";
    const ticks = [-1, -0.5, 0, 0.5, 1].map(f => f * d.peak_mm);
    for (const v of ticks) {
      ctx.beginPath(); ctx.moveTo(B.x0 - 4, by(v)); ctx.lineTo(B.x0, by(v)); ctx.stroke();
      ctx.fillText(v.toFixed(Math.abs(d.peak_mm) < 10 ? 1 : 0), B.x0 - 6, by(v) + 4);
    }
    ctx.textAlign = "center";
    for (let x = 0; x <= L + 1e-6; x += 200) {   // ticks every 0.2 m
      ctx.beginPath(); ctx.moveTo(bx(x), B.y0 + B.h); ctx.lineTo(bx(x), B.y0 + B.h + 4); ctx.stroke();
      ctx.fillText((x / 1000).toFixed(1), bx(x), B.y0 + B.h + 17);
    }
    ctx.strokeStyle = "#bbb"; ctx.beginPath(); ctx.moveTo(B.x0, by(0)); ctx.lineTo(B.x0 + B.w, by(0)); ctx.stroke();
    // Plan view: start and target lines, hub.
    const a = d.step_deg * Math.PI / 180;
    ctx.setLineDash([2, 3]);
    ctx.beginPath(); ctx.moveTo(px(0), py(0)); ctx.lineTo(px(L), py(0)); ctx.stroke();
    ctx.setLineDash([6, 4]);
    ctx.beginPath(); ctx.moveTo(px(0), py(0)); ctx.lineTo(px(L * Math.cos(a)), py(L * Math.sin(a))); ctx.stroke();
    ctx.setLineDash([]);
    ctx.fillStyle = "#333"; ctx.beginPath(); ctx.arc(px(0), py(0), 7, 0, 2 * Math.PI); ctx.fill();
  }
  function line(xs, ys, colour, width) {
    ctx.strokeStyle = colour; ctx.lineWidth = width; ctx.beginPath();
    for (let i = 0; i < xs.length; i++) (i ? ctx.lineTo : ctx.moveTo).call(ctx, xs[i], ys[i]);
    ctx.stroke();
  }
  function draw(k) {
    axes();
    d.series.forEach((s, j) => {
      line(s.X[k].map(px), s.Y[k].map(py), s.colour, 2.4);
      line(d.x_mm.map(bx), s.B[k].map(by), s.colour, 2.0);
      ctx.fillStyle = s.colour; ctx.font = "12px serif"; ctx.textAlign = "left";
      ctx.fillText(s.label + ": hub " + s.hub_deg[k].toFixed(1) + "°", B.x0 + 8, B.y0 + 16 + 16 * j);
    });
    clock.textContent = "t = " + d.t[k].toFixed(2) + " s";
    root.dataset.frame = k;
  }
  let k = 0, timer = null;
  function stop() { if (timer) clearInterval(timer); timer = null; play.textContent = "▶ play"; }
  play.onclick = () => {
    if (timer) { stop(); return; }
    if (k >= n - 1) k = 0;
    play.textContent = "❚❚ pause";
    timer = setInterval(() => {
      k += 1; scrub.value = k; draw(k);
      if (k >= n - 1) stop();
    }, d.interval_ms);
  };
  scrub.oninput = () => { stop(); k = +scrub.value; draw(k); };
  draw(0);
}
