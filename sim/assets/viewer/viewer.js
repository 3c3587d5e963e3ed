// The results page's viewer: draws the data the Rust side computed (sim/src/report); it does no
// kinematics. three.js arrives as text in #three-src and is imported from a blob: URL, because a
// page opened from the file system may not import modules from files.
const data = JSON.parse(document.getElementById('page-data').textContent);
const $ = (id) => document.getElementById(id);

const COLORS = { arm: 0x3b4a63, joint: 0xf0a030, actual: 0x1f9d55, reference: 0xd9480f, wall: 0x6c8ebf, force: 0xc2255c };
const FORCE_SCALE = 0.02; // m of arrow per N
const hex = (c) => '#' + c.toString(16).padStart(6, '0');
const add = (scene, object) => (scene.add(object), object);

function element(tag, text, className) {
  const e = document.createElement(tag);
  if (text !== undefined) e.textContent = text;
  if (className) e.className = className;
  return e;
}

// ---- The tables, plots and identification: plain DOM. ----

function renderComparisons() {
  const root = $('comparisons');
  for (const c of data.comparisons) {
    root.append(element('h3', c.title));
    const table = element('table');
    const head = table.createTHead().insertRow();
    for (const h of ['', 'this run', 'paper']) head.append(element('th', h));
    const body = table.createTBody();
    for (const r of c.rows) {
      const row = body.insertRow();
      row.append(element('td', r.quantity), element('td', r.value, 'num'), element('td', r.paper || '\u2014', 'num'));
    }
    root.append(table);
    if (c.note) root.append(element('p', c.note, 'note'));
  }
}

function renderPlots() {
  const list = $('plot-list');
  if (data.plots.length === 0) $('plots').hidden = true;
  for (const p of data.plots) {
    const figure = element('figure');
    const img = element('img');
    img.src = p.src;
    img.alt = p.title;
    figure.append(img, element('figcaption', `${p.title} (${p.file})`));
    list.append(figure);
  }
}

// One small chart per joint: measured torque against the identified model's prediction.
function drawFit(canvas, time, measured, predicted) {
  const ctx = canvas.getContext('2d');
  const w = (canvas.width = canvas.clientWidth * devicePixelRatio || 520);
  const h = (canvas.height = canvas.clientHeight * devicePixelRatio || 280);
  const all = measured.concat(predicted).filter(Number.isFinite);
  const [lo, hi] = [Math.min(...all), Math.max(...all)];
  const [t0, t1] = [time[0], time[time.length - 1]];
  const x = (t) => ((t - t0) / (t1 - t0 || 1)) * (w - 8) + 4;
  const y = (v) => h - 4 - ((v - lo) / (hi - lo || 1)) * (h - 8);
  for (const [values, color] of [[measured, '#5b6475'], [predicted, '#d9480f']]) {
    ctx.strokeStyle = color;
    ctx.lineWidth = devicePixelRatio;
    ctx.beginPath();
    values.forEach((v, i) => (i ? ctx.lineTo(x(time[i]), y(v)) : ctx.moveTo(x(time[i]), y(v))));
    ctx.stroke();
  }
}

function renderIdentification() {
  const id = data.identification;
  if (!id) return;
  $('identification').hidden = false;
  $('identification-title').textContent = id.title;
  const body = $('identification-body');
  const table = element('table');
  const head = table.createTHead().insertRow();
  for (const h of ['parameter', 'estimate', 'table']) head.append(element('th', h));
  for (const p of id.parameters) {
    const row = table.createTBody().insertRow();
    row.append(element('td', p.name), element('td', p.estimate.toPrecision(5), 'num'));
    row.append(element('td', p.reference == null ? '\u2014' : p.reference.toPrecision(5), 'num'));
  }
  body.append(table, element('p', 'Joint torques (N m): measured (grey) and predicted by the identified model (red).', 'note'));
  const fits = element('div', undefined, 'fits');
  body.append(fits);
  id.measured.forEach((measured, j) => {
    const figure = element('figure');
    const canvas = element('canvas');
    canvas.dataset.joint = String(j + 1);
    figure.append(canvas, element('figcaption', `joint ${j + 1}`));
    fits.append(figure);
    drawFit(canvas, id.time, measured, id.predicted[j] || []);
  });
}

// ---- The 3D replay. ----

