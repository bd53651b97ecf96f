// The taskseq tour viewer. Reads the tour from #tour-data (written by client/tour_html.cc),
// draws the cell in 3-D with three.js, plays the arm along the tour, and plots the joint angles
// over the tour with their limits. #viewer-state holds what a test reads back: meshes drawn,
// frames played, errors.
(function () {
  'use strict';

  const data = JSON.parse(document.getElementById('tour-data').textContent);
  const state = {
    ready: false,
    robotGeometries: 0,
    obstacles: 0,
    tasks: 0,
    meshes: 0,
    frames: data.frames.count,
    framesPlayed: 0,
    frame: 0,
    playing: true,
    errors: window.viewerErrors,
  };
  const stateElement = document.getElementById('viewer-state');
  const report = () => { stateElement.textContent = JSON.stringify(state); };
  window.taskseqViewer = state;

  // Typed arrays arrive as base64 of their little-endian bytes.
  const bufferOf = (b64) => {
    const text = atob(b64);
    const bytes = new Uint8Array(text.length);
    for (let i = 0; i < text.length; ++i) bytes[i] = text.charCodeAt(i);
    return bytes.buffer;
  };
  const frameQ = new Float32Array(bufferOf(data.frames.q));
  const frameLinks = new Float32Array(bufferOf(data.frames.links));
  const frameTcp = new Float32Array(bufferOf(data.frames.tcp));
  const frameLeg = new Int32Array(bufferOf(data.frames.leg));
  const dof = data.joints.length;
  const frameCount = data.frames.count;

  // A rigid transform from the 12 entries of its top three rows.
  const matrixOf = (rows, at = 0) => new THREE.Matrix4().set(
      rows[at], rows[at + 1], rows[at + 2], rows[at + 3],
      rows[at + 4], rows[at + 5], rows[at + 6], rows[at + 7],
      rows[at + 8], rows[at + 9], rows[at + 10], rows[at + 11],
      0, 0, 0, 1);
  const place = (object, matrix) => {
    object.matrixAutoUpdate = false;
    object.matrix.copy(matrix);
    return object;
  };

  const meshGeometries = data.meshes.map((m) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(bufferOf(m.positions)), 3));
    g.setIndex(new THREE.BufferAttribute(new Uint32Array(bufferOf(m.indices)), 1));
    g.computeVertexNormals();
    return g;
  });

  // How large the cell is: the tasks, the tool path and the links' origins along it (the
  // obstacles may reach far beyond: a floor).
  const bounds = new THREE.Box3();
  for (let f = 0; f < frameCount; ++f) {
    bounds.expandByPoint(new THREE.Vector3(frameTcp[3 * f], frameTcp[3 * f + 1], frameTcp[3 * f + 2]));
  }
  for (let f = 0; f < frameCount; f += Math.max(1, Math.floor(frameCount / 200))) {
    for (let i = 0; i < data.links; ++i) {
      const at = (f * data.links + i) * 12;
      bounds.expandByPoint(new THREE.Vector3(frameLinks[at + 3], frameLinks[at + 7], frameLinks[at + 11]));
    }
  }
  for (const t of data.tasks) bounds.expandByPoint(new THREE.Vector3(t.X[3], t.X[7], t.X[11]));
  bounds.expandByPoint(new THREE.Vector3(0, 0, 0));
  const size = Math.max(bounds.getSize(new THREE.Vector3()).length(), 0.1);
  // Boxes are drawn at least this thick [m]: a planar arm's links are 0.1 mm boxes.
  const thinnest = size * 0.006;

  // One shape as a three.js object in its own frame G (cylinders and capsules along z).
  const objectOf = (shape, material) => {
    const mesh = (geometry) => { ++state.meshes; return new THREE.Mesh(geometry, material); };
    switch (shape.kind) {
      case 'box':
        return mesh(new THREE.BoxBufferGeometry(...shape.size.map((s) => Math.max(s, thinnest))));
      case 'sphere':
        return mesh(new THREE.SphereBufferGeometry(shape.radius, 24, 16));
      case 'cylinder':
        return mesh(new THREE.CylinderBufferGeometry(shape.radius, shape.radius, shape.length, 32)
            .rotateX(Math.PI / 2));
      case 'capsule': {
        const group = new THREE.Group();
        group.add(mesh(new THREE.CylinderBufferGeometry(shape.radius, shape.radius, shape.length, 32)
            .rotateX(Math.PI / 2)));
        for (const z of [-shape.length / 2, shape.length / 2]) {
          group.add(mesh(new THREE.SphereBufferGeometry(shape.radius, 24, 16).translate(0, 0, z)));
        }
        return group;
      }
      case 'mesh':
        return mesh(meshGeometries[shape.mesh]);
      default:
        throw new Error('tour viewer: unknown shape ' + shape.kind);
    }
  };

  // The scene: z up, as robot cells are.
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
  renderer.setPixelRatio(window.devicePixelRatio);
  renderer.setClearColor(0xf4f5f7);
  view.insertBefore(renderer.domElement, view.firstChild);
  const scene = new THREE.Scene();
  scene.add(new THREE.HemisphereLight(0xffffff, 0x777788, 0.75));
  const sun = new THREE.DirectionalLight(0xffffff, 0.55);
  sun.position.set(2, -3, 5);
  scene.add(sun);

  const robotMaterial = new THREE.MeshPhongMaterial({color: 0xe8892b, shininess: 40});
  const obstacleMaterial = new THREE.MeshPhongMaterial(
      {color: 0x8d99a6, transparent: true, opacity: 0.8, shininess: 10});

  const linkFrames = [];
  for (let i = 0; i < data.links; ++i) {
    const frame = new THREE.Group();
    frame.matrixAutoUpdate = false;
    linkFrames.push(frame);
    scene.add(frame);
  }
  for (const g of data.robot) {
    linkFrames[g.link].add(place(objectOf(g.shape, robotMaterial), matrixOf(g.X)));
    ++state.robotGeometries;
  }
  for (const o of data.obstacles) {
    const object = place(objectOf(o.shape, obstacleMaterial), matrixOf(o.X));
    object.name = o.name;
    scene.add(object);
    ++state.obstacles;
  }

  // Tasks: up to markerLimit (1500, or the address's markers=N), a ball at the tool point and the pose's axes (x red, y green,
  // z blue); beyond, one point each, as a draw call per task would stall the page. paintTasks
  // colours them by their state ('reached', 'visited', 'unreachable', 'target').
  const params = new URLSearchParams(window.location.search);  // ?play=0&frame=K&markers=N
  const markerLimit = Number(params.get('markers') ?? 1500);
  const taskColour = {reached: 0x22aa22, visited: 0x88bb88, unreachable: 0xdd2222, target: 0xffcc00};
  let paintTasks;
  if (data.tasks.length <= markerLimit) {
    const materials = {};
    for (const [kind, colour] of Object.entries(taskColour)) {
      materials[kind] = new THREE.MeshPhongMaterial(
          {color: colour, emissive: kind === 'target' ? 0x664400 : 0x000000});
    }
    const ballGeometry = new THREE.SphereBufferGeometry(size * 0.008, 16, 12);
    const markers = data.tasks.map((t) => {
      const marker = place(new THREE.Group(), matrixOf(t.X));
      const ball = new THREE.Mesh(ballGeometry, materials.reached);
      marker.add(ball);
      marker.add(new THREE.AxesHelper(size * 0.03));
      scene.add(marker);
      return {marker: marker, ball: ball, X: matrixOf(t.X)};
    });
    paintTasks = (kindOf) => data.tasks.forEach((t, i) => {
      const kind = kindOf(t);
      markers[i].ball.material = materials[kind];
      markers[i].marker.matrix.copy(markers[i].X).scale(new THREE.Vector3().setScalar(kind === 'target' ? 2 : 1));
    });
  } else {
    const positions = new Float32Array(3 * data.tasks.length);
    data.tasks.forEach((t, i) => positions.set([t.X[3], t.X[7], t.X[11]], 3 * i));
    const colours = new THREE.BufferAttribute(new Float32Array(3 * data.tasks.length), 3);
    const geometry = new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(positions, 3));
    geometry.setAttribute('color', colours);
    scene.add(new THREE.Points(geometry, new THREE.PointsMaterial(
        {size: 5, sizeAttenuation: false, vertexColors: THREE.VertexColors})));
    const target = new THREE.Mesh(new THREE.SphereBufferGeometry(size * 0.012, 16, 12),
                                  new THREE.MeshPhongMaterial({color: taskColour.target, emissive: 0x664400}));
    scene.add(target);
    const colour = new THREE.Color();
    paintTasks = (kindOf) => {
      target.visible = false;
      data.tasks.forEach((t, i) => {
        const kind = kindOf(t);
        colour.setHex(taskColour[kind]).toArray(colours.array, 3 * i);
        if (kind === 'target') { target.position.set(t.X[3], t.X[7], t.X[11]); target.visible = true; }
      });
      colours.needsUpdate = true;
    };
  }
  state.tasks = data.tasks.length;

  // The tool path: the whole tour a thin line, the current leg a tube (WebGL lines are 1 px).
  const pathGeometry = new THREE.BufferGeometry().setAttribute(
      'position', new THREE.BufferAttribute(frameTcp, 3));
  scene.add(new THREE.Line(pathGeometry, new THREE.LineBasicMaterial({color: 0x8899aa})));
  const legTube = new THREE.Mesh(new THREE.BufferGeometry(),
                                 new THREE.MeshPhongMaterial({color: 0x1e78ff, emissive: 0x0a2a66}));
  scene.add(legTube);
  const tubeOf = (begin, end) => {
    const points = [];
    for (let f = begin; f < end; ++f) {
      const p = new THREE.Vector3(frameTcp[3 * f], frameTcp[3 * f + 1], frameTcp[3 * f + 2]);
      if (points.length === 0 || p.distanceTo(points[points.length - 1]) > 1e-6) points.push(p);
    }
    if (points.length < 2) return new THREE.BufferGeometry();
    return new THREE.TubeBufferGeometry(new THREE.CatmullRomCurve3(points), Math.min(4 * points.length, 400),
                                        size * 0.0025, 6, false);
  };

  const grid = new THREE.GridHelper(Math.ceil(size * 2), Math.ceil(size * 2) * 4, 0xbbbbbb, 0xdddddd);
  grid.rotateX(Math.PI / 2);  // GridHelper lies in x-z; the floor is x-y
  scene.add(grid);

  const center = bounds.getCenter(new THREE.Vector3());
  const camera = new THREE.PerspectiveCamera(40, 1, size * 0.01, size * 20);
  camera.up.set(0, 0, 1);
  // Looking down on a planar cell, from the front and above on others; the cell fills the view.
  const eye = (data.planar ? new THREE.Vector3(0.05, -0.4, 1) : new THREE.Vector3(1.1, -1.3, 0.8))
      .normalize();
  camera.position.copy(center).addScaledVector(eye, (data.planar ? 1.25 : 1.4) * size);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(center);
  controls.update();

  // Joint angles over the tour: one row per joint, its limits dashed, the legs banded.
  const plot = document.getElementById('joint-plot');
  const plotContext = plot.getContext('2d');
  const rowHeight = 72;
  const plotWidth = 380;
  const margin = {left: 44, right: 8};
  plot.width = plotWidth * window.devicePixelRatio;
  plot.height = rowHeight * dof * window.devicePixelRatio;
  plot.style.width = plotWidth + 'px';
  plot.style.height = rowHeight * dof + 'px';
  plotContext.scale(window.devicePixelRatio, window.devicePixelRatio);
  const xOf = (f) => margin.left + (plotWidth - margin.left - margin.right) * f / Math.max(frameCount - 1, 1);
  const rows = data.joints.map((joint, j) => {
    let lo = Infinity;
    let hi = -Infinity;
    for (let f = 0; f < frameCount; ++f) {
      lo = Math.min(lo, frameQ[f * dof + j]);
      hi = Math.max(hi, frameQ[f * dof + j]);
    }
    if (joint.lower !== null) lo = Math.min(lo, joint.lower);
    if (joint.upper !== null) hi = Math.max(hi, joint.upper);
    if (!(hi > lo)) { lo -= 1; hi += 1; }
    const pad = 0.08 * (hi - lo);
    const top = j * rowHeight + 16;
    const height = rowHeight - 24;
    return {lo: lo - pad, hi: hi + pad, top: top, height: height,
            y: (v) => top + height * (1 - (v - (lo - pad)) / (hi - lo + 2 * pad))};
  });
  // What does not move (rows, limits, traces) is drawn once, off screen; each frame adds the
  // leg's band, the values and the cursor.
  const still = document.createElement('canvas');
  still.width = plot.width;
  still.height = plot.height;
  const stillContext = still.getContext('2d');
  stillContext.scale(window.devicePixelRatio, window.devicePixelRatio);
  stillContext.font = '11px sans-serif';
  data.joints.forEach((joint, j) => {
    const c = stillContext;
    const row = rows[j];
    c.strokeStyle = '#ccd';
    c.strokeRect(margin.left, row.top, plotWidth - margin.left - margin.right, row.height);
    c.fillStyle = '#222';
    c.strokeStyle = '#d22';
    c.setLineDash([4, 3]);
    for (const limit of [joint.lower, joint.upper]) {
      if (limit === null) continue;
      c.fillText(limit.toFixed(2), 4, row.y(limit) + 4);
      c.beginPath();
      c.moveTo(margin.left, row.y(limit));
      c.lineTo(plotWidth - margin.right, row.y(limit));
      c.stroke();
    }
    c.setLineDash([]);
    c.strokeStyle = '#1e78ff';
    c.beginPath();
    for (let f = 0; f < frameCount; ++f) {
      const x = xOf(f);
      const y = row.y(frameQ[f * dof + j]);
      if (f === 0) c.moveTo(x, y); else c.lineTo(x, y);
    }
    c.stroke();
  });
  const drawPlot = (frame) => {
    const c = plotContext;
    c.clearRect(0, 0, plotWidth, rowHeight * dof);
    const leg = frameCount > 0 ? frameLeg[frame] : -1;
    if (leg >= 0 && data.legs[leg].end > data.legs[leg].begin) {
      c.fillStyle = 'rgba(30, 120, 255, 0.12)';
      c.fillRect(xOf(data.legs[leg].begin), 0, xOf(data.legs[leg].end - 1) - xOf(data.legs[leg].begin) + 1,
                 rowHeight * dof);
    }
    c.drawImage(still, 0, 0, plotWidth, rowHeight * dof);
    c.fillStyle = '#222';
    c.font = '11px sans-serif';
    data.joints.forEach((joint, j) => {
      const value = frameCount > 0 ? frameQ[frame * dof + j] : 0;
      c.fillText(joint.name + ' = ' + value.toFixed(3) + (joint.prismatic ? ' m' : ' rad'),
                 margin.left, rows[j].top - 4);
    });
    c.strokeStyle = '#000';
    c.beginPath();
    c.moveTo(xOf(frame), 0);
    c.lineTo(xOf(frame), rowHeight * dof);
    c.stroke();
  };

  // The header and the current leg.
  const reached = data.tasks.filter((t) => t.reached).length;
  document.getElementById('title').textContent = data.name + ' (' + data.method + ')';
  document.getElementById('summary').textContent = ': ' + reached + ' of ' + data.tasks.length +
      ' tasks reached, cost ' + data.cost.toFixed(4) + ' rad over ' + data.legs.length + ' legs';
  const legLabel = document.getElementById('leg');
  const scrub = document.getElementById('scrub');
  scrub.max = String(Math.max(frameCount - 1, 0));

  let shownLeg = -2;
  const showLeg = (leg) => {
    if (leg === shownLeg) return;
    shownLeg = leg;
    // Tasks whose stop comes before this leg's end are visited; the leg's target is current.
    const visited = new Set();
    const target = leg >= 0 ? data.stops[data.legs[leg].to] : null;
    if (leg >= 0) for (let s = 0; s <= data.legs[leg].from; ++s) visited.add(data.stops[s]);
    paintTasks((t) => !t.reached ? 'unreachable'
        : t.id === target ? 'target' : visited.has(t.id) ? 'visited' : 'reached');
    if (leg >= 0) {
      const l = data.legs[leg];
      legTube.geometry.dispose();
      legTube.geometry = tubeOf(l.begin, l.end);
      legLabel.textContent = 'leg ' + (leg + 1) + ' of ' + data.legs.length + ': ' +
          data.stops[l.from] + ' \u2192 ' + data.stops[l.to] + ', ' + l.cost.toFixed(3) + ' rad';
    } else {
      legTube.geometry.dispose();
      legTube.geometry = new THREE.BufferGeometry();
      legLabel.textContent = data.stops.length > 0 ? 'at ' + data.stops[0] : 'no tour';
    }
  };

  const showFrame = (frame) => {
    state.frame = frame;
    if (frameCount === 0) return;
    for (let i = 0; i < data.links; ++i) {
      linkFrames[i].matrix.copy(matrixOf(frameLinks, (frame * data.links + i) * 12));
      linkFrames[i].matrixWorldNeedsUpdate = true;
    }
    showLeg(frameLeg[frame]);
    scrub.value = String(frame);
    drawPlot(frame);
  };

  const resize = () => {
    const width = view.clientWidth;
    const height = view.clientHeight;
    renderer.setSize(width, height);
    camera.aspect = width / Math.max(height, 1);
    camera.updateProjectionMatrix();
  };
  window.addEventListener('resize', resize);
  resize();

  // Playback: 60 frames a second at 1x; the tour loops.
  let position = 0;  // the frame played, fractional
  let last = null;  // the previous tick's time [ms]
  const playButton = document.getElementById('play');
  const speed = document.getElementById('speed');
  const setPlaying = (playing) => {
    state.playing = playing;
    playButton.textContent = playing ? 'Pause' : 'Play';
  };
  playButton.addEventListener('click', () => setPlaying(!state.playing));
  scrub.addEventListener('input', () => { position = Number(scrub.value); showFrame(position); });
  window.addEventListener('keydown', (e) => {
    if (e.key === ' ') { setPlaying(!state.playing); e.preventDefault(); }
    if (e.key === 'ArrowRight') { position = Math.min(frameCount - 1, state.frame + 1); showFrame(position); }
    if (e.key === 'ArrowLeft') { position = Math.max(0, state.frame - 1); showFrame(position); }
  });
  if (params.get('play') === '0') setPlaying(false);

  const tick = (now) => {
    if (last !== null && state.playing && frameCount > 1) {
      position = (position + (now - last) * 0.06 * Number(speed.value)) % frameCount;
      const frame = Math.floor(position);
      if (frame !== state.frame) {
        showFrame(frame);
        ++state.framesPlayed;
      }
    }
    last = now;
    controls.update();
    renderer.render(scene, camera);
    report();
    requestAnimationFrame(tick);
  };
  const asked = Math.floor(Number(params.get('frame'))) || 0;  // a bad number shows frame 0
  showFrame(Math.min(Math.max(asked, 0), Math.max(frameCount - 1, 0)));
  position = state.frame;
  state.ready = true;
  report();
  requestAnimationFrame(tick);
})();
