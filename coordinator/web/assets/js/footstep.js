// The footstep tool (the paper's §3.6): a top view of the floor with the
// previous support foot, the area where the landing point (r, θ) is feasible
// (from the server: the largest r per direction, interpolated in θ), and the
// landing footprint. A click inside the area sets (r, θ), and φ to the one
// with which the server found the nearest grid point at or beyond r feasible
// (area.phi; toes turned in reach farther sideways); dragging from the
// footprint turns it toward the pointer (φ, toes outward positive).

const SCALE = 900; // pixels per metre

export class Footstep {
  constructor(canvas, onChange) {
    this.canvas = canvas;
    this.onChange = onChange;
    this.area = null;
    this.sole = null;
    this.landing = { r_m: 0, theta_rad: 0, phi_rad: 0 };
    this.message = '';
    this.dragging = false;
    canvas.addEventListener('pointerdown', (ev) => this.down(ev));
    canvas.addEventListener('pointermove', (ev) => this.move(ev));
    canvas.addEventListener('pointerup', (ev) => this.up(ev));
  }

  setArea(area, sole) {
    const same = this.area && area && this.area.origin[0] === area.origin[0] && this.area.origin[1] === area.origin[1];
    this.area = area;
    this.sole = sole;
    if (!same) this.landing = { r_m: 0, theta_rad: 0, phi_rad: 0 };
    this.draw();
  }

  /** Largest feasible r in direction θ (null outside), as the server computes it. */
  limit(theta) {
    const a = this.area; const th = a.thetas; const n = th.length;
    if (!(theta >= th[0] - 1e-12 && theta <= th[n - 1] + 1e-12)) return null;
    const step = (th[n - 1] - th[0]) / (n - 1);
    const u = Math.min(n - 1, Math.max(0, (theta - th[0]) / step));
    const i = Math.min(n - 2, Math.floor(u)); const f = u - i;
    const r0 = a.r_limit[i]; const r1 = a.r_limit[i + 1];
    if (r0 === null && r1 === null) return null;
    return (r0 ?? 0) * (1 - f) + (r1 ?? 0) * f;
  }

  // floor (x forward, y left) <-> canvas: forward is up, left is left
  centre() {
    const a = this.area;
    return [(a.origin[0] + a.support_sole[0]) / 2 + 0.035, (a.origin[1] + a.support_sole[1]) / 2];
  }
  toCanvas(p) {
    const [cx, cy] = this.centre();
    const w = this.canvas.width; const h = this.canvas.height;
    return [w / 2 - (p[1] - cy) * SCALE, h / 2 - (p[0] - cx) * SCALE];
  }
  toFloor(px, py) {
    const [cx, cy] = this.centre();
    const w = this.canvas.width; const h = this.canvas.height;
    return [cx + (h / 2 - py) / SCALE, cy + (w / 2 - px) / SCALE];
  }
  /** The floor point of a landing (r, θ). */
  point(r, theta) {
    const a = this.area;
    return [a.origin[0] + (a.outward[0] * Math.cos(theta) + a.forward[0] * Math.sin(theta)) * r,
      a.origin[1] + (a.outward[1] * Math.cos(theta) + a.forward[1] * Math.sin(theta)) * r];
  }
  /** Client (page) coordinates of a landing point, for tests and scripts. */
  clientPoint(r, theta) {
    const [px, py] = this.toCanvas(this.point(r, theta));
    const b = this.canvas.getBoundingClientRect();
    return [b.left + px * (b.width / this.canvas.width), b.top + py * (b.height / this.canvas.height)];
  }
  /** Client coordinates of a floor point. */
  clientOfFloor(p) {
    const [px, py] = this.toCanvas(p);
    const b = this.canvas.getBoundingClientRect();
    return [b.left + px * (b.width / this.canvas.width), b.top + py * (b.height / this.canvas.height)];
  }
  eventFloor(ev) {
    const b = this.canvas.getBoundingClientRect();
    return this.toFloor((ev.clientX - b.left) * (this.canvas.width / b.width), (ev.clientY - b.top) * (this.canvas.height / b.height));
  }
  yaw() { return this.area.support_sole[2] + this.area.side_sign * this.landing.phi_rad; }

  down(ev) {
    if (!this.area) return;
    const p = this.eventFloor(ev);
    const ankle = this.point(this.landing.r_m, this.landing.theta_rad);
    if (Math.hypot(p[0] - ankle[0], p[1] - ankle[1]) < 0.012) {
      this.dragging = true;
      this.moved = false;
      this.pressedAt = p;
      this.canvas.setPointerCapture(ev.pointerId);
      return;
    }
    this.place(p);
  }

  /** The φ the server found feasible at the grid point nearest (r, θ) at or beyond r (null: none). */
  phiNear(r, theta) {
    const a = this.area;
    if (!a.phi) return null;
    let ray = 0;
    a.thetas.forEach((t, i) => { if (Math.abs(t - theta) < Math.abs(a.thetas[ray] - theta)) ray = i; });
    const j = a.radii.findIndex((x) => x >= r - 1e-9);
    if (j < 0) return null;
    return a.phi[ray]?.[j] ?? null;
  }