// A camera turned about a target by dragging, zoomed by the wheel; z is up, as for the robot.
class Orbit {
  constructor(THREE, camera, canvas, onChange) {
    Object.assign(this, { THREE, camera, onChange, target: new THREE.Vector3(), azimuth: -0.9, elevation: 0.45, distance: 2 });
    let last = null;
    canvas.addEventListener('pointerdown', (e) => { last = [e.clientX, e.clientY]; canvas.setPointerCapture(e.pointerId); });
    canvas.addEventListener('pointerup', () => { last = null; });
    canvas.addEventListener('pointermove', (e) => {
      if (!last) return;
      this.azimuth -= (e.clientX - last[0]) * 0.008;
      this.elevation = Math.max(-1.5, Math.min(1.5, this.elevation + (e.clientY - last[1]) * 0.008));
      last = [e.clientX, e.clientY];
      this.update();
    });
    canvas.addEventListener('wheel', (e) => { e.preventDefault(); this.distance *= Math.exp(e.deltaY * 0.001); this.update(); }, { passive: false });
  }

  frame(box) {
    box.getCenter(this.target);
    this.distance = Math.max(0.3, box.getSize(new this.THREE.Vector3()).length() * 1.25);
    this.update();
  }

  update() {
    const { azimuth: a, elevation: e, distance: d, target } = this;
    this.camera.position.set(target.x + d * Math.cos(e) * Math.cos(a), target.y + d * Math.cos(e) * Math.sin(a), target.z + d * Math.sin(e));
    this.camera.lookAt(target);
    this.onChange();
  }
}

// The drawn arm: a cylinder per link between consecutive chain points, a sphere per joint.
class Arm {
  constructor(THREE, scene, points) {
    this.THREE = THREE;
    const link = new THREE.MeshStandardMaterial({ color: COLORS.arm, metalness: 0.2, roughness: 0.6 });
    const joint = new THREE.MeshStandardMaterial({ color: COLORS.joint, roughness: 0.5 });
    this.links = points.slice(1).map(() => add(scene, new THREE.Mesh(new THREE.CylinderGeometry(0.018, 0.018, 1, 16), link)));
    this.joints = points.map(() => add(scene, new THREE.Mesh(new THREE.SphereGeometry(0.03, 20, 12), joint)));
    const tip = new THREE.MeshStandardMaterial({ color: COLORS.actual });
    this.tip = add(scene, new THREE.Mesh(new THREE.SphereGeometry(0.022, 20, 12), tip));
  }

  set(points) {
    const { Vector3, Quaternion } = this.THREE;
    const up = new Vector3(0, 1, 0);
    points.forEach((p, i) => this.joints[i].position.set(...p));
    this.links.forEach((mesh, i) => {
      const [a, b] = [new Vector3(...points[i]), new Vector3(...points[i + 1])];
      const length = a.distanceTo(b);
      mesh.visible = length > 1e-6;
      if (!mesh.visible) return;
      mesh.position.copy(a).add(b).multiplyScalar(0.5);
      mesh.quaternion.copy(new Quaternion().setFromUnitVectors(up, b.clone().sub(a).divideScalar(length)));
      mesh.scale.set(1, length, 1);
    });
    this.tip.position.set(...points[points.length - 1]);
  }
}

function line(THREE, points, color, dashed) {
  const geometry = new THREE.BufferGeometry().setFromPoints(points.filter((p) => p.every(Number.isFinite)).map((p) => new THREE.Vector3(...p)));
  const material = dashed ? new THREE.LineDashedMaterial({ color, dashSize: 0.01, gapSize: 0.006 }) : new THREE.LineBasicMaterial({ color });
  const object = new THREE.Line(geometry, material);
  if (dashed) object.computeLineDistances();
  return object;
}

// The wall as a translucent square around where the end effector meets it.
function wallMesh(THREE, wall, near) {
  const normal = new THREE.Vector3(...wall.normal).normalize();
  const point = new THREE.Vector3(...wall.point);
  const centre = near.clone().sub(normal.clone().multiplyScalar(near.clone().sub(point).dot(normal)));
  const mesh = new THREE.Mesh(
    new THREE.PlaneGeometry(0.35, 0.35),
    new THREE.MeshStandardMaterial({ color: COLORS.wall, transparent: true, opacity: 0.35, side: THREE.DoubleSide, depthWrite: false }),
  );
  mesh.position.copy(centre);
  mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), normal);
  return mesh;
}

