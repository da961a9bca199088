/* hqcnbv episode viewer, part 2 of 3: the map after a view (the grid image), pan and zoom,
   and the drawing of fields of view, the executed path, planned poses and viewpoints. */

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
/* The area, widened to the planned poses (at most one area size beyond each side). */
var bounds = (function () {
  var b = [0, 0, W, H], m = Math.max(W, H);
  V.forEach(function (v) {
    if (!v.planned) return;
    b[0] = Math.min(b[0], Math.max(v.planned[0], -m));
    b[1] = Math.min(b[1], Math.max(v.planned[1], -m));
    b[2] = Math.max(b[2], Math.min(v.planned[0], W + m));
    b[3] = Math.max(b[3], Math.min(v.planned[1], H + m));
  });
  return b;
})();
function fitView() {
  var bw = bounds[2] - bounds[0], bh = bounds[3] - bounds[1];
  var s = 0.97 * Math.min(cssW / bw, cssH / bh);
  view.scale = s;
  view.ox = (cssW - bw * s) / 2 - bounds[0] * s;
  view.oy = (cssH - bh * s) / 2 - (H - bounds[3]) * s;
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
// A team's robot draws its path and viewpoints in its own colour; each start is a square.
function robotColour(i, single) {
  return D.team ? D.team.colours[D.team.robot[i] % D.team.colours.length] : single;
}
function isStart(i) { return D.team ? D.team.start[i] : i === 0; }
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
      polyline(V[j].path, robotColour(j, j === k - 1 ? "#0b3d91" : "#222222"),
               j === k - 1 ? 2.6 : 1.2);
    }
  }
  ctx.restore();
  ctx.strokeStyle = "#000000";
  ctx.lineWidth = 1.5;
  ctx.strokeRect(view.ox, view.oy, sw, sh);
  // Planned poses may lie outside the area: drawn unclipped.
  if (opt.planned.checked) {
    for (var f = 0; f < k; f++) if (V[f].fallback && V[f].planned) drawPlanned(V[f], f === k - 1);
  }
  if (plannedMoved(V[k - 1]) && !(opt.planned.checked && V[k - 1].fallback)) {
    drawPlanned(V[k - 1], true);
  }
  drawViewpoints(k);
}
function drawViewpoints(k) {
  ctx.font = "11px system-ui, sans-serif";
  for (var i = 0; i < k; i++) {
    var v = V[i], p = toScreen(v.x, v.y), last = i === k - 1;
    ctx.beginPath();
    if (isStart(i)) ctx.rect(p[0] - 4, p[1] - 4, 8, 8);
    else ctx.arc(p[0], p[1], last ? 5.5 : 3.8, 0, 2 * Math.PI);
    ctx.fillStyle = robotColour(i, i === 0 ? "#000000" : "#1f77b4");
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
