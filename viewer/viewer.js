// hitflux replay viewer: draws one replay, or two side by side, of a simulated hit with three.js,
// with playback controls and a plot of lambda_h, end-effector speed and flux against time.
//
// An ES module; the page (viewer.html.in) imports it and calls startViewer(THREE, replays, root)
// with the three.js module and the parsed replays (format: viewer/README.md). The data are in
// the robot base frame, z up, metres and seconds.

/** The three.js module, given to startViewer (this module is loaded from a Blob URL, so it
 *  cannot import three itself). */
let THREE = null;

const PLAYBACK_SPEEDS = [0.1, 0.25, 0.5, 1, 2];
const HITTING_LINE_HALF_LENGTH = 1.5; // m, each side of hitting_line.point
const VIRTUAL_END_EFFECTOR_RADIUS = 0.015; // m

const COLORS = {
  background: 0xdfe4ea,
  links: [0xf07d00, 0xd9dde2], // alternating: orange, light grey
  striker: 0x2f3640,
  table: 0xb89468,
  box: 0x2e73c4,
  boxEdges: 0x0d2a4d,
  hittingLine: 0xc0392b,
  virtualEndEffector: 0x16a05a,
  endEffectorPath: 0x59606b,
  gridCenter: 0x8c96a3,
  grid: 0xbfc6cf,
};

// Plot series: key in replay.frames, legend label, unit, axis, colour.
const PLOT_SERIES = [
  { key: 'lambda_h', label: 'λh', unit: 'kg', axis: 'left', color: '#8e44ad' },
  { key: 'speed', label: '|v_ee|', unit: 'm/s', axis: 'right', color: '#1f78b4' },
  { key: 'flux', label: 'flux', unit: 'm/s', axis: 'right', color: '#e67e22' },
];
const PLOT_CONTACT_COLOR = '#c0392b';

/**
 * Builds the viewer inside `root` and publishes the test API on window.hitfluxViewer once the
 * first frame is rendered. Throws an Error naming the replay and field on an invalid replay.
 */
export function startViewer(three, replays, root) {
  THREE = three;
  if (!Array.isArray(replays) || replays.length < 1 || replays.length > 2) {
    throw new Error('the page must embed a JSON array of one or two replays');
  }
  replays.forEach(validateReplay);
  const app = new ViewerApp(replays, root);
  window.hitfluxViewer = app.testApi();
}

// ---------------------------------------------------------------------------------------------
// Replay validation

