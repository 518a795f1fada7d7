// The 3D view: floor, the task's ball and box, the robot twice (the
// pipeline's kinematic trajectory and the rapier simulation; a third, red,
// beside them when the motion is also played on robots that differ), and on the
// floor the support polygon, the desired and computed ZMP, the simulation's
// centre of pressure, with their histories. World frame: z up, x forward.

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/OrbitControls.js';
import URDFLoader from 'urdf-loader';

export const COLORS = {
  desired: 0x4f8cff,
  computed: 0x36c5d6,
  cop: 0xff8a3d,
  support: 0x5ad17a,
  sim: 0xff9d5c,
  beside: 0xe0525e,
  group: 0x6fc2a8,
  ball: 0xe8e8e8,
  box: 0x8a6a4a,
};

function parseRobot(urdf) {
  const loader = new URDFLoader();
  loader.parseCollision = false;
  const robot = loader.parse(urdf);
  for (const joint of Object.values(robot.joints)) joint.ignoreLimits = true;
  robot.traverse((o) => {
    if (o.isMesh) { o.castShadow = true; o.receiveShadow = true; }
  });
  return robot;
}

function floorLine(color, width = 2, dashed = false) {
  const geometry = new THREE.BufferGeometry();
  const material = dashed
    ? new THREE.LineDashedMaterial({ color, dashSize: 0.006, gapSize: 0.004, linewidth: width, depthTest: false })
    : new THREE.LineBasicMaterial({ color, linewidth: width, depthTest: false });
  const line = new THREE.Line(geometry, material);
  line.frustumCulled = false;
  line.renderOrder = 2;
  return line;
}

function setPoints(line, points, z) {
  const a = new Float32Array(points.length * 3);
  points.forEach((p, i) => { a[3 * i] = p[0]; a[3 * i + 1] = p[1]; a[3 * i + 2] = z; });
  line.geometry.setAttribute('position', new THREE.BufferAttribute(a, 3));
  line.geometry.setDrawRange(0, 0);
  if (line.material.isLineDashedMaterial) line.computeLineDistances();
}

function marker(color, radius) {
  const m = new THREE.Mesh(
    new THREE.CylinderGeometry(radius, radius, 0.002, 24),
    new THREE.MeshBasicMaterial({ color, depthTest: false, transparent: true, opacity: 0.95 }),
  );
  m.rotation.x = Math.PI / 2;
  m.renderOrder = 3;
  return m;
}

