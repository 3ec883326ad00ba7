// SPDX-License-Identifier: MIT
// The viewer page's player: each motion `vmp view` wrote into #vmp-data becomes a three.js skinned
// mesh (the body in that motion's shape, four joints per vertex), posed per frame from the joints'
// quaternions and the root's path; bodies stand side by side or overlaid. window.vmpView is the
// handle the browser test (tests/browser) steps the page with.
(function () {
  'use strict';

  const COLORS = [0xe0a060, 0x5fb0e8, 0x7fd07f, 0xd070c0, 0xe8e070, 0x70d8d0];
  const REFERENCE_COLOR = 0xc8c8c8;
  const BACKGROUND = 0x1d2230;

  function fail(text) {
    const box = document.getElementById('message');
    box.textContent = text;
    box.hidden = false;
    console.error('vmp view: ' + text);
  }

  function bytesOf(base64) {
    const s = atob(base64);
    const out = new Uint8Array(s.length);
    for (let i = 0; i < s.length; ++i) out[i] = s.charCodeAt(i);
    return out;
  }
  const floatsOf = (b64) => new Float32Array(bytesOf(b64).buffer);
  const uintsOf = (b64) => new Uint32Array(bytesOf(b64).buffer);

  const data = JSON.parse(document.getElementById('vmp-data').textContent);
  document.title = data.title + ' - vmp view';
  document.getElementById('title').textContent = data.title;

  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ canvas: document.getElementById('view'), antialias: true,
                                         preserveDrawingBuffer: true });
  } catch (e) {
    fail('this browser cannot draw WebGL 2 here (' + e.message + ')');
    window.vmpView = { ready: false };
    return;
  }
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(BACKGROUND);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x3a3a48, 2.2));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(2, 5, 4);
  scene.add(sun);

  // The shared mesh topology and skin; each motion has its own rest shape.
  const faces = uintsOf(data.faces);
  const skinIndex = bytesOf(data.skinIndex);
  const skinWeight = floatsOf(data.skinWeight);
  const parents = data.parents;

  // Side by side: the bodies spread across the way the first motion travels, so they never meet.
  const first = floatsOf(data.motions[0].root);
  let spanX = 0, spanZ = 0;
  for (let t = 0; t < first.length / 3; ++t) {
    spanX = Math.max(spanX, Math.abs(first[3 * t] - first[0]));
    spanZ = Math.max(spanZ, Math.abs(first[3 * t + 2] - first[2]));
  }
  const acrossX = spanZ >= spanX;
  const count = data.motions.length;

  let floor = Infinity;
  const bodies = data.motions.map((m, i) => {
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.BufferAttribute(floatsOf(m.positions), 3));
    geometry.setAttribute('skinIndex', new THREE.BufferAttribute(skinIndex, 4));
    geometry.setAttribute('skinWeight', new THREE.BufferAttribute(skinWeight, 4));
    geometry.setIndex(new THREE.BufferAttribute(faces, 1));
    geometry.computeVertexNormals();
    const reference = m.role === 'reference';
    const overlaid = data.layout === 'overlay' && i > 0;
    const material = new THREE.MeshStandardMaterial({
      color: reference ? REFERENCE_COLOR : COLORS[i % COLORS.length], roughness: 0.65, metalness: 0.0,
      transparent: overlaid, opacity: overlaid ? 0.55 : 1.0, depthWrite: !overlaid });
    const mesh = new THREE.SkinnedMesh(geometry, material);
    mesh.frustumCulled = false;  // the bounds are the rest pose's; the motion goes elsewhere
    const bones = parents.map((p, j) => {
      const b = new THREE.Bone();
      b.name = data.jointNames[j];
      const J = m.restJoints;
      if (p < 0) b.position.set(J[0], J[1], J[2]);
      else b.position.set(J[3 * j] - J[3 * p], J[3 * j + 1] - J[3 * p + 1], J[3 * j + 2] - J[3 * p + 2]);
      return b;
    });
    parents.forEach((p, j) => { if (p >= 0) bones[p].add(bones[j]); });
    mesh.add(bones[0]);
    mesh.updateMatrixWorld(true);
    mesh.bind(new THREE.Skeleton(bones));
    const holder = new THREE.Group();
    if (data.layout !== 'overlay') {
      const offset = (i - (count - 1) / 2) * 1.2;
      holder.position.set(acrossX ? offset : 0, 0, acrossX ? 0 : offset);
    }
    holder.add(mesh);
    scene.add(holder);
    floor = Math.min(floor, m.floor);
    return { m, mesh, bones, holder, rotations: floatsOf(m.rotations), root: floatsOf(m.root) };
  });

  // The timeline runs at the fastest motion's rate, for as long as the longest one lasts.
  const rate = Math.max(...data.motions.map((m) => m.fps));
  const duration = Math.max(...data.motions.map((m) => m.frames / m.fps));
  const frames = Math.max(1, Math.round(duration * rate));
  const frameOf = (body, t) => Math.min(body.m.frames - 1, Math.floor((t / rate) * body.m.fps + 1e-6));

  // The floor under the lowest joint, and a camera that sees every body over the whole motion.
  const bounds = new THREE.Box3();
  for (const b of bodies) {
    for (let t = 0; t < b.m.frames; ++t) {
      bounds.expandByPoint(new THREE.Vector3(b.root[3 * t], b.root[3 * t + 1], b.root[3 * t + 2]).add(b.holder.position));
    }
  }
  bounds.expandByScalar(0.6);
  // One-metre squares (the floor is a little below the lowest joint: the toes' joints sit above the sole).
  const cells = Math.max(6, 2 * Math.ceil(bounds.getSize(new THREE.Vector3()).length()));
  const grid = new THREE.GridHelper(cells, cells, 0x59607a, 0x394056);
  const centre = bounds.getCenter(new THREE.Vector3());
  grid.position.set(Math.round(centre.x), floor - 0.04, Math.round(centre.z));
  scene.add(grid);

  // An orbit camera: turn with the left button, move with shift or the right button, zoom with the wheel.
  const camera = new THREE.PerspectiveCamera(40, 1, 0.02, 500);
  const orbit = { target: new THREE.Vector3(), radius: 4, azimuth: 0.5, elevation: 0.25 };
  function resetView() {
    bounds.getCenter(orbit.target);
    const size = bounds.getSize(new THREE.Vector3());
    orbit.radius = Math.max(3.2, 1.25 * Math.max(size.x, size.z, size.y + 0.8) / (2 * Math.tan((camera.fov * Math.PI) / 360)));
    // Facing the row of bodies, a little from one side and above.
    orbit.azimuth = acrossX ? 0.3 : Math.PI / 2 + 0.3;
    orbit.elevation = 0.22;
  }
  function placeCamera() {
    const c = Math.cos(orbit.elevation);
    camera.position.set(orbit.target.x + orbit.radius * c * Math.sin(orbit.azimuth),
                        orbit.target.y + orbit.radius * Math.sin(orbit.elevation),
                        orbit.target.z + orbit.radius * c * Math.cos(orbit.azimuth));
    camera.lookAt(orbit.target);
  }
  resetView();

  const canvas = renderer.domElement;
  let drag = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey || e.button === 2 };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointerup', () => { drag = null; });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) {
      const scale = (2 * orbit.radius * Math.tan((camera.fov * Math.PI) / 360)) / canvas.clientHeight;
      const right = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(camera.matrixWorld, 1);
      orbit.target.addScaledVector(right, -dx * scale).addScaledVector(up, dy * scale);
    } else {
      orbit.azimuth -= dx * 0.008;
      orbit.elevation = Math.min(1.5, Math.max(-1.2, orbit.elevation + dy * 0.008));
    }
    draw();
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    orbit.radius = Math.min(200, Math.max(0.3, orbit.radius * Math.exp(e.deltaY * 0.001)));
    draw();
  }, { passive: false });
  canvas.addEventListener('dblclick', () => { resetView(); draw(); });

  // The legend: one row a motion, with its error against the reference where there is one.
  const table = document.getElementById('motions');
  const errorCells = bodies.map((b, i) => {
    const row = table.insertRow();
    const swatch = document.createElement('span');
    swatch.className = 'swatch';
    swatch.style.background = '#' + b.mesh.material.color.getHexString();
    row.insertCell().appendChild(swatch);
    row.insertCell().textContent = b.m.name;
    row.insertCell().textContent = b.m.frames + ' frames, ' + +b.m.fps.toFixed(2) + ' fps';
    const mean = row.insertCell();
    mean.className = 'num';
    const now = row.insertCell();
    now.className = 'num';
    if (b.m.role === 'reference') mean.textContent = 'reference';
    else if (b.m.meanError !== null) mean.textContent = 'MPJPE ' + b.m.meanError.toFixed(1) + ' mm';
    return b.m.error ? now : null;
  });

  const slider = document.getElementById('slider');
  const frameText = document.getElementById('frame');
  const playButton = document.getElementById('play');
  const speed = document.getElementById('speed');
  const follow = document.getElementById('follow');
  slider.max = String(frames - 1);

  let frame = 0, clock = 0, playing = false, last = 0;

  function pose(t) {
    for (const b of bodies) {
      const f = frameOf(b, t);
      for (let j = 0; j < b.bones.length; ++j) b.bones[j].quaternion.fromArray(b.rotations, (f * 24 + j) * 4);
      b.bones[0].position.fromArray(b.root, f * 3);
    }
  }

  function draw() {
    if (follow.checked) {
      const b = bodies[0];
      const f = frameOf(b, frame);
      orbit.target.set(b.root[3 * f], b.root[3 * f + 1], b.root[3 * f + 2]).add(b.holder.position);
    }
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(1, h);
      camera.updateProjectionMatrix();
    }
    placeCamera();
    renderer.render(scene, camera);
  }

  function show(t) {
    frame = Math.min(frames - 1, Math.max(0, Math.round(t)));
    pose(frame);
    slider.value = String(frame);
    frameText.textContent = 'frame ' + (frame + 1) + ' / ' + frames + '  (' + (frame / rate).toFixed(2) + ' s)';
    bodies.forEach((b, i) => {
      if (!errorCells[i]) return;
      const e = b.m.error[frameOf(b, frame)];
      errorCells[i].textContent = e === null || e === undefined ? '' : 'now ' + e.toFixed(1) + ' mm';
    });
    draw();
  }

  function setPlaying(on) {
    playing = on;
    playButton.innerHTML = on ? '&#10074;&#10074;' : '&#9654;';
    if (on) {
      if (frame >= frames - 1) clock = 0;
      else clock = frame / rate;
      last = performance.now();
      requestAnimationFrame(tick);
    }
  }

  function tick(now) {
    if (!playing) return;
    clock += ((now - last) / 1000) * Number(speed.value);
    last = now;
    if (clock >= duration) clock %= duration;  // loops
    show(Math.floor(clock * rate));
    requestAnimationFrame(tick);
  }

  playButton.addEventListener('click', () => setPlaying(!playing));
  slider.addEventListener('input', () => { setPlaying(false); show(Number(slider.value)); });
  follow.addEventListener('change', () => draw());
  window.addEventListener('resize', () => draw());
  window.addEventListener('keydown', (e) => {
    if (e.target && e.target.tagName === 'SELECT') return;
    if (e.key === ' ') { e.preventDefault(); setPlaying(!playing); }
    else if (e.key === 'ArrowRight') { setPlaying(false); show(frame + 1); }
    else if (e.key === 'ArrowLeft') { setPlaying(false); show(frame - 1); }
  });

  show(0);

  window.vmpView = {
    ready: true,
    frames,
    // Stops playback and draws frame t (0-based); returns what the page now shows.
    setFrame(t) { setPlaying(false); show(t); return this.state(); },
    state() {
      return { frame, frames, playing, text: frameText.textContent,
               errors: errorCells.map((c) => (c ? c.textContent : null)) };
    },
    play() { setPlaying(true); },
    pause() { setPlaying(false); },
  };
})();
