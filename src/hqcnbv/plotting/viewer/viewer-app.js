/* hqcnbv episode viewer, part 3 of 3: the coverage curve, the tooltip, the side panel,
   playback and input, the header, and the start-up that marks the page ready. */

// ---- coverage curve ---------------------------------------------------------------------

var curve = document.getElementById("curve");
var CW = 380, CH = 200, M = { l: 42, r: 10, t: 10, b: 30 };
var PW = CW - M.l - M.r, PH = CH - M.t - M.b, curveMarker = null;
function cx(k) { return M.l + (N > 1 ? ((k - 1) / (N - 1)) * PW : PW / 2); }
function cy(c) { return M.t + (1 - c) * PH; }
function niceStep(n) {
  var raw = Math.max(1, (n - 1) / 6), p = Math.pow(10, Math.floor(Math.log10(raw)));
  var steps = [1, 2, 5, 10];
  for (var i = 0; i < steps.length; i++) if (steps[i] * p >= raw) return steps[i] * p;
  return 10 * p;
}
function buildCurve() {
  var g;
  [0, 0.25, 0.5, 0.75, 1].forEach(function (c) {
    curve.appendChild(svg("line", { "class": "grid", x1: M.l, x2: M.l + PW, y1: cy(c), y2: cy(c) }));
    g = svg("text", { "class": "tick", x: M.l - 4, y: cy(c) + 3, "text-anchor": "end" });
    g.textContent = (100 * c) + " %";
    curve.appendChild(g);
  });
  var step = niceStep(N);
  for (var k = 1; k <= N; k += (k === 1 && step > 1 ? step - 1 : step)) {
    g = svg("text", { "class": "tick", x: cx(k), y: M.t + PH + 13, "text-anchor": "middle" });
    g.textContent = String(k);
    curve.appendChild(g);
  }
  g = svg("text", { "class": "tick", x: M.l + PW / 2, y: CH - 3, "text-anchor": "middle" });
  g.textContent = "view";
  curve.appendChild(g);
  curve.appendChild(svg("line", { "class": "axis", x1: M.l, x2: M.l, y1: M.t, y2: M.t + PH }));
  curve.appendChild(svg("line", { "class": "axis", x1: M.l, x2: M.l + PW, y1: M.t + PH, y2: M.t + PH }));
  var target = D.episode.coverage_target;
  curve.appendChild(svg("line", { "class": "target", x1: M.l, x2: M.l + PW, y1: cy(target), y2: cy(target) }));
  var pts = V.map(function (v, i) { return cx(i + 1).toFixed(2) + "," + cy(v.coverage).toFixed(2); });
  curve.appendChild(svg("polyline", { "class": "cov", points: pts.join(" ") }));
  V.forEach(function (v, i) {
    if (v.fallback) curve.appendChild(svg("circle", { "class": "fb", cx: cx(i + 1), cy: cy(v.coverage), r: 3 }));
  });
  var now = svg("line", { "class": "now", y1: M.t, y2: M.t + PH });
  var dot = svg("circle", { "class": "marker", r: 4.5, id: "curve-marker" });
  curve.appendChild(now);
  curve.appendChild(dot);
  curveMarker = { line: now, dot: dot };
  var wHit = N > 1 ? PW / (N - 1) : PW;
  V.forEach(function (v, i) {
    var hit = svg("rect", { "class": "hit", x: cx(i + 1) - wHit / 2, y: M.t, width: wHit, height: PH });
    hit.addEventListener("mousemove", function (e) { showViewTip(i + 1, e); });
    hit.addEventListener("mouseleave", hideTip);
    hit.addEventListener("click", function () { setView(i + 1); });
    curve.appendChild(hit);
  });
}
function updateCurve(k) {
  var x = cx(k), y = cy(V[k - 1].coverage);
  curveMarker.line.setAttribute("x1", x);
  curveMarker.line.setAttribute("x2", x);
  curveMarker.dot.setAttribute("cx", x);
  curveMarker.dot.setAttribute("cy", y);
  curveMarker.dot.setAttribute("data-view", String(k));
}