function validateReplay(replay, index) {
  const where = `replay ${index + 1}`;
  const fail = (what) => { throw new Error(`${where}: ${what}`); };
  const isNumber = (v) => typeof v === 'number' && Number.isFinite(v);
  const numbers = (v, n, name) => {
    if (!Array.isArray(v) || v.length !== n || !v.every(isNumber)) fail(`${name} must be an array of ${n} numbers`);
  };
  const positive = (v, n, name) => {
    numbers(v, n, name);
    if (!v.every((x) => x > 0)) fail(`${name} must be positive`);
  };

  if (replay === null || typeof replay !== 'object') fail('not an object');
  if (replay.format !== 'hitflux-replay') fail(`format is ${JSON.stringify(replay.format)}, not "hitflux-replay"`);
  if (replay.version !== 1) fail(`version ${JSON.stringify(replay.version)} is not supported (1 is)`);
  if (!(isNumber(replay.frame_rate) && replay.frame_rate > 0)) fail('frame_rate must be a positive number');
  if (!Array.isArray(replay.links) || replay.links.length === 0) fail('links must be a non-empty array');
  replay.links.forEach((link, i) => {
    if (!(link && isNumber(link.radius) && link.radius > 0)) fail(`links[${i}].radius must be a positive number`);
  });
  const striker = replay.striker;
  if (striker?.shape === 'sphere') {
    if (!(isNumber(striker.radius) && striker.radius > 0)) fail('striker.radius must be a positive number');
  } else if (striker?.shape === 'block') {
    positive(striker.size, 3, 'striker.size');
  } else {
    fail('striker.shape must be "sphere" or "block"');
  }
  positive(replay.table?.size, 3, 'table.size');
  numbers(replay.table.position, 3, 'table.position');
  if (!Array.isArray(replay.boxes)) fail('boxes must be an array');
  replay.boxes.forEach((box, b) => positive(box?.size, 3, `boxes[${b}].size`));
  numbers(replay.hitting_line?.point, 3, 'hitting_line.point');
  numbers(replay.hitting_line.direction, 3, 'hitting_line.direction');
  if (Math.hypot(...replay.hitting_line.direction) === 0) fail('hitting_line.direction must not be zero');

  const frames = replay.frames;
  if (!frames || !Array.isArray(frames.time) || frames.time.length === 0) fail('frames.time must be a non-empty array');
  const count = frames.time.length;
  numbers(frames.time, count, 'frames.time');
  for (let k = 1; k < count; ++k) {
    if (frames.time[k] < frames.time[k - 1]) fail(`frames.time must not decrease (frame ${k})`);
  }
  const perFrame = (key, check) => {
    const series = frames[key];
    if (!Array.isArray(series) || series.length !== count) fail(`frames.${key} must have ${count} entries, one per frame`);
    series.forEach((entry, k) => check(entry, `frames.${key}[${k}]`));
  };
  const pointCount = replay.links.length + 1;
  perFrame('link_points', (v, name) => numbers(v, 3 * pointCount, name));
  perFrame('tool_quaternion', (v, name) => numbers(v, 4, name));
  perFrame('boxes', (v, name) => {
    if (!Array.isArray(v) || v.length !== replay.boxes.length) fail(`${name} must hold ${replay.boxes.length} box poses`);
    v.forEach((pose, b) => numbers(pose, 7, `${name}[${b}]`));
  });
  perFrame('virtual_end_effector', (v, name) => numbers(v, 3, name));
  for (const key of ['lambda_h', 'effective_mass', 'speed', 'flux']) {
    perFrame(key, (v, name) => { if (!isNumber(v)) fail(`${name} must be a number`); });
  }
  if (frames.stein_divergence != null) {
    perFrame('stein_divergence', (v, name) => { if (!isNumber(v)) fail(`${name} must be a number`); });
  }
  const contact = replay.contact;
  if (contact != null) {
    if (!(Number.isInteger(contact.frame) && contact.frame >= 0 && contact.frame < count)) {
      fail(`contact.frame must be a frame index in [0, ${count - 1}]`);
    }
    if (!isNumber(contact.time)) fail('contact.time must be a number');
  }
}

// ---------------------------------------------------------------------------------------------
// Small helpers

/** Index of the frame whose time is nearest to t (times sorted, non-decreasing). */
function nearestFrame(times, t) {
  let lo = 0;
  let hi = times.length - 1;
  while (lo < hi) { // first index with times[index] >= t
    const mid = (lo + hi) >> 1;
    if (times[mid] < t) lo = mid + 1; else hi = mid;
  }
  return lo > 0 && t - times[lo - 1] <= times[lo] - t ? lo - 1 : lo;
}

/** A "nice" tick step (1, 2 or 5 times a power of ten) for about `count` ticks over `range`. */
function niceStep(range, count) {
  const raw = range / Math.max(count, 1);
  const power = 10 ** Math.floor(Math.log10(raw));
  const fraction = raw / power;
  return (fraction < 1.5 ? 1 : fraction < 3.5 ? 2 : fraction < 7.5 ? 5 : 10) * power;
}

/** Decimals that show a tick step exactly. */
const decimalsFor = (step) => Math.max(0, -Math.floor(Math.log10(step) + 1e-9));

/** Creates an element, appended to parent. */
function element(tag, className, parent, text) {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text !== undefined) node.textContent = text;
  parent.appendChild(node);
  return node;
}

const standardMaterial = (color) => new THREE.MeshStandardMaterial({ color, roughness: 0.55, metalness: 0.1 });

// ---------------------------------------------------------------------------------------------
// The 3D scene of one replay

class ReplayScene {
  constructor(replay) {
    this.replay = replay;
    this.frame = -1;
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(COLORS.background);
    this.addEnvironment();
    this.addTableAndBoxes();
    this.addArm();
    this.addHittingLine();
  }

