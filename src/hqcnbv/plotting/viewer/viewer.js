/* hqcnbv episode viewer: the map as known after each view, the fields of view, the executed
   path, the planned poses the fallback moved, the coverage curve and each view's planner
   diagnostics. Reads the payload of hqcnbv.plotting.viewer.data.viewer_payload from the
   #episode-data element; loads nothing from the network. */
(function () {
  "use strict";

  var api = { ready: false, readyMs: null, error: null, n: 0 };
  window.hqcnbvViewer = api;

  // ---- data -------------------------------------------------------------------------------

  /* Inverse of hqcnbv.plotting.viewer.codec.encode_runs: base64 of LEB128 varint pairs
     (value, run length) -> a flat array of `size` cells, row-major, row 0 at the bottom. */
  function decodeRuns(text, size) {
    var bin = atob(text), out = new Uint32Array(size);
    var pos = 0, acc = 0, mult = 1, value = 0, haveValue = false;
    for (var i = 0; i < bin.length; i++) {
      var b = bin.charCodeAt(i);
      acc += (b & 0x7f) * mult;
      mult *= 128;
      if (b & 0x80) continue;
      if (!haveValue) {
        value = acc;
        haveValue = true;
      } else {
        if (pos + acc > size) throw new Error("grid data: runs exceed " + size + " cells");
        out.fill(value, pos, pos + acc);
        pos += acc;
        haveValue = false;
      }
      acc = 0;
      mult = 1;
    }
    if (pos !== size || haveValue || mult !== 1) {
      throw new Error("grid data: runs cover " + pos + " of " + size + " cells");
    }
    return out;
  }

  var D = JSON.parse(document.getElementById("episode-data").textContent);
  var S = D.scene, V = D.views, N = V.length, ROWS = S.rows, COLS = S.cols;
  var NCELL = ROWS * COLS, W = S.width, H = S.height, RES = S.resolution;
  var FOV = D.camera.fov, RANGE = D.camera.range;
  var truth = decodeRuns(D.grids.truth, NCELL);
  var knownAt = decodeRuns(D.grids.known_at, NCELL);
  var observedAt = decodeRuns(D.grids.observed_at, NCELL);
  var finalCode = decodeRuns(D.grids.final, NCELL);
  var CODE_FREE = 1, CODE_OCC = 2;
  api.n = N;

  /* Per-view cell counts, cumulated: cells known, cells observed, free cells observed. */
  var knownCum = new Float64Array(N + 1), obsCum = new Float64Array(N + 1);
  var obsFreeCum = new Float64Array(N + 1);
  (function countCells() {
    for (var i = 0; i < NCELL; i++) {
      var ka = knownAt[i], oa = observedAt[i];
      if (ka > 0 && ka <= N) knownCum[ka] += 1;
      if (oa > 0 && oa <= N) {
        obsCum[oa] += 1;
        if (!truth[i]) obsFreeCum[oa] += 1;
      }
    }
    for (var k = 1; k <= N; k++) {
      knownCum[k] += knownCum[k - 1];
      obsCum[k] += obsCum[k - 1];
      obsFreeCum[k] += obsFreeCum[k - 1];
    }
  })();
  var nFree = S.n_free;
  function cellCoverage(k) { return nFree > 0 ? obsFreeCum[k] / nFree : 0; }

  // ---- formatting -------------------------------------------------------------------------

  function fmt(x, digits) {
    if (x === null || x === undefined) return "\u2014";
    if (typeof x !== "number") return String(x);
    if (!isFinite(x)) return String(x);
    if (Number.isInteger(x)) return String(x);
    var a = Math.abs(x);
    if (a !== 0 && (a >= 1e6 || a < 1e-3)) return x.toExponential(digits ? digits - 1 : 4);
    return String(Number(x.toPrecision(digits || 6)));
  }
  function pct(x) { return (100 * x).toFixed(2) + " %"; }
  function el(tag, attrs, text) {
    var e = document.createElement(tag);
    if (attrs) for (var a in attrs) e.setAttribute(a, attrs[a]);
    if (text !== undefined) e.textContent = text;
    return e;
  }
  var SVGNS = "http://www.w3.org/2000/svg";
  function svg(tag, attrs) {
    var e = document.createElementNS(SVGNS, tag);
    for (var a in attrs) e.setAttribute(a, attrs[a]);
    return e;
  }

  // ---- diagnostics ------------------------------------------------------------------------

  var HIGHLIGHT = D.highlight || [];
  function isHighlighted(path) {
    var last = path.split(".").pop();
    return HIGHLIGHT.indexOf(path) >= 0 || HIGHLIGHT.indexOf(last) >= 0;
  }
  function flatten(obj, prefix, out, depth) {
    Object.keys(obj).forEach(function (key) {
      var v = obj[key], path = prefix ? prefix + "." + key : key;
      if (v && typeof v === "object" && !Array.isArray(v) && depth < 4 &&
          Object.keys(v).length) {
        flatten(v, path, out, depth + 1);
      } else {
        out.push([path, v]);
      }
    });
    return out;
  }
  /* Rows of a view's diagnostics: highlighted keys first, then the rest in record order. */
  function diagRows(diag) {
    var rows = flatten(diag || {}, "", [], 0);
    var hl = rows.filter(function (r) { return isHighlighted(r[0]); });
    var rest = rows.filter(function (r) { return !isHighlighted(r[0]); });
    return { hl: hl, rest: rest };
  }
  function isNumbers(v) {
    return Array.isArray(v) && v.length > 0 && v.every(function (x) {
      return typeof x === "number";
    });
  }
  function sparkline(values) {
    var w = 120, h = 22, lo = Math.min.apply(null, values), hi = Math.max.apply(null, values);
    var span = hi - lo || 1, pts = [];
    values.forEach(function (v, i) {
      var x = values.length > 1 ? (i / (values.length - 1)) * (w - 2) + 1 : w / 2;
      pts.push(x.toFixed(1) + "," + (h - 1 - ((v - lo) / span) * (h - 2)).toFixed(1));
    });
    var s = svg("svg", { "class": "spark", width: w, height: h, viewBox: "0 0 " + w + " " + h });
    s.appendChild(svg("polyline", { points: pts.join(" ") }));
    return s;
  }
  function valueCell(v, compact) {
    var td = el("td");
    if (v === null || v === undefined) {
      td.appendChild(el("span", { "class": "none" }, "\u2014"));
    } else if (typeof v === "number" || typeof v === "boolean" || typeof v === "string") {
      td.textContent = typeof v === "number" ? fmt(v) : String(v);
    } else if (isNumbers(v) && v.length <= 8) {
      td.textContent = "[" + v.map(function (x) { return fmt(x, 4); }).join(", ") + "]";
    } else if (isNumbers(v)) {
      if (!compact) td.appendChild(sparkline(v));
      var lo = Math.min.apply(null, v), hi = Math.max.apply(null, v);
      td.appendChild(document.createTextNode(
        v.length + " values: first " + fmt(v[0], 4) + ", last " + fmt(v[v.length - 1], 4) +
        ", min " + fmt(lo, 4) + ", max " + fmt(hi, 4)));
    } else {
      var kind = Array.isArray(v) ? "list of " + v.length : "mapping of " +
        Object.keys(v).length;
      if (compact) {
        td.textContent = kind;
      } else {
        var det = el("details");
        det.appendChild(el("summary", null, kind));
        det.appendChild(el("pre", null, JSON.stringify(v)));
        td.appendChild(det);
      }
    }
    return td;
  }
  /* The diagnostics table; `limit` rows at most (compact, for the tooltip) or all. */
  function diagTable(diag, limit) {
    var rows = diagRows(diag), table = el("table"), body = el("tbody"), n = 0;
    var all = rows.hl.concat(rows.rest.filter(function (r) {
      return limit === undefined || !(r[1] && typeof r[1] === "object");
    }));
    all.forEach(function (r) {
      if (limit !== undefined && n >= limit) return;
      var tr = el("tr", isHighlighted(r[0]) ? { "class": "hl" } : null);
      tr.appendChild(el("th", null, r[0]));
      tr.appendChild(valueCell(r[1], limit !== undefined));
      body.appendChild(tr);
      n += 1;
    });
    table.appendChild(body);
    return { table: table, shown: n, total: rows.hl.length + rows.rest.length };
  }

  // ---- state ------------------------------------------------------------------------------

  var cur = 1, playing = null;
  var canvas = document.getElementById("map"), ctx = canvas.getContext("2d");
  var slider = document.getElementById("slider");
  var opt = {
    fovs: document.getElementById("opt-fovs"), path: document.getElementById("opt-path"),
    planned: document.getElementById("opt-planned"), truth: document.getElementById("opt-truth"),
    labels: document.getElementById("opt-labels")
  };

  // ---- the grid image ---------------------------------------------------------------------

  function rgb(hex, alpha) {
    var n = parseInt(hex.slice(1), 16), a = alpha === undefined ? 255 : alpha;
    return ((a << 24) | ((n & 0xff) << 16) | (n & 0xff00) | ((n >> 16) & 0xff)) >>> 0;
  }
  var C = {
    unknown: rgb("#c8c8c8"), unknownFree: rgb("#e2e2e2"), unknownOcc: rgb("#e8b4b4"),
    free: rgb("#ffffff"), seen: rgb("#d3eed3"), seenNow: rgb("#7ccd7c"),
    occ: rgb("#d62728"), occNow: rgb("#8b1515")
  };
  var off = document.createElement("canvas");
  off.width = COLS;
  off.height = ROWS;
  var offCtx = off.getContext("2d"), image = offCtx.createImageData(COLS, ROWS);
  var pixels = new Uint32Array(image.data.buffer);
  var littleEndian = new Uint8Array(new Uint32Array([1]).buffer)[0] === 1;

  function cellColour(i, k, showTruth) {
    var ka = knownAt[i];
    if (ka === 0 || ka > k) {
      if (!showTruth) return C.unknown;
      return truth[i] ? C.unknownOcc : C.unknownFree;
    }
    var oa = observedAt[i], seen = oa > 0 && oa <= k;
    if (finalCode[i] === CODE_OCC) return seen && oa === k ? C.occNow : C.occ;
    if (!seen) return C.free;
    return oa === k ? C.seenNow : C.seen;
  }
  function renderGrid(k) {
    var showTruth = opt.truth.checked;
    for (var r = 0; r < ROWS; r++) {
      var src = r * COLS, dst = (ROWS - 1 - r) * COLS;
      for (var c = 0; c < COLS; c++) pixels[dst + c] = cellColour(src + c, k, showTruth);
    }
    if (!littleEndian) {
      for (var j = 0; j < pixels.length; j++) {
        var p = pixels[j];
        pixels[j] = (((p & 0xff) << 24) | ((p & 0xff00) << 8) | ((p >>> 8) & 0xff00) |
                     (p >>> 24)) >>> 0;
      }
    }
    offCtx.putImageData(image, 0, 0);
  }

  // ---- the map view (pan and zoom) --------------------------------------------------------

  var view = { scale: 1, ox: 0, oy: 0, user: false }, cssW = 0, cssH = 0;
  function fitView() {
    var s = 0.97 * Math.min(cssW / W, cssH / H);
    view.scale = s;
    view.ox = (cssW - W * s) / 2;
    view.oy = (cssH - H * s) / 2;
    view.user = false;
  }
  function toScreen(x, y) { return [view.ox + x * view.scale, view.oy + (H - y) * view.scale]; }
  function toWorld(sx, sy) { return [(sx - view.ox) / view.scale, H - (sy - view.oy) / view.scale]; }
  function resize() {
    var dpr = window.devicePixelRatio || 1;
    var w = canvas.clientWidth, h = canvas.clientHeight;
    if (w !== cssW || h !== cssH) {
      cssW = w;
      cssH = h;
      canvas.width = Math.max(1, Math.round(w * dpr));
      canvas.height = Math.max(1, Math.round(h * dpr));
      if (!view.user) fitView();
    }
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  }

  // ---- drawing ----------------------------------------------------------------------------

  function wedge(v, fill, stroke, width) {
    var p = toScreen(v.x, v.y), r = RANGE * view.scale;
    ctx.beginPath();
    ctx.moveTo(p[0], p[1]);
    ctx.arc(p[0], p[1], r, -v.theta - FOV / 2, -v.theta + FOV / 2);
    ctx.closePath();
    ctx.fillStyle = fill;
    ctx.fill();
    ctx.lineWidth = width;
    ctx.strokeStyle = stroke;
    ctx.stroke();
  }
  function polyline(points, colour, width, dash) {
    if (points.length < 2) return;
    ctx.beginPath();
    points.forEach(function (q, i) {
      var p = toScreen(q[0], q[1]);
      if (i) ctx.lineTo(p[0], p[1]); else ctx.moveTo(p[0], p[1]);
    });
    ctx.setLineDash(dash || []);
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.stroke();
    ctx.setLineDash([]);
  }
  function heading(x, y, theta, length, colour, width) {
    var p = toScreen(x, y);
    ctx.beginPath();
    ctx.moveTo(p[0], p[1]);
    ctx.lineTo(p[0] + length * Math.cos(theta), p[1] - length * Math.sin(theta));
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.stroke();
  }
  function plannedMoved(v) {
    return v.planned && (Math.abs(v.planned[0] - v.x) > 1e-9 ||
                         Math.abs(v.planned[1] - v.y) > 1e-9 ||
                         Math.abs(v.planned[2] - v.theta) > 1e-9);
  }
  function drawPlanned(v, strong) {
    var q = v.planned, p = toScreen(q[0], q[1]), s = strong ? 6 : 4.5;
    polyline([[q[0], q[1]], [v.x, v.y]], "#ff7f0e", strong ? 1.6 : 1.1, [4, 3]);
    heading(q[0], q[1], q[2], 12, "#ff7f0e", 1.4);
    ctx.beginPath();
    ctx.moveTo(p[0], p[1] - s);
    ctx.lineTo(p[0] + s, p[1]);
    ctx.lineTo(p[0], p[1] + s);
    ctx.lineTo(p[0] - s, p[1]);
    ctx.closePath();
    ctx.fillStyle = "#ffffff";
    ctx.fill();
    ctx.strokeStyle = "#ff7f0e";
    ctx.lineWidth = 2;
    ctx.stroke();
  }
  function draw() {
    resize();
    var k = cur, sw = W * view.scale, sh = H * view.scale;
    ctx.clearRect(0, 0, cssW, cssH);
    ctx.fillStyle = "#f3f3f3";
    ctx.fillRect(0, 0, cssW, cssH);
    ctx.imageSmoothingEnabled = false;
    ctx.drawImage(off, view.ox, view.oy, sw, sh);
    ctx.save();
    ctx.beginPath();
    ctx.rect(view.ox, view.oy, sw, sh);
    ctx.clip();
    for (var i = 0; i < k - 1; i++) {
      if (opt.fovs.checked) wedge(V[i], "rgba(31,119,180,0.06)", "rgba(31,119,180,0.30)", 0.6);
    }
    wedge(V[k - 1], "rgba(31,119,180,0.22)", "rgba(31,119,180,0.95)", 1.4);
    if (opt.path.checked) {
      for (var j = 0; j < k; j++) {
        polyline(V[j].path, j === k - 1 ? "#0b3d91" : "#222222", j === k - 1 ? 2.6 : 1.2);
      }
    }
    if (opt.planned.checked) {
      for (var f = 0; f < k; f++) if (V[f].fallback && V[f].planned) drawPlanned(V[f], f === k - 1);
    }
    if (plannedMoved(V[k - 1]) && !(opt.planned.checked && V[k - 1].fallback)) {
      drawPlanned(V[k - 1], true);
    }
    ctx.restore();
    ctx.strokeStyle = "#000000";
    ctx.lineWidth = 1.5;
    ctx.strokeRect(view.ox, view.oy, sw, sh);
    drawViewpoints(k);
  }
  function drawViewpoints(k) {
    ctx.font = "11px system-ui, sans-serif";
    for (var i = 0; i < k; i++) {
      var v = V[i], p = toScreen(v.x, v.y), last = i === k - 1;
      ctx.beginPath();
      if (i === 0) ctx.rect(p[0] - 4, p[1] - 4, 8, 8);
      else ctx.arc(p[0], p[1], last ? 5.5 : 3.8, 0, 2 * Math.PI);
      ctx.fillStyle = i === 0 ? "#000000" : "#1f77b4";
      ctx.fill();
      ctx.lineWidth = v.fallback ? 2 : 1;
      ctx.strokeStyle = v.fallback ? "#ff7f0e" : "#ffffff";
      ctx.stroke();
      if (opt.labels.checked) {
        ctx.fillStyle = "#000000";
        ctx.fillText(String(i + 1), p[0] + 6, p[1] - 6);
      }
    }
    var c = V[k - 1];
    heading(c.x, c.y, c.theta, 18, "#000000", 2);
  }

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

  try {
    header();
    buildCurve();
    wire();
    setView(initialView());
    api.setView = setView;
    api.play = play;
    api.pause = pause;
    api.coverage = function (k) { return V[k - 1].coverage; };
    api.cellCoverage = cellCoverage;
    Object.defineProperty(api, "view", { get: function () { return cur; } });
    api.ready = true;
    api.readyMs = performance.now();
    document.documentElement.setAttribute("data-ready", "true");
  } catch (err) {
    api.error = String(err && err.message || err);
    var w = document.getElementById("warnings");
    w.appendChild(el("li", null, "the viewer failed: " + api.error));
    throw err;
  }
})();