// ---- tooltip ----------------------------------------------------------------------------

var tip = document.getElementById("tooltip");
function placeTip(e) {
  tip.hidden = false;
  var x = e.clientX + 14, y = e.clientY + 14, r = tip.getBoundingClientRect();
  if (x + r.width > window.innerWidth - 4) x = e.clientX - r.width - 10;
  if (y + r.height > window.innerHeight - 4) y = e.clientY - r.height - 10;
  tip.style.left = Math.max(2, x) + "px";
  tip.style.top = Math.max(2, y) + "px";
}
function showViewTip(k, e) {
  var v = V[k - 1];
  tip.textContent = "";
  tip.appendChild(el("b", null, "view " + k + ": coverage " + pct(v.coverage) + ", " +
                      v.new_cells + " new cells" + (v.fallback ? ", fallback" : "")));
  var t = diagTable(v.diagnostics, 8);
  if (t.total) {
    tip.appendChild(t.table);
    if (t.shown < t.total) tip.appendChild(el("div", { "class": "none" }, (t.total - t.shown) +
                                              " more: click to select the view"));
  } else {
    tip.appendChild(el("div", { "class": "none" }, "no planner diagnostics"));
  }
  placeTip(e);
}
function showCellTip(x, y, e) {
  var col = Math.floor(x / RES), row = Math.floor(y / RES);
  if (col < 0 || row < 0 || col >= COLS || row >= ROWS) { hideTip(); return; }
  var i = row * COLS + col, ka = knownAt[i], oa = observedAt[i], k = cur, state;
  if (ka === 0 || ka > k) state = "unknown" + (opt.truth.checked ? (truth[i] ? " (occupied)" : " (free)") : "");
  else state = finalCode[i] === CODE_OCC ? "occupied" : "free";
  tip.textContent = "";
  tip.appendChild(el("b", null, "cell (row " + row + ", col " + col + ") at x " + fmt(x, 4) + ", y " + fmt(y, 4)));
  var lines = [state, ka ? "known after view " + ka : "never known",
               oa ? "observed by view " + oa : "never observed"];
  lines.forEach(function (s) { tip.appendChild(el("div", null, s)); });
  placeTip(e);
}
function hideTip() { tip.hidden = true; }
function viewpointAt(sx, sy) {
  var best = 0, bestD = 81;
  for (var i = 0; i < cur; i++) {
    var v = V[i], p = toScreen(v.x, v.y), d = (p[0] - sx) * (p[0] - sx) + (p[1] - sy) * (p[1] - sy);
    if (d <= bestD) { bestD = d; best = i + 1; }
    if (v.planned && v.fallback && opt.planned.checked) {
      p = toScreen(v.planned[0], v.planned[1]);
      d = (p[0] - sx) * (p[0] - sx) + (p[1] - sy) * (p[1] - sy);
      if (d < bestD) { bestD = d; best = i + 1; }
    }
  }
  return best;
}

// ---- the side panel ---------------------------------------------------------------------

function setText(id, text) { document.getElementById(id).textContent = text; }
function updatePanel(k) {
  var v = V[k - 1], covEl = document.getElementById("coverage");
  setText("view-number", String(k));
  covEl.textContent = pct(v.coverage) + " (target " + pct(D.episode.coverage_target) + ")";
  covEl.setAttribute("data-coverage", String(v.coverage));
  covEl.setAttribute("data-cell-coverage", String(cellCoverage(k)));
  setText("new-cells", String(v.new_cells));
  setText("pose", fmt(v.x, 4) + ", " + fmt(v.y, 4) + ", " + fmt(v.theta, 4) + " rad");
  setText("path-length", fmt(v.path_length, 5) + " units");
  setText("step-length", fmt(v.step_length, 5) + " units");
  var fb = v.fallback ? "yes" : "no";
  if (v.planned && plannedMoved(v)) {
    fb += ": planned " + v.planned.map(function (q) { return fmt(q, 4); }).join(", ");
  }
  setText("fallback", fb);
  setText("plan-time", fmt(1000 * v.plan_time_s, 4) + " ms");
  setText("cell-counts", knownCum[k] + " / " + obsCum[k] + " of " + NCELL);
  setText("diag-title", "planner diagnostics (view " + k + ")");
  var box = document.getElementById("diag"), t = diagTable(v.diagnostics);
  box.textContent = "";
  if (t.total) box.appendChild(t.table);
  else box.appendChild(el("p", { "class": "none" }, k === 1 ?
    "none: view 1 is the start observation" : "the planner recorded no diagnostics"));
}

