// Playback of one motion on its real 2 ms timeline: play, pause, scrub,
// speed, planned / simulated / both, keyframes marked on the timeline, and
// the numbers at the cursor. Frames are shown as they are (no interpolation):
// the planned frame at time t is round(t / dt); a simulated row holds the
// state at the end of its step, time[i] = (i + 1) dt.

import { Scene3D } from 'hoap/scene.js';

const clamp = (v, lo, hi) => Math.max(lo, Math.min(hi, v));

/** Signed distance of p inside the convex counter-clockwise polygon (negative outside). */
export function polygonMargin(polygon, p) {
  if (!polygon || polygon.length < 3) return null;
  let inside = Infinity;
  let outside = 0;
  for (let i = 0; i < polygon.length; i += 1) {
    const a = polygon[i];
    const b = polygon[(i + 1) % polygon.length];
    const ex = b[0] - a[0]; const ey = b[1] - a[1];
    const len = Math.hypot(ex, ey) || 1;
    const d = (ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / len; // left of edge: inside
    inside = Math.min(inside, d);
    if (d < 0) {
      const t = clamp(((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (len * len), 0, 1);
      outside = Math.max(outside, Math.hypot(p[0] - a[0] - t * ex, p[1] - a[1] - t * ey));
    }
  }
  return inside >= 0 ? inside : -outside;
}

export class Player {
  constructor(elements, scene, model) {
    this.el = elements;
    this.scene = scene;
    this.names = model.joint_names;
    this.motion = null;
    this.time = 0;
    this.playing = false;
    this.speed = 1;
    this.mode = 'both';
    this.last = null;
    this.onFrame = () => {};

    elements.play.addEventListener('click', () => (this.playing ? this.pause() : this.play()));
    elements.speed.addEventListener('change', () => { this.speed = Number(elements.speed.value); });
    elements.mode.addEventListener('change', () => this.setMode(elements.mode.value));
    for (const [layer, box] of Object.entries(elements.layers)) {
      box.addEventListener('change', () => { this.scene.layers[layer] = box.checked; this.draw(); });
    }
    const canvas = elements.timeline;
    const seekAt = (ev) => {
      const r = canvas.getBoundingClientRect();
      const x = clamp((ev.clientX - r.left - this.pad) / (r.width - 2 * this.pad), 0, 1);
      this.seek(x * this.duration());
    };
    canvas.addEventListener('pointerdown', (ev) => {
      canvas.setPointerCapture(ev.pointerId);
      this.pause();
      seekAt(ev);
      const move = (e) => seekAt(e);
      const up = () => { canvas.removeEventListener('pointermove', move); canvas.removeEventListener('pointerup', up); };
      canvas.addEventListener('pointermove', move);
      canvas.addEventListener('pointerup', up);
    });
    window.addEventListener('keydown', (ev) => {
      if (ev.target.tagName === 'INPUT' || ev.target.tagName === 'SELECT') return;
      if (ev.code === 'Space') { ev.preventDefault(); this.playing ? this.pause() : this.play(); }
      if (ev.code === 'ArrowRight') this.seek(this.time + this.dt() * (ev.shiftKey ? 50 : 1));
      if (ev.code === 'ArrowLeft') this.seek(this.time - this.dt() * (ev.shiftKey ? 50 : 1));
    });
    this.pad = 14;
    new ResizeObserver(() => this.drawTimeline()).observe(canvas);
    requestAnimationFrame((t) => this.tick(t));
  }

  dt() {
    const m = this.motion;
    return (m && (m.planned || m.simulated) ? (m.planned || m.simulated).dt : 0.002);
  }

  duration() {
    const m = this.motion;
    if (!m) return 0;
    const p = m.planned ? m.planned.time[m.planned.time.length - 1] : 0;
    const s = m.simulated && m.simulated.time.length ? m.simulated.time[m.simulated.time.length - 1] : 0;
    return Math.max(p, s);
  }

  /** Shows `motion` from time 0. */
  load(motion) {
    this.motion = motion;
    const key = document.getElementById('key-beside');
    if (key) key.hidden = !motion.beside;
    this.loadGroup(motion);
    this.scene.setProps(motion.scene);
    this.scene.setHistories(motion.planned, motion.simulated);
    this.el.mode.disabled = !motion.simulated;
    this.time = 0;
    this.setMode(motion.simulated ? this.mode : 'planned');
    this.drawTimeline();
    this.draw();
  }

  /** A group's robots: the selected one drawn as the motion, the others beside it. */
  loadGroup(motion) {
    const group = motion.group || [];
    this.selected = 0;
    this.scene.setOthers(Math.max(0, group.length - 1));
    const select = this.el.robot;
    const key = document.getElementById('key-group');
    if (key) key.hidden = !group.length;
    if (!select) return;
    select.parentElement.hidden = !group.length;
    select.innerHTML = group.map((g, k) => `<option value="${k}">${g.label}</option>`).join('');
    select.onchange = () => this.selectRobot(Number(select.value));
  }

  /** Shows robot `k` of a group as the motion (its plots and numbers), the others beside it. */
  selectRobot(k) {
    const m = this.motion;
    if (!m || !m.group || !m.group[k]) return;
    this.selected = k;
    m.planned = m.group[k].planned;
    m.simulated = m.group[k].simulated;
    if (this.el.robot) this.el.robot.value = String(k);
    this.scene.setHistories(m.planned, m.simulated);
    this.draw();
  }

  /** The group's robots other than the selected one, with their drawn models. */
  others() {
    const m = this.motion;
    if (!m || !m.group) return [];
    return m.group.map((g, k) => [g, k]).filter(([, k]) => k !== this.selected)
      .map(([g, k], i) => ({ g, k, robot: this.scene.others[i] }));
  }

  setMode(mode) {
    this.mode = mode;
    this.el.mode.value = mode;
    this.draw();
  }

  play() {
    if (this.time >= this.duration() - 1e-9) this.time = 0;
    this.playing = true;
    this.last = null;
    this.el.play.textContent = '❚❚';
    this.el.play.title = 'Pause (space)';
  }

  pause() {
    this.playing = false;
    this.el.play.textContent = '▶';
    this.el.play.title = 'Play (space)';
  }

  seek(t) {
    this.time = clamp(t, 0, this.duration());
    this.draw();
  }

  tick(now) {
    if (this.playing && this.motion) {
      if (this.last !== null) {
        const t = this.time + ((now - this.last) / 1000) * this.speed;
        if (t >= this.duration()) { this.time = this.duration(); this.pause(); } else this.time = t;
        this.draw();
      }
      this.last = now;
    }
    requestAnimationFrame((t) => this.tick(t));
  }

  /** Frame indices at the cursor: planned frame, simulated row (-1: none). */
  indices() {
    const m = this.motion;
    const k = Math.round(this.time / this.dt());
    const pi = m && m.planned ? clamp(k, 0, m.planned.time.length - 1) : -1;
    const si = m && m.simulated && m.simulated.time.length ? clamp(k - 1, 0, m.simulated.time.length - 1) : -1;
    return { pi, si };
  }

  draw() {
    const m = this.motion;
    if (!m || !this.scene.planned) return;
    const { pi, si } = this.indices();
    const p = m.planned; const s = m.simulated;
    if (p) Scene3D.pose(this.scene.planned, p.q[pi], p.root[pi], this.names);
    if (s && si >= 0) Scene3D.pose(this.scene.simulated, s.q[si], s.root[si], this.names);
    this.scene.setMode(this.mode, !!(s && si >= 0));
    const simShown = s && si >= 0 && this.mode !== 'planned';
    this.scene.setBall(simShown ? s.ball[si] : null);
    for (const { g, robot } of this.others()) {
      const showSim = this.mode !== 'planned' && g.simulated.time.length && si >= 0;
      if (showSim) {
        const i = Math.min(si, g.simulated.time.length - 1);
        Scene3D.pose(robot, g.simulated.q[i], g.simulated.root[i], this.names);
      } else {
        const i = Math.min(pi, g.planned.time.length - 1);
        Scene3D.pose(robot, g.planned.q[i], g.planned.root[i], this.names);
      }
    }
    const b = m.beside;
    const bi = b && si >= 0 && this.mode !== 'planned' ? Math.min(si, b.simulated.time.length - 1) : -1;
    if (bi >= 0) this.scene.setBeside(b.simulated.q[bi], b.simulated.root[bi], b.offset_m, this.names, b.simulated.ball[bi]);
    else this.scene.setBeside(null);
    const span = p ? p.support.find((sp) => pi >= sp.from && pi < sp.to) : null;
    this.scene.setSupport(span ? span.polygon : null);
    this.scene.showHistory(this.mode !== 'simulated' ? pi : -1, this.mode !== 'planned' ? si : -1, p, s);
    this.scene.render();
    this.numbers(pi, si, span);
    this.drawTimeline();
    this.onFrame();
  }

  numbers(pi, si, span) {
    const m = this.motion; const p = m.planned; const s = m.simulated;
    const fmt = (v, digits, scale = 1) => (v === null || v === undefined || Number.isNaN(v) ? '–' : (v * scale).toFixed(digits));
    const rows = [];
    rows.push(['Time', `${this.time.toFixed(3)} s`]);
    rows.push(['Frame', pi >= 0 ? `${pi} / ${p.time.length - 1}` : '–']);
    let plannedRows = [];
    if (p) {
      const zd = p.zmp_desired[pi]; const zc = p.zmp_computed[pi];
      plannedRows = [
        ['ZMP error', `${fmt(Math.hypot(zd[0] - zc[0], zd[1] - zc[1]), 2, 1e3)} mm`],
        ['ZMP margin', `${fmt(span ? polygonMargin(span.polygon, zc) : null, 1, 1e3)} mm`],
        ['CoM height', `${fmt(p.com[pi][2], 1, 1e3)} mm`],
      ];
      // The joint nearest its limit in this frame, and how near (share of the limit).
      const limitRow = (label, joints, shares, limits, unit) => {
        if (!shares || !shares.length) return null;
        const j = joints[pi]; const share = shares[pi];
        return [label, `${fmt(share * limits[j], 2)} ${unit} (${this.names[j]}, ${fmt(share, 0, 100)} % of ${limits[j]} ${unit})`];
      };
      [limitRow('Joint speed', p.speed_joint, p.speed_share, p.speed_limit, 'rad/s'),
        limitRow('Joint torque', p.torque_joint, p.torque_share, p.torque_limit, 'N·m')]
        .forEach((row) => { if (row) plannedRows.push(row); });
    }
    let simRows = [];
    if (s && si >= 0) {
      let ball = null;
      if (s.ball[si] && s.ball[0]) ball = Math.hypot(s.ball[si][0] - s.ball[0][0], s.ball[si][1] - s.ball[0][1]);
      simRows = [
        ['Chest speed', `${fmt(s.chest_speed_mps[si], 3)} m/s`],
        ['Tilt', `${fmt(s.tilt_rad[si], 1, 180 / Math.PI)}°`],
        ['ZMP margin', `${fmt(s.zmp_margin_m[si], 1, 1e3)} mm`],
        ['Ball moved', `${fmt(ball, 3)} m`],
        ['Root height', `${fmt(s.root[si][2], 1, 1e3)} mm`],
      ];
    }
    const table = (title, list, cls) => (list.length
      ? `<tr class="group ${cls}"><th colspan="2">${title}</th></tr>${list.map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join('')}`
      : '');
    let besideRows = [];
    const b = m.beside;
    if (b && si >= 0) {
      const bs = b.simulated; const bi = Math.min(si, bs.time.length - 1);
      let ball = null;
      if (bs.ball[bi] && bs.ball[0]) ball = Math.hypot(bs.ball[bi][0] - bs.ball[0][0], bs.ball[bi][1] - bs.ball[0][1]);
      besideRows = [
        ['Robot', b.label],
        ['Its parameters', b.parameters],
        ['Chest speed', `${fmt(bs.chest_speed_mps[bi], 3)} m/s`],
        ['Tilt', `${fmt(bs.tilt_rad[bi], 1, 180 / Math.PI)}°`],
        ['Ball moved', `${fmt(ball, 3)} m`],
      ];
    }
    this.el.numbers.innerHTML = table('Cursor', rows, '') + table('Planned (pipeline)', plannedRows, 'planned')
      + table(s ? `Simulated (rapier) · ${s.status}` : 'Simulated', simRows, 'simulated')
      + table(b ? `Beside, in red · ${b.simulated.status}` : '', besideRows, 'beside');
    this.el.time.textContent = `${this.time.toFixed(3)} / ${this.duration().toFixed(3)} s`;
  }

  drawTimeline() {
    const c = this.el.timeline;
    const dpr = window.devicePixelRatio || 1;
    const w = c.clientWidth; const h = c.clientHeight;
    if (c.width !== Math.round(w * dpr)) { c.width = Math.round(w * dpr); c.height = Math.round(h * dpr); }
    const g = c.getContext('2d');
    g.setTransform(dpr, 0, 0, dpr, 0, 0);
    g.clearRect(0, 0, w, h);
    const m = this.motion;
    const d = this.duration();
    if (!m || d <= 0) return;
    const x = (t) => this.pad + (t / d) * (w - 2 * this.pad);
    const top = 6; const bottom = h - 16;
    g.fillStyle = '#1b1f26';
    g.fillRect(this.pad, top, w - 2 * this.pad, bottom - top);
    // Chest speed of the simulation (or CoM height of the plan) as a sparkline.
    const s = m.simulated;
    if (s && s.time.length) {
      const vmax = Math.max(0.05, ...s.chest_speed_mps);
      g.beginPath();
      s.time.forEach((t, i) => {
        const y = bottom - (s.chest_speed_mps[i] / vmax) * (bottom - top - 4);
        if (i === 0) g.moveTo(x(t), y); else g.lineTo(x(t), y);
      });
      g.strokeStyle = 'rgba(255,157,92,0.8)';
      g.lineWidth = 1.2;
      g.stroke();
    }
    if (m.planned) {
      const p = m.planned;
      const end = p.time[p.time.length - 1];
      g.fillStyle = 'rgba(79,140,255,0.10)';
      g.fillRect(this.pad, top, x(end) - this.pad, bottom - top);
      // The planned joint speed and torque nearest their limits, as shares
      // of the limits, against the limit (solid) and the planner's 90 % (dotted).
      if (p.speed_share && p.speed_share.length) {
        const smax = Math.max(1.1, ...p.speed_share, ...p.torque_share);
        const y = (share) => bottom - (share / smax) * (bottom - top - 4);
        g.lineWidth = 1;
        [[1.0, []], [0.9, [2, 3]]].forEach(([share, dash]) => {
          g.setLineDash(dash);
          g.strokeStyle = 'rgba(255,80,80,0.7)';
          g.beginPath(); g.moveTo(this.pad, y(share)); g.lineTo(w - this.pad, y(share)); g.stroke();
        });
        g.setLineDash([]);
        [[p.speed_share, 'rgba(120,220,140,0.85)'], [p.torque_share, 'rgba(200,140,255,0.85)']].forEach(([shares, colour]) => {
          g.beginPath();
          p.time.forEach((t, i) => {
            if (i === 0) g.moveTo(x(t), y(shares[i])); else g.lineTo(x(t), y(shares[i]));
          });
          g.strokeStyle = colour;
          g.stroke();
        });
      }
    }
    g.font = '10px system-ui, sans-serif';
    g.textAlign = 'center';
    m.keyframes.forEach((t, i) => {
      const kx = x(t);
      g.strokeStyle = 'rgba(230,200,90,0.7)';
      g.beginPath(); g.moveTo(kx, top); g.lineTo(kx, bottom); g.stroke();
      g.fillStyle = '#e6c85a';
      g.beginPath(); g.moveTo(kx, bottom - 1); g.lineTo(kx + 4, bottom + 4); g.lineTo(kx, bottom + 9); g.lineTo(kx - 4, bottom + 4); g.fill();
      g.fillText(`K${i}`, kx, h - 1);
    });
    const cx = x(this.time);
    g.strokeStyle = '#ffffff';
    g.lineWidth = 2;
    g.beginPath(); g.moveTo(cx, top - 3); g.lineTo(cx, bottom + 2); g.stroke();
  }

  /** What the page shows now, read back from the drawn robots. */
  state() {
    const m = this.motion;
    const { pi, si } = m ? this.indices() : { pi: -1, si: -1 };
    const read = (robot) => ({
      q: this.names.map((n) => robot.joints[n].angle),
      root: [robot.position.x, robot.position.y, robot.position.z,
        robot.quaternion.x, robot.quaternion.y, robot.quaternion.z, robot.quaternion.w],
    });
    return {
      time: this.time,
      playing: this.playing,
      speed: this.speed,
      mode: this.mode,
      duration: this.duration(),
      motion_title: m ? m.title : null,
      planned: m && m.planned ? { frame: pi, frame_time: m.planned.time[pi], visible: this.scene.planned.visible, ...read(this.scene.planned) } : null,
      simulated: m && m.simulated && si >= 0 ? { frame: si, frame_time: m.simulated.time[si], visible: this.scene.simulated.visible, ...read(this.scene.simulated) } : null,
      beside: m && m.beside ? { label: m.beside.label, visible: this.scene.beside.visible, ...read(this.scene.beside) } : null,
      // Every robot of a group as drawn: the selected one by the mode (its
      // planned model in 'planned', else its simulated one), the others alike.
      group: m && m.group ? m.group.map((g, k) => {
        const other = this.others().find((o) => o.k === k);
        const model = other ? other.robot : (this.mode === 'planned' ? this.scene.planned : this.scene.simulated);
        return { label: g.label, selected: k === this.selected, ...read(model) };
      }) : null,
    };
  }
}
