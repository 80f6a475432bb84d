// dronegame run browser (inlined into view.html by scripts/view.py). Reads DRONEGAME_RUN:
//   {title, n, groups[n], times[T], pos[T][3n], plans: [{t, paths[n]: [x,y,z,...] | null}],
//    obstacles: [{kind, x, y, r}], series: {time_s, ...}, summary: [[label, value]...],
//    separation_m, events: [{a, b, start, end, min, at, open}],
//    obstacle_events: [{drone, obstacle, start, end, min, at}], lost: [{drone, t, reason}]}
// World frame: z up, metres. #t=SECONDS opens at that time (&trails=0, &plans=0, &drones=0 hide those);
// #selftest checks the page itself and
// writes the outcome as JSON into <pre id="selftest"> (tests/viewer_test.py reads it).
(function () {
  "use strict";
  const run = DRONEGAME_RUN;
  const errors = [];
  window.addEventListener("error", (e) => errors.push(String(e.message || e)));
  const consoleError = console.error.bind(console);
  console.error = (...args) => { errors.push(args.map(String).join(" ")); consoleError(...args); };
  const COLOURS = [0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd, 0x8c564b];
  const CSS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"];
  const colour = (g) => COLOURS[g % COLOURS.length];
  const $ = (id) => document.getElementById(id);
  const host = $("scene");
  const T = run.times.length;
  const dt = T > 1 ? run.times[1] - run.times[0] : 0.1;
  // The clock's decimals: the fewest (at least 1) that write the period exactly (0.05 s as 0.05,
  // 0.25 s as 0.25, not 0.1 or 0.3).
  let digits = 1;
  while (digits < 6 && Math.abs(Math.round(dt * 10 ** digits) - dt * 10 ** digits) > 1e-6) ++digits;

  // --- side panel -------------------------------------------------------------------------
  const groups = [...new Set(run.groups)].sort((a, b) => a - b);
  $("legend").innerHTML = groups
    .map((g) => `<span style="background:${CSS[g % CSS.length]}"></span>group ${g}`)
    .join("");
  $("summary").innerHTML = run.summary
    .map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`)
    .join("");
  // The events, each a link to its closest approach (at most kListed listed: the count says how
  // many there are).
  const kListed = 500;
  const fmt = (v, d) => (v === null || v === undefined ? "n/a" : Number(v).toFixed(d));
  function list(id, items, text, none) {
    const box = $(id);
    if (!items.length) { box.textContent = none; return []; }
    const ol = document.createElement("ol");
    ol.className = "events";
    const out = [];
    items.slice(0, kListed).forEach((e) => {
      const li = document.createElement("li");
      const a = document.createElement("a");
      a.textContent = text(e);
      a.addEventListener("click", () => setFrame(Math.round((e.at - run.times[0]) / dt)));
      li.appendChild(a);
      ol.appendChild(li);
      out.push(li);
    });
    box.appendChild(ol);
    if (items.length > kListed) box.appendChild(document.createTextNode(`(the first ${kListed} of ${items.length})`));
    return out;
  }
  const eventItems = list("events", run.events || [],
    (e) => `drones ${e.a}-${e.b}: ${fmt(e.min, 3)} m at ${fmt(e.at, 2)} s (${fmt(e.start, 2)}-${e.open ? "end" : fmt(e.end, 2)} s)`,
    run.separation_m ? "none" : "not monitored (monitor.separation_m: 0)");
  const obstacleItems = list("obstacle-events", run.obstacle_events || [],
    (e) => `drone ${e.drone}, ${e.obstacle}: ${fmt(e.min, 3)} m at ${fmt(e.at, 2)} s`, "none");
  $("lost").textContent = (run.lost || []).length
    ? run.lost.map((x) => `drone ${x.drone} at ${fmt(x.t, 2)} s: ${x.reason}`).join("; ")
    : "none";

  // --- scene ------------------------------------------------------------------------------
  let renderer;
  try {
    renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  } catch (e) {
    const box = $("error");
    box.style.display = "block";
    box.textContent = "WebGL is not available in this browser: " + e.message;
    errors.push("WebGL: " + e.message);
  }
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f6f8);
  const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 5000);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.AmbientLight(0xffffff, 0.65));
  const sun = new THREE.DirectionalLight(0xffffff, 0.6);
  sun.position.set(10, -20, 30);
  scene.add(sun);

  // Extent of the whole run: the camera's target and distance, the ground's size.
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const frame of run.pos) {
    for (let i = 0; i < frame.length; i += 3) {
      for (let a = 0; a < 3; ++a) {
        lo[a] = Math.min(lo[a], frame[i + a]);
        hi[a] = Math.max(hi[a], frame[i + a]);
      }
    }
  }
  const centre = new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2);
  const span = Math.max(hi[0] - lo[0], hi[1] - lo[1], 1);

  if (run.ground) {
    const size = Math.ceil(span * 1.2);
    const grid = new THREE.GridHelper(size, Math.min(100, size), 0x999999, 0xdddddd);
    grid.rotation.x = Math.PI / 2;  // GridHelper lies in x-z; ours is the plane z = 0
    grid.position.set(centre.x, centre.y, 0);
    scene.add(grid);
  }
  for (const o of run.obstacles) {
    if (o.kind !== "cylinder") continue;
    const h = Math.max(hi[2] + 1, 3);
    const geo = new THREE.CylinderGeometry(o.r, o.r, h, 48);
    const mesh = new THREE.Mesh(geo, new THREE.MeshLambertMaterial({ color: 0x9aa3ad, transparent: true, opacity: 0.55 }));
    mesh.rotation.x = Math.PI / 2;  // the cylinder's axis along z
    mesh.position.set(o.x, o.y, h / 2);
    scene.add(mesh);
  }

  const radius = Math.max(0.06, span / 300);
  const sphere = new THREE.SphereGeometry(radius, 12, 8);
  const materials = groups.map((g) => new THREE.MeshLambertMaterial({ color: colour(g) }));
  const lostMaterial = new THREE.MeshLambertMaterial({ color: 0x8a8a8a });
  const drones = [];
  for (let i = 0; i < run.n; ++i) {
    const m = new THREE.Mesh(sphere, materials[groups.indexOf(run.groups[i])]);
    m.userData.drone = i;
    scene.add(m);
    drones.push(m);
  }
  // When each drone was lost (Infinity: never), and why.
  const lostAt = new Array(run.n).fill(Infinity), lostWhy = new Array(run.n).fill("");
  for (const x of run.lost || []) {
    if (x.t < lostAt[x.drone]) { lostAt[x.drone] = x.t; lostWhy[x.drone] = x.reason; }
  }
  // The pairs too close now: a red segment each.
  const events = run.events || [], obstacleEvents = run.obstacle_events || [];
  const pairGeometry = new THREE.BufferGeometry();
  pairGeometry.setAttribute("position", new THREE.BufferAttribute(new Float32Array(Math.max(1, events.length) * 6), 3));
  const pairLines = new THREE.LineSegments(pairGeometry, new THREE.LineBasicMaterial({ color: 0xd62728 }));
  pairLines.frustumCulled = false;
  scene.add(pairLines);

  // Trails: the last trailSteps positions flown; plans: the latest planned trajectory.
  const trailSteps = Math.max(2, Math.round(3.0 / dt));
  const trails = [];
  const plans = [];
  for (let i = 0; i < run.n; ++i) {
    const lineColour = colour(run.groups[i]);
    const tg = new THREE.BufferGeometry();
    tg.setAttribute("position", new THREE.BufferAttribute(new Float32Array(trailSteps * 3), 3));
    const trail = new THREE.Line(tg, new THREE.LineBasicMaterial({ color: lineColour, transparent: true, opacity: 0.35 }));
    trail.frustumCulled = false;
    scene.add(trail);
    trails.push(trail);
    const pg = new THREE.BufferGeometry();
    // (a loop, not Math.max(...spread): a spread of ~125k plan instants overflows the stack)
    let maxPoints = 2;
    for (const p of run.plans) if (p.paths[i]) maxPoints = Math.max(maxPoints, p.paths[i].length / 3);
    pg.setAttribute("position", new THREE.BufferAttribute(new Float32Array(maxPoints * 3), 3));
    const plan = new THREE.Line(pg, new THREE.LineDashedMaterial({ color: lineColour, dashSize: radius * 3, gapSize: radius * 2 }));
    plan.frustumCulled = false;
    scene.add(plan);
    plans.push(plan);
  }

  // --- camera: a small orbit control (drag rotates, right-drag pans, wheel zooms) ------------
  // The first view holds the whole run: the distance at which the sphere around its extent fits
  // the narrower of the two fields of view (at span * 0.6 the ends of a one-on-one or of the
  // crossing groups were out of the picture), fitted again on a resize until the user zooms.
  const extent = 0.5 * Math.max(Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]), 1);
  function fittedDistance() {
    const half = (camera.fov * Math.PI) / 360;
    const narrower = Math.min(half, Math.atan(Math.tan(half) * camera.aspect));
    return (1.05 * extent) / Math.sin(narrower);
  }
  let zoomed = false;
  const orbit = { theta: -Math.PI / 2 + 0.5, phi: 0.95, r: fittedDistance(), target: centre.clone() };
  function placeCamera() {
    const s = Math.sin(orbit.phi);
    camera.position.set(
      orbit.target.x + orbit.r * s * Math.cos(orbit.theta),
      orbit.target.y + orbit.r * s * Math.sin(orbit.theta),
      orbit.target.z + orbit.r * Math.cos(orbit.phi));
    camera.lookAt(orbit.target);
  }
  let drag = null;
  host.addEventListener("contextmenu", (e) => e.preventDefault());
  host.addEventListener("pointerdown", (e) => { drag = { x: e.clientX, y: e.clientY, pan: e.button !== 0 }; });
  window.addEventListener("pointerup", () => { drag = null; });
  // Hover: the drone under the pointer.
  const ray = new THREE.Raycaster(), pointer = new THREE.Vector2(), tip = $("tip");
  host.addEventListener("pointermove", (e) => {
    if (drag) return;
    const box = host.getBoundingClientRect();
    pointer.set(((e.clientX - box.left) / box.width) * 2 - 1, -((e.clientY - box.top) / box.height) * 2 + 1);
    ray.setFromCamera(pointer, camera);
    const hit = ray.intersectObjects(drones, false).find((h) => h.object.visible);
    if (!hit) { tip.style.display = "none"; return; }
    const i = hit.object.userData.drone;
    const now = run.times[frame];
    tip.textContent = `drone ${i}, group ${run.groups[i]}` + (now + 1e-9 >= lostAt[i] ? `, lost at ${fmt(lostAt[i], 2)} s (${lostWhy[i]})` : "");
    tip.style.left = `${e.clientX - box.left + 12}px`;
    tip.style.top = `${e.clientY - box.top + 12}px`;
    tip.style.display = "block";
  });
  host.addEventListener("pointerleave", () => { tip.style.display = "none"; });
  window.addEventListener("pointermove", (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) {
      const k = orbit.r / 800;
      const right = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 0);
      const up = new THREE.Vector3().setFromMatrixColumn(camera.matrix, 1);
      orbit.target.addScaledVector(right, -dx * k).addScaledVector(up, dy * k);
    } else {
      orbit.theta -= dx * 0.01;
      orbit.phi = Math.min(Math.PI - 0.05, Math.max(0.05, orbit.phi - dy * 0.01));
    }
    placeCamera();
    draw();
  });
  host.addEventListener("wheel", (e) => {
    e.preventDefault();
    orbit.r *= Math.exp(e.deltaY * 0.001);
    zoomed = true;
    placeCamera();
    draw();
  }, { passive: false });

  function resize() {
    const w = host.clientWidth || 800, h = host.clientHeight || 600;
    if (renderer) renderer.setSize(w, h);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    if (!zoomed) {
      orbit.r = fittedDistance();
      placeCamera();
    }
  }
  if (renderer) host.appendChild(renderer.domElement);
  window.addEventListener("resize", () => { resize(); draw(); });

  // --- time -------------------------------------------------------------------------------
  const slider = $("slider");
  slider.max = String(T - 1);
  let frame = 0;

  function latestPlan(t) {
    let best = null;
    for (const p of run.plans) {
      if (p.t <= t + 1e-9) best = p;
      else break;
    }
    return best;
  }

  function setFrame(k, fromClock) {
    frame = Math.max(0, Math.min(T - 1, k));
    // A seek while playing (slider, keys, an event's link): playback goes on from there.
    if (playing && !fromClock) { clock = frame * dt; last = performance.now(); }
    // (the clock's frame is floor(clock / dt + 1e-6): k dt / dt may round to just under k)
    const p = run.pos[frame];
    const now = run.times[frame];
    for (let i = 0; i < run.n; ++i) {
      drones[i].position.set(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
      drones[i].material = now + 1e-9 >= lostAt[i] ? lostMaterial : materials[groups.indexOf(run.groups[i])];
    }
    // (an event is on between its start and end; the instants are the control instants)
    const seg = pairGeometry.attributes.position;
    let segs = 0;
    events.forEach((e, q) => {
      // (also at the instant nearest its closest approach: an event may begin and end between two)
      const on = (e.start <= now + 1e-9 && now - 1e-9 <= e.end) || Math.round((e.at - run.times[0]) / dt) === frame;
      if (eventItems[q]) eventItems[q].className = on ? "now" : "";
      if (!on) return;
      seg.setXYZ(2 * segs, p[3 * e.a], p[3 * e.a + 1], p[3 * e.a + 2]);
      seg.setXYZ(2 * segs + 1, p[3 * e.b], p[3 * e.b + 1], p[3 * e.b + 2]);
      ++segs;
    });
    seg.needsUpdate = true;
    pairGeometry.setDrawRange(0, 2 * segs);
    obstacleEvents.forEach((e, q) => {
      if (obstacleItems[q]) obstacleItems[q].className = e.start <= now + 1e-9 && now - 1e-9 <= e.end ? "now" : "";
    });
    const showTrails = $("show-trails").checked, showPlans = $("show-plans").checked;
    const first = Math.max(0, frame - trailSteps + 1);
    for (let i = 0; i < run.n; ++i) {
      const a = trails[i].geometry.attributes.position;
      let c = 0;
      for (let f = first; f <= frame; ++f, ++c) a.setXYZ(c, run.pos[f][3 * i], run.pos[f][3 * i + 1], run.pos[f][3 * i + 2]);
      a.needsUpdate = true;
      trails[i].geometry.setDrawRange(0, c);
      trails[i].visible = showTrails;
    }
    const plan = latestPlan(run.times[frame]);
    for (let i = 0; i < run.n; ++i) {
      const path = plan && plan.paths[i];
      plans[i].visible = showPlans && !!path;
      if (!path) continue;
      const a = plans[i].geometry.attributes.position;
      for (let q = 0; q < path.length / 3; ++q) a.setXYZ(q, path[3 * q], path[3 * q + 1], path[3 * q + 2]);
      a.needsUpdate = true;
      plans[i].geometry.setDrawRange(0, path.length / 3);
      plans[i].computeLineDistances();
    }
    slider.value = String(frame);
    $("clock").textContent = `t = ${run.times[frame].toFixed(digits)} s`
      + (plan && showPlans ? `  (plan of ${plan.t.toFixed(digits)} s)` : "");
    sparks();
    draw();
  }

  function draw() {
    if (renderer) renderer.render(scene, camera);
  }

  // --- sparklines ---------------------------------------------------------------------------
  function spark(id, ys, opts) {
    const cv = $(id), g = cv.getContext("2d");
    const w = cv.width, h = cv.height, xs = run.series.time_s;
    g.clearRect(0, 0, w, h);
    const vals = ys.filter((v) => v !== null && isFinite(v));
    if (!vals.length || !xs.length) {
      // Said, not a blank box (e.g. the lane index: undefined without crossings of both groups
      // at one plane).
      g.font = "20px sans-serif";
      g.fillStyle = "#666";
      g.fillText(opts.none || "no value at any instant", 10, h / 2, w - 20);  // (squeezed to fit)
      return;
    }
    // (a loop, not Math.min(...vals): a spread of 125 k values overflows the call stack)
    let lo = Infinity, hi = -Infinity;
    for (const v of vals) { if (v < lo) lo = v; if (v > hi) hi = v; }
    let y0 = opts.min !== undefined ? opts.min : lo, y1 = opts.max !== undefined ? opts.max : hi;
    if (opts.line !== undefined && opts.line > y0 && opts.line >= y1 && opts.max === undefined) {
      y1 = opts.line * 1.1;  // (the threshold above every value: still drawn)
    }
    if (y1 <= y0) y1 = y0 + 1;
    const X = (t) => (t - xs[0]) / Math.max(1e-9, xs[xs.length - 1] - xs[0]) * (w - 60) + 50;
    const Y = (v) => h - 20 - (v - y0) / (y1 - y0) * (h - 30);
    g.font = "20px sans-serif";
    g.fillStyle = "#666";
    g.fillText(y1.toPrecision(3), 0, 20);
    g.fillText(y0.toPrecision(3), 0, h - 20);
    if (opts.line !== undefined && opts.line > y0 && opts.line < y1) {
      g.strokeStyle = "#d62728";
      g.setLineDash([6, 6]);
      g.beginPath(); g.moveTo(50, Y(opts.line)); g.lineTo(w - 10, Y(opts.line)); g.stroke();
      g.setLineDash([]);
    }
    g.strokeStyle = opts.colour || "#1f77b4";
    g.lineWidth = 2;
    g.beginPath();
    let pen = false;
    for (let k = 0; k < xs.length; ++k) {
      const v = ys[k];
      if (v === null || !isFinite(v)) { pen = false; continue; }
      if (pen) g.lineTo(X(xs[k]), Y(v)); else g.moveTo(X(xs[k]), Y(v));
      pen = true;
    }
    g.stroke();
    // Marks: each event's closest approach (found between the instants, where the curve of the
    // instants may not reach).
    for (const m of opts.marks || []) {
      if (m.at === null || m.min === null) continue;
      g.fillStyle = "#d62728";
      g.fillRect(X(m.at) - 3, Math.max(0, Math.min(h - 6, Y(m.min) - 3)), 6, 6);
    }
    const t = run.times[frame];
    g.strokeStyle = "#000";
    g.lineWidth = 1;
    g.beginPath(); g.moveTo(X(t), 0); g.lineTo(X(t), h); g.stroke();
  }
  function sparks() {
    spark("spark-distance", run.series.min_distance_m, { min: 0, line: run.separation_m, marks: events });
    spark("spark-speed", run.series.mean_speed_desired_mps, { colour: "#2ca02c" });
    spark("spark-lanes", run.series.lane_index, { min: -1, max: 1, colour: "#9467bd",
      none: "lane index undefined throughout (no crossings of both groups at one plane)" });
  }

  // --- controls -----------------------------------------------------------------------------
  let playing = false, last = 0, clock = 0;
  function tick(now) {
    if (!playing) return;
    const speed = Number($("speed").value);
    // (a frame's timestamp may precede a seek's performance.now(): no step back)
    clock += Math.max(0, now - last) / 1000 * speed;
    last = Math.max(last, now);
    const k = Math.floor(clock / dt + 1e-6);
    if (k >= T - 1) { playing = false; setFrame(T - 1); $("play").textContent = "Play"; return; }
    if (k !== frame) setFrame(k, true);
    requestAnimationFrame(tick);
  }
  function toggle() {
    playing = !playing;
    $("play").textContent = playing ? "Pause" : "Play";
    if (playing) {
      if (frame >= T - 1) setFrame(0);
      clock = frame * dt;
      last = performance.now();
      requestAnimationFrame(tick);
    }
  }
  $("play").addEventListener("click", toggle);
  slider.addEventListener("input", () => setFrame(Number(slider.value)));
  $("show-trails").addEventListener("change", () => setFrame(frame));
  $("show-plans").addEventListener("change", () => setFrame(frame));
  window.addEventListener("keydown", (e) => {
    if (e.target && (e.target.tagName === "SELECT" || (e.target.tagName === "INPUT" && e.target !== slider))) return;
    if (e.key === " ") { e.preventDefault(); toggle(); }
    // (also when the slider has the focus: its own step would come on top of this one)
    if (e.key === "ArrowRight") { e.preventDefault(); setFrame(frame + 1); }
    if (e.key === "ArrowLeft") { e.preventDefault(); setFrame(frame - 1); }
  });

  resize();
  placeCamera();
  const hash = new URLSearchParams(location.hash.slice(1));
  if (hash.get("trails") === "0") $("show-trails").checked = false;
  if (hash.get("plans") === "0") $("show-plans").checked = false;
  if (hash.get("drones") === "0") drones.forEach((m) => { m.visible = false; });
  // #zoom=Z: Z times closer than the first view, which holds the whole run (a figure of a
  // moment, where the drones fill a small part of the run's extent).
  const zoom = Number(hash.get("zoom"));
  if (hash.has("zoom") && Number.isFinite(zoom) && zoom > 0) {
    orbit.r /= zoom;
    zoomed = true;
    placeCamera();
  }
  const start = hash.has("t") ? Math.round((Number(hash.get("t")) - run.times[0]) / dt) : 0;
  setFrame(Number.isFinite(start) ? start : 0);

  // --- self-test: the slider moves the drones to the recorded positions -------------------------
  if (hash.has("selftest")) {
    const out = { errors, frames: T, drones: run.n, webgl: !!renderer };
    // The first view holds the whole run: the share of every recorded position that projects
    // into the picture from the starting camera.
    camera.updateMatrixWorld();
    let inside = 0, all = 0;
    const q = new THREE.Vector3();
    for (const f of run.pos) {
      for (let i = 0; i < f.length; i += 3) {
        q.set(f[i], f[i + 1], f[i + 2]).project(camera);
        ++all;
        if (Math.abs(q.x) <= 1 && Math.abs(q.y) <= 1 && q.z < 1) ++inside;
      }
    }
    out.in_view = all ? inside / all : 1;
    const at = (k) => { slider.value = String(k); slider.dispatchEvent(new Event("input")); return drones[0].position.clone(); };
    const mid = Math.floor((T - 1) / 2);
    const p0 = at(0), p1 = at(mid);
    out.moved_m = p0.distanceTo(p1);
    const want = run.pos[mid];
    out.matches_data = Math.abs(p1.x - want[0]) < 1e-6 && Math.abs(p1.y - want[1]) < 1e-6 && Math.abs(p1.z - want[2]) < 1e-6;
    out.clock = $("clock").textContent;
    out.summary_rows = $("summary").rows.length;
    out.events_listed = eventItems.length;
    out.events = events.length;
    // A lost drone is grey from its loss on, and in its colour before.
    const firstLost = (run.lost || [])[0];
    if (firstLost) {
      at(T - 1);
      out.lost_grey_at_end = drones[firstLost.drone].material === lostMaterial;
      at(0);
      out.lost_coloured_at_start = drones[firstLost.drone].material !== lostMaterial;
    }
    // An event's closest approach is joined while on.
    if (events.length) {
      at(Math.round((events[0].at - run.times[0]) / dt));
      out.pair_segments = pairGeometry.drawRange.count / 2;
    }
    // A seek while playing stays: playback goes on from the frame sought.
    toggle();
    at(Math.floor(T / 2));
    tick(last + 1);
    out.seek_while_playing = frame;
    out.seek_target = Math.floor(T / 2);
    toggle();
    at(start);
    $("selftest").textContent = JSON.stringify(out);
  }
})();