  addEnvironment() {
    const sky = new THREE.HemisphereLight(0xffffff, 0x7d7468, 1.6);
    sky.position.set(0, 0, 1);
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(1.5, -2.5, 4);
    const grid = new THREE.GridHelper(4, 40, COLORS.gridCenter, COLORS.grid);
    grid.rotation.x = Math.PI / 2; // GridHelper lies in the xz plane; the floor is z = 0
    this.scene.add(sky, sun, grid, new THREE.AxesHelper(0.25));
  }

  addTableAndBoxes() {
    const { table, boxes } = this.replay;
    const tableMesh = new THREE.Mesh(new THREE.BoxGeometry(...table.size), standardMaterial(COLORS.table));
    tableMesh.position.set(...table.position);
    this.scene.add(tableMesh);

    this.boxMeshes = boxes.map((box) => {
      const geometry = new THREE.BoxGeometry(...box.size);
      const mesh = new THREE.Mesh(geometry, standardMaterial(COLORS.box));
      mesh.add(new THREE.LineSegments(new THREE.EdgesGeometry(geometry),
        new THREE.LineBasicMaterial({ color: COLORS.boxEdges })));
      this.scene.add(mesh);
      return mesh;
    });
  }

  // One capsule mesh per link, from link point i to i + 1; its geometry has the link's length in
  // frame 0 (its axis is y), and it is stretched along that axis if the length changes later.
  addArm() {
    const { links, striker, frames } = this.replay;
    const points0 = frames.link_points[0];
    this.linkMeshes = links.map((link, i) => {
      const length = Math.hypot(points0[3 * i + 3] - points0[3 * i], points0[3 * i + 4] - points0[3 * i + 1],
        points0[3 * i + 5] - points0[3 * i + 2]);
      const mesh = new THREE.Mesh(new THREE.CapsuleGeometry(link.radius, length, 8, 24),
        standardMaterial(COLORS.links[i % COLORS.links.length]));
      mesh.name = link.name ?? `link_${i + 1}`;
      mesh.userData = { kind: 'link', restLength: length };
      this.scene.add(mesh);
      return mesh;
    });

    const strikerGeometry = striker.shape === 'sphere'
      ? new THREE.SphereGeometry(striker.radius, 32, 16)
      : new THREE.BoxGeometry(...striker.size);
    this.strikerMesh = new THREE.Mesh(strikerGeometry, standardMaterial(COLORS.striker));
    this.scene.add(this.strikerMesh);

    // The end effector's whole path, faint.
    const last = 3 * links.length;
    const path = frames.link_points.map((p) => new THREE.Vector3(p[last], p[last + 1], p[last + 2]));
    this.scene.add(new THREE.Line(new THREE.BufferGeometry().setFromPoints(path),
      new THREE.LineBasicMaterial({ color: COLORS.endEffectorPath, transparent: true, opacity: 0.55 })));
  }

  addHittingLine() {
    const { point, direction } = this.replay.hitting_line;
    const p = new THREE.Vector3(...point);
    const h = new THREE.Vector3(...direction).normalize().multiplyScalar(HITTING_LINE_HALF_LENGTH);
    const line = new THREE.Line(new THREE.BufferGeometry().setFromPoints([p.clone().sub(h), p.clone().add(h)]),
      new THREE.LineDashedMaterial({ color: COLORS.hittingLine, dashSize: 0.04, gapSize: 0.025 }));
    line.computeLineDistances();
    this.virtualEndEffector = new THREE.Mesh(new THREE.SphereGeometry(VIRTUAL_END_EFFECTOR_RADIUS, 20, 10),
      new THREE.MeshBasicMaterial({ color: COLORS.virtualEndEffector }));
    this.scene.add(line, this.virtualEndEffector);
  }