export class Scene3D {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFSoftShadowMap;
    container.appendChild(this.renderer.domElement);
    this.framesDrawn = 0;

    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0x14171c);
    scene.fog = new THREE.Fog(0x14171c, 2.5, 6);
    this.scene = scene;

    this.camera = new THREE.PerspectiveCamera(35, 1, 0.01, 50);
    this.camera.up.set(0, 0, 1);
    this.camera.position.set(0.85, -1.0, 0.75);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0.06, 0, 0.11);
    this.controls.enableDamping = false;
    this.controls.update();
    this.controls.addEventListener('change', () => this.render());

    scene.add(new THREE.HemisphereLight(0xdde6ff, 0x2a2620, 1.6));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(1.2, -0.8, 2.0);
    sun.castShadow = true;
    sun.shadow.mapSize.set(1024, 1024);
    sun.shadow.bias = -0.0004;
    sun.shadow.normalBias = 0.002;
    const sc = sun.shadow.camera;
    sc.left = -0.6; sc.right = 0.6; sc.top = 0.6; sc.bottom = -0.6; sc.near = 0.5; sc.far = 5;
    scene.add(sun);

    const floor = new THREE.Mesh(
      new THREE.PlaneGeometry(8, 8),
      new THREE.MeshStandardMaterial({ color: 0x1d2128, roughness: 0.95 }),
    );
    floor.receiveShadow = true;
    scene.add(floor);
    const grid = new THREE.GridHelper(4, 80, 0x39404c, 0x272c35);
    grid.rotation.x = Math.PI / 2;
    grid.position.z = 0.0005;
    scene.add(grid);
    const axes = new THREE.AxesHelper(0.06);
    axes.position.z = 0.001;
    scene.add(axes);

    // Floor overlays, drawn over the feet (no depth test) so they stay visible under the soles.
    this.supportLine = new THREE.LineLoop(new THREE.BufferGeometry(),
      new THREE.LineBasicMaterial({ color: COLORS.support, depthTest: false }));
    this.supportLine.renderOrder = 1;
    this.supportLine.frustumCulled = false;
    this.supportFill = new THREE.Mesh(new THREE.BufferGeometry(),
      new THREE.MeshBasicMaterial({ color: COLORS.support, transparent: true, opacity: 0.22, depthWrite: false, depthTest: false }));
    this.supportFill.renderOrder = 1;
    this.supportFill.frustumCulled = false;
    scene.add(this.supportLine, this.supportFill);
    this.desiredLine = floorLine(COLORS.desired);
    this.computedLine = floorLine(COLORS.computed, 2, true);
    this.copLine = floorLine(COLORS.cop);
    scene.add(this.desiredLine, this.computedLine, this.copLine);
    this.desiredMark = marker(COLORS.desired, 0.005);
    this.computedMark = marker(COLORS.computed, 0.0035);
    this.copMark = marker(COLORS.cop, 0.0045);
    scene.add(this.desiredMark, this.computedMark, this.copMark);

    this.ball = null;
    this.box = null;
    this.planned = null;
    this.simulated = null;
    this.beside = null;
    this.besideBall = null;
    this.layers = { zmp: true, cop: true, support: true };

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
    this.resize();
  }

  /** Builds both robots from the URDF text. */
  loadRobot(urdf) {
    this.urdf = urdf;
    this.others = [];
    this.planned = parseRobot(urdf);
    this.simulated = parseRobot(urdf);
    // The planned robot keeps the URDF's colours, and becomes a blue ghost
    // when both are shown; the simulated one is orange.
    this.planned.traverse((o) => {
      if (o.isMesh) {
        const c = o.material.color ? o.material.color.clone() : new THREE.Color(0xd8dbe0);
        o.userData.solid = new THREE.MeshStandardMaterial({ color: c, roughness: 0.6, metalness: 0.05 });
        o.userData.ghost = new THREE.MeshStandardMaterial({
          color: 0x8fb3ff, roughness: 0.6, transparent: true, opacity: 0.32, depthWrite: false,
        });
        o.material = o.userData.solid;
      }
    });
    this.simulated.traverse((o) => {
      if (o.isMesh) {
        o.material = new THREE.MeshStandardMaterial({ color: COLORS.sim, roughness: 0.55, metalness: 0.05 });
      }
    });
    // Until a motion is shown: the zero pose standing on the floor (soles
    // 0.237 m below the waist), the simulated robot hidden.
    this.planned.position.z = 0.237;
    this.simulated.visible = false;
    // A second simulated robot (red), drawn beside the first when a motion
    // is also played on robots that differ (the worst of them).
    this.beside = parseRobot(urdf);
    this.beside.traverse((o) => {
      if (o.isMesh) {
        o.material = new THREE.MeshStandardMaterial({ color: COLORS.beside, roughness: 0.55, metalness: 0.05 });
      }
    });
    this.beside.visible = false;
    this.scene.add(this.planned, this.simulated, this.beside);
  }

  /** Makes `count` more robots (green), for the other robots of a group. */
  setOthers(count) {
    for (const r of this.others) this.scene.remove(r);
    this.others = [];
    for (let i = 0; i < count; i += 1) {
      const r = parseRobot(this.urdf);
      r.traverse((o) => {
        if (o.isMesh) o.material = new THREE.MeshStandardMaterial({ color: COLORS.group, roughness: 0.55, metalness: 0.05 });
      });
      this.scene.add(r);
      this.others.push(r);
    }
  }

  /** Poses the robot beside at `q`, `root` moved by `offset` (x, y), or hides it. */
  setBeside(q, root, offset, names, ball) {
    const shown = !!q;
    this.beside.visible = shown;
    if (this.besideBall) this.besideBall.visible = shown && !!ball;
    if (!shown) return;
    Scene3D.pose(this.beside, q, [root[0] + offset[0], root[1] + offset[1], ...root.slice(2)], names);
    if (this.besideBall && ball) this.besideBall.position.set(ball[0] + offset[0], ball[1] + offset[1], ball[2]);
  }

  /** The task's props. */
  setProps(props) {
    if (this.ball) { this.scene.remove(this.ball); this.ball = null; }
    if (this.besideBall) { this.scene.remove(this.besideBall); this.besideBall = null; }
    if (this.box) { this.scene.remove(this.box); this.box = null; }
    if (props && props.ball) {
      const b = props.ball;
      this.ball = new THREE.Mesh(new THREE.SphereGeometry(b.radius_m, 32, 16),
        new THREE.MeshStandardMaterial({ color: COLORS.ball, roughness: 0.4 }));
      this.ball.castShadow = true;
      this.ballStart = b.centre;
      this.ball.position.set(...b.centre);
      this.scene.add(this.ball);
      this.besideBall = this.ball.clone();
      this.besideBall.material = new THREE.MeshStandardMaterial({ color: COLORS.beside, roughness: 0.4 });
      this.besideBall.visible = false;
      this.scene.add(this.besideBall);
    }
    if (props && props.box) {
      const b = props.box;
      const [hx, hy, hz] = b.half_extents_m;
      this.box = new THREE.Mesh(new THREE.BoxGeometry(2 * hx, 2 * hy, 2 * hz),
        new THREE.MeshStandardMaterial({ color: COLORS.box, roughness: 0.8 }));
      this.box.castShadow = true;
      this.box.receiveShadow = true;
      this.box.position.set(...b.centre);
      this.scene.add(this.box);
    }
  }

  /** The floor histories of a motion (drawn up to the cursor by `showHistory`). */
  setHistories(planned, simulated) {
    setPoints(this.desiredLine, planned ? planned.zmp_desired : [], 0.0015);
    setPoints(this.computedLine, planned ? planned.zmp_computed : [], 0.0018);
    setPoints(this.copLine, simulated ? simulated.cop.filter((p) => p !== null) : [], 0.0021);
    // Index of each simulated step in the filtered CoP list.
    this.copIndex = [];
    if (simulated) {
      let k = 0;
      for (const p of simulated.cop) { if (p !== null) k += 1; this.copIndex.push(k); }
    }
  }

  setSupport(polygon) {
    if (!polygon || polygon.length < 3 || !this.layers.support) {
      this.supportLine.visible = false; this.supportFill.visible = false; return;
    }
    const pts = polygon.map(([x, y]) => new THREE.Vector3(x, y, 0.0012));
    this.supportLine.geometry.setFromPoints(pts);
    const shape = new THREE.Shape(polygon.map(([x, y]) => new THREE.Vector2(x, y)));
    this.supportFill.geometry.dispose();
    this.supportFill.geometry = new THREE.ShapeGeometry(shape);
    this.supportFill.position.z = 0.001;
    this.supportLine.visible = true; this.supportFill.visible = true;
  }

  /** Shows the histories up to planned frame `pi` and simulated step `si` (-1: none). */
  showHistory(pi, si, planned, simulated) {
    const zmp = this.layers.zmp && planned && pi >= 0;
    this.desiredLine.visible = zmp; this.computedLine.visible = zmp;
    this.desiredMark.visible = zmp; this.computedMark.visible = zmp;
    if (zmp) {
      this.desiredLine.geometry.setDrawRange(0, pi + 1);
      this.computedLine.geometry.setDrawRange(0, pi + 1);
      this.desiredMark.position.set(...planned.zmp_desired[pi], 0.0025);
      this.computedMark.position.set(...planned.zmp_computed[pi], 0.003);
    }
    const cop = this.layers.cop && simulated && si >= 0;
    this.copLine.visible = cop;
    this.copMark.visible = cop && simulated.cop[si] !== null;
    if (cop) {
      this.copLine.geometry.setDrawRange(0, this.copIndex[si]);
      if (simulated.cop[si] !== null) this.copMark.position.set(...simulated.cop[si], 0.0035);
    }
  }

  /** Which robots are drawn: 'planned', 'simulated' or 'both' (the plan as a ghost). */
  setMode(mode, hasSim) {
    const sim = hasSim && mode !== 'planned';
    this.planned.visible = mode !== 'simulated' || !hasSim;
    this.simulated.visible = sim;
    const ghost = sim && mode === 'both';
    this.planned.traverse((o) => {
      if (o.isMesh) {
        o.material = ghost ? o.userData.ghost : o.userData.solid;
        o.castShadow = !ghost;
      }
    });
  }

  static pose(robot, q, root, names) {
    for (let j = 0; j < names.length; j += 1) robot.setJointValue(names[j], q[j]);
    robot.position.set(root[0], root[1], root[2]);
    robot.quaternion.set(root[3], root[4], root[5], root[6]);
    robot.updateMatrixWorld(true);
  }

  setBall(position) {
    if (!this.ball) return;
    const p = position || this.ballStart;
    this.ball.position.set(p[0], p[1], p[2]);
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.renderer.domElement.style.width = `${w}px`;
    this.renderer.domElement.style.height = `${h}px`;
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    this.render();
  }

  render() {
    this.renderer.render(this.scene, this.camera);
    this.framesDrawn += 1;
  }
}
