// Small canvas plots for the run view: lines per generation (per island and
// overall) and the Pareto front as clickable points.

export const PALETTE = ['#4f8cff', '#ff8a3d', '#5ad17a', '#e6c85a', '#c77dff', '#36c5d6', '#ff5c7a', '#9aa5b1'];

function niceTicks(lo, hi, n = 5, minStep = 0) {
  if (!(hi > lo)) { hi = lo + 1; }
  const step0 = Math.max((hi - lo) / n, minStep);
  const mag = 10 ** Math.floor(Math.log10(step0));
  const step = [1, 2, 2.5, 5, 10].map((k) => k * mag).find((s) => s >= step0) || step0;
  const ticks = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) ticks.push(Number(v.toFixed(10)));
  return ticks;
}

function setup(canvas) {
  const dpr = window.devicePixelRatio || 1;
  const w = canvas.clientWidth; const h = canvas.clientHeight;
  if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
    canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
  }
  const g = canvas.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.clearRect(0, 0, w, h);
  return { g, w, h };
}

function frame(g, w, h, xr, yr, xlabel, left = 48, integerX = false) {
  const m = { l: left, r: 10, t: 8, b: 30 };
  const X = (v) => m.l + ((v - xr[0]) / (xr[1] - xr[0] || 1)) * (w - m.l - m.r);
  const Y = (v) => h - m.b - ((v - yr[0]) / (yr[1] - yr[0] || 1)) * (h - m.t - m.b);
  g.font = '10px system-ui, sans-serif';
  g.strokeStyle = '#2a303a'; g.fillStyle = '#8b95a3'; g.lineWidth = 1;
  g.textAlign = 'right'; g.textBaseline = 'middle';
  for (const v of niceTicks(yr[0], yr[1], 4)) {
    g.beginPath(); g.moveTo(m.l, Y(v)); g.lineTo(w - m.r, Y(v)); g.stroke();
    g.fillText(Math.abs(v) >= 100 ? v.toFixed(0) : String(Number(v.toPrecision(3))), m.l - 5, Y(v));
  }
  g.textAlign = 'center'; g.textBaseline = 'top';
  for (const v of niceTicks(xr[0], xr[1], 6, integerX ? 1 : 0)) {
    g.beginPath(); g.moveTo(X(v), m.t); g.lineTo(X(v), h - m.b); g.stroke();
    g.fillText(String(Number(v.toPrecision(4))), X(v), h - m.b + 4);
  }
  g.fillText(xlabel, (m.l + w - m.r) / 2, h - 12);
  return { X, Y };
}

function range(values, pad = 0.06) {
  const v = values.filter((x) => x !== null && Number.isFinite(x));
  if (!v.length) return [0, 1];
  let lo = Math.min(...v); let hi = Math.max(...v);
  if (hi === lo) { lo -= Math.abs(lo) * 0.1 + 1e-3; hi += Math.abs(hi) * 0.1 + 1e-3; }
  const d = hi - lo;
  return [lo - d * pad, hi + d * pad];
}

/** Lines: series = [{ name, color, points: [[x, y|null]...], width, dash }]. */
export function linePlot(canvas, series, xlabel = 'generation') {
  const { g, w, h } = setup(canvas);
  const xs = series.flatMap((s) => s.points.map((p) => p[0]));
  const ys = series.flatMap((s) => s.points.map((p) => p[1]));
  if (!ys.some((y) => y !== null && Number.isFinite(y))) {
    g.fillStyle = '#8b95a3'; g.font = '12px system-ui, sans-serif'; g.textAlign = 'center';
    g.fillText('no data yet', w / 2, h / 2);
    return;
  }
  const xr = range(xs, 0); if (xr[1] - xr[0] < 1) xr[1] = xr[0] + 1;
  const { X, Y } = frame(g, w, h, xr, range(ys), xlabel, 48, true);
  for (const s of series) {
    g.strokeStyle = s.color; g.lineWidth = s.width || 1.5; g.setLineDash(s.dash || []);
    g.beginPath();
    let pen = false;
    for (const [x, y] of s.points) {
      if (y === null || !Number.isFinite(y)) { pen = false; continue; }
      if (pen) g.lineTo(X(x), Y(y)); else g.moveTo(X(x), Y(y));
      pen = true;
    }
    g.stroke();
    g.setLineDash([]);
    g.fillStyle = s.color;
    for (const [x, y] of s.points) {
      if (y !== null && Number.isFinite(y)) { g.beginPath(); g.arc(X(x), Y(y), s.width > 2 ? 2.5 : 1.8, 0, 2 * Math.PI); g.fill(); }
    }
  }
}

/** The front: points = [{ x, y, index }]; returns a hit test (clientX, clientY) -> index|null. */
export function frontPlot(canvas, points, labels, selected) {
  const { g, w, h } = setup(canvas);
  if (!points.length) {
    g.fillStyle = '#8b95a3'; g.font = '12px system-ui, sans-serif'; g.textAlign = 'center';
    g.fillText('no front yet', w / 2, h / 2);
    return () => null;
  }
  const { X, Y } = frame(g, w, h, range(points.map((p) => p.x)), range(points.map((p) => p.y)), labels[0], 62);
  g.save(); g.translate(11, h / 2); g.rotate(-Math.PI / 2); g.textAlign = 'center'; g.fillStyle = '#8b95a3';
  g.fillText(labels[1], 0, 0); g.restore();
  const sorted = [...points].sort((a, b) => a.x - b.x);
  g.strokeStyle = 'rgba(79,140,255,0.45)'; g.lineWidth = 1; g.beginPath();
  sorted.forEach((p, i) => (i ? g.lineTo(X(p.x), Y(p.y)) : g.moveTo(X(p.x), Y(p.y))));
  g.stroke();
  for (const p of points) {
    const on = p.index === selected;
    g.fillStyle = on ? '#ff8a3d' : '#4f8cff';
    g.beginPath(); g.arc(X(p.x), Y(p.y), on ? 6 : 4.5, 0, 2 * Math.PI); g.fill();
    if (on) { g.strokeStyle = '#fff'; g.lineWidth = 1.5; g.stroke(); }
  }
  return (cx, cy) => {
    const r = canvas.getBoundingClientRect();
    const px = cx - r.left; const py = cy - r.top;
    let best = null; let bd = 12;
    for (const p of points) {
      const d = Math.hypot(X(p.x) - px, Y(p.y) - py);
      if (d < bd) { bd = d; best = p.index; }
    }
    return best;
  };
}