  /** Places every moving object as in frame k. */
  setFrame(k) {
    this.frame = k;
    const { frames } = this.replay;
    const p = frames.link_points[k];
    const a = new THREE.Vector3();
    const b = new THREE.Vector3();
    const axis = new THREE.Vector3();
    const yAxis = new THREE.Vector3(0, 1, 0);
    this.linkMeshes.forEach((mesh, i) => {
      a.fromArray(p, 3 * i);
      b.fromArray(p, 3 * i + 3);
      mesh.position.addVectors(a, b).multiplyScalar(0.5);
      axis.subVectors(b, a);
      const length = axis.length();
      if (length > 1e-9) mesh.quaternion.setFromUnitVectors(yAxis, axis.divideScalar(length));
      const rest = mesh.userData.restLength;
      mesh.scale.set(1, rest > 1e-9 ? length / rest : 1, 1);
    });

    this.strikerMesh.position.copy(b);
    const [w, x, y, z] = frames.tool_quaternion[k];
    this.strikerMesh.quaternion.set(x, y, z, w).normalize();

    this.boxMeshes.forEach((mesh, i) => {
      const [px, py, pz, qw, qx, qy, qz] = frames.boxes[k][i];
      mesh.position.set(px, py, pz);
      mesh.quaternion.set(qx, qy, qz, qw).normalize();
    });
    this.virtualEndEffector.position.fromArray(frames.virtual_end_effector[k]);
  }

  /** Bounds of the arm over all frames, the table and the boxes over all frames. */
  bounds() {
    const { frames, table, boxes } = this.replay;
    const box = new THREE.Box3();
    const v = new THREE.Vector3();
    for (const points of frames.link_points) {
      for (let j = 0; j < points.length; j += 3) box.expandByPoint(v.fromArray(points, j));
    }
    const half = new THREE.Vector3(...table.size).multiplyScalar(0.5);
    box.expandByPoint(v.fromArray(table.position).add(half));
    box.expandByPoint(v.fromArray(table.position).sub(half));
    boxes.forEach((b, i) => {
      const radius = Math.hypot(...b.size) / 2;
      for (const poses of frames.boxes) {
        v.fromArray(poses[i]);
        box.expandByPoint(v.clone().addScalar(radius));
        box.expandByPoint(v.clone().addScalar(-radius));
      }
    });
    return box;
  }

  linkCount() {
    let count = 0;
    this.scene.traverse((object) => { if (object.isMesh && object.userData.kind === 'link') ++count; });
    return count;
  }
}

// ---------------------------------------------------------------------------------------------
// Camera control: an orbit around a target, z up. Drag rotates, right- or shift-drag pans,
// the wheel zooms, a double click returns to the initial view. One state may drive several views.

class Orbit {
  constructor(target, distance) {
    this.home = { target: target.clone(), distance, azimuth: -1.3, elevation: 0.6 };
    this.reset();
  }

  reset() {
    this.target = this.home.target.clone();
    this.distance = this.home.distance;
    this.azimuth = this.home.azimuth;
    this.elevation = this.home.elevation;
  }

  applyTo(camera) {
    const c = Math.cos(this.elevation);
    camera.position.set(c * Math.cos(this.azimuth), c * Math.sin(this.azimuth), Math.sin(this.elevation))
      .multiplyScalar(this.distance).add(this.target);
    camera.up.set(0, 0, 1);
    camera.lookAt(this.target);
  }

  /** Listens to pointer and wheel events on the view's canvas; calls onChange after each change. */
  attach(canvas, camera, onChange) {
    let drag = null;
    canvas.addEventListener('contextmenu', (event) => event.preventDefault());
    canvas.addEventListener('pointerdown', (event) => {
      canvas.setPointerCapture(event.pointerId);
      drag = { x: event.clientX, y: event.clientY, pan: event.button === 2 || event.shiftKey };
    });
    canvas.addEventListener('pointermove', (event) => {
      if (!drag) return;
      const dx = event.clientX - drag.x;
      const dy = event.clientY - drag.y;
      drag.x = event.clientX;
      drag.y = event.clientY;
      if (drag.pan) {
        // Pixels to metres at the target's depth.
        const metresPerPixel = (2 * this.distance * Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2)) /
          canvas.clientHeight;
        const right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0);
        const up = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 1);
        this.target.addScaledVector(right, -dx * metresPerPixel).addScaledVector(up, dy * metresPerPixel);
      } else {
        this.azimuth -= dx * 0.008;
        this.elevation = THREE.MathUtils.clamp(this.elevation + dy * 0.008, -1.5, 1.5);
      }
      onChange();
    });
    const endDrag = () => { drag = null; };
    canvas.addEventListener('pointerup', endDrag);
    canvas.addEventListener('pointercancel', endDrag);
    canvas.addEventListener('wheel', (event) => {
      event.preventDefault();
      this.distance = THREE.MathUtils.clamp(this.distance * Math.exp(event.deltaY * 0.0012), 0.1, 30);
      onChange();
    }, { passive: false });
    canvas.addEventListener('dblclick', () => { this.reset(); onChange(); });
  }
}