  /** Sets (r, θ) to floor point `p` if it is inside the area (and φ to one found feasible there). */
  place(p) {
    const a = this.area;
    const d = [p[0] - a.origin[0], p[1] - a.origin[1]];
    const r = Math.hypot(d[0], d[1]);
    const theta = Math.atan2(d[0] * a.forward[0] + d[1] * a.forward[1], d[0] * a.outward[0] + d[1] * a.outward[1]);
    const lim = this.limit(theta);
    if (lim === null || r > lim + 1e-9) {
      this.message = `(${(r * 100).toFixed(1)} cm, ${(theta * 180 / Math.PI).toFixed(0)}°) is outside the feasible area`;
    } else {
      const phi = this.phiNear(r, theta);
      this.landing = { ...this.landing, r_m: r, theta_rad: theta, ...(phi === null ? {} : { phi_rad: phi }) };
      this.message = '';
      this.onChange(this.landing);
    }
    this.draw();
  }

  move(ev) {
    if (!this.dragging) return;
    const p = this.eventFloor(ev);
    const ankle = this.point(this.landing.r_m, this.landing.theta_rad);
    const dx = p[0] - ankle[0]; const dy = p[1] - ankle[1];
    if (Math.hypot(dx, dy) < 0.01) return;
    this.moved = true;
    const a = this.area;
    let phi = a.side_sign * (Math.atan2(dy, dx) - a.support_sole[2]);
    phi = Math.atan2(Math.sin(phi), Math.cos(phi));
    this.landing = { ...this.landing, phi_rad: Math.max(a.phi_range[0], Math.min(a.phi_range[1], phi)) };
    this.draw();
  }

  up() {
    if (!this.dragging) return;
    this.dragging = false;
    // a click on the footprint without a drag moves the point there
    if (!this.moved) this.place(this.pressedAt); else this.onChange(this.landing);
  }

  foot(g, x, y, yaw, fill, stroke) {
    const [off, hl, hw] = this.sole;
    const corners = [[off + hl, hw], [off - hl, hw], [off - hl, -hw], [off + hl, -hw]].map(([u, v]) =>
      this.toCanvas([x + u * Math.cos(yaw) - v * Math.sin(yaw), y + u * Math.sin(yaw) + v * Math.cos(yaw)]));
    g.beginPath();
    corners.forEach(([px, py], i) => (i ? g.lineTo(px, py) : g.moveTo(px, py)));
    g.closePath();
    g.fillStyle = fill; g.fill();
    g.strokeStyle = stroke; g.lineWidth = 1.5; g.stroke();
    const [tx, ty] = this.toCanvas([x + (off + hl) * Math.cos(yaw), y + (off + hl) * Math.sin(yaw)]);
    const [ax, ay] = this.toCanvas([x, y]);
    g.beginPath(); g.moveTo(ax, ay); g.lineTo(tx, ty); g.stroke();
    g.beginPath(); g.arc(ax, ay, 3.5, 0, 2 * Math.PI); g.fillStyle = stroke; g.fill();
  }

  draw() {
    const g = this.canvas.getContext('2d');
    const w = this.canvas.width; const h = this.canvas.height;
    g.clearRect(0, 0, w, h);
    const a = this.area;
    if (!a) return;
    // a 1 cm grid
    g.strokeStyle = '#222832'; g.lineWidth = 1;
    const [cx, cy] = this.centre();
    for (let k = -15; k <= 15; k += 1) {
      const [x1, y1] = this.toCanvas([cx + k * 0.01, cy - 0.2]); const [x2, y2] = this.toCanvas([cx + k * 0.01, cy + 0.2]);
      g.beginPath(); g.moveTo(x1, y1); g.lineTo(x2, y2); g.stroke();
      const [x3, y3] = this.toCanvas([cx - 0.2, cy + k * 0.01]); const [x4, y4] = this.toCanvas([cx + 0.2, cy + k * 0.01]);
      g.beginPath(); g.moveTo(x3, y3); g.lineTo(x4, y4); g.stroke();
    }
    // the feasible area
    const th = a.thetas;
    g.beginPath();
    const [ox, oy] = this.toCanvas(a.origin);
    g.moveTo(ox, oy);
    for (let i = 0; i <= 90; i += 1) {
      const theta = th[0] + (th[th.length - 1] - th[0]) * (i / 90);
      const r = this.limit(theta) ?? 0;
      const [px, py] = this.toCanvas(this.point(r, theta));
      g.lineTo(px, py);
    }
    g.closePath();
    g.fillStyle = 'rgba(90,209,122,0.25)'; g.fill();
    g.strokeStyle = '#5ad17a'; g.lineWidth = 1.5; g.stroke();
    // the grid points the pipeline tried (each ray up to its first infeasible point)
    a.feasible.forEach((row, i) => row.slice(0, row.indexOf(false) < 0 ? row.length : row.indexOf(false) + 1).forEach((ok, j) => {
      const [px, py] = this.toCanvas(this.point(a.radii[j], th[i]));
      g.fillStyle = ok ? '#5ad17a' : '#ff5c7a';
      g.fillRect(px - 1, py - 1, 2, 2);
    }));
    const s = a.support_sole;
    this.foot(g, s[0], s[1], s[2], 'rgba(143,179,255,0.35)', '#8fb3ff');
    const p = this.point(this.landing.r_m, this.landing.theta_rad);
    this.foot(g, p[0], p[1], this.yaw(), 'rgba(255,157,92,0.35)', '#ff9d5c');
    g.fillStyle = '#8b95a3'; g.font = '11px system-ui, sans-serif';
    g.fillText('forward ↑', 6, 14);
    g.fillText(`${a.foot} foot lands`, 6, h - 6);
  }
}