// One scenario's objects in a scene of their own.
function buildScene(THREE, replay) {
  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.6);
  sun.position.set(1, -1.5, 2);
  scene.add(sun);
  const grid = new THREE.GridHelper(2, 20, 0x9aa4b5, 0xc9cfda);
  grid.rotation.x = Math.PI / 2;
  scene.add(grid, new THREE.AxesHelper(0.15));
  const arm = new Arm(THREE, scene, replay.chain[0]);
  const actual = line(THREE, replay.actual, COLORS.actual, false);
  scene.add(actual);
  if (replay.reference) scene.add(line(THREE, replay.reference, COLORS.reference, true));
  let arrow = null;
  if (replay.force) {
    arrow = new THREE.ArrowHelper(new THREE.Vector3(1, 0, 0), new THREE.Vector3(), 0.1, COLORS.force, 0.025, 0.014);
    scene.add(arrow);
  }
  if (replay.wall) scene.add(wallMesh(THREE, replay.wall, new THREE.Vector3(...replay.actual[replay.actual.length - 1])));
  const box = new THREE.Box3();
  for (const chain of replay.chain.filter((_, i) => i % 25 === 0)) chain.forEach((p) => box.expandByPoint(new THREE.Vector3(...p)));
  replay.actual.forEach((p) => p.every(Number.isFinite) && box.expandByPoint(new THREE.Vector3(...p)));
  return { scene, arm, actual, arrow, box };
}

function legend(replay) {
  const items = [['arm (joint frames)', COLORS.arm], ['end-effector path', COLORS.actual]];
  if (replay.reference) items.push(['reference', COLORS.reference]);
  if (replay.wall) items.push(['wall', COLORS.wall]);
  if (replay.force) items.push([`contact force (${FORCE_SCALE * 1000} mm/N)`, COLORS.force]);
  $('legend').replaceChildren(...items.map(([label, color]) => {
    const li = element('li');
    const swatch = element('i');
    swatch.style.background = hex(color);
    li.append(swatch, label);
    return li;
  }));
}

const fmt = (p) => p.map((v) => (v == null ? '  n/a' : v.toFixed(4).padStart(7))).join(' ');

class Viewer {
  constructor(THREE, renderer) {
    Object.assign(this, { THREE, renderer, playing: false, speed: 1, index: 0, dirty: true });
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 50);
    this.camera.up.set(0, 0, 1);
    this.orbit = new Orbit(THREE, this.camera, renderer.domElement, () => (this.dirty = true));
    this.built = new Map();
  }

  select(name) {
    const replay = data.replays.find((r) => r.name === name) || data.replays[0];
    this.replay = replay;
    if (!this.built.has(replay.name)) this.built.set(replay.name, buildScene(this.THREE, replay));
    this.current = this.built.get(replay.name);
    for (const b of $('scenarios').children) b.setAttribute('aria-pressed', String(b.dataset.name === replay.name));
    const slider = $('slider');
    slider.min = String(replay.time[0]);
    slider.max = String(replay.time[replay.time.length - 1]);
    legend(replay);
    this.orbit.frame(this.current.box);
    this.setTime(replay.time[0]);
  }

  // Shows the last frame at or before `t` (the first frame before the start).
  setTime(t) {
    const time = this.replay.time;
    let [lo, hi] = [0, time.length - 1];
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (time[mid] <= t) lo = mid; else hi = mid - 1;
    }
    this.showFrame(lo);
  }

  showFrame(index) {
    const { replay, current } = this;
    this.index = index;
    current.arm.set(replay.chain[index]);
    current.actual.geometry.setDrawRange(0, index + 1);
    if (current.arrow) this.placeArrow(replay.force[index], replay.chain[index].at(-1));
    $('slider').value = String(replay.time[index]);
    $('clock').textContent = `t = ${replay.time[index].toFixed(3)} s`;
    this.readout();
    this.dirty = true;
  }

  placeArrow(force, tip) {
    const { Vector3 } = this.THREE;
    const f = new Vector3(...force.map((v) => v || 0));
    const magnitude = f.length();
    this.current.arrow.visible = magnitude > 1e-3;
    if (!this.current.arrow.visible) return;
    this.current.arrow.position.set(...tip);
    this.current.arrow.setDirection(f.divideScalar(magnitude));
    this.current.arrow.setLength(Math.max(magnitude * FORCE_SCALE, 0.03), 0.025, 0.014);
  }

  readout() {
    const { replay, index } = this;
    const lines = [`${replay.robot}, frame ${index + 1}/${replay.time.length}`, `end effector ${fmt(this.endEffectorPosition())} m`];
    if (replay.reference) lines.push(`reference    ${fmt(replay.reference[index])} m`);
    if (replay.force) lines.push(`|f| = ${Math.hypot(...replay.force[index].map((v) => v || 0)).toFixed(3)} N`);
    $('readout').textContent = lines.join('\n');
  }

  // The drawn end effector (the tip sphere's position), base frame, m.
  endEffectorPosition() {
    const p = this.current.arm.tip.position;
    return [p.x, p.y, p.z];
  }

  tick(dt) {
    if (this.playing) {
      const time = this.replay.time;
      const next = time[this.index] + dt * this.speed;
      if (next >= time[time.length - 1]) this.setPlaying(false);
      this.setTime(Math.min(next, time[time.length - 1]));
    }
    this.resize();
    if (this.dirty) this.renderer.render(this.current.scene, this.camera);
    this.dirty = false;
  }

  resize() {
    const canvas = this.renderer.domElement;
    const [w, h] = [canvas.clientWidth, canvas.clientHeight];
    if (canvas.width === Math.floor(w * devicePixelRatio) && canvas.height === Math.floor(h * devicePixelRatio)) return;
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / Math.max(h, 1);
    this.camera.updateProjectionMatrix();
    this.dirty = true;
  }

  setPlaying(playing) {
    const time = this.replay.time;
    if (playing && this.index === time.length - 1) this.showFrame(0);
    this.playing = playing;
    $('play').innerHTML = playing ? '&#10074;&#10074; Pause' : '&#9654; Play';
  }
}

