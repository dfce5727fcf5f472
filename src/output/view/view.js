// stplace view: the flight of the first orbit in body axes (docs/view.md). The data come
// from the program (window.STPLACE_VIEW); this script only draws them.
(function () {
  'use strict';
  const D = JSON.parse(document.getElementById('stplace-data').textContent);
  const errors = [];
  window.addEventListener('error', (e) => {
    errors.push(String(e.message));
    document.getElementById('summary').textContent = JSON.stringify({ errors: errors });
  });
  const K = D.steps.t.length;
  const STATES = D.states, COLOURS = D.state_colours;  // the program's, as its strips use
  const MODES = D.modes;  // by the program's mode numbers, with the strip's colours
  const MODE_COLOURS = D.mode_colours;
  const S = D.size_m;  // the scene's scale: the structure's radius

  const canvas = document.getElementById('scene');
  const renderer = new THREE.WebGLRenderer({ canvas: canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setClearColor(0x10131a);
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(45, 1, 0.01 * S, 100 * S);
  // Body axes: +Z_B down (nadir in nadir pointing), so the camera's up is -Z_B.
  camera.up.set(0, 0, -1);
  const controls = new THREE.OrbitControls(camera, canvas);
  scene.add(new THREE.AmbientLight(0xffffff, 0.45));
  const sunLight = new THREE.DirectionalLight(0xffffff, 0.8);
  scene.add(sunLight);

  function vec(a, i) { return new THREE.Vector3(a[3 * i], a[3 * i + 1], a[3 * i + 2]); }
  function meshOf(triangles, colour) {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(triangles, 3));
    g.computeVertexNormals();
    const m = new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color: colour, side: THREE.DoubleSide }));
    return m;
  }
  let meshes = 0;
  if (D.body.length) { scene.add(meshOf(D.body, 0xb8bcc6)); ++meshes; }
  const parts = D.parts.map((p) => {
    // A part turns about its axis through its pivot: a group at the pivot, the mesh inside.
    const pivot = new THREE.Group();
    pivot.position.set(p.pivot[0], p.pivot[1], p.pivot[2]);
    const inner = meshOf(p.triangles.map((x, i) => x - p.pivot[i % 3]), 0x3d5a98);
    pivot.add(inner);
    scene.add(pivot);
    ++meshes;
    return { group: pivot, axis: new THREE.Vector3(p.axis[0], p.axis[1], p.axis[2]) };
  });

  // Each head: its field-of-view cone (solid) and clearance cone (wire) from its aperture.
  function cone(half, length, material) {
    const g = new THREE.ConeGeometry(length * Math.tan(half), length, 40, 1, true);
    g.translate(0, -length / 2, 0);  // apex at the origin, opening along -y
    const m = new THREE.Mesh(g, material);
    return m;
  }
  const up = new THREE.Vector3(0, -1, 0);
  const heads = D.trackers.map((t) => {
    const group = new THREE.Group();
    group.position.set(t.aperture[0], t.aperture[1], t.aperture[2]);
    group.quaternion.setFromUnitVectors(up, new THREE.Vector3(t.boresight[0], t.boresight[1], t.boresight[2]));
    const fov = new THREE.MeshBasicMaterial({ color: COLOURS[0], transparent: true, opacity: 0.55, side: THREE.DoubleSide });
    group.add(cone(t.fov_half_rad, 1.6 * S, fov));
    if (t.clearance_half_rad > 0)
      group.add(cone(t.clearance_half_rad, 1.2 * S, new THREE.MeshBasicMaterial({ color: 0xffffff, wireframe: true, transparent: true, opacity: 0.25 })));
    scene.add(group);
    return { group: group, material: fov };
  });
  const devices = D.devices.map((d) => {
    const dir = new THREE.Vector3(d.axis[0], d.axis[1], d.axis[2]);
    const arrow = new THREE.ArrowHelper(dir, new THREE.Vector3(d.position[0], d.position[1], d.position[2]), 1.2 * S, 0xffffff, 0.2 * S, 0.1 * S);
    scene.add(arrow);
    return arrow;
  });

  // The Sun, the Earth (a disc facing the spacecraft at the disc's true angular size) and
  // the Moon, 8 S away (beyond the camera's views at 5 S).
  const far = 8 * S;
  const sun = new THREE.Mesh(new THREE.SphereGeometry(0.3 * S, 24, 16), new THREE.MeshBasicMaterial({ color: 0xffd43b }));
  const earth = new THREE.Mesh(new THREE.CircleGeometry(1, 96), new THREE.MeshBasicMaterial({ color: 0x2f5f9e, side: THREE.DoubleSide, transparent: true, opacity: 0.7 }));
  const moon = new THREE.Mesh(new THREE.SphereGeometry(0.15 * S, 16, 12), new THREE.MeshBasicMaterial({ color: 0xd0d0d0 }));
  // The Earth covers up to half the sky in low orbit: drawn first and behind everything, so
  // that the Sun, the Moon and the spacecraft are never hidden by its disc.
  earth.material.depthWrite = false;
  earth.renderOrder = -1;
  // The Sun and the Moon just beyond the cones, a line from the body to each.
  const near = 2.4 * S;
  function ray(colour) {
    const g = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3(1, 0, 0)]);
    return new THREE.Line(g, new THREE.LineDashedMaterial({ color: colour, dashSize: 0.1 * S, gapSize: 0.06 * S }));
  }
  const sunRay = ray(0xffd43b), moonRay = ray(0xd0d0d0);
  scene.add(sun, earth, moon, sunRay, moonRay);
  // The relays (a relay antenna's satellites), violet where in sight.
  const relays = D.steps.relays.map(() => {
    const r = { ball: new THREE.Mesh(new THREE.OctahedronGeometry(0.1 * S), new THREE.MeshBasicMaterial({ color: 0xb197fc })), ray: ray(0xb197fc) };
    scene.add(r.ball, r.ray);
    return r;
  });

  // Body axes, labelled.
  const axes = new THREE.AxesHelper(1.3 * S);
  scene.add(axes);
  const labels = [];
  function label(text, colour, at) {
    const c = document.createElement('canvas');
    c.width = 128; c.height = 64;
    const g = c.getContext('2d');
    g.font = 'bold 40px sans-serif'; g.fillStyle = colour; g.fillText(text, 8, 46);
    const s = new THREE.Sprite(new THREE.SpriteMaterial({ map: new THREE.CanvasTexture(c), depthTest: false }));
    s.scale.set(0.5 * S, 0.25 * S, 1);
    s.position.copy(at);
    scene.add(s);
    labels.push(s);
  }
  label('X_B', '#ff6b6b', new THREE.Vector3(1.45 * S, 0, 0));
  label('Y_B', '#69db7c', new THREE.Vector3(0, 1.45 * S, 0));
  label('Z_B', '#4dabf7', new THREE.Vector3(0, 0, 1.45 * S));

  function view(axis) {
    const d = 5 * S;
    const at = { '+X': [d, 0, 0], '-X': [-d, 0, 0], '+Y': [0, d, 0], '-Y': [0, -d, 0], '+Z': [0, 0, d], '-Z': [0, 0, -d] }[axis]
      || [4 * S, -4 * S, -3.2 * S];
    camera.up.set(0, 0, axis === '+Z' || axis === '-Z' ? 0 : -1);
    if (axis === '+Z' || axis === '-Z') camera.up.set(1, 0, 0);
    camera.position.set(at[0], at[1], at[2]);
    controls.target.set(0, 0, 0);
    controls.update();
  }

  let k = 0;
  function setStep(i) {
    k = Math.max(0, Math.min(K - 1, i | 0));
    const st = D.steps;
    const s = vec(st.sun, k), n = vec(st.nadir, k), m = vec(st.moon, k);
    sun.position.copy(s.clone().multiplyScalar(near));
    sunLight.position.copy(s.clone().multiplyScalar(far));
    sun.visible = sunRay.visible = !st.eclipse[k] && !sun.userData.hidden;
    sunRay.scale.setScalar(near);
    sunRay.quaternion.setFromUnitVectors(new THREE.Vector3(1, 0, 0), s);
    sunRay.computeLineDistances();
    const rho = st.earth_rad[k];
    earth.position.copy(n.clone().multiplyScalar(far));
    earth.scale.setScalar(far * Math.tan(Math.min(rho, 1.5)));
    earth.lookAt(0, 0, 0);
    moon.visible = moonRay.visible = m.lengthSq() > 0.5 && !moon.userData.hidden;
    if (moon.visible) {
      moon.position.copy(m.clone().multiplyScalar(near));
      moonRay.scale.setScalar(near);
      moonRay.quaternion.setFromUnitVectors(new THREE.Vector3(1, 0, 0), m.clone().normalize());
      moonRay.computeLineDistances();
    }
    relays.forEach((r, j) => {
      const d = vec(st.relays[j], k);
      r.ball.visible = r.ray.visible = d.lengthSq() > 0.5 && !sun.userData.hidden;
      if (!r.ball.visible) return;
      r.ball.position.copy(d.clone().multiplyScalar(near));
      r.ray.scale.setScalar(near);
      r.ray.quaternion.setFromUnitVectors(new THREE.Vector3(1, 0, 0), d.clone().normalize());
      r.ray.computeLineDistances();
    });
    parts.forEach((p, j) => { p.group.quaternion.setFromAxisAngle(p.axis, st.parts[j][k]); });
    heads.forEach((h, j) => { h.material.color.set(COLOURS[st.states[j][k]]); });
    devices.forEach((a, j) => { a.setColor(new THREE.Color(st.devices[j][k] ? 0x69db7c : 0xff6b6b)); });
    document.getElementById('slider').value = k;
    const lines = ['t = ' + st.t[k].toFixed(0) + ' s (step ' + k + ' of ' + K + ')', 'mode: ' + MODES[st.mode[k]] + (st.eclipse[k] ? ', in the shadow' : '')];
    D.trackers.forEach((t, j) => lines.push(t.name + ': ' + STATES[st.states[j][k]]));
    D.devices.forEach((d, j) => lines.push(d.name + ': ' + (st.devices[j][k] ? d.good : d.bad)));
    document.getElementById('status').textContent = lines.join('\n');
    report();
  }
  function report() {
    const statesAt = (i) => D.trackers.map((t, j) => ({ name: t.name, state: STATES[D.steps.states[j][i]] }));
    const summary = {
      meshes: meshes, cones: heads.length, steps: K, step: k, errors: errors, states: statesAt(k),
      mode: MODES[D.steps.mode[k]],
    };
    // ?check=k1,k2: the states at other steps too, for the browser test.
    const check = new URLSearchParams(location.search).get('check');
    if (check) summary.checks = check.split(',').map((x) => ({ step: +x, states: statesAt(+x), mode: MODES[D.steps.mode[+x]] }));
    window.stplaceView = summary;
    document.getElementById('summary').textContent = JSON.stringify(summary);
  }

  // The strip of states along the slider: the mode, then a row a head.
  function strip() {
    const c = document.getElementById('strip');
    const rows = 1 + D.trackers.length, h = 10;
    c.width = 900; c.height = rows * h;
    const g = c.getContext('2d');
    for (let x = 0; x < c.width; ++x) {
      const i = Math.min(K - 1, Math.floor(x * K / c.width));
      g.fillStyle = MODE_COLOURS[D.steps.mode[i]]; g.fillRect(x, 0, 1, h - 1);
      D.trackers.forEach((t, j) => { g.fillStyle = COLOURS[D.steps.states[j][i]]; g.fillRect(x, (j + 1) * h, 1, h - 1); });
    }
    c.onclick = (e) => setStep(Math.floor(e.offsetX * K / c.clientWidth));
    const legend = document.getElementById('legend');
    legend.innerHTML = STATES.map((s, i) => '<span><i style="background:' + COLOURS[i] + '"></i>' + s + '</span>').join('');
  }

  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
  }
  let playing = false, last = 0;
  function frame(time) {
    if (playing && time - last > 60) { last = time; setStep(k + 1 < K ? k + 1 : 0); }
    controls.update();
    renderer.render(scene, camera);
    requestAnimationFrame(frame);
  }
  document.getElementById('slider').max = K - 1;
  document.getElementById('slider').oninput = (e) => setStep(+e.target.value);
  document.getElementById('play').onclick = (e) => { playing = !playing; e.target.textContent = playing ? 'pause' : 'play'; };
  document.querySelectorAll('[data-view]').forEach((b) => { b.onclick = () => view(b.dataset.view); });
  window.addEventListener('resize', resize);
  const query = new URLSearchParams(location.search);
  const asked = query.get('step');
  if (query.get('only') === 'mesh') {  // the browser test's check that the mesh is drawn
    [sun, earth, moon, axes, sunRay, moonRay].concat(labels, heads.map((h) => h.group), devices).forEach((x) => { x.visible = false; });
    sun.userData.hidden = earth.userData.hidden = moon.userData.hidden = true;
    earth.visible = false;
  }
  strip();
  resize();
  view('reset');
  setStep(asked ? +asked : 0);
  renderer.render(scene, camera);
  requestAnimationFrame(frame);
})();
