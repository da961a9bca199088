/* hqcnbv episode viewer, part 1 of 3: the payload (read from #episode-data and decoded),
   per-view cell counts, number formatting and the diagnostics table. The three parts run in
   order in one function scope (template.html); the page loads nothing from the network. */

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
/* The rank of a diagnostics key in the highlight list (by its dotted path or its last key);
   -1 if it is not highlighted. */
function highlightRank(path) {
  var whole = HIGHLIGHT.indexOf(path), last = HIGHLIGHT.indexOf(path.split(".").pop());
  return whole >= 0 ? whole : last;
}
function isHighlighted(path) { return highlightRank(path) >= 0; }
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
/* Rows of a view's diagnostics: the highlighted keys first, in the order of the highlight
   list (record order among equals), then the rest in record order. */
function diagRows(diag) {
  var rows = flatten(diag || {}, "", [], 0);
  var hl = rows.map(function (r, i) { return [highlightRank(r[0]), i, r]; })
    .filter(function (t) { return t[0] >= 0; })
    .sort(function (a, b) { return a[0] - b[0] || a[1] - b[1]; })
    .map(function (t) { return t[2]; });
  var rest = rows.filter(function (r) { return !isHighlighted(r[0]); });
  return { hl: hl, rest: rest };
}
function isNumbers(v) {
  return Array.isArray(v) && v.length > 0 && v.every(function (x) {
    return typeof x === "number";
  });
}
/* [min, max] of a list of numbers, by a loop: Math.min.apply / spreading passes every value
   as an argument and overflows the call stack from about 10^5 values. */
function extent(values) {
  var lo = Infinity, hi = -Infinity;
  for (var i = 0; i < values.length; i++) {
    if (values[i] < lo) lo = values[i];
    if (values[i] > hi) hi = values[i];
  }
  return [lo, hi];
}
function sparkline(values) {
  var w = 120, h = 22, ext = extent(values), lo = ext[0], hi = ext[1];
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
    var ext = extent(v), lo = ext[0], hi = ext[1];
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
