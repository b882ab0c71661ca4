// groundnav run viewer: draws one run recorded by groundnav (data in #run-data, coordinates in
// integer millimetres) on a canvas, with a time slider, a play button and a per-critic breakdown
// of the chosen or clicked candidate trajectory. No library, no network.
(function () {
  "use strict";
  var D = JSON.parse(document.getElementById("run-data").textContent);
  var MM = 0.001;
  var canvas = document.getElementById("map");
  var ctx = canvas.getContext("2d");
  var slider = document.getElementById("slider");
  var playBtn = document.getElementById("play");
  var speedSel = document.getElementById("speed");
  var showCand = document.getElementById("show-candidates");
  var nSteps = Math.max(1, D.poses.length / 3);
  var step = 0, selected = -1, playing = false, lastTime = null, carry = 0;

  document.getElementById("title").textContent = D.name;
  document.getElementById("outcome").textContent =
    D.outcome + (D.reason ? ": " + D.reason : "") + " (" + ((nSteps - 1) * D.dt).toFixed(1) + " s)";
  slider.max = String(nSteps - 1);

  // ---- world extent and the world -> canvas transform (x right, y up)
  var ext = [Infinity, -Infinity, Infinity, -Infinity];
  function grow(x, y) {
    if (x < ext[0]) ext[0] = x; if (x > ext[1]) ext[1] = x;
    if (y < ext[2]) ext[2] = y; if (y > ext[3]) ext[3] = y;
  }
  function growFlat(a) { for (var i = 0; i + 1 < a.length; i += 2) grow(a[i] * MM, a[i + 1] * MM); }
  if (D.grid) {
    grow(D.grid.origin[0], D.grid.origin[1]);
    grow(D.grid.origin[0] + D.grid.cols * D.grid.resolution, D.grid.origin[1] + D.grid.rows * D.grid.resolution);
  }
  growFlat(D.known); growFlat(D.unknown);
  for (var i = 0; i < D.poses.length; i += 3) grow(D.poses[i] * MM, D.poses[i + 1] * MM);
  D.paths.forEach(function (p) { growFlat(p.pts); });
  grow(D.goal[0], D.goal[1]);
  var pad = Math.max(1.0, D.robot.radius * 2);
  ext = [ext[0] - pad, ext[1] + pad, ext[2] - pad, ext[3] + pad];
  var scale = 1, offX = 0, offY = 0;
  function layout() {
    var w = canvas.clientWidth || canvas.width;
    var aspect = (ext[3] - ext[2]) / (ext[1] - ext[0]);
    var h = Math.max(200, Math.min(900, Math.round(w * aspect)));
    var dpr = window.devicePixelRatio || 1;
    canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
    canvas.style.height = h + "px";
    scale = Math.min(canvas.width / (ext[1] - ext[0]), canvas.height / (ext[3] - ext[2]));
    offX = (canvas.width - scale * (ext[1] - ext[0])) / 2;
    offY = (canvas.height - scale * (ext[3] - ext[2])) / 2;
  }
  function px(x) { return offX + (x - ext[0]) * scale; }
  function py(y) { return canvas.height - offY - (y - ext[2]) * scale; }

  // ---- the occupancy image, drawn once into an offscreen canvas (row 0 is the bottom row)
  var mapImage = null;
  if (D.grid) {
    var g = D.grid, raw = atob(g.bits);
    mapImage = document.createElement("canvas");
    mapImage.width = g.cols; mapImage.height = g.rows;
    var mctx = mapImage.getContext("2d"), img = mctx.createImageData(g.cols, g.rows);
    for (var r = 0; r < g.rows; r++) {
      for (var c = 0; c < g.cols; c++) {
        var idx = r * g.cols + c;
        var bit = (raw.charCodeAt(idx >> 3) >> (7 - (idx & 7))) & 1;
        var o = ((g.rows - 1 - r) * g.cols + c) * 4;
        var v = bit ? 60 : 255;
        img.data[o] = v; img.data[o + 1] = v; img.data[o + 2] = v; img.data[o + 3] = 255;
      }
    }
    mctx.putImageData(img, 0, 0);
  }

  function polyline(a, stride, upto) {
    var n = upto === undefined ? a.length / stride : Math.min(upto, a.length / stride);
    if (n < 1) return;
    ctx.beginPath();
    ctx.moveTo(px(a[0] * MM), py(a[1] * MM));
    for (var i = 1; i < n; i++) ctx.lineTo(px(a[i * stride] * MM), py(a[i * stride + 1] * MM));
    ctx.stroke();
  }
  function disc(x, y, r, fill) {
    ctx.beginPath(); ctx.arc(px(x), py(y), Math.max(2.5, r * scale), 0, 2 * Math.PI);
    if (fill) ctx.fill(); else ctx.stroke();
  }
  function costColour(t) { // 0 cheap (green) .. 1 costly (red)
    var a = [26, 152, 80], b = [215, 48, 39];
    return "rgb(" + [0, 1, 2].map(function (j) { return Math.round(a[j] + (b[j] - a[j]) * t); }).join(",") + ")";
  }
  function currentPath(k) {
    var p = null;
    D.paths.forEach(function (q) { if (q.step <= k) p = q; });
    return p;
  }
  function samplesAt(k) { return k < D.samples.length ? D.samples[k] : null; }

  function drawFootprint(x, y, yaw) {
    ctx.strokeStyle = "#1f5fd6"; ctx.fillStyle = "rgba(31,95,214,0.25)"; ctx.lineWidth = 2;
    if (D.robot.rect) {
      var L = D.robot.rect[0] / 2, W = D.robot.rect[1] / 2, cs = Math.cos(yaw), sn = Math.sin(yaw);
      var pts = [[L, W], [-L, W], [-L, -W], [L, -W]];
      ctx.beginPath();
      pts.forEach(function (p, i) {
        var X = px(x + p[0] * cs - p[1] * sn), Y = py(y + p[0] * sn + p[1] * cs);
        if (i === 0) ctx.moveTo(X, Y); else ctx.lineTo(X, Y);
      });
      ctx.closePath(); ctx.fill(); ctx.stroke();
    } else {
      disc(x, y, D.robot.radius, true); disc(x, y, D.robot.radius, false);
    }
    var len = Math.max(D.robot.radius, D.robot.rect ? D.robot.rect[0] / 2 : 0);
    ctx.beginPath(); ctx.moveTo(px(x), py(y));
    ctx.lineTo(px(x + len * Math.cos(yaw)), py(y + len * Math.sin(yaw))); ctx.stroke();
  }

  function draw() {
    var k = step, lw = Math.max(1, canvas.width / 900);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (mapImage) {
      ctx.imageSmoothingEnabled = false;
      var g = D.grid;
      ctx.drawImage(mapImage, px(g.origin[0]), py(g.origin[1] + g.rows * g.resolution),
        g.cols * g.resolution * scale, g.rows * g.resolution * scale);
    }
    ctx.fillStyle = "#333";
    for (var i = 0; i + 1 < D.known.length; i += 2) disc(D.known[i] * MM, D.known[i + 1] * MM, D.obstacle_radius, true);
    for (i = 0; i + 1 < D.unknown.length; i += 2) {
      var s = D.sensed_step[i / 2], seen = s >= 0 && s <= k;
      ctx.fillStyle = "#c0392b"; ctx.strokeStyle = "rgba(192,57,43,0.35)"; ctx.lineWidth = lw;
      disc(D.unknown[i] * MM, D.unknown[i + 1] * MM, D.obstacle_radius, seen);
    }
    var first = D.paths.length ? D.paths[0] : null, cur = currentPath(k);
    if (first) { ctx.strokeStyle = "#9db8ec"; ctx.lineWidth = 3 * lw; polyline(first.pts, 2); }
    if (cur) { ctx.strokeStyle = "#1f5fd6"; ctx.lineWidth = 2 * lw; polyline(cur.pts, 2); }
    ctx.strokeStyle = "#2ca02c"; ctx.lineWidth = 2 * lw;
    ctx.beginPath(); ctx.arc(px(D.goal[0]), py(D.goal[1]), Math.max(3, D.goal_tolerance * scale), 0, 2 * Math.PI); ctx.stroke();
    var sm = samplesAt(k);
    if (sm && showCand.checked) {
      var lo = Infinity, hi = -Infinity;
      sm.cost.forEach(function (c) { if (c !== null) { lo = Math.min(lo, c); hi = Math.max(hi, c); } });
      sm.trajs.forEach(function (t, j) {
        var c = sm.cost[j];
        ctx.lineWidth = (j === selected ? 3 : 1) * lw;
        if (c === null) { ctx.strokeStyle = "rgba(150,150,150,0.5)"; ctx.setLineDash([4 * lw, 4 * lw]); }
        else { ctx.strokeStyle = costColour(hi > lo ? (c - lo) / (hi - lo) : 0); ctx.setLineDash([]); }
        polyline(t, 2);
      });
      ctx.setLineDash([]);
    }
    if (k < D.predicted.length) { ctx.strokeStyle = "#ff7f0e"; ctx.lineWidth = 3 * lw; polyline(D.predicted[k], 2); }
    if (sm && selected >= 0 && selected < sm.trajs.length) {
      ctx.strokeStyle = "#8e44ad"; ctx.lineWidth = 3 * lw; polyline(sm.trajs[selected], 2);
    }
    ctx.strokeStyle = "#111"; ctx.lineWidth = 1.5 * lw; polyline(D.poses, 3, k + 1);
    if (k < D.subgoals.length / 2) {
      ctx.fillStyle = "#ff7f0e"; disc(D.subgoals[2 * k] * MM, D.subgoals[2 * k + 1] * MM, 0.08, true);
    }
    var x = D.poses[3 * k] * MM, y = D.poses[3 * k + 1] * MM, yaw = D.poses[3 * k + 2] * MM;
    if (D.sensor_range) {
      ctx.strokeStyle = "rgba(31,95,214,0.3)"; ctx.lineWidth = lw; ctx.setLineDash([6 * lw, 6 * lw]);
      disc(x, y, D.sensor_range, false); ctx.setLineDash([]);
    }
    drawFootprint(x, y, yaw);
    panel(k, sm);
  }

  function fmt(v, d) { return v === null || v === undefined ? "inf" : Number(v).toFixed(d); }
  function panel(k, sm) {
    document.getElementById("step-label").textContent =
      "step " + k + " / " + (nSteps - 1) + "  t=" + (k * D.dt).toFixed(1) + " s";
    var tw = [D.twists[2 * k], D.twists[2 * k + 1]];
    var rows = [["v (m/s)", fmt(tw[0], 3)], ["omega (rad/s)", fmt(tw[1], 3)],
      ["clearance (m)", fmt(D.clearances[k], 3)],
      ["x, y (m)", fmt(D.poses[3 * k] * MM, 2) + ", " + fmt(D.poses[3 * k + 1] * MM, 2)]];
    document.getElementById("state").innerHTML = rows.map(function (r) {
      return "<tr><td>" + r[0] + "</td><td>" + r[1] + "</td></tr>";
    }).join("");
    var items = document.querySelectorAll("#events li");
    for (var e = 0; e < items.length; e++) items[e].className = D.events[e].time <= k * D.dt ? "now" : "";
    var body = document.querySelector("#critics tbody"), label = document.getElementById("selected");
    body.innerHTML = "";
    if (!sm || !sm.scores) { label.textContent = "(none recorded at this step)"; return; }
    var j = selected >= 0 && selected < sm.trajs.length ? selected : sm.chosen;
    label.textContent = "#" + j + (j === sm.chosen ? " (chosen)" : "");
    Object.keys(sm.scores).forEach(function (name) {
      var sc = sm.scores[name][j], w = sm.weights[name];
      var wsc = sc === null || w === undefined || w === null ? null : sc * w;
      var tr = document.createElement("tr");
      [name, fmt(w, 3), fmt(sc, 4), fmt(wsc, 4)].forEach(function (t) {
        var td = document.createElement("td"); td.textContent = t; tr.appendChild(td);
      });
      body.appendChild(tr);
    });
    var tot = document.createElement("tr");
    tot.className = "total";
    ["total", "", "", fmt(sm.cost[j], 4)].forEach(function (t) {
      var td = document.createElement("td"); td.textContent = t; tot.appendChild(td);
    });
    body.appendChild(tot);
  }

  D.events.forEach(function (e) {
    var li = document.createElement("li");
    li.textContent = e.time.toFixed(1) + " s " + e.kind + ": " + e.message;
    document.getElementById("events").appendChild(li);
  });

  function setStep(k) {
    step = Math.max(0, Math.min(nSteps - 1, k | 0));
    slider.value = String(step);
    selected = -1;
    draw();
  }
  // The canvas point (CSS pixels) of candidate j's middle pose at the current step.
  function candidatePoint(j) {
    var sm = samplesAt(step);
    if (!sm || j < 0 || j >= sm.trajs.length) return null;
    var t = sm.trajs[j], m = 2 * Math.floor(t.length / 4);
    var s = canvas.clientWidth / canvas.width;
    return [px(t[m] * MM) * s, py(t[m + 1] * MM) * s];
  }
  canvas.addEventListener("click", function (ev) {
    var sm = samplesAt(step);
    if (!sm) return;
    var rect = canvas.getBoundingClientRect(), s = canvas.width / rect.width;
    var cx = (ev.clientX - rect.left) * s, cy = (ev.clientY - rect.top) * s, best = -1, bd = 12 * s;
    sm.trajs.forEach(function (t, j) {
      for (var i = 0; i + 1 < t.length; i += 2) {
        var d = Math.hypot(px(t[i] * MM) - cx, py(t[i + 1] * MM) - cy);
        if (d < bd) { bd = d; best = j; }
      }
    });
    selected = best;
    draw();
  });
  slider.addEventListener("input", function () { setStep(Number(slider.value)); });
  showCand.addEventListener("change", draw);
  function tick(now) {
    if (!playing) return;
    if (lastTime !== null) {
      carry += (now - lastTime) / 1000 / D.dt * Number(speedSel.value);
      var adv = Math.floor(carry);
      if (adv > 0) { carry -= adv; setStep(step + adv); }
      if (step >= nSteps - 1) { toggle(false); return; }
    }
    lastTime = now;
    window.requestAnimationFrame(tick);
  }
  function toggle(on) {
    playing = on; lastTime = null; carry = 0;
    playBtn.textContent = on ? "Pause" : "Play";
    if (on) { if (step >= nSteps - 1) setStep(0); window.requestAnimationFrame(tick); }
  }
  playBtn.addEventListener("click", function () { toggle(!playing); });
  document.addEventListener("keydown", function (ev) {
    if (ev.key === "ArrowRight") setStep(step + 1);
    else if (ev.key === "ArrowLeft") setStep(step - 1);
    else if (ev.key === " ") { ev.preventDefault(); toggle(!playing); }
  });
  window.addEventListener("resize", function () { layout(); draw(); });
  window.groundnavViewer = {
    steps: nSteps, setStep: setStep, candidatePoint: candidatePoint,
    get step() { return step; }, get selected() { return selected; }
  };
  layout();
  setStep(0);
  document.body.dataset.ready = "1";
})();
