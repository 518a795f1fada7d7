// The viewer page: a motion (planned and simulated), or a run (its progress
// plots and front; a clicked front member's motion plays). Exposes
// `window.hoapViewer` for tests and scripts: state(), seek(t), play(),
// pause(), setMode(m), setSpeed(s), selectMember(i), selectRobot(k) (of a
// group), and `ready`, a promise.

import * as api from 'hoap/api.js';
import { Scene3D } from 'hoap/scene.js';
import { Player } from 'hoap/player.js';
import { linePlot, frontPlot, PALETTE } from 'hoap/plots.js';

const $ = (id) => document.getElementById(id);
const POLL_MS = 2000;

const page = {
  view: null,
  player: null,
  scene: null,
  run: null,
  member: null,
  loading: false,
  error: null,
  polls: 0,
  hit: () => null,
};

function status(text, kind = '') {
  const el = $('status');
  el.textContent = text;
  el.className = kind;
}

function showMotion(motion) {
  page.player.load(motion);
  $('motion-title').textContent = motion.title;
  $('overlay-msg').textContent = motion.infeasible ? `Infeasible: ${motion.infeasible}` : '';
  $('overlay-msg').hidden = !motion.infeasible;
  const metrics = motion.metrics.map((m) => {
    const v = m.value === null ? '–' : Number.isInteger(m.value) ? String(m.value) : Math.abs(m.value) >= 100 ? m.value.toFixed(1) : Number(m.value.toPrecision(4));
    // `max_tilt_rad` in rad reads "max tilt": the unit stands by the value.
    const label = m.name.replace(/_(rad|m|s|mps|nm|rad_s)$/, '').replaceAll('_', ' ');
    return `<tr><td>${label}</td><td>${v} ${m.unit}</td></tr>`;
  });
  $('metrics').innerHTML = metrics.length ? `<tr class="group"><th colspan="2">Summary</th></tr>${metrics.join('')}` : '';
}

// ---- run view ----

function seriesBy(rows, key, islands, overall, overallKey) {
  const get = typeof key === 'function' ? key : (r) => r[key];
  const series = [];
  for (let i = 0; i < islands; i += 1) {
    series.push({
      name: `island ${i}`,
      color: PALETTE[i % PALETTE.length],
      points: rows.filter((r) => r.island === i).map((r) => [r.generation, get(r)]),
    });
  }
  const gens = [...new Set(rows.map((r) => r.generation))].sort((a, b) => a - b);
  const points = gens.map((gen) => {
    const vals = rows.filter((r) => r.generation === gen && get(r) !== null && get(r) !== undefined).map(get);
    return [gen, vals.length ? overall(vals) : null];
  });
  if (overallKey) {
    series.push({ name: 'overall', color: '#ffffff', width: 2.5, points: overallKey.map((v, g) => [g, v]) });
  } else {
    series.push({ name: 'overall', color: '#ffffff', width: 2.5, dash: [5, 3], points });
  }
  return series;
}

function bestSoFar(series, better) {
  return series.map((s) => {
    let best = null;
    return { ...s, points: s.points.map(([x, y]) => { if (y !== null && (best === null || better(y, best))) best = y; return [x, best]; }) };
  });
}

function drawRun() {
  const run = page.run;
  if (!run) return;
  const islands = Math.max(1, ...run.generations.map((r) => r.island + 1));
  const rows = run.generations;
  const max = (v) => Math.max(...v); const min = (v) => Math.min(...v);
  // One best-so-far plot per headline of the task, and one of its fitness if it has one.
  const plots = run.headlines.map((h, k) => ({
    label: h.label, key: (r) => r.headlines[k] ?? null, larger: h.larger_is_better,
  }));
  if (run.has_fitness) plots.push({ label: 'fitness', key: 'best_fitness', larger: true });
  const box = $('headline-plots');
  if (box.dataset.task !== run.task) {
    box.dataset.task = run.task;
    box.innerHTML = plots.map((p, k) => `<div class="card"><h3>Best-so-far ${p.label}</h3><canvas id="plot-headline-${k}"></canvas></div>`).join('');
  }
  page.headlinePlots = plots.map((p, k) => {
    const better = p.larger ? (a, b) => a > b : (a, b) => a < b;
    const series = bestSoFar(seriesBy(rows, p.key, islands, p.larger ? max : min), better);
    linePlot($(`plot-headline-${k}`), series);
    const values = series.flatMap((s) => s.points.map(([, y]) => y)).filter((y) => y !== null && y !== undefined);
    return { title: $(`plot-headline-${k}`).previousElementSibling.textContent, values: values.length };
  });
  const hvOverall = run.archive_hypervolume.length ? run.archive_hypervolume : null;
  $('card-hv').hidden = !run.has_hypervolume;
  if (run.has_hypervolume) linePlot($('plot-hv'), seriesBy(rows, 'hypervolume', islands, max, hvOverall));
  $('legend').innerHTML = [...Array(islands).keys()]
    .map((i) => `<span><i style="background:${PALETTE[i % PALETTE.length]}"></i>island ${i}</span>`)
    .join('') + '<span><i style="background:#fff"></i>overall</span>';

  const points = run.front.map((m) => ({ x: m.objectives[0], y: m.objectives[1] ?? 0, index: m.index }));
  page.hit = frontPlot($('plot-front'), points, run.front_axes, page.member);
  const fmt = (v) => (v === null || v === undefined ? '–' : Number(v.toPrecision(4)));
  $('front-table').innerHTML = `<thead><tr><th>#</th><th>${run.front_axes[0]}</th><th>${run.front_axes[1]}</th><th>fitness</th><th>status</th></tr></thead><tbody>${
    run.front.map((m, i) => `<tr data-member="${m.index}" class="${m.index === page.member ? 'selected' : ''}">`
      + `<td>${m.index}</td><td>${fmt(points[i].x)}</td><td>${fmt(points[i].y)}</td><td>${fmt(m.fitness)}</td><td>${m.status}</td></tr>`).join('')
  }</tbody>`;
  const last = rows.length ? rows[rows.length - 1].generation : null;
  const evals = rows.filter((r) => r.generation === last).reduce((a, r) => Math.max(a, r.evaluations), 0);
  $('run-summary').innerHTML = `<b>${run.task}</b> · ${run.algorithm} · generation ${last ?? '–'} of ${run.planned_generations}`
    + ` · ${evals} evaluations · ${run.front.length} on the front · `
    + (run.finished ? '<span class="done">finished</span>' : '<span class="live">● running</span>');
}