// One 3D view: a canvas with its own renderer and camera, driven by a (possibly shared) orbit.
class View {
  constructor(replayScene, container, orbit, onChange) {
    this.replayScene = replayScene;
    this.container = container;
    this.orbit = orbit;
    this.renderer = new THREE.WebGLRenderer({ antialias: true });
    this.renderer.setPixelRatio(window.devicePixelRatio);
    container.prepend(this.renderer.domElement);
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 50);
    orbit.attach(this.renderer.domElement, this.camera, onChange);
  }

  resize() {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }

  render() {
    this.orbit.applyTo(this.camera);
    this.renderer.render(this.replayScene.scene, this.camera);
  }
}

// ---------------------------------------------------------------------------------------------
// The plot pane of one replay: lambda_h (left axis, kg), speed and flux (right axis, m/s) against
// time, with the impact instant and the current time. Clicking or dragging seeks.

/**
 * Value ranges of the plot axes, shared by the replays' plots so that they compare at a glance:
 * each from min(0, lowest value) to the highest value plus a margin.
 */
function plotAxes(replays) {
  const range = (side) => {
    let lo = 0;
    let hi = -Infinity;
    for (const series of PLOT_SERIES.filter((s) => s.axis === side)) {
      for (const replay of replays) {
        for (const v of replay.frames[series.key]) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      }
    }
    return hi > lo ? [lo, hi + 0.08 * (hi - lo)] : [lo, lo + 1];
  };
  return { left: range('left'), right: range('right') };
}

class Plot {
  /** timeRange: [t0, t1] of the time axis; axes: { left: [lo, hi], right: [lo, hi] } (plotAxes). */
  constructor(replay, container, timeRange, axes, onSeek) {
    this.replay = replay;
    this.container = container;
    this.timeRange = timeRange;
    this.axes = axes;
    this.canvas = element('canvas', null, container);
    this.margin = { left: 50, right: 50, top: 24, bottom: 26 };

    let dragging = false;
    const seek = (event) => {
      const box = this.canvas.getBoundingClientRect();
      const [t0, t1] = this.timeRange;
      const fraction = (event.clientX - box.left - this.margin.left) / (box.width - this.margin.left - this.margin.right);
      onSeek(t0 + THREE.MathUtils.clamp(fraction, 0, 1) * (t1 - t0));
    };
    this.canvas.addEventListener('pointerdown', (event) => {
      dragging = true;
      this.canvas.setPointerCapture(event.pointerId);
      seek(event);
    });
    this.canvas.addEventListener('pointermove', (event) => { if (dragging) seek(event); });
    this.canvas.addEventListener('pointerup', () => { dragging = false; });
    this.canvas.addEventListener('pointercancel', () => { dragging = false; });
  }

  resize() {
    const ratio = window.devicePixelRatio;
    this.width = Math.max(1, this.container.clientWidth);
    this.height = Math.max(1, this.container.clientHeight);
    this.canvas.width = Math.round(this.width * ratio);
    this.canvas.height = Math.round(this.height * ratio);
    this.context = this.canvas.getContext('2d');
    this.context.setTransform(ratio, 0, 0, ratio, 0, 0);
  }

