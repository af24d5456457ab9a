// cspace view: the page. It asks the server (`cspace view`) for sections, a cell's pairs and
// plans, or, exported, reads everything from window.CSPACE_DATA. The robots are posed here,
// by forward kinematics over the scene's joints, so that a pose follows the mouse at once.
"use strict";
(function () {
  const UNKNOWN = 65535;
  const offline = typeof window.CSPACE_DATA === "object";
  const $ = (id) => document.getElementById(id);
  const state = {
    data: null, axes: [0, 1], cell: [], section: null, path: null, sample: 0,
    playing: false, start: null, goal: null, info: null, requests: 0,
    free: new Map(), planning: null,
  };

  // ---- errors: shown in the page, never a blank screen --------------------------------
  function showError(message) {
    const box = $("error");
    box.textContent = message;
    box.hidden = false;
  }
  function clearError() { $("error").hidden = true; }
  window.addEventListener("error", (e) => showError("error: " + e.message));
  window.addEventListener("unhandledrejection", (e) => showError(String(e.reason && e.reason.message || e.reason)));

  async function api(path) {
    if (offline) throw new Error("this exported page has no server: run `cspace view` for " + path.split("?")[0]);
    state.requests += 1;
    let response;
    try {
      response = await fetch(path);
    } catch (e) {
      // The server is gone (stopped, or the network): say so rather than "ready".
      $("status").textContent = "server unreachable";
      $("status").dataset.unreachable = "1";
      throw new Error(`the server does not answer (${path.split("?")[0]}): is \`cspace view\` still running?`);
    }
    if ($("status").dataset.unreachable) {
      delete $("status").dataset.unreachable;
      $("status").textContent = "ready";
    }
    let body;
    try { body = await response.json(); } catch (e) { throw new Error(path + ": " + response.status + " " + response.statusText); }
    if (!response.ok || body.error) throw new Error(body.error || response.statusText);
    return body;
  }

  // ---- units and values ---------------------------------------------------------------
  const axis = (k) => state.data.axes[k];
  const value = (k, i) => axis(k).start + i * axis(k).step;
  const unit = (k) => (axis(k).unit === "deg" ? "°" : axis(k).unit === "rad" ? " rad" : " m");
  const internal = (k, v) => (axis(k).unit === "deg" ? (v * Math.PI) / 180 : v);
  const cellValues = (cell) => cell.map((i, k) => value(k, i));
  const fmt = (v) => (Number.isInteger(v) ? String(v) : Math.abs(v) >= 100 ? v.toFixed(1) : Math.abs(v) >= 1 ? v.toFixed(2) : v.toFixed(4));
  const pairName = (p) => state.data.pairs[p];
  // The colours of the pairs a section shows: its present pairs spread evenly round the hue
  // circle, alternately lighter and darker, so that two pairs of one section never share a
  // colour (a fixed hue per pair gave g1–o1 and g2–o4 the same magenta).
  let palette = new Map();
  function choosePalette(labels) {
    const present = [...new Set(labels)].filter((l) => l !== 0 && l !== UNKNOWN).sort((a, b) => a - b);
    palette = new Map(present.map((l, i) => {
      const hue = (i * 360) / Math.max(present.length, 1) + 10;
      return [l, `hsl(${hue.toFixed(1)}, 68%, ${i % 2 ? 40 : 58}%)`];
    }));
    rgbCache.clear();
    return present;
  }
  function colour(k) {
    return palette.get(k + 1) || `hsl(${((k * 137.508) % 360).toFixed(1)}, 62%, 52%)`;
  }
  const rgbCache = new Map();
  function rgb(label) {
    if (rgbCache.has(label)) return rgbCache.get(label);
    const c = document.createElement("canvas").getContext("2d");
    c.fillStyle = label === 0 ? "#ffffff" : label === UNKNOWN ? "#777777" : colour(label - 1);
    c.fillRect(0, 0, 1, 1);
    const px = Array.from(c.getImageData(0, 0, 1, 1).data.slice(0, 3));
    rgbCache.set(label, px);
    return px;
  }

  // ---- coordination: robots on their own paths ------------------------------------------
  // A coordination task's page (`cspace view TASK --plan PLAN`): the path is the schedule;
  // each robot pair's coordination diagram (one robot's slots along its path against the
  // other's, cells coloured by the body pair blocking them) with the schedule drawn through
  // it, and every robot's timeline (moving, waiting) with the interlocks.
  const co = { pair: 0, image: null, palette: new Map() };
  const coordination = () => state.data.coordination;
  // Each robot's position along its path (fractional slots) at time t of the schedule.
  function positionsAt(t) {
    const d = coordination(), rows = d.schedule;
    const k = Math.min(Math.max(Math.floor(t / d.dt), 0), rows.length - 1);
    const next = rows[Math.min(k + 1, rows.length - 1)], f = Math.min(Math.max(t / d.dt - k, 0), 1);
    return rows[k].map((p, r) => p + (next[r] - p) * f);
  }
  function buildCoordination() {
    const d = coordination();
    if (!d) return;
    $("coordination-panel").hidden = false;
    const select = $("coordination-pair");
    d.pairs.forEach((p, k) => select.add(new Option(`${d.robots[p.a].name} × ${d.robots[p.b].name}`, k)));
    select.addEventListener("change", () => {
      co.pair = Number(select.value);
      $("coordination-hover").textContent = "hover the diagram; click it to pose the two robots there";
      paintDiagram();
    });
    const diagram = $("coordination-diagram");
    diagram.addEventListener("mousemove", (e) => describeDiagramCell(diagramCellUnder(e), false));
    diagram.addEventListener("click", (e) => describeDiagramCell(diagramCellUnder(e), true));
    $("coordination-info").textContent = `makespan ${d.makespan.toFixed(2)} s; one robot after another ${d.sequential.toFixed(2)} s (${(d.sequential / d.makespan).toFixed(2)}×)`;
    $("interlocks").textContent = d.interlocks.length
      ? "interlocks:\n" + d.interlocks.map((l) => `${l.waits} waits at ${l.at.toFixed(2)} s of its path (${l.from.toFixed(2)}–${l.to.toFixed(2)} s)` +
          (l.for_robot ? ` until ${l.for_robot} has passed ${l.until.toFixed(2)} s of its path` : " (the schedule's choice)")).join("\n")
      : "no interlocks: no robot waits";
    paintDiagram();
  }
  function paintDiagram() {
    const d = coordination(), p = d.pairs[co.pair];
    const nx = d.robots[p.a].slots, ny = d.robots[p.b].slots;
    const present = [...new Set(p.labels)].filter((l) => l !== 0).sort((a, b) => a - b);
    co.palette = new Map(present.map((l, i) => [l, `hsl(${((i * 360) / Math.max(present.length, 1) + 10).toFixed(1)}, 68%, ${i % 2 ? 40 : 58}%)`]));
    const c = $("coordination-diagram"), w = c.width, h = c.height;
    const image = c.getContext("2d").createImageData(w, h);
    const pixel = new Map([[0, [255, 255, 255]]]);
    for (const [l, css] of co.palette) {
      const probe = document.createElement("canvas").getContext("2d");
      probe.fillStyle = css; probe.fillRect(0, 0, 1, 1);
      pixel.set(l, Array.from(probe.getImageData(0, 0, 1, 1).data.slice(0, 3)));
    }
    for (let py = 0; py < h; py++) {
      const j = Math.min(ny - 1, Math.floor(((h - py - 0.5) / h) * ny));
      for (let px = 0; px < w; px++) {
        const i = Math.min(nx - 1, Math.floor(((px + 0.5) / w) * nx));
        const rgbValue = pixel.get(p.labels[i * ny + j]), o = 4 * (py * w + px);
        image.data[o] = rgbValue[0]; image.data[o + 1] = rgbValue[1]; image.data[o + 2] = rgbValue[2]; image.data[o + 3] = 255;
      }
    }
    co.image = image;
    const legend = $("coordination-legend");
    legend.innerHTML = "";
    for (const l of present) {
      const item = document.createElement("span"), swatch = document.createElement("i");
      swatch.style.background = co.palette.get(l);
      item.append(swatch, pairName(l - 1));
      legend.appendChild(item);
    }
    if (!present.length) legend.textContent = "these two robots never meet";
    drawCoordination();
  }
  function drawCoordination() {
    const d = coordination();
    if (!d || !co.image) return;
    const p = d.pairs[co.pair], nx = d.robots[p.a].slots, ny = d.robots[p.b].slots;
    const c = $("coordination-diagram"), ctx = c.getContext("2d"), w = c.width, h = c.height;
    ctx.putImageData(co.image, 0, 0);
    const X = (i) => (i / nx) * w, Y = (j) => h - (j / ny) * h;
    // The schedule: the pair's positions after each slot; a wait drawn in orange.
    ctx.lineWidth = 2.5;
    d.schedule.forEach((row, k) => {
      if (k === 0) return;
      const before = d.schedule[k - 1];
      const waits = [p.a, p.b].some((r) => row[r] === before[r] && row[r] < d.robots[r].slots);
      ctx.strokeStyle = waits ? "#e67814" : "#111";
      ctx.beginPath(); ctx.moveTo(X(before[p.a]), Y(before[p.b])); ctx.lineTo(X(row[p.a]), Y(row[p.b])); ctx.stroke();
    });
    ctx.lineWidth = 1;
    if (state.path) {
      const at = positionsAt(state.path.times[state.sample]);
      ctx.beginPath(); ctx.arc(X(at[p.a]), Y(at[p.b]), 5, 0, 2 * Math.PI);
      ctx.fillStyle = "#d62828"; ctx.fill(); ctx.strokeStyle = "#fff"; ctx.lineWidth = 2; ctx.stroke(); ctx.lineWidth = 1;
      co.marker = { x: X(at[p.a]), y: Y(at[p.b]) };
    }
    ctx.fillStyle = "#333"; ctx.font = "12px sans-serif";
    ctx.fillText(`→ ${d.robots[p.a].name} (${nx} slots)`, 6, h - 6);
    ctx.save(); ctx.translate(14, h - 60); ctx.rotate(-Math.PI / 2); ctx.fillText(`→ ${d.robots[p.b].name} (${ny} slots)`, 0, 0); ctx.restore();
    drawTimeline();
  }
  function diagramCellUnder(event) {
    const d = coordination(), p = d.pairs[co.pair], c = $("coordination-diagram"), r = c.getBoundingClientRect();
    const x = (event.clientX - r.left) / r.width, y = 1 - (event.clientY - r.top) / r.height;
    if (x < 0 || y < 0 || x >= 1 || y >= 1) return null;
    return [Math.floor(x * d.robots[p.a].slots), Math.floor(y * d.robots[p.b].slots)];
  }
  // A diagram cell named (and, on a click, the two robots posed at its slots' middles, the
  // others where the schedule has them now).
  function describeDiagramCell(cell, pose) {
    if (!cell) return;
    const d = coordination(), p = d.pairs[co.pair], [i, j] = cell;
    const l = p.labels[i * d.robots[p.b].slots + j];
    const ra = d.robots[p.a], rb = d.robots[p.b];
    $("coordination-hover").textContent = `${ra.name} in slot ${i + 1}/${ra.slots}, ${rb.name} in slot ${j + 1}/${rb.slots}: ` +
      (l ? `blocked by ${pairName(l - 1)}` : "free");
    if (!pose) return;
    const values = (state.posed || cellValues(state.cell)).slice();
    [[ra, i], [rb, j]].forEach(([r, slot]) => r.axes.forEach((k, n) => { values[k] = r.slot_configs[slot][n]; }));
    state.posed = values;
    poseBodies(values);
    highlight(l ? [l - 1] : [], null);
    $("scene-info").textContent = `posed from the coordination diagram: ${$("coordination-hover").textContent}`;
    drawOverlay();
  }
  function drawTimeline() {
    const d = coordination();
    const { ctx, width, height } = sharpCanvas($("coordination-timeline"), 600, 160);
    const left = 80, right = width - 10, top = 16, n = d.robots.length;
    const row = Math.min(28, (height - top - 24) / n), end = (d.schedule.length - 1) * d.dt;
    const X = (t) => left + (t / end) * (right - left);
    ctx.font = "12px sans-serif";
    d.robots.forEach((r, k) => {
      const y = top + k * row;
      ctx.fillStyle = "#333"; ctx.fillText(r.name, 4, y + row * 0.65);
      d.schedule.forEach((now, s) => {
        if (s === 0) return;
        const before = d.schedule[s - 1];
        if (before[k] >= r.slots) return;
        ctx.fillStyle = now[k] > before[k] ? "#3c6eb4" : "#e67814";
        ctx.fillRect(X((s - 1) * d.dt), y + 3, X(s * d.dt) - X((s - 1) * d.dt) + 0.5, row - 6);
      });
    });
    ctx.fillStyle = "#555";
    ctx.fillText("0 s", left, top + n * row + 14);
    ctx.fillText(`${end.toFixed(2)} s   blue: moving, orange: waiting`, right - 260, top + n * row + 14);
    if (state.path) {
      const t = state.path.times[state.sample];
      ctx.strokeStyle = "#000"; ctx.beginPath(); ctx.moveTo(X(t), top); ctx.lineTo(X(t), top + n * row); ctx.stroke();
    }
  }

  // ---- forward kinematics (the scene description's joints) ----------------------------
  let linkCount = 0;
  function matrixOf(rows) {
    const m = new THREE.Matrix4();
    m.set(...rows[0], ...rows[1], ...rows[2], ...rows[3]);
    return m;
  }
  function linkPoses(values) {
    const d = state.data.description;
    // Joints no axis drives keep the task's values unless moved with their own sliders.
    const q = d.joints.map((j, k) => (state.free.has(k) ? state.free.get(k) : j.value));
    d.axes.forEach((a, k) => { q[a.joint] = internal(k, values[k]); });
    for (const j of d.mimic_order) {
      const [leader, multiplier, offset] = d.joints[j].mimic;
      q[j] = multiplier * q[leader] + offset;
    }
    const poses = new Array(linkCount);
    poses[d.root] = new THREE.Matrix4();
    for (const j of d.pose_order) {
      const joint = d.joints[j];
      const motion = new THREE.Matrix4();
      const ax = new THREE.Vector3(...joint.axis);
      if (joint.kind === "revolute" || joint.kind === "continuous") motion.makeRotationAxis(ax.normalize(), q[j]);
      else if (joint.kind === "prismatic") motion.makeTranslation(ax.x * q[j], ax.y * q[j], ax.z * q[j]);
      poses[joint.child] = poses[joint.parent].clone().multiply(joint._origin).multiply(motion);
    }
    return poses;
  }

  // ---- the 3-D scene --------------------------------------------------------------------
  const view = { renderer: null, scene: null, camera: null, controls: null, bodies: [], line: null };
  const bodyColour = (b) => (state.data.moving[b] ? 0x5a7fb5 : 0xa8a8a0);
  function buildScene() {
    const host = $("scene");
    const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    // Sharp on high-DPI screens: the canvas at the device's pixel ratio.
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(host.clientWidth, host.clientHeight);
    host.appendChild(renderer.domElement);
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0xeef1f4);
    scene.add(new THREE.AmbientLight(0xffffff, 0.55));
    const sun = new THREE.DirectionalLight(0xffffff, 0.7);
    sun.position.set(3, -4, 6);
    scene.add(sun);
    const camera = new THREE.PerspectiveCamera(40, host.clientWidth / host.clientHeight, 0.01, 1000);
    camera.up.set(0, 0, 1);
    const d = state.data.description;
    linkCount = 1 + Math.max(d.root, ...d.joints.map((j) => Math.max(j.parent, j.child)));
    for (const j of d.joints) j._origin = matrixOf(j.origin);
    view.bodies = d.bodies.map((body, b) => {
      const group = new THREE.Group();
      group.matrixAutoUpdate = false;
      const material = new THREE.MeshLambertMaterial({ color: bodyColour(b) });
      for (const shape of body.shapes) {
        let geometry;
        if (shape.type === "box") {
          const h = shape.half_extents;
          geometry = new THREE.BoxGeometry(2 * h[0], 2 * h[1], 2 * h[2]);
        } else if (shape.type === "cylinder") {
          geometry = new THREE.CylinderGeometry(shape.radius, shape.radius, 2 * shape.half_length, 32);
          geometry.rotateX(Math.PI / 2);
        } else if (shape.type === "sphere") {
          geometry = new THREE.SphereGeometry(shape.radius, 32, 16);
        } else {
          geometry = new THREE.BufferGeometry();
          geometry.setAttribute("position", new THREE.Float32BufferAttribute(shape.vertices.flat(), 3));
          geometry.setIndex(shape.triangles.flat());
          geometry.computeVertexNormals();
        }
        const mesh = new THREE.Mesh(geometry, material);
        mesh.matrixAutoUpdate = false;
        mesh.matrix.copy(matrixOf(shape.origin));
        group.add(mesh);
      }
      scene.add(group);
      return { group, material, base: bodyColour(b) };
    });
    const lineGeometry = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(), new THREE.Vector3()]);
    view.line = new THREE.Line(lineGeometry, new THREE.LineBasicMaterial({ color: 0xff8800, linewidth: 2 }));
    view.line.visible = false;
    scene.add(view.line);
    view.ends = [0, 1].map(() => {
      const end = new THREE.Mesh(new THREE.SphereGeometry(1, 12, 8), new THREE.MeshBasicMaterial({ color: 0xff8800 }));
      end.visible = false;
      scene.add(end);
      return end;
    });
    Object.assign(view, { renderer, scene, camera });
    poseBodies(cellValues(state.cell));
    // The bodies alone are framed (the hidden markers, a unit sphere at the origin, made the
    // fit a 2 m cube, in which the turrets filled a quarter of the view), wherever the axes
    // take them: each body's bounding sphere at the current pose and at 256 spread over the
    // grid, so that an arm clicked to another cell stays in view.
    const box = new THREE.Box3();
    for (const b of view.bodies) box.expandByObject(b.group);
    const spheres = view.bodies.map((b) => {
      const local = new THREE.Box3();
      for (const mesh of b.group.children) {
        mesh.geometry.computeBoundingBox();
        local.union(mesh.geometry.boundingBox.clone().applyMatrix4(mesh.matrix));
      }
      return local.isEmpty() ? null : local.getBoundingSphere(new THREE.Sphere());
    });
    const reach = [];
    let seed = 12345;
    const random = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
    for (let n = 0; n < 256; n++) {
      const values = state.data.axes.map((a) => a.start + Math.floor(random() * a.count) * a.step);
      const poses = linkPoses(values);
      d.bodies.forEach((body, b) => {
        if (!spheres[b]) return;
        const centre = spheres[b].center.clone().applyMatrix4(poses[body.link]);
        reach.push([centre, spheres[b].radius]);
        box.expandByPoint(centre.clone().addScalar(spheres[b].radius));
        box.expandByPoint(centre.clone().addScalar(-spheres[b].radius));
      });
    }
    // What the view must hold: the bodies' boxes at the current pose, corner by corner, and
    // their spheres wherever the axes take them.
    const current = new THREE.Box3();
    for (const b of view.bodies) current.expandByObject(b.group);
    for (const x of [current.min.x, current.max.x]) for (const y of [current.min.y, current.max.y]) for (const z of [current.min.z, current.max.z]) {
      reach.push([new THREE.Vector3(x, y, z), 0]);
    }
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3()).length() || 1;
    view.size = size;
    view.box = box;
    // A floor grid under the bodies and the world's axes at the origin, to the scene's scale.
    const step = Math.pow(10, Math.floor(Math.log10(size / 2)));
    const grid = new THREE.GridHelper(Math.ceil(size / step) * step * 2, Math.ceil(size / step) * 2, 0xb8bec6, 0xd4d8dd);
    grid.rotateX(Math.PI / 2);
    grid.position.set(centre.x, centre.y, box.min.z);
    scene.add(grid);
    // Muted x (red-brown), y (green), z (blue): the blocking pair alone is drawn bright red.
    const axes = new THREE.AxesHelper(size / 4);
    axes.setColors(new THREE.Color(0xa86a5a), new THREE.Color(0x5a9a5a), new THREE.Color(0x5a6aa8));
    scene.add(axes);
    view.controls = new THREE.OrbitControls(camera, renderer.domElement);
    view.controls.addEventListener("change", draw3d);
    // A moved camera goes into the URL (once the mouse rests), so a shared view shows it.
    let cameraTimer = null;
    view.controls.addEventListener("end", () => {
      state.cameraMoved = true;
      clearTimeout(cameraTimer);
      cameraTimer = setTimeout(writeUrl, 150);
    });
    view.home = () => {
      // As near as lets all of `reach` project inside the view (a sphere round its box
      // framed an arm at half the size), with a margin of 5 %.
      const vertical = Math.tan((camera.fov * Math.PI) / 360) * 0.95;
      const horizontal = vertical * camera.aspect;
      const direction = new THREE.Vector3(0.55, -0.75, 0.45).normalize();
      camera.position.copy(centre).add(direction);
      camera.lookAt(centre);
      camera.updateMatrixWorld();
      const toCamera = camera.matrixWorldInverse.clone().setPosition(0, 0, 0);
      let distance = 0;
      for (const [point, radius] of reach) {
        const p = point.clone().sub(centre).applyMatrix4(toCamera);
        distance = Math.max(distance, p.z + radius + (Math.abs(p.x) + radius) / horizontal, p.z + radius + (Math.abs(p.y) + radius) / vertical);
      }
      camera.position.copy(centre).add(direction.multiplyScalar(distance || size));
      camera.lookAt(centre);
      view.controls.target.copy(centre);
      view.controls.update();
      draw3d();
    };
    view.home();
    view.look = (position, target) => {
      camera.position.set(...position);
      view.controls.target.set(...target);
      camera.lookAt(view.controls.target);
      view.controls.update();
      draw3d();
    };
    $("reset-view").addEventListener("click", () => { view.home(); state.cameraMoved = false; writeUrl(); });
    $("screenshot").addEventListener("click", () => {
      draw3d();
      const link = document.createElement("a");
      link.download = `${state.data.title || "cspace"}-view.png`.replace(/[^\w.-]+/g, "_");
      link.href = renderer.domElement.toDataURL("image/png");
      document.body.appendChild(link);
      link.click();
      link.remove();
    });
    // The body under the mouse, named: nothing else in the 3-D view says which box is o4.
    const raycaster = new THREE.Raycaster();
    renderer.domElement.addEventListener("mousemove", (e) => {
      const r = renderer.domElement.getBoundingClientRect();
      const at = new THREE.Vector2(((e.clientX - r.left) / r.width) * 2 - 1, -((e.clientY - r.top) / r.height) * 2 + 1);
      raycaster.setFromCamera(at, camera);
      const hit = raycaster.intersectObjects(view.bodies.map((b) => b.group), true)[0];
      const b = hit ? view.bodies.findIndex((body) => body.group === hit.object.parent) : -1;
      $("body-name").textContent = b >= 0 ? state.data.description.bodies[b].name : "";
    });
    window.addEventListener("resize", () => {
      renderer.setSize(host.clientWidth, host.clientHeight);
      camera.aspect = host.clientWidth / host.clientHeight;
      camera.updateProjectionMatrix();
      draw3d();
      drawClearance();
    });
  }
  function draw3d() { view.renderer.render(view.scene, view.camera); }
  function poseBodies(values) {
    const started = performance.now();
    const poses = linkPoses(values);
    state.data.description.bodies.forEach((body, b) => {
      view.bodies[b].group.matrix.copy(poses[body.link]);
      view.bodies[b].group.matrixWorldNeedsUpdate = true;
    });
    draw3d();
    state.poseMs = performance.now() - started;
    return poses;
  }
  function highlight(blocking, closest) {
    const marked = new Set();
    for (const p of blocking) {
      const pair = state.data.description.pairs[p];
      marked.add(pair.a); marked.add(pair.b);
    }
    view.bodies.forEach((b, k) => b.material.color.setHex(marked.has(k) ? 0xd62828 : b.base));
    if (closest) {
      const [a, b] = closest;
      view.line.geometry.setFromPoints([new THREE.Vector3(...a), new THREE.Vector3(...b)]);
      view.line.visible = true;
      const radius = Math.max(0.004, view.size * 0.006);
      [a, b].forEach((p, k) => { view.ends[k].position.set(...p); view.ends[k].scale.setScalar(radius); view.ends[k].visible = true; });
    } else {
      view.line.visible = false;
      view.ends.forEach((e) => { e.visible = false; });
    }
    draw3d();
  }

  // ---- the section ----------------------------------------------------------------------
  const canvas = $("section");
  function sectionGeometry() {
    const [nx, ny] = state.section.shape;
    const circular = $("circular").checked;
    return { nx, ny, circular, w: canvas.width, h: canvas.height };
  }
  // Canvas pixel -> fractional cell coordinates, or null outside.
  function toCell(px, py) {
    const g = sectionGeometry();
    if (!g.circular) {
      const x = (px / g.w) * g.nx, y = ((g.h - py) / g.h) * g.ny;
      return x >= 0 && y >= 0 && x < g.nx && y < g.ny ? [x, y] : null;
    }
    const cx = g.w / 2, cy = g.h / 2, outer = g.w / 2 - 4, inner = outer * 0.18;
    const dx = px - cx, dy = cy - py, r = Math.hypot(dx, dy);
    if (r < inner || r >= outer) return null;
    let angle = Math.atan2(dy, dx);
    if (angle < 0) angle += 2 * Math.PI;
    return [(angle / (2 * Math.PI)) * g.nx, ((r - inner) / (outer - inner)) * g.ny];
  }
  function toPixel(x, y) {
    const g = sectionGeometry();
    if (!g.circular) return [(x / g.nx) * g.w, g.h - (y / g.ny) * g.h];
    const cx = g.w / 2, cy = g.h / 2, outer = g.w / 2 - 4, inner = outer * 0.18;
    const angle = (x / g.nx) * 2 * Math.PI, r = inner + (y / g.ny) * (outer - inner);
    return [cx + r * Math.cos(angle), cy - r * Math.sin(angle)];
  }
  function label(i, j) { return state.section.labels[i * state.section.shape[1] + j]; }
  let sectionImage = null;
  function paintSection() {
    const present = choosePalette(state.section.labels);
    if (state.section.labels.includes(UNKNOWN)) present.push(UNKNOWN);
    labelAxes();
    const g = sectionGeometry();
    const ctx = canvas.getContext("2d");
    const image = ctx.createImageData(g.w, g.h);
    for (let py = 0; py < g.h; py++) {
      for (let px = 0; px < g.w; px++) {
        const at = toCell(px + 0.5, py + 0.5);
        const o = 4 * (py * g.w + px);
        if (!at) { image.data[o] = image.data[o + 1] = image.data[o + 2] = 246; image.data[o + 3] = 255; continue; }
        const c = rgb(label(Math.floor(at[0]), Math.floor(at[1])));
        image.data[o] = c[0]; image.data[o + 1] = c[1]; image.data[o + 2] = c[2]; image.data[o + 3] = 255;
      }
    }
    sectionImage = image;
    drawOverlay();
    const legend = $("legend");
    legend.innerHTML = "";
    for (const l of present) {
      const item = document.createElement("span");
      const name = l === UNKNOWN ? "occupied" : state.section.names[l - 1];
      const swatch = document.createElement("i");
      swatch.style.background = l === UNKNOWN ? "#777" : colour(l - 1);
      item.append(swatch, name);
      item.title = name;
      legend.appendChild(item);
    }
    if (present.length === 0) legend.textContent = "every cell of this section is free";
  }
  // The section's axes named beside it, with their units and ranges.
  function labelAxes() {
    const [ax, ay] = state.section.axes;
    const range = (k) => `${axis(k).joint} (${unit(k).trim() || "m"}): ${fmt(value(k, 0))} … ${fmt(value(k, axis(k).count - 1))}`;
    $("section-x-label").textContent = `→ ${range(ax)}`;
    $("section-y-label").textContent = `↑ ${range(ay)}`;
  }
  // Where the current configuration and the path lie on the section (fractional cells).
  function fractional(values, k) { return (values[k] - axis(k).start) / axis(k).step + 0.5; }
  function drawOverlay() {
    if (!sectionImage) return;
    const ctx = canvas.getContext("2d");
    ctx.putImageData(sectionImage, 0, 0);
    const [ax, ay] = state.section.axes;
    const g = sectionGeometry();
    if (state.path) {
      ctx.strokeStyle = "#111"; ctx.lineWidth = 2; ctx.beginPath();
      let previous = null;
      for (const s of state.path.samples) {
        let x = fractional(s, ax), y = fractional(s, ay);
        if (axis(ax).wraps) x = ((x % g.nx) + g.nx) % g.nx;
        if (axis(ay).wraps) y = ((y % g.ny) + g.ny) % g.ny;
        const [px, py] = toPixel(x, y);
        const jump = previous && (Math.abs(x - previous[0]) > g.nx / 2 || Math.abs(y - previous[1]) > g.ny / 2);
        if (!previous || jump) ctx.moveTo(px, py); else ctx.lineTo(px, py);
        previous = [x, y];
      }
      ctx.stroke();
    }
    const dot = (cell, colourName, radius) => {
      if (!cell) return;
      const [px, py] = toPixel(cell[ax] + 0.5, cell[ay] + 0.5);
      ctx.beginPath(); ctx.arc(px, py, radius, 0, 2 * Math.PI);
      ctx.strokeStyle = colourName; ctx.lineWidth = 3; ctx.stroke();
    };
    dot(state.start, "#1b8a3a", 7);
    dot(state.goal, "#b5179e", 7);
    const current = state.posed || cellValues(state.cell);
    const [px, py] = toPixel(fractional(current, ax), fractional(current, ay));
    ctx.beginPath(); ctx.arc(px, py, 5, 0, 2 * Math.PI);
    ctx.fillStyle = "#000"; ctx.fill(); ctx.strokeStyle = "#fff"; ctx.lineWidth = 2; ctx.stroke();
  }
  // Whether `section` is the one the controls show: over the chosen axes, through `cell`'s
  // values on every other axis. A section that is not is never drawn or read.
  function sectionFits(section, cell) {
    return !!section && section.axes[0] === state.axes[0] && section.axes[1] === state.axes[1]
      && section.at.every((i, k) => section.axes.includes(k) || i === cell[k]);
  }
  // The section an export holds over axes `ax`, `ay` (through its one cell: its sliders
  // off those axes are disabled).
  function exportedSection(ax, ay) {
    return state.data.sections.find((s) => s.axes[0] === ax && s.axes[1] === ay);
  }
  function exportedPairs() {
    return state.data.sections.map((s) => s.axes.map((k) => axis(k).joint).join(" × ")).join(", ");
  }
  // Marks the drawn section as not the controls' (greyed, its cells not read) until the
  // one they ask for arrives.
  function markStale() {
    canvas.dataset.stale = "1";
    canvas.style.opacity = "0.35";
  }
  async function loadSection() {
    const [ax, ay] = state.axes;
    const started = performance.now();
    if (offline) {
      const found = exportedSection(ax, ay);
      if (!found) throw new Error(`this export holds the sections over ${exportedPairs()}`);
      state.section = found;
    } else {
      // Replies arrive in any order: only the last request's is drawn, and only while the
      // controls still show what it was asked for.
      const request = (state.sectionRequest = (state.sectionRequest || 0) + 1);
      const at = state.cell.join(",");
      markStale();
      const answer = await api(`/api/section?axes=${ax},${ay}&at=${at}`);
      if (request !== state.sectionRequest || !sectionFits(answer, state.cell)) return;
      state.section = answer;
      $("section-time").textContent = `${answer.shape[0]}×${answer.shape[1]} cells in ${(answer.seconds * 1000).toFixed(0)} ms (server)`;
    }
    delete canvas.dataset.stale;
    canvas.style.opacity = "";
    canvas.dataset.drawn = JSON.stringify({ axes: state.section.axes, at: state.section.at });
    state.sectionMs = performance.now() - started;
    $("circular").disabled = !axis(ax).wraps;
    if (!axis(ax).wraps) $("circular").checked = false;
    paintSection();
  }

  // ---- a cell ---------------------------------------------------------------------------
  function describeCell(cell) {
    const values = cellValues(cell);
    return state.data.axes.map((a, k) => `${a.joint} = ${fmt(values[k])}${unit(k)}`).join(", ");
  }
  async function setCell(cell, why) {
    try {
      const counts = state.data.axes.map((a) => a.count);
      if (cell.length !== counts.length || cell.some((i, k) => !(Number.isInteger(i) && i >= 0 && i < counts[k]))) {
        throw new Error(`cell [${cell.join(", ")}] is off the grid (${counts.join(" × ")} cells)`);
      }
      const sectionChanged = state.cell.some((i, k) => i !== cell[k] && !state.axes.includes(k));
      state.cell = cell.slice();
      state.posed = null;
      updateSliders();
      poseBodies(cellValues(cell));
      if (sectionChanged) {
        markStale();
        const shown = showCell(cell, why);
        await loadSection();
        await shown;
        if (sectionFits(state.section, state.cell)) await showCell(state.cell, why);
      } else {
        drawOverlay();
        await showCell(cell, why);
      }
      writeUrl();
      clearError();
    } catch (e) {
      showError(e.message);
      throw e;
    }
  }
  async function showCell(cell, why) {
    const info = $("cell-info");
    // The drawn section's label only when the section is this cell's; otherwise it is on
    // its way, and nothing is said of the cell until it or the server's answer is here.
    const fits = sectionFits(state.section, cell);
    const l = fits ? label(cell[state.section.axes[0]], cell[state.section.axes[1]]) : 0;
    const labelText = !fits ? "(section loading)" : l === 0 ? "free" : l === UNKNOWN ? "occupied" : `occupied, blocked by ${state.section.names[l - 1]}`;
    info.textContent = `${why || "cell"} [${cell.join(", ")}]: ${describeCell(cell)}\n${labelText}`;
    if (offline) {
      const blocking = l > 0 && l !== UNKNOWN ? [l - 1] : [];
      highlight(blocking, null);
      info.textContent += "\n(distances need the server: run `cspace view`)";
      return;
    }
    const requested = cell.join(",");
    const answer = await api(`/api/cell?at=${requested}`);
    if (state.cell.join(",") !== requested) return;
    state.info = answer;
    const blocking = answer.pairs.map((p, k) => (p.blocking ? k : -1)).filter((k) => k >= 0);
    const closest = answer.closest;
    highlight(blocking, closest ? closest[1] : null);
    const lines = [
      `${answer.occupied ? "occupied" : "free"}` + (blocking.length ? `, blocked by ${blocking.map(pairName).join(", ")}` : ""),
    ];
    if (closest) lines.push(`closest pair ${pairName(closest[0])}: ${(answer.pairs[closest[0]].distance * 1000).toFixed(2)} mm (delta ${(state.data.safe_distance * 1000).toFixed(2)} mm)`);
    const nearest = answer.pairs.map((p, k) => [p.distance, k]).sort((a, b) => a[0] - b[0]).slice(0, 6);
    lines.push("nearest pairs: " + nearest.map(([d, k]) => `${pairName(k)} ${(d * 1000).toFixed(1)} mm`).join(", "));
    lines.push(`(${state.data.method} distances in ${(answer.seconds * 1000).toFixed(1)} ms)`);
    info.textContent = `${why || "cell"} [${cell.join(", ")}]: ${describeCell(cell)}\n` + lines.join("\n");
    $("scene-info").textContent = closest
      ? `closest: ${pairName(closest[0])} at ${(answer.pairs[closest[0]].distance * 1000).toFixed(2)} mm` + (blocking.length ? `; blocking (red): ${blocking.map(pairName).join(", ")}` : "")
      : "";
  }

  // ---- sliders (one per axis) -------------------------------------------------------------
  function buildSliders() {
    const host = $("sliders");
    host.innerHTML = "";
    state.data.axes.forEach((a, k) => {
      const name = document.createElement("label");
      name.textContent = a.joint;
      name.title = a.joint;
      name.htmlFor = `slider-${k}`;
      const input = document.createElement("input");
      input.type = "range"; input.min = 0; input.max = a.count - 1; input.step = 1; input.id = `slider-${k}`;
      const shown = document.createElement("span");
      shown.id = `slider-value-${k}`;
      input.addEventListener("input", () => {
        const cell = state.cell.slice();
        cell[k] = Number(input.value);
        setCell(cell, "slider").catch((e) => showError(e.message));
      });
      host.append(name, input, shown);
    });
    updateSliders();
    buildFreeSliders();
  }
  // A slider for every joint the task holds (not an axis, not a mimic): moving one shows
  // the robots so posed, but the section, distances and plans stay the task's, and the page
  // says so while any joint is off its task value.
  function buildFreeSliders() {
    const d = state.data.description;
    const driven = new Set(d.axes.map((a) => a.joint));
    const free = d.joints.map((j, k) => [j, k]).filter(([j, k]) => j.limits && !j.mimic && !driven.has(k));
    $("free-joints").hidden = free.length === 0;
    const host = $("free-sliders");
    host.innerHTML = "";
    for (const [j, k] of free) {
      const [lower, upper] = j.limits;
      const degrees = j.kind !== "prismatic";
      const shownValue = (v) => (degrees ? `${fmt((v * 180) / Math.PI)}°` : `${fmt(v)} m`);
      const name = document.createElement("label");
      name.textContent = j.name; name.title = j.name; name.htmlFor = `free-${k}`;
      const input = document.createElement("input");
      input.type = "range"; input.id = `free-${k}`;
      input.min = lower; input.max = upper; input.step = (upper - lower) / 1000; input.value = j.value;
      const shown = document.createElement("span");
      shown.textContent = shownValue(j.value);
      input.addEventListener("input", () => {
        const v = Number(input.value);
        if (Math.abs(v - j.value) < 1e-12) state.free.delete(k); else state.free.set(k, v);
        shown.textContent = shownValue(v);
        freeMoved();
      });
      host.append(name, input, shown);
    }
    $("free-reset").onclick = () => {
      state.free.clear();
      for (const [j, k] of free) $(`free-${k}`).value = j.value;
      buildFreeSliders();
      freeMoved();
    };
  }
  function freeMoved() {
    const d = state.data.description;
    const moved = [...state.free.keys()].map((k) => d.joints[k].name);
    const warning = $("free-warning");
    warning.hidden = moved.length === 0;
    warning.textContent = moved.length
      ? `looking only: ${moved.join(", ")} off the task's values; the section, the distances and plans are for the task's values`
      : "";
    document.body.dataset.freeMoved = moved.length ? "1" : "";
    poseBodies(state.posed || cellValues(state.cell));
  }
  function updateSliders() {
    state.data.axes.forEach((a, k) => {
      const input = $(`slider-${k}`);
      if (!input) return;
      input.value = state.cell[k];
      input.disabled = offline && !state.axes.includes(k);
      input.title = input.disabled ? "an export holds its sections at fixed values" : "";
      $(`slider-value-${k}`).textContent = `${fmt(value(k, state.cell[k]))}${unit(k)}`;
    });
  }

  // ---- the path -------------------------------------------------------------------------
  // The path as `cspace plan --out` writes it (a header of the axes' joints, one
  // configuration a row, task units), offered for download.
  function pathCsv(path) {
    const header = ["time", ...state.data.axes.map((a) => a.joint)].join(",");
    const times = path.configs.map((_, k) => {
      const at = path.along.indexOf(k);
      return at >= 0 ? path.times[at] : k;
    });
    const rows = path.configs.map((c, k) => [times[k], ...c].join(","));
    return [header, ...rows].join("\n") + "\n";
  }
  function setPath(path) {
    state.path = path;
    const link = $("download-path");
    link.href = URL.createObjectURL(new Blob([pathCsv(path)], { type: "text/csv" }));
    link.hidden = false;
    state.sample = 0;
    const t = $("timeline");
    t.max = Math.max(0, path.samples.length - 1);
    t.value = 0;
    showSample(0);
    drawClearance();
  }
  function showSample(s) {
    const p = state.path;
    state.sample = s;
    $("timeline").value = s;
    const values = p.samples[s];
    state.posed = values;
    const poses = poseBodies(values);
    drawOverlay();
    const pair = p.min_pair[s];
    $("time").textContent = `t = ${p.times[s].toFixed(2)} s (sample ${s + 1}/${p.samples.length}): ` +
      `clearance ${(p.min_distance[s] * 1000).toFixed(2)} mm (${pairName(pair)})`;
    const below = p.min_distance[s] <= state.data.safe_distance;
    highlight(below ? [pair] : [], null);
    $("scene-info").textContent = `path at t = ${p.times[s].toFixed(2)} s: closest ${pairName(pair)} at ${(p.min_distance[s] * 1000).toFixed(2)} mm` + (below ? " (below delta: red)" : "");
    drawClearance();
    drawCoordination();
    return poses;
  }
  // A plot canvas cleared for drawing at its own CSS size and the device's pixel ratio:
  // sharp, its text unscaled.
  function sharpCanvas(c, defaultWidth, defaultHeight) {
    const ctx = c.getContext("2d"), ratio = window.devicePixelRatio || 1;
    const width = c.clientWidth || defaultWidth, height = c.clientHeight || defaultHeight;
    if (c.width !== Math.round(width * ratio)) c.width = Math.round(width * ratio);
    if (c.height !== Math.round(height * ratio)) c.height = Math.round(height * ratio);
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    ctx.clearRect(0, 0, width, height);
    return { ctx, width, height };
  }
  function drawClearance() {
    const { ctx, width, height } = sharpCanvas($("clearance"), 1100, 170);
    const p = state.path;
    ctx.fillStyle = "#555"; ctx.font = "12px sans-serif";
    if (!p) { ctx.fillText("no path: give --path, or set a start and a goal and plan", 10, 20); return; }
    const left = 60, right = width - 10, top = 14, bottom = height - 22;
    const finite = p.min_distance.filter(Number.isFinite);
    const high = Math.max(state.data.safe_distance * 2, ...finite) * 1.05;
    const end = p.times[p.times.length - 1] || 1;
    const X = (t) => left + (t / end) * (right - left), Y = (d) => bottom - (d / high) * (bottom - top);
    ctx.strokeStyle = "#ccc"; ctx.strokeRect(left, top, right - left, bottom - top);
    ctx.fillText(`${(high * 1000).toFixed(0)} mm`, 4, top + 8); ctx.fillText("0", 40, bottom);
    ctx.fillText(coordination() ? "clearance (smallest pair distance) over the schedule's time" : "clearance (smallest pair distance) over time, each move at the axis speeds", left + 6, top + 12);
    ctx.fillText(`${end.toFixed(1)} s`, right - 34, bottom + 14); ctx.fillText("0 s", left, bottom + 14);
    ctx.strokeStyle = "#d62828"; ctx.setLineDash([6, 4]); ctx.beginPath();
    ctx.moveTo(left, Y(state.data.safe_distance)); ctx.lineTo(right, Y(state.data.safe_distance)); ctx.stroke();
    ctx.setLineDash([]); ctx.fillStyle = "#d62828"; ctx.fillText("delta", right - 40, Y(state.data.safe_distance) - 4);
    ctx.strokeStyle = "#2d5aa0"; ctx.lineWidth = 1.5; ctx.beginPath();
    p.times.forEach((t, k) => { const d = Math.min(p.min_distance[k], high); if (k === 0) ctx.moveTo(X(t), Y(d)); else ctx.lineTo(X(t), Y(d)); });
    ctx.stroke(); ctx.lineWidth = 1;
    ctx.strokeStyle = "#000"; ctx.beginPath();
    ctx.moveTo(X(p.times[state.sample]), top); ctx.lineTo(X(p.times[state.sample]), bottom); ctx.stroke();
    // The smallest clearance marked and named: where the path comes closest.
    let lowest = 0;
    p.min_distance.forEach((d, k) => { if (d < p.min_distance[lowest]) lowest = k; });
    const mx = X(p.times[lowest]), my = Y(Math.min(p.min_distance[lowest], high));
    ctx.fillStyle = "#d62828"; ctx.beginPath(); ctx.arc(mx, my, 4.5, 0, 2 * Math.PI); ctx.fill();
    const text = `min ${(p.min_distance[lowest] * 1000).toFixed(2)} mm at ${p.times[lowest].toFixed(2)} s (${pairName(p.min_pair[lowest])})`;
    ctx.font = "12px sans-serif";
    const textWidth = ctx.measureText(text).width;
    ctx.fillText(text, Math.min(Math.max(left + 4, mx + 8), right - textWidth - 4), Math.max(top + 26, Math.min(bottom - 4, my - 8)));
    // In CSS pixels from the canvas's corner, for the hover and the tests.
    state.clearanceMinimum = { sample: lowest, x: mx, y: my };
    state.clearanceLayout = { left, right, end };
  }
  // Hovering the clearance plot seeks the path there (while it is not playing).
  function seekClearance(event) {
    const p = state.path, layout = state.clearanceLayout;
    if (!p || !layout || state.playing) return;
    const x = event.clientX - $("clearance").getBoundingClientRect().left;
    const t = Math.min(Math.max((x - layout.left) / (layout.right - layout.left), 0), 1) * layout.end;
    let k = 0;
    while (k < p.times.length - 1 && Math.abs(p.times[k + 1] - t) <= Math.abs(p.times[k] - t)) k++;
    if (k !== state.sample) showSample(k);
  }
  // The grid cell nearest `values` (task units), each axis clamped or wrapped.
  function nearestCell(values) {
    return values.map((v, k) => {
      const a = axis(k);
      const i = Math.round((v - a.start) / a.step);
      return a.wraps ? ((i % a.count) + a.count) % a.count : Math.min(a.count - 1, Math.max(0, i));
    });
  }
  // Plays the path in real time at the chosen speed (a 75 s path takes 75 s at 1x, 7.5 s at
  // 10x), the sliders, the cell and the section following the robots (the section reloaded
  // at most every 250 ms).
  function play() {
    if (!state.path) { showError("no path to play: give --path, or plan one"); return; }
    state.playing = !state.playing;
    $("play").textContent = state.playing ? "pause" : "play";
    const p = state.path;
    const steps = p.samples.length;
    if (state.sample >= steps - 1) state.sample = 0;
    delete $("time").dataset.done;
    const speed = Number($("speed").value) || 1;
    const startedAt = performance.now() - (p.times[state.sample] * 1000) / speed;
    let lastFollow = 0, following = false;
    const tick = (now) => {
      if (!state.playing) return;
      const t = ((now - startedAt) / 1000) * speed;
      let next = state.sample;
      while (next < steps - 1 && p.times[next + 1] <= t) next++;
      showSample(next);
      if (!following && now - lastFollow > 250 && !offline) {
        following = true;
        lastFollow = now;
        setCell(nearestCell(p.samples[next]), "path").catch(() => {}).finally(() => { following = false; });
      } else if (offline) {
        state.cell = state.cell.map((i, k) => (state.axes.includes(k) ? nearestCell(p.samples[next])[k] : i));
        updateSliders();
      }
      if (next >= steps - 1) {
        state.playing = false;
        $("play").textContent = "play";
        // The controls end where the robots end, whatever the throttle skipped.
        const end = nearestCell(p.samples[steps - 1]);
        const done = () => {
          showSample(steps - 1);
          $("time").dataset.done = "1";
        };
        if (offline) done();
        else setCell(end, "path end").catch(() => {}).finally(done);
        return;
      }
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }
  async function planHere() {
    if (!state.start || !state.goal) { showError("set a start and a goal first (the buttons use the current cell)"); return; }
    const planner = $("planner").value;
    const rounds = $("shortcut").value.trim();
    if (rounds !== "" && !/^\d+$/.test(rounds)) { showError(`shortcut: \`${rounds}\` is not a whole number of rounds`); return; }
    $("plan-info").textContent = `planning with ${planner}…`;
    // Busy until the answer is here: a second request while one runs is not sent; cancel
    // stops it on the server.
    const token = `p${Date.now().toString(36)}${Math.floor(Math.random() * 1e9).toString(36)}`;
    state.planning = token;
    $("plan").disabled = true;
    $("cancel-plan").hidden = false;
    document.body.dataset.busy = "1";
    let answer;
    try {
      answer = await api(`/api/plan?start=${state.start.join(",")}&goal=${state.goal.join(",")}&planner=${planner}&request=${token}` + (rounds !== "" ? `&shortcut=${rounds}` : ""));
    } finally {
      state.planning = null;
      $("plan").disabled = false;
      $("cancel-plan").hidden = true;
      delete document.body.dataset.busy;
    }
    if (answer.cancelled) { $("plan-info").textContent = `${planner}: cancelled`; return; }
    $("plan-info").textContent = `${planner}: ${answer.configs.length} configurations in ${(answer.seconds * 1000).toFixed(0)} ms; every sample's clearance below`;
    clearError();
    setPath(answer);
  }

  // ---- wiring ---------------------------------------------------------------------------
  function cellUnder(event) {
    const r = canvas.getBoundingClientRect();
    const at = toCell(((event.clientX - r.left) / r.width) * canvas.width, ((event.clientY - r.top) / r.height) * canvas.height);
    if (!at || !state.section) return null;
    const cell = state.cell.slice();
    cell[state.section.axes[0]] = Math.floor(at[0]);
    cell[state.section.axes[1]] = Math.floor(at[1]);
    return cell;
  }
  let hoverTimer = null;
  function hover(event) {
    const cell = cellUnder(event);
    if (!cell || !sectionFits(state.section, cell)) return;
    const l = label(cell[state.section.axes[0]], cell[state.section.axes[1]]);
    const text = `${describeCell(cell)}: ` + (l === 0 ? "free" : l === UNKNOWN ? "occupied" : `blocked by ${state.section.names[l - 1]}`);
    $("hover-info").textContent = text;
    clearTimeout(hoverTimer);
    if (offline) return;
    // Each pair's distance, asked once the mouse rests on a cell.
    hoverTimer = setTimeout(async () => {
      try {
        const answer = await api(`/api/cell?at=${cell.join(",")}`);
        if ($("hover-info").textContent !== text) return;
        const nearest = answer.pairs.map((p, k) => [p.distance, k]).sort((a, b) => a[0] - b[0]).slice(0, 4);
        $("hover-info").textContent = text + "\n" + nearest.map(([d, k]) => `${pairName(k)} ${(d * 1000).toFixed(1)} mm`).join(", ");
      } catch (e) { showError(e.message); }
    }, 200);
  }
  function fillAxisSelects() {
    for (const [id, n] of [["axis-x", 0], ["axis-y", 1]]) {
      const select = $(id);
      select.innerHTML = "";
      state.data.axes.forEach((a, k) => select.add(new Option(`${k + 1}: ${a.joint}`, k)));
      select.value = state.axes[n];
      select.addEventListener("change", () => {
        const chosen = [Number($("axis-x").value), Number($("axis-y").value)];
        // A pair the page cannot show leaves the controls where they were: the section drawn
        // stays the one they name.
        const refuse = (message) => {
          $("axis-x").value = state.axes[0];
          $("axis-y").value = state.axes[1];
          showError(message);
        };
        if (chosen[0] === chosen[1]) { refuse("pick two different axes"); return; }
        if (offline && !state.data.sections.some((s) => s.axes[0] === chosen[0] && s.axes[1] === chosen[1])) {
          refuse(`this export holds the sections over ${exportedPairs()}`);
          return;
        }
        clearError();
        state.axes = chosen;
        updateSliders();
        loadSection().then(() => { writeUrl(); return showCell(state.cell, "shown"); }).catch((e) => showError(e.message));
      });
    }
  }
  async function cancelPlan() {
    if (!state.planning) return;
    $("plan-info").textContent = "cancelling…";
    await api(`/api/cancel?request=${state.planning}`);
  }
  async function start() {
    state.data = offline ? window.CSPACE_DATA : await api("/api/scene");
    const d = state.data;
    $("title").textContent = `${d.title}: ${d.axes.length} axes, ${d.description.bodies.length} bodies, ${d.pairs.length} pairs, ${d.stored ? "stored C-space" : d.method + " sections on demand"}${offline ? " (exported)" : ""}`;
    state.cell = d.at.slice();
    if (offline && d.sections.length) state.axes = d.sections[0].axes.slice();
    else if (d.axes.length < 2) throw new Error("a section needs two axes");
    fillAxisSelects();
    buildSliders();
    buildScene();
    await loadSection();
    canvas.addEventListener("mousemove", hover);
    canvas.addEventListener("click", (e) => { const cell = cellUnder(e); if (cell) setCell(cell, "clicked").catch((err) => showError(err.message)); });
    $("circular").addEventListener("change", paintSection);
    $("play").addEventListener("click", play);
    // Space plays and pauses, as in video players (not while typing in a field).
    document.addEventListener("keydown", (e) => {
      if (e.code === "Space" && !["INPUT", "SELECT", "TEXTAREA"].includes(document.activeElement.tagName)) {
        e.preventDefault();
        play();
      }
    });
    $("timeline").addEventListener("input", (e) => { if (state.path) showSample(Number(e.target.value)); });
    $("set-start").addEventListener("click", () => { state.start = state.cell.slice(); drawOverlay(); $("plan-info").textContent = `start [${state.start}]`; });
    $("set-goal").addEventListener("click", () => { state.goal = state.cell.slice(); drawOverlay(); $("plan-info").textContent = `goal [${state.goal}]`; });
    $("plan").addEventListener("click", () => planHere().catch((e) => { $("plan-info").textContent = ""; showError(e.message); }));
    $("cancel-plan").addEventListener("click", () => cancelPlan().catch((e) => showError(e.message)));
    $("clearance").addEventListener("mousemove", seekClearance);
    for (const id of ["set-start", "set-goal", "plan", "planner", "shortcut"]) $(id).disabled = offline;
    // Grid planners search a stored C-space: without one they are not offered.
    if (!d.stored) {
      for (const option of [...$("planner").options]) if (option.value.startsWith("astar")) option.remove();
    }
    buildCoordination();
    if (d.path) setPath(d.path); else drawClearance();
    await restoreFromUrl();
    await showCell(state.cell, "shown");
    $("status").textContent = offline ? "exported page (no server)" : "ready";
    document.body.dataset.ready = "1";
  }
  // The view's state in the URL (#axes=0,2&cell=20,5,80,8), so that a view can be shared:
  // written as it changes, read when the page opens.
  function writeUrl() {
    let hash = `#axes=${state.axes.join(",")}&cell=${state.cell.join(",")}`;
    if (state.cameraMoved && view.camera) {
      const r = (v) => Number(v.toFixed(4));
      const p = view.camera.position, t = view.controls.target;
      hash += `&camera=${[p.x, p.y, p.z, t.x, t.y, t.z].map(r).join(",")}`;
    }
    if (location.hash !== hash) history.replaceState(null, "", hash);
  }
  async function restoreFromUrl() {
    const params = new URLSearchParams(location.hash.slice(1));
    const numbers = (name) => (params.get(name) || "").split(",").filter((x) => x !== "").map(Number);
    const axes = numbers("axes"), cell = numbers("cell"), camera = numbers("camera");
    if (camera.length === 6 && camera.every(Number.isFinite)) {
      view.look(camera.slice(0, 3), camera.slice(3));
      state.cameraMoved = true;
    }
    const n = state.data.axes.length;
    if (axes.length === 2 && axes.every((k) => Number.isInteger(k) && k >= 0 && k < n) && axes[0] !== axes[1]
        && (!offline || state.data.sections.some((s) => s.axes[0] === axes[0] && s.axes[1] === axes[1]))) {
      state.axes = axes;
      $("axis-x").value = axes[0];
      $("axis-y").value = axes[1];
      updateSliders();
      await loadSection();
    }
    if (cell.length === n) await setCell(cell, "from the URL").catch(() => {});
    writeUrl();
  }
  window.cspaceViewer = { state, co, setCell, linkPoses, poseBodies, play, showSample, loadSection, view, writeUrl };
  start().catch((e) => { showError(e.message); $("status").textContent = "failed"; });
})();