async function refreshRun() {
  try {
    page.run = await api.run();
    page.polls += 1;
    drawRun();
    status(page.run.finished ? 'run finished' : `live · updated ${new Date().toLocaleTimeString()}`, page.run.finished ? '' : 'live');
  } catch (e) {
    status(`cannot read the run: ${e.message}`, 'error');
  }
  if (!api.standalone && !(page.run && page.run.finished)) setTimeout(refreshRun, POLL_MS);
}

async function selectMember(index) {
  if (!page.run || !page.run.members_have_motions) throw new Error('this task\'s genomes are not motions');
  page.member = index;
  page.loading = true;
  drawRun();
  status(`simulating front member ${index}…`);
  try {
    const motion = await api.member(index);
    if (page.member !== index) return;
    showMotion(motion);
    page.player.play();
    status(`front member ${index}`);
  } catch (e) {
    status(e.message, 'error');
    throw e;
  } finally {
    page.loading = false;
  }
}

// ---- boot ----

async function boot() {
  const view = await api.view();
  page.view = view;
  document.title = `${view.title} · hoap-evo`;
  $('title').textContent = view.title;
  document.body.dataset.view = view.kind;
  status('loading the model…');
  const model = await api.model();
  page.scene = new Scene3D($('viewport'));
  page.scene.loadRobot(model.urdf);
  page.player = new Player({
    play: $('play'), speed: $('speed'), mode: $('mode'), time: $('time'), timeline: $('timeline'),
    numbers: $('numbers'), robot: $('robot'),
    layers: { support: $('layer-support'), zmp: $('layer-zmp'), cop: $('layer-cop') },
  }, page.scene, model);
  if (view.kind === 'motion') {
    status('loading the motion…');
    showMotion(await api.motion());
    status(api.standalone ? 'self-contained file' : 'ready');
  } else {
    $('run-panel').hidden = false;
    $('motion-title').textContent = 'Click a front member to play its motion';
    const pick = (i) => selectMember(i).catch(() => {});
    $('plot-front').addEventListener('click', (ev) => { const i = page.hit(ev.clientX, ev.clientY); if (i !== null) pick(i); });
    $('front-table').addEventListener('click', (ev) => {
      const tr = ev.target.closest('tr[data-member]');
      if (tr) pick(Number(tr.dataset.member));
    });
    window.addEventListener('resize', drawRun);
    await refreshRun();
  }
  page.scene.render();
}

const ready = boot().catch((e) => {
  page.error = String(e && e.message ? e.message : e);
  status(page.error, 'error');
  throw e;
});

window.hoapViewer = {
  ready,
  state: () => ({
    view: page.view ? page.view.kind : null,
    error: page.error,
    robot_drawn: !!(page.scene && page.scene.planned && page.scene.framesDrawn > 0),
    frames_drawn: page.scene ? page.scene.framesDrawn : 0,
    webgl: !!(page.scene && page.scene.renderer.getContext()),
    member: page.member,
    loading: page.loading,
    run: page.run ? {
      finished: page.run.finished,
      rows: page.run.generations.length,
      last_generation: page.run.generations.length ? page.run.generations[page.run.generations.length - 1].generation : null,
      front: page.run.front.length,
      polls: page.polls,
      headline_plots: page.headlinePlots || [],
      front_axes: page.run.front_axes,
      members_have_motions: page.run.members_have_motions,
      hypervolume_shown: !$('card-hv').hidden,
    } : null,
    ...(page.player ? page.player.state() : {}),
  }),
  seek: (t) => { page.player.pause(); page.player.seek(t); return page.player.state(); },
  play: () => page.player.play(),
  pause: () => page.player.pause(),
  setMode: (m) => page.player.setMode(m),
  setSpeed: (s) => { page.player.speed = s; $('speed').value = String(s); },
  selectMember,
  selectRobot: (k) => { page.player.selectRobot(k); return page.player.state(); },
};