  draw(time, frame) {
    const ctx = this.context;
    const { left, right, top, bottom } = this.margin;
    const x0 = left;
    const x1 = this.width - right;
    const y0 = this.height - bottom;
    const y1 = top;
    const [t0, t1] = this.timeRange;
    const xOf = (t) => x0 + ((t - t0) / (t1 - t0 || 1)) * (x1 - x0);
    const yOf = (v, [lo, hi]) => y0 - ((v - lo) / (hi - lo)) * (y0 - y1);

    ctx.clearRect(0, 0, this.width, this.height);
    ctx.font = '11px system-ui, sans-serif';
    ctx.lineWidth = 1;

    // Grid and time axis.
    ctx.strokeStyle = '#e3e6ea';
    ctx.fillStyle = '#555';
    ctx.textAlign = 'center';
    ctx.textBaseline = 'top';
    const timeStep = niceStep(t1 - t0 || 1, Math.max(2, Math.floor((x1 - x0) / 70)));
    for (let t = Math.ceil(t0 / timeStep) * timeStep; t <= t1 + 1e-9; t += timeStep) {
      const x = Math.round(xOf(t)) + 0.5;
      ctx.beginPath(); ctx.moveTo(x, y1); ctx.lineTo(x, y0); ctx.stroke();
      ctx.fillText(t.toFixed(decimalsFor(timeStep)), x, y0 + 4);
    }
    ctx.textAlign = 'right';
    ctx.fillText('t (s)', x1, y0 + 14);

    // Value axes: ticks on the left (kg) and right (m/s).
    ctx.textBaseline = 'middle';
    for (const side of ['left', 'right']) {
      const axisRange = this.axes[side];
      const step = niceStep(axisRange[1] - axisRange[0], 4);
      ctx.textAlign = side === 'left' ? 'right' : 'left';
      for (let v = Math.ceil(axisRange[0] / step) * step; v <= axisRange[1] + 1e-9; v += step) {
        const y = Math.round(yOf(v, axisRange)) + 0.5;
        if (side === 'left') {
          ctx.beginPath(); ctx.moveTo(x0, y); ctx.lineTo(x1, y); ctx.stroke();
        }
        ctx.fillText(v.toFixed(decimalsFor(step)), side === 'left' ? x0 - 5 : x1 + 5, y);
      }
    }
    ctx.save();
    ctx.textAlign = 'center';
    ctx.translate(11, (y0 + y1) / 2); ctx.rotate(-Math.PI / 2); ctx.fillText('kg', 0, 0);
    ctx.restore();
    ctx.save();
    ctx.textAlign = 'center';
    ctx.translate(this.width - 9, (y0 + y1) / 2); ctx.rotate(Math.PI / 2); ctx.fillText('m/s', 0, 0);
    ctx.restore();
    ctx.strokeStyle = '#9aa1a9';
    ctx.strokeRect(x0 + 0.5, y1 + 0.5, x1 - x0, y0 - y1);

    // Series.
    const { frames, contact } = this.replay;
    ctx.lineWidth = 1.6;
    for (const series of PLOT_SERIES) {
      const values = frames[series.key];
      ctx.strokeStyle = series.color;
      ctx.beginPath();
      values.forEach((v, k) => {
        const x = xOf(frames.time[k]);
        const y = yOf(v, this.axes[series.axis]);
        if (k === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
      });
      ctx.stroke();
    }

    // Impact instant (dashed) and current time.
    ctx.lineWidth = 1.2;
    if (contact) {
      const x = Math.round(xOf(contact.time)) + 0.5;
      ctx.strokeStyle = PLOT_CONTACT_COLOR;
      ctx.setLineDash([5, 3]);
      ctx.beginPath(); ctx.moveTo(x, y1); ctx.lineTo(x, y0); ctx.stroke();
      ctx.setLineDash([]);
      ctx.fillStyle = PLOT_CONTACT_COLOR;
      ctx.textAlign = 'left';
      ctx.textBaseline = 'bottom';
      ctx.fillText('impact', x + 3, y0 - 2);
    }
    const cursor = Math.round(xOf(time)) + 0.5;
    ctx.strokeStyle = '#222';
    ctx.beginPath(); ctx.moveTo(cursor, y1); ctx.lineTo(cursor, y0); ctx.stroke();

    // Legend with the values at the shown frame.
    ctx.textAlign = 'left';
    ctx.textBaseline = 'middle';
    let x = x0;
    for (const series of PLOT_SERIES) {
      const text = `${series.label} ${frames[series.key][frame].toFixed(3)} ${series.unit}`;
      ctx.fillStyle = series.color;
      ctx.fillRect(x, 9, 14, 3);
      ctx.fillStyle = '#333';
      ctx.fillText(text, x + 18, 11);
      x += 18 + ctx.measureText(text).width + 16;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The application: columns of (3D view, plot), one per replay, and shared playback controls.
// The shared time runs over the union of the replays' time ranges; each replay shows its frame
// nearest to it.

class ViewerApp {
  constructor(replays, root) {
    this.scenes = replays.map((replay) => new ReplayScene(replay));
    const times = replays.map((r) => r.frames.time);
    this.timeRange = [Math.min(...times.map((t) => t[0])), Math.max(...times.map((t) => t.at(-1)))];
    this.tick = 1 / Math.max(...replays.map((r) => r.frame_rate)); // slider resolution, s
    this.time = this.timeRange[0];
    this.playing = false;
    this.playbackRun = 0; // counts play() calls, to end a superseded playback loop
    this.speed = 1;
    this.renderQueued = false;

    const bounds = new THREE.Box3();
    this.scenes.forEach((s) => bounds.union(s.bounds()));
    // The camera looks at the first replay's hitting point, from a distance that shows most of the
    // scene's bounds (arm, table and boxes over all frames).
    const radius = Math.max(bounds.getBoundingSphere(new THREE.Sphere()).radius, 0.2);
    const orbit = new Orbit(new THREE.Vector3(...replays[0].hitting_line.point),
      (0.85 * radius) / Math.sin(THREE.MathUtils.degToRad(20)));

    const columns = element('div', null, root);
    columns.id = 'columns';
    const axes = plotAxes(replays);
    this.views = [];
    this.plots = [];
    this.readouts = [];
    replays.forEach((replay, i) => {
      const column = element('div', 'column', columns);
      const viewBox = element('div', 'view', column);
      element('div', 'title', viewBox, replay.title ?? `replay ${i + 1}`);
      this.readouts.push(element('div', 'readout', viewBox));
      this.views.push(new View(this.scenes[i], viewBox, orbit, () => this.requestRender()));
      const plotBox = element('div', 'plot', column);
      this.plots.push(new Plot(replay, plotBox, this.timeRange, axes, (t) => { this.pause(); this.seekTime(t); }));
    });
    this.buildControls(root);
    this.bindKeys();

    this.layout();
    this.seekTime(this.time);
    new ResizeObserver(() => { this.layout(); this.renderNow(); }).observe(columns);
  }

  buildControls(root) {
    const bar = element('div', null, root);
    bar.id = 'controls';
    this.playButton = element('button', null, bar, 'Play');
    this.playButton.type = 'button';
    this.playButton.addEventListener('click', () => (this.playing ? this.pause() : this.play()));

    this.slider = element('input', null, bar);
    this.slider.type = 'range';
    this.slider.min = '0';
    this.slider.max = String(Math.max(1, Math.round((this.timeRange[1] - this.timeRange[0]) / this.tick)));
    this.slider.step = '1';
    this.slider.setAttribute('aria-label', 'time');
    this.slider.addEventListener('input', () => {
      this.pause();
      this.seekTime(this.timeRange[0] + Number(this.slider.value) * this.tick);
    });

    const label = element('label', null, bar, 'speed ');
    this.speedSelect = element('select', null, label);
    for (const speed of PLAYBACK_SPEEDS) {
      const option = element('option', null, this.speedSelect, `${speed}x`);
      option.value = String(speed);
      option.selected = speed === this.speed;
    }
    this.speedSelect.addEventListener('change', () => { this.speed = Number(this.speedSelect.value); });

    this.output = element('output', null, bar);
  }

  // Space plays or pauses, the left and right arrows step by one slider tick (outside the controls).
  bindKeys() {
    window.addEventListener('keydown', (event) => {
      if (event.target.closest?.('input, select, button')) return;
      if (event.key === ' ') {
        event.preventDefault();
        if (this.playing) this.pause(); else this.play();
      } else if (event.key === 'ArrowLeft' || event.key === 'ArrowRight') {
        event.preventDefault();
        this.pause();
        this.seekTime(this.time + (event.key === 'ArrowRight' ? this.tick : -this.tick));
      }
    });
  }

  layout() {
    this.views.forEach((v) => v.resize());
    this.plots.forEach((p) => p.resize());
  }

  /** Shows the shared time t (clamped), each replay at its nearest frame, and renders now. */
  seekTime(t) {
    this.time = THREE.MathUtils.clamp(t, ...this.timeRange);
    this.scenes.forEach((s) => s.setFrame(nearestFrame(s.replay.frames.time, this.time)));
    this.showTime();
  }

  /** Shows frame k of replay i (the other replay at its nearest frame) and renders now. */
  seekFrame(i, k) {
    const times = this.scenes[i].replay.frames.time;
    if (!(Number.isInteger(k) && k >= 0 && k < times.length)) {
      throw new RangeError(`frame ${k} is out of range [0, ${times.length - 1}] for replay ${i}`);
    }
    this.time = times[k];
    this.scenes.forEach((s, j) => s.setFrame(j === i ? k : nearestFrame(s.replay.frames.time, this.time)));
    this.showTime();
  }

  showTime() {
    this.slider.value = String(Math.round((this.time - this.timeRange[0]) / this.tick));
    const frameTexts = this.scenes.map((s) => `${s.frame}/${s.replay.frames.time.length - 1}`);
    this.output.value = `t = ${this.time.toFixed(3)} s   frame ${frameTexts.join(', ')}`;
    this.scenes.forEach((s, i) => {
      const { frames, contact } = s.replay;
      const impact = contact ? `impact at ${contact.time.toFixed(3)} s (frame ${contact.frame})` : 'no impact';
      this.readouts[i].textContent =
        `frame ${s.frame} / ${frames.time.length - 1}   t = ${frames.time[s.frame].toFixed(3)} s   ${impact}`;
    });
    this.renderNow();
  }

  renderNow() {
    this.views.forEach((v) => v.render());
    this.plots.forEach((p, i) => p.draw(this.time, this.scenes[i].frame));
  }

  /** Renders at the next animation frame (camera moves while paused); coalesces requests. */
  requestRender() {
    if (this.renderQueued || this.playing) return;
    this.renderQueued = true;
    requestAnimationFrame(() => { this.renderQueued = false; this.renderNow(); });
  }

  /** Plays from the current time (from the start when at the end) at the selected speed. */
  play() {
    if (this.playing) return;
    if (this.time >= this.timeRange[1]) this.time = this.timeRange[0];
    this.playing = true;
    this.playButton.textContent = 'Pause';
    // A pause followed by a play within one animation frame must not leave two loops running.
    const run = ++this.playbackRun;
    let last = null;
    const step = (now) => {
      if (!this.playing || run !== this.playbackRun) return;
      if (last !== null) this.time += ((now - last) / 1000) * this.speed;
      last = now;
      if (this.time >= this.timeRange[1]) {
        this.time = this.timeRange[1];
        this.pause();
      } else {
        requestAnimationFrame(step);
      }
      this.seekTime(this.time);
    };
    requestAnimationFrame(step);
  }

  pause() {
    this.playing = false;
    this.playButton.textContent = 'Play';
  }

  /** The test API published as window.hitfluxViewer. */
  testApi() {
    const scene = (i) => {
      if (!(Number.isInteger(i) && i >= 0 && i < this.scenes.length)) {
        throw new RangeError(`replay index ${i} is out of range [0, ${this.scenes.length - 1}]`);
      }
      return this.scenes[i];
    };
    return {
      ready: true,
      replayCount: this.scenes.length,
      linkCount: (i) => scene(i).linkCount(),
      frameCount: (i) => scene(i).replay.frames.time.length,
      seekFrame: (i, k) => { scene(i); this.pause(); this.seekFrame(i, k); },
      seekTime: (t) => { this.pause(); this.seekTime(t); },
      contactFrame: (i) => scene(i).replay.contact?.frame ?? null,
      boxPosition: (i, b) => {
        const mesh = scene(i).boxMeshes[b];
        if (!mesh) throw new RangeError(`box index ${b} is out of range for replay ${i}`);
        return mesh.getWorldPosition(new THREE.Vector3()).toArray();
      },
      currentFrame: (i) => scene(i).frame,
    };
  }
}