function setView(k) {
  k = Math.max(1, Math.min(N, Math.round(Number(k)) || 1));
  cur = k;
  slider.value = String(k);
  renderGrid(k);
  draw();
  updateCurve(k);
  updatePanel(k);
  try { history.replaceState(null, "", "#view=" + k); } catch (err) { /* file: in some browsers */ }
  return k;
}

// ---- playback and input -----------------------------------------------------------------

var playBtn = document.getElementById("play");
function pause() {
  if (playing !== null) clearInterval(playing);
  playing = null;
  playBtn.textContent = "play";
}
function play() {
  if (playing !== null) return;
  if (cur >= N) setView(1);
  var rate = Number(document.getElementById("speed").value) || 2;
  playBtn.textContent = "pause";
  playing = setInterval(function () {
    if (cur >= N) pause(); else setView(cur + 1);
  }, 1000 / rate);
}
function toggle() { if (playing === null) play(); else pause(); }

function wire() {
  slider.addEventListener("input", function () { setView(slider.value); });
  playBtn.addEventListener("click", toggle);
  document.getElementById("first").addEventListener("click", function () { pause(); setView(1); });
  document.getElementById("last").addEventListener("click", function () { pause(); setView(N); });
  document.getElementById("prev").addEventListener("click", function () { pause(); setView(cur - 1); });
  document.getElementById("next").addEventListener("click", function () { pause(); setView(cur + 1); });
  document.getElementById("speed").addEventListener("change", function () {
    if (playing !== null) { pause(); play(); }
  });
  document.getElementById("zoom-reset").addEventListener("click", function () { fitView(); draw(); });
  Object.keys(opt).forEach(function (name) {
    opt[name].addEventListener("change", function () { setView(cur); });
  });
  document.addEventListener("keydown", function (e) {
    var tag = (e.target && e.target.tagName) || "";
    if (tag === "SELECT" || (tag === "INPUT" && e.target.type !== "checkbox")) return;
    if (e.key === " ") { e.preventDefault(); toggle(); }
    else if (e.key === "ArrowRight") { pause(); setView(cur + 1); }
    else if (e.key === "ArrowLeft") { pause(); setView(cur - 1); }
    else if (e.key === "Home") { pause(); setView(1); }
    else if (e.key === "End") { pause(); setView(N); }
  });
  wireMap();
  window.addEventListener("resize", function () { draw(); });
}
function wireMap() {
  var drag = null;
  function local(e) {
    var r = canvas.getBoundingClientRect();
    return [e.clientX - r.left, e.clientY - r.top];
  }
  canvas.addEventListener("wheel", function (e) {
    e.preventDefault();
    var p = local(e), f = Math.exp(-e.deltaY * 0.0015);
    view.ox = p[0] - (p[0] - view.ox) * f;
    view.oy = p[1] - (p[1] - view.oy) * f;
    view.scale *= f;
    view.user = true;
    draw();
  }, { passive: false });
  canvas.addEventListener("mousedown", function (e) {
    drag = { x: e.clientX, y: e.clientY, moved: false };
  });
  window.addEventListener("mouseup", function (e) {
    if (drag && !drag.moved) {
      var p = local(e), k = viewpointAt(p[0], p[1]);
      if (k && e.target === canvas) { pause(); setView(k); }
    }
    drag = null;
    canvas.classList.remove("dragging");
  });
  canvas.addEventListener("mousemove", function (e) {
    if (drag) {
      var dx = e.clientX - drag.x, dy = e.clientY - drag.y;
      if (drag.moved || dx * dx + dy * dy > 9) {
        drag.moved = true;
        canvas.classList.add("dragging");
        view.ox += dx;
        view.oy += dy;
        view.user = true;
        drag.x = e.clientX;
        drag.y = e.clientY;
        hideTip();
        draw();
        return;
      }
    }
    var p = local(e), k = viewpointAt(p[0], p[1]);
    canvas.classList.toggle("pointing", k > 0);
    if (k) { showViewTip(k, e); return; }
    var w = toWorld(p[0], p[1]);
    if (w[0] >= 0 && w[1] >= 0 && w[0] < W && w[1] < H) showCellTip(w[0], w[1], e);
    else hideTip();
  });
  canvas.addEventListener("mouseleave", hideTip);
  canvas.addEventListener("dblclick", function () { fitView(); draw(); });
}