function wireControls(viewer) {
  $('play').addEventListener('click', () => viewer.setPlaying(!viewer.playing));
  $('slider').addEventListener('input', (e) => { viewer.setPlaying(false); viewer.setTime(Number(e.target.value)); });
  $('speed').addEventListener('change', (e) => (viewer.speed = Number(e.target.value)));
  $('view').addEventListener('keydown', (e) => {
    const step = { ArrowRight: 1, ArrowLeft: -1 }[e.key];
    if (e.key === ' ') { e.preventDefault(); viewer.setPlaying(!viewer.playing); }
    if (step) viewer.showFrame(Math.max(0, Math.min(viewer.replay.time.length - 1, viewer.index + step * 10)));
  });
  for (const r of data.replays) {
    const button = element('button', r.title);
    button.type = 'button';
    button.dataset.name = r.name;
    button.addEventListener('click', () => viewer.select(r.name));
    $('scenarios').append(button);
  }
}

async function startReplay() {
  if (data.replays.length === 0) return ($('replay').hidden = true);
  const source = JSON.parse($('three-src').textContent);
  const url = URL.createObjectURL(new Blob([source], { type: 'text/javascript' }));
  const THREE = await import(url);
  URL.revokeObjectURL(url);
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas: $('view'), antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    $('no-webgl').hidden = false;
    return;
  }
  renderer.setPixelRatio(devicePixelRatio);
  renderer.setClearColor(0xeef1f6);
  const viewer = new Viewer(THREE, renderer);
  wireControls(viewer);
  viewer.select(data.replays[0].name);
  let last = performance.now();
  const loop = (now) => { viewer.tick(Math.min(0.1, (now - last) / 1000)); last = now; requestAnimationFrame(loop); };
  requestAnimationFrame(loop);
  return viewer;
}

// What the browser test (tests/browser) and a curious reader can drive from the console.
function api(viewer) {
  return {
    ready: true,
    replays: () => data.replays.map((r) => r.name),
    select: (name) => viewer && viewer.select(name),
    setTime: (t) => viewer && viewer.setTime(t),
    time: () => (viewer ? viewer.replay.time[viewer.index] : null),
    frame: () => (viewer ? viewer.index : null),
    playing: () => Boolean(viewer && viewer.playing),
    endEffectorPosition: () => (viewer ? viewer.endEffectorPosition() : null),
    render: () => viewer && viewer.tick(0),
  };
}

$('subtitle').textContent = data.subtitle;
renderComparisons();
renderPlots();
renderIdentification();
window.viewer = api(await startReplay());
