// The replay player: a 3-D view of one episode (three.js r111 from Debian's libjs-three, classic
// scripts) with play/pause, scrub, speed and a follow camera, and the episode's plots: joint
// target vs actual (thesis fig. 4.17), foot contacts, torque and power. The data is the
// "simloid-replay" document of worker/episode/replay.h, found inline (file:// reports) or
// fetched from the server, which answers 202 while evo-worker is still simulating it.
(function () {
  'use strict';
  var P = SimloidPlot;
  var root = document.getElementById('replay');
  if (!root) return;
  var status = document.getElementById('replay-status') || root;

  function say(text, isError) {
    status.textContent = text;
    status.className = isError ? 'status error' : 'status';
  }

  function params() {
    var out = {};
    location.search.replace(/^\?/, '').split('&').forEach(function (kv) {
      if (!kv) return;
      var p = kv.split('=');
      out[decodeURIComponent(p[0])] = decodeURIComponent(p[1] || '');
    });
    return out;
  }

  function load() {
    var inline = document.getElementById('replay-data');
    if (inline) return start(JSON.parse(inline.textContent));
    if (window.SIMLOID_REPLAY) return start(window.SIMLOID_REPLAY);
    var src = root.getAttribute('data-src');
    if (!src) return say('no replay data on this page', true);
    var tries = 0;
    (function poll() {
      fetch(src).then(function (r) {
        if (r.status === 202) {
          return r.json().then(function (j) {
            say('Simulating this individual with evo-worker: ' + (j.state || 'queued') +
                (j.position ? ' (' + j.position + ' ahead in the queue)' : '') + '…');
            if (++tries < 600) setTimeout(poll, 500);
          });
        }
        if (!r.ok) return r.text().then(function (t) { say('Replay unavailable: ' + t, true); });
        return r.json().then(start);
      }).catch(function (e) { say('Replay unavailable: ' + e, true); });
    })();
  }

  function cumsum(a, unit) {
    var out = new Float64Array(a.length), s = 0;
    for (var i = 0; i < a.length; i++) { s += a[i]; out[i] = s * unit; }
    return out;
  }

  function decode(d) {
    var u = d.units;
    var r = {doc: d, n: d.frames, t: cumsum(d.t, u.time)};
    r.pose = d.pose.map(function (ch) {
      return ch.map(function (s, k) { return cumsum(s, k < 3 ? u.position : u.quaternion); });
    });
    r.hip = d.hip.map(function (s) { return cumsum(s, u.position); });
    r.target = d.target.map(function (s) { return cumsum(s, u.angle); });
    r.angle = d.angle.map(function (s) { return cumsum(s, u.angle); });
    r.torque = d.torque.map(function (s) { return cumsum(s, u.torque); });
    // Joint speed by central differences of the actual angle, for the power plots.
    r.power = r.angle.map(function (a, j) {
      var p = new Float64Array(r.n);
      for (var i = 0; i < r.n; i++) {
        var i0 = Math.max(0, i - 1), i1 = Math.min(r.n - 1, i + 1);
        var dt = r.t[i1] - r.t[i0];
        p[i] = dt > 0 ? r.torque[j][i] * (a[i1] - a[i0]) / dt : 0;
      }
      return p;
    });
    r.totalPower = new Float64Array(r.n);
    r.power.forEach(function (p) { for (var i = 0; i < r.n; i++) r.totalPower[i] += Math.abs(p[i]); });
    return r;
  }

  function colorFor(name) {
    if (/^l_/.test(name)) return 0x3b7dd8;
    if (/^r_/.test(name)) return 0xd8573b;
    if (/^accel_/.test(name)) return 0x333333;
    return 0x9aa3ad;
  }

  function buildUi() {
    root.innerHTML = '';
    var bar = document.createElement('div');
    bar.className = 'toolbar';
    bar.innerHTML =
      '<button id="rp-play" title="space">Pause</button>' +
      '<input id="rp-scrub" type="range" min="0" max="0" value="0" step="1">' +
      '<span id="rp-time" class="mono"></span>' +
      '<label>speed <select id="rp-speed"><option>0.1</option><option>0.25</option>' +
      '<option>0.5</option><option selected>1</option><option>2</option><option>4</option></select>×</label>' +
      '<label><input id="rp-follow" type="checkbox" checked> follow</label>' +
      '<label><input id="rp-trail" type="checkbox" checked> hip trail</label>';
    root.appendChild(bar);
    var view = document.createElement('div');
    view.className = 'viewport';
    view.id = 'rp-view';
    root.appendChild(view);
    var legend = document.createElement('div');
    legend.className = 'hint';
    legend.innerHTML = 'Drag to orbit, wheel to zoom, right-drag to pan. ' +
      '<span class="swatch" style="background:#3b7dd8"></span>left ' +
      '<span class="swatch" style="background:#d8573b"></span>right ' +
      '<span class="swatch" style="background:#f2b705"></span>hip path ' +
      '<span class="swatch" style="background:#2ca02c"></span>foot on the floor (footprints stay). ' +
      'Floor grid: 10 cm.';
    root.appendChild(legend);
    return view;
  }

  function start(doc) {
    if (!doc || doc.format !== 'simloid-replay') return say('not a simloid replay document', true);
    say('');
    var R = decode(doc);
    var q = params();
    var view = buildUi();
    var W = view.clientWidth || 900, H = view.clientHeight || 480;
    var renderer = new THREE.WebGLRenderer({antialias: true, preserveDrawingBuffer: true});
    renderer.setPixelRatio(window.devicePixelRatio || 1);
    renderer.setSize(W, H);
    renderer.setClearColor(0xdde6ef);
    view.appendChild(renderer.domElement);
    var scene = new THREE.Scene();
    var camera = new THREE.PerspectiveCamera(35, W / H, 0.01, 100);
    camera.up.set(0, 0, 1);
    scene.add(new THREE.HemisphereLight(0xffffff, 0x8090a0, 0.75));
    var sun = new THREE.DirectionalLight(0xffffff, 0.55);
    sun.position.set(1.5, -2, 3);
    scene.add(sun);

    // Floor: a plane, a 10 cm grid and the walking line (the x axis).
    var floor = new THREE.Mesh(new THREE.PlaneGeometry(40, 40),
        new THREE.MeshBasicMaterial({color: 0xf1f3f5}));
    scene.add(floor);
    var grid = new THREE.GridHelper(20, 200, 0x5d6b7a, 0xa7b1bb);
    grid.rotation.x = Math.PI / 2;
    grid.position.z = 0.0005;
    scene.add(grid);
    var axisGeom = new THREE.BufferGeometry().setFromPoints([new THREE.Vector3(-10, 0, 0.001), new THREE.Vector3(10, 0, 0.001)]);
    scene.add(new THREE.Line(axisGeom, new THREE.LineBasicMaterial({color: 0x7d8a96})));
    (doc.floor_boxes || []).forEach(function (b) {
      var m = new THREE.Mesh(new THREE.BoxGeometry(b.size[0], b.size[1], b.size[2]),
          new THREE.MeshLambertMaterial({color: 0xa89f91}));
      m.position.set(b.center[0], b.center[1], b.center[2]);
      m.rotation.z = b.yaw;
      scene.add(m);
    });

    // Robot: one group per link, its collision shapes inside in the link frame.
    var links = doc.links.map(function (link) {
      var g = new THREE.Group();
      var mat = new THREE.MeshLambertMaterial({color: colorFor(link.name)});
      link.shapes.forEach(function (s) {
        var geom;
        if (s.type === 'box') geom = new THREE.BoxGeometry(s.size[0], s.size[1], s.size[2]);
        else if (s.type === 'sphere') geom = new THREE.SphereGeometry(s.radius, 16, 12);
        else { geom = new THREE.CylinderGeometry(s.radius, s.radius, s.length, 16); geom.rotateX(Math.PI / 2); }
        var mesh = new THREE.Mesh(geom, mat);
        mesh.position.set(s.pos[0], s.pos[1], s.pos[2]);
        mesh.quaternion.set(s.quat[1], s.quat[2], s.quat[3], s.quat[0]);
        g.add(mesh);
        var edges = new THREE.LineSegments(new THREE.EdgesGeometry(geom), new THREE.LineBasicMaterial({color: 0x40464d}));
        edges.position.copy(mesh.position);
        edges.quaternion.copy(mesh.quaternion);
        g.add(edges);
      });
      scene.add(g);
      return g;
    });

    // Hip trail, drawn up to the current frame.
    var trailPts = new Float32Array(R.n * 3);
    for (var i = 0; i < R.n; i++) {
      trailPts[i * 3] = R.hip[0][i]; trailPts[i * 3 + 1] = R.hip[1][i]; trailPts[i * 3 + 2] = R.hip[2][i];
    }
    var trailGeom = new THREE.BufferGeometry();
    trailGeom.setAttribute('position', new THREE.BufferAttribute(trailPts, 3));
    var trail = new THREE.Line(trailGeom, new THREE.LineBasicMaterial({color: 0xf2b705}));
    scene.add(trail);
    var groundPts = new Float32Array(R.n * 3);
    for (i = 0; i < R.n; i++) { groundPts[i * 3] = R.hip[0][i]; groundPts[i * 3 + 1] = R.hip[1][i]; groundPts[i * 3 + 2] = 0.001; }
    var groundGeom = new THREE.BufferGeometry();
    groundGeom.setAttribute('position', new THREE.BufferAttribute(groundPts, 3));
    var groundTrail = new THREE.Line(groundGeom, new THREE.LineDashedMaterial({color: 0xc99a04}));
    scene.add(groundTrail);

    // Foot contacts: a marker under each foot while it touches, a footprint at each touchdown.
    var linkIndex = {};
    doc.links.forEach(function (l, k) { linkIndex[l.name] = k; });
    var feet = [{name: 'l_foot', flags: doc.contact.left}, {name: 'r_foot', flags: doc.contact.right}];
    var printMat = new THREE.MeshBasicMaterial({color: 0x2ca02c, transparent: true, opacity: 0.35});
    var footprints = [];
    feet.forEach(function (f) {
      f.link = linkIndex[f.name];
      f.marker = new THREE.Mesh(new THREE.CircleGeometry(0.025, 24), new THREE.MeshBasicMaterial({color: 0x2ca02c}));
      f.marker.position.z = 0.002;
      scene.add(f.marker);
      if (f.link === undefined) return;
      for (var i = 0; i < R.n; i++) {
        if (!f.flags[i] || (i > 0 && f.flags[i - 1])) continue;
        var p = R.pose[f.link];
        var fp = new THREE.Mesh(new THREE.PlaneGeometry(0.1, 0.06), printMat);
        fp.position.set(p[0][i], p[1][i], 0.0015);
        var qq = new THREE.Quaternion(p[4][i], p[5][i], p[6][i], p[3][i]);
        var e = new THREE.Euler().setFromQuaternion(qq, 'ZYX');
        fp.rotation.z = e.z;
        fp.userData.frame = i;
        scene.add(fp);
        footprints.push(fp);
      }
    });

    var controls = new THREE.OrbitControls(camera, renderer.domElement);
    // From the robot's right and a little ahead, slightly above the hip: the walking direction
    // (+x) runs left to right across the screen.
    var hip0 = new THREE.Vector3(R.hip[0][0], R.hip[1][0], Math.max(R.hip[2][0] * 0.7, 0.08));
    controls.target.copy(hip0);
    camera.position.set(hip0.x + 0.3, hip0.y - 0.85, hip0.z + 0.22);
    controls.update();

    var play = document.getElementById('rp-play'), scrub = document.getElementById('rp-scrub');
    var timeLabel = document.getElementById('rp-time'), speedSel = document.getElementById('rp-speed');
    var follow = document.getElementById('rp-follow'), trailBox = document.getElementById('rp-trail');
    scrub.max = R.n - 1;
    if (q.speed) speedSel.value = q.speed;
    if (q.follow === '0') follow.checked = false;
    var frame = -1, playing = q.t === undefined && q.paused === undefined, simTime = 0, lastWall = null;
    var cursors = [];

    function frameAt(time) {
      var lo = 0, hi = R.n - 1;
      while (lo < hi) { var mid = (lo + hi + 1) >> 1; if (R.t[mid] <= time + 1e-9) lo = mid; else hi = mid - 1; }
      return lo;
    }

    var lastHip = null;
    function show(f) {
      f = Math.max(0, Math.min(R.n - 1, f));
      if (f === frame) return;
      frame = f;
      links.forEach(function (g, k) {
        var p = R.pose[k];
        g.position.set(p[0][f], p[1][f], p[2][f]);
        g.quaternion.set(p[4][f], p[5][f], p[6][f], p[3][f]);
        g.quaternion.normalize();
      });
      trail.geometry.setDrawRange(0, f + 1);
      groundTrail.geometry.setDrawRange(0, f + 1);
      footprints.forEach(function (fp) { fp.visible = fp.userData.frame <= f; });
      feet.forEach(function (ft) {
        if (ft.link === undefined) { ft.marker.visible = false; return; }
        ft.marker.visible = !!ft.flags[f];
        ft.marker.position.x = R.pose[ft.link][0][f];
        ft.marker.position.y = R.pose[ft.link][1][f];
      });
      var hip = new THREE.Vector3(R.hip[0][f], R.hip[1][f], 0);
      if (follow.checked && lastHip) {
        var d = hip.clone().sub(lastHip);
        camera.position.add(d);
        controls.target.add(d);
      }
      lastHip = hip;
      scrub.value = f;
      var init = doc.init_seconds || 0;
      timeLabel.textContent = 't = ' + R.t[f].toFixed(2) + ' s / ' + R.t[R.n - 1].toFixed(2) + ' s' +
          (R.t[f] < init ? '  (init phase)' : '');
      cursors.forEach(function (c) { c.setCursor(R.t[f]); });
      controls.update();
    }

    function setPlaying(p) {
      playing = p;
      play.textContent = p ? 'Pause' : 'Play';
      if (p && frame >= R.n - 1) { simTime = 0; show(0); }
      lastWall = null;
    }
    play.onclick = function () { setPlaying(!playing); };
    scrub.oninput = function () { setPlaying(false); simTime = R.t[+scrub.value]; show(+scrub.value); render(); };
    follow.onchange = function () { lastHip = null; };
    trailBox.onchange = function () { trail.visible = groundTrail.visible = trailBox.checked; render(); };
    document.addEventListener('keydown', function (e) {
      if (e.code === 'Space' && e.target.tagName !== 'INPUT') { e.preventDefault(); setPlaying(!playing); }
    });
    controls.addEventListener('change', function () { render(); });
    window.addEventListener('resize', function () {
      var w = view.clientWidth, h = view.clientHeight;
      renderer.setSize(w, h);
      camera.aspect = w / h;
      camera.updateProjectionMatrix();
      render();
    });

    function render() { renderer.render(scene, camera); }
    function tick(now) {
      if (playing) {
        if (lastWall !== null) simTime += (now - lastWall) / 1000 * parseFloat(speedSel.value);
        lastWall = now;
        if (simTime >= R.t[R.n - 1]) { simTime = R.t[R.n - 1]; setPlaying(false); }
        show(frameAt(simTime));
      }
      render();
      requestAnimationFrame(tick);
    }

    if (q.t !== undefined) simTime = parseFloat(q.t) || 0;
    // The follow camera starts from the chosen frame's view, not the first frame's.
    var f0 = frameAt(simTime);
    if (follow.checked && f0 > 0) {
      var d0 = new THREE.Vector3(R.hip[0][f0] - R.hip[0][0], R.hip[1][f0] - R.hip[1][0], 0);
      camera.position.add(d0);
      controls.target.add(d0);
    }
    lastHip = null;
    show(f0);
    lastHip = new THREE.Vector3(R.hip[0][f0], R.hip[1][f0], 0);
    setPlaying(playing);
    render();
    requestAnimationFrame(tick);
    root.setAttribute('data-frames', R.n);
    root.setAttribute('data-frame', frame);
    root.setAttribute('data-ready', '1');

    buildPlots(R, cursors, function (time) { setPlaying(false); simTime = time; show(frameAt(time)); render(); });
    cursors.forEach(function (c) { c.setCursor(R.t[frame]); });
  }

  function figures(R) {
    var d = R.doc, r = d.result, n = R.n - 1;
    var dx = R.hip[0][n] - R.hip[0][0], dy = R.hip[1][n] - R.hip[1][0];
    var walk = Math.max(R.t[n] - (d.init_seconds || 0), 1e-9);
    var rows = [
      ['fitness', String(r.fitness), 'task ' + d.task + ', as replayed'],
      ['hip moved', Math.hypot(dx, dy).toFixed(3) + ' m', 'x ' + dx.toFixed(3) + ' m, y ' + dy.toFixed(3) + ' m'],
      ['mean speed', (Math.hypot(dx, dy) / walk).toFixed(3) + ' m/s', 'after the init phase'],
      ['simulated', r.sim_seconds.toFixed(2) + ' s', r.steps + ' steps of ' + d.step_seconds + ' s, init ' + d.init_seconds + ' s'],
      ['ended', r.aborted ? 'aborted: ' + r.abort_reason : 'full length', ''],
      ['setup', d.setup, d.controller + ' controller, setup hash ' + d.setup_hash.slice(0, 12)],
      ['episode seed', d.episode_seed, ''],
      ['build', d.build_id, '']
    ];
    var stored = document.getElementById('stored-fitness');
    if (stored) {
      var same = parseFloat(stored.textContent) === r.fitness;
      rows.splice(1, 0, ['stored fitness', stored.textContent, same ? 'the replay reproduces it bit for bit'
          : 'differs from the replay: another build, or nondeterminism']);
    }
    gaitRows(d.gait).forEach(function (row) { rows.splice(rows.length - 3, 0, row); });
    var t = '<table class="figures">';
    rows.forEach(function (row) {
      t += '<tr><th>' + row[0] + '</th><td class="mono">' + esc(row[1]) + '</td><td class="dim">' + esc(row[2]) + '</td></tr>';
    });
    return t + '</table>';
  }

  // The gait figures of the replay header (docs/gait-figures.md), and whether they show steps: a
  // swing clearance of 5 mm on both feet and feet that alternate, the bar the stepping rule's
  // goal sets. Files written before the figures existed have none.
  function gaitRows(g) {
    if (!g || !g.left || !g.right) return [];
    var L = g.left, Rt = g.right, mm = function (v) { return (1000 * v).toFixed(1); };
    var pct = function (v) { return Math.round(100 * v) + ' %'; };
    var why = [];
    var low = Math.min(L.median_clearance_m, Rt.median_clearance_m);
    if (L.touchdowns === 0 || Rt.touchdowns === 0) why.push((L.touchdowns === 0 ? 'left' : 'right') + ' foot never lands after a swing');
    else if (low < 0.005) why.push('swing clearance ' + mm(low) + ' mm < 5 mm');
    if (g.alternation < 0.8) why.push('alternation ' + g.alternation.toFixed(2) + ' < 0.8');
    var lift = Math.max(L.max_lift_m, Rt.max_lift_m);
    var kind = why.length === 0 ? 'steps' : (lift < 0.002 ? 'does not step: the soles never rise 2 mm (skate or shuffle)' : 'does not step');
    return [
      ['walking', kind, why.length ? why.join('; ') : 'both feet clear 5 mm and alternate'],
      ['touchdowns', L.touchdowns + ' / ' + Rt.touchdowns, 'left / right, ' + L.steps_per_second.toFixed(2) + ' / ' +
          Rt.steps_per_second.toFixed(2) + ' per second; alternation ' + g.alternation.toFixed(2)],
      ['swing clearance', mm(L.median_clearance_m) + ' / ' + mm(Rt.median_clearance_m) + ' mm',
          'median above each sole\'s stance height; highest lift ' + mm(L.max_lift_m) + ' / ' + mm(Rt.max_lift_m) + ' mm'],
      ['slip', pct(L.slip) + ' / ' + pct(Rt.slip), 'share of each foot\'s travel made while in contact; stance yaw ' +
          Math.round(L.stance_yaw_deg) + ' / ' + Math.round(Rt.stance_yaw_deg) + '°'],
      ['double support', pct(g.double_support), 'share of the controller phase on both feet'],
      ['init phase', mm(g.init_displacement_m) + ' mm, ' + g.init_yaw_deg.toFixed(0) + '°',
          'moved and turned while blending into the start pose']
    ];
  }

  function esc(s) {
    return String(s).replace(/[&<>"]/g, function (c) { return {'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;'}[c]; });
  }

  function buildPlots(R, cursors, seek) {
    var host = document.getElementById('replay-plots');
    if (!host) return;
    host.innerHTML = '';
    var d = R.doc, t = R.t, deg = 180 / Math.PI;
    function section(title, note) {
      var s = document.createElement('section');
      s.className = 'card';
      s.innerHTML = '<h2>' + title + '</h2>' + (note ? '<p class="dim">' + note + '</p>' : '');
      host.appendChild(s);
      return s;
    }
    function clickable(plot) {
      plot.svg.addEventListener('click', function (e) {
        var rect = plot.svg.getBoundingClientRect();
        if (plot.toX) seek(plot.toX((e.clientX - rect.left) * (plot.svg.viewBox.baseVal.width / rect.width)));
      });
      cursors.push(plot);
      return plot;
    }
    var fig = section('Evaluation');
    fig.insertAdjacentHTML('beforeend', figures(R));

    var c = section('Foot contacts', 'Green: the foot touches the floor (or an obstacle).');
    cursors.push(P.timeline(c, {title: '', xlabel: 'time (s)', x: t, width: 1100, tracks: [
      {label: 'left', flags: d.contact.left, color: '#2ca02c'},
      {label: 'right', flags: d.contact.right, color: '#2ca02c'}]}));

    var j = section('Joint angles: target vs actual',
        'As thesis fig. 4.17: dashed orange = servo target, blue = actual angle (degrees). ' +
        'The first ' + d.init_seconds + ' s blend from the zero pose to the start pose. Click a plot to seek.');
    var gridDiv = document.createElement('div');
    gridDiv.className = 'small-multiples';
    j.appendChild(gridDiv);
    d.servos.forEach(function (s, k) {
      var cell = document.createElement('div');
      gridDiv.appendChild(cell);
      clickable(P.linePlot(cell, {title: s.name, width: 270, height: 150, xlabel: 'time (s)', ylabel: 'deg',
        series: [
          {x: t, y: Array.prototype.map.call(R.target[k], function (v) { return v * deg; }), color: '#ff7f0e', dash: '4 2'},
          {x: t, y: Array.prototype.map.call(R.angle[k], function (v) { return v * deg; }), color: '#1f77b4'}]}));
    });

    var tp = section('Torque and power', 'Motor torque from the joint feedback (N·m, dashed: the servo\'s torque limit) and ' +
        'mechanical power τ·ω (W) of one servo; below, the summed |τ·ω| of all servos.');
    var pick = document.createElement('select');
    d.servos.forEach(function (s, k) { var o = document.createElement('option'); o.value = k; o.textContent = s.name; pick.appendChild(o); });
    var knee = d.servos.findIndex(function (s) { return /knee/.test(s.name); });
    pick.value = knee >= 0 ? knee : 0;
    var label = document.createElement('label');
    label.textContent = 'servo ';
    label.appendChild(pick);
    tp.appendChild(label);
    var holder = document.createElement('div');
    holder.className = 'row';
    tp.appendChild(holder);
    var total = document.createElement('div');
    tp.appendChild(total);
    var servoPlots = [];
    function drawServo() {
      servoPlots.forEach(function (p) { var i = cursors.indexOf(p); if (i >= 0) cursors.splice(i, 1); });
      holder.innerHTML = '';
      var k = +pick.value, lim = d.servos[k].torque_limit;
      servoPlots = [
        clickable(P.linePlot(holder, {title: 'torque, ' + d.servos[k].name, width: 540, height: 200, xlabel: 'time (s)', ylabel: 'N·m',
          series: [{x: [t[0], t[R.n - 1]], y: [lim, lim], color: '#999', dash: '3 3'},
                   {x: [t[0], t[R.n - 1]], y: [-lim, -lim], color: '#999', dash: '3 3'},
                   {x: t, y: R.torque[k], color: '#9467bd', label: 'torque'}]})),
        clickable(P.linePlot(holder, {title: 'power, ' + d.servos[k].name, width: 540, height: 200, xlabel: 'time (s)', ylabel: 'W',
          series: [{x: t, y: R.power[k], color: '#d62728', label: 'τ·ω'}]}))];
      if (frameNow() >= 0) servoPlots.forEach(function (p) { p.setCursor(frameNow()); });
    }
    function frameNow() { var v = document.getElementById('rp-scrub'); return v ? t[+v.value] : -1; }
    pick.onchange = drawServo;
    drawServo();
    clickable(P.linePlot(total, {title: 'all servos: Σ|τ·ω|', width: 1100, height: 200, xlabel: 'time (s)', ylabel: 'W',
      series: [{x: t, y: R.totalPower, color: '#8c564b', label: 'Σ|τ·ω|'}]}));
  }

  load();
})();