// ---- header -----------------------------------------------------------------------------

function header() {
  var E = D.episode, eff = E.efficiency;
  setText("summary", [
    (E.planner && E.planner.name) + ", seed " + E.seed,
    N + " views (budget " + E.max_views + ")",
    "final coverage " + pct(E.final_coverage) + " (target " + pct(E.coverage_target) + ")",
    "path " + fmt(E.total_path_length, 5) + " units" +
      (eff === null ? "" : " (" + fmt(eff, 4) + " %/unit)"),
    "terminated by " + E.terminated_by,
    "scene " + S.name + ": " + COLS + " \u00D7 " + ROWS + " cells of " + fmt(RES) + " units",
    "camera " + fmt(FOV * 180 / Math.PI, 4) + "\u00B0, range " + fmt(RANGE) + " units"
  ].join(" \u00B7 "));
  setText("view-count", String(N));
  slider.max = String(N);
  var warn = document.getElementById("warnings");
  var warnings = (D.warnings || []).slice();
  var off1 = [];
  for (var k = 1; k <= N; k++) {
    if (Math.abs(cellCoverage(k) - D.replayed_coverage[k - 1]) > 1e-9) off1.push(k);
  }
  if (off1.length) warnings.push("the decoded grid disagrees with the replay at view " + off1[0]);
  warnings.forEach(function (w) { warn.appendChild(el("li", null, w)); });
  var legend = document.getElementById("legend");
  [["#c8c8c8", "unknown"], ["#ffffff", "known free"], ["#d3eed3", "observed free"],
   ["#7ccd7c", "observed by this view"], ["#d62728", "known obstacle"],
   ["rgba(31,119,180,0.35)", "field of view"], ["#ff7f0e", "planned pose (fallback moved it)"]]
    .forEach(function (s) {
      var span = el("span"), i = el("i");
      i.style.background = s[0];
      span.appendChild(i);
      span.appendChild(document.createTextNode(s[1]));
      legend.appendChild(span);
    });
}

function initialView() {
  var m = /(?:^|[#&?])view=(\d+)/.exec(location.hash + "&" + location.search);
  return m ? Number(m[1]) : 1;
}

// ---- start-up -------------------------------------------------------------------------

header();
buildCurve();
wire();
setView(initialView());
api.setView = setView;
api.play = play;
api.pause = pause;
api.coverage = function (k) { return V[k - 1].coverage; };
api.cellCoverage = cellCoverage;
/* Where view k's viewpoint (or its planned pose) is drawn, in client coordinates. */
api.screenOf = function (k, planned) {
  var v = V[k - 1], r = canvas.getBoundingClientRect();
  var p = planned ? toScreen(v.planned[0], v.planned[1]) : toScreen(v.x, v.y);
  return { x: r.left + p[0], y: r.top + p[1] };
};
Object.defineProperty(api, "view", { get: function () { return cur; } });
api.ready = true;
api.readyMs = performance.now();
document.documentElement.setAttribute("data-ready", "true");
