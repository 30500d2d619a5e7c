// dragline viewer: draws a tracked run of a .loop model from the JSON in #dragline-data.
// Plain canvas 2D, no libraries and no network: the page must open anywhere, offline.
(function () {
  "use strict";
  var root = document.getElementById("dragline-viewer");
  var D = JSON.parse(document.getElementById("dragline-data").textContent);
  var N = D.t.length;
  var NP = D.points.length;
  var PALETTE = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#7f7f7f", "#bcbd22", "#ff7f0e"];
  var POINT = "#d9480f", LINK = "#495057", LOOP = "#1c7ed6", TRAIL = "rgba(112,72,232,0.75)";
  var KIND = { bound: "#e8590c", range: "#f59f00", singular: "#c92a2a", lost: "#c92a2a", jump: "#c92a2a", stop: "#c92a2a" };
  var state = { frame: 0, playing: false, speed: 1, labels: true, trails: D.trails.slice(), yaw: -0.6, pitch: 0.35, zoom: 1, last: null, clock: 0 };

  function el(tag, attrs, parent, text) {
    var e = document.createElement(tag);
    for (var k in attrs) e.setAttribute(k, attrs[k]);
    if (text !== undefined) e.textContent = text;
    if (parent) parent.appendChild(e);
    return e;
  }
  function fmt(v, d) { return v === null || v === undefined ? "-" : Number(v).toFixed(d); }
  function num(v) {
    if (v === null || !isFinite(v)) return "-";
    var a = Math.abs(v);
    return a !== 0 && (a < 1e-3 || a >= 1e5) ? v.toExponential(3) : v.toPrecision(5).replace(/\.?0+$/, "");
  }
  function tEnd() { return N ? D.t[N - 1] : D.t0; }
  function span() { return Math.max(D.t_end_requested - D.t0, 1e-12); }

  // ---- page structure -------------------------------------------------------------------
  var head = el("div", { class: "dv-head" }, root);
  el("h2", {}, head, D.name + (D.description ? ": " + D.description : ""));
  el("p", { class: "dv-file" }, head, D.file + " \u00b7 " + D.summary);
  var msg = el("div", { class: "dv-message", id: "dv-message" }, root);
  function note(cls, text) { el("p", { class: cls }, msg, text); }
  if (D.stopped !== null) {
    if (N <= 1) note("dv-stop", "The run stopped at its start, so there is no motion to show: " + D.stopped);
    else note("dv-stop", "The run stopped early at t = " + fmt(tEnd(), 4) + " s (of " + num(D.t_end_requested) + " s asked for): " + D.stopped + " The plots are greyed past the stop.");
  }
  if (D.every > 1) note("dv-note", "This run has " + D.steps + " steps; the page shows every " + D.every + "th step and the last (" + N + " frames).");
  D.warnings.forEach(function (w) { note("dv-warn", w); });
  if (!msg.childNodes.length) msg.style.display = "none";

  var ctl = el("div", { class: "dv-controls" }, root);
  var play = el("button", { id: "dv-play", type: "button", title: "Play or pause (Space)" }, ctl, "\u25b6 Play");
  var slider = el("input", { id: "dv-slider", type: "range", min: "0", max: String(Math.max(N - 1, 0)), step: "1", value: "0", "aria-label": "time" }, ctl);
  var tlabel = el("span", { id: "dv-time", class: "dv-time" }, ctl);
  var speedSel = el("select", { id: "dv-speed", title: "Playback speed (+ and -)" }, ctl);
  [0.1, 0.25, 0.5, 1, 2, 4, 10].forEach(function (s) { var o = el("option", { value: String(s) }, speedSel, s + "\u00d7"); if (s === 1) o.selected = true; });
  var labelBox = checkbox(ctl, "dv-labels", "labels (L)", true);
  var trailBox = checkbox(ctl, "dv-trails", "trails (T)", true);
  if (N <= 1) ctl.style.display = "none";
  var resetBtn = D.spatial ? el("button", { id: "dv-reset", type: "button", title: "Reset the 3D view (R)" }, ctl, "reset view") : null;
  function checkbox(parent, id, text, on) {
    var l = el("label", { class: "dv-check" }, parent);
    var c = el("input", { id: id, type: "checkbox" }, l);
    c.checked = on;
    l.appendChild(document.createTextNode(" " + text));
    return c;
  }

  var stage = el("div", { class: "dv-stage" + (D.spatial ? " dv-spatial" : "") }, root);
  var views = [];
  if (NP && N) {
    var mainBox = el("div", { class: "dv-view dv-main" }, stage);
    views.push(makeView(mainBox, "dv-main", D.spatial ? "3D (drag to orbit, wheel to zoom)" : "x-y plane", D.spatial ? "3d" : [0, 1]));
    if (D.spatial) {
      var side = el("div", { class: "dv-proj" }, stage);
      views.push(makeView(el("div", { class: "dv-view" }, side), "dv-top", "top (x-z, from above)", [0, 2]));
      views.push(makeView(el("div", { class: "dv-view" }, side), "dv-side", "side (x-y)", [0, 1]));
    }
  } else if (N) {
    el("p", { class: "dv-note" }, stage, "This model has no points to draw; its plots are below.");
  }
  var active = el("div", { class: "dv-active", id: "dv-active" }, root);
  if (NP && N) {
    var pick = el("details", { class: "dv-pick" }, root);
    el("summary", {}, pick, "Trails of points");
    D.points.forEach(function (p, i) {
      var c = checkbox(pick, "dv-trail-" + i, p.name, state.trails.indexOf(i) >= 0);
      c.addEventListener("change", function () {
        state.trails = D.points.map(function (_, k) { return k; }).filter(function (k) { return document.getElementById("dv-trail-" + k).checked; });
        draw();
      });
    });
  }
  var plotsBox = el("div", { class: "dv-plots" }, root);
  var plots = N ? D.groups.map(makePlot) : [];
  var evBox = el("div", { class: "dv-events" }, root);
  if (D.events.length) {
    el("h3", {}, evBox, "Events (click to go there)");
    var ul = el("ul", {}, evBox);
    D.events.forEach(function (e, k) {
      var li = el("li", { class: "dv-event", "data-k": String(k) }, ul);
      el("span", { class: "dv-kind", style: "background:" + (KIND[e.kind] || "#555") }, li, e.kind);
      li.appendChild(document.createTextNode(" t = " + fmt(e.t_start, 4) + " s: " + e.message));
      li.addEventListener("click", function () { setFrame(frameFrom(e.t_start)); });
    });
  }
  el("p", { class: "dv-help" }, root, "Keys: Space play/pause \u00b7 \u2190 \u2192 one step (Shift: 10) \u00b7 Home/End \u00b7 + \u2212 speed \u00b7 L labels \u00b7 T trails" + (D.spatial ? " \u00b7 R reset 3D view" : "") + ". Click a plot to go to that time.");

  // ---- geometry -------------------------------------------------------------------------
  function P(i, f) { var p = D.points[i]; return [p.x[f], p.y[f], p.z ? p.z[f] : 0]; }
  var box = (function () {
    var lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (var i = 0; i < NP; i++) for (var f = 0; f < N; f++) {
      var p = P(i, f);
      for (var c = 0; c < 3; c++) if (p[c] !== null && isFinite(p[c])) { lo[c] = Math.min(lo[c], p[c]); hi[c] = Math.max(hi[c], p[c]); }
    }
    for (c = 0; c < 3; c++) if (!isFinite(lo[c])) { lo[c] = 0; hi[c] = 0; }
    return { lo: lo, hi: hi, mid: [0, 1, 2].map(function (c) { return (lo[c] + hi[c]) / 2; }) };
  })();
  var radius = Math.max(Math.hypot(box.hi[0] - box.lo[0], box.hi[1] - box.lo[1], box.hi[2] - box.lo[2]) / 2, 1e-9);

  function makeView(parent, id, title, axes) {
    el("div", { class: "dv-caption" }, parent, title);
    var c = el("canvas", { id: id, class: "dv-canvas" }, parent);
    var v = { canvas: c, axes: axes, w: 0, h: 0 };
    if (axes === "3d") orbit(v);
    return v;
  }
  // a map world -> CSS pixels of the view's canvas, fixed for the whole run
  function mapper(v) {
    var m = 28, w = v.w, h = v.h;
    if (v.axes === "3d") {
      var cy = Math.cos(state.yaw), sy = Math.sin(state.yaw), cp = Math.cos(state.pitch), sp = Math.sin(state.pitch);
      var s = state.zoom * (Math.min(w, h) / 2 - m) / radius;
      return function (p) {
        var x = p[0] - box.mid[0], y = p[1] - box.mid[1], z = p[2] - box.mid[2];
        var x1 = cy * x + sy * z, z1 = -sy * x + cy * z;
        var y2 = cp * y - sp * z1;
        return [w / 2 + s * x1, h / 2 - s * y2];
      };
    }
    var a = v.axes[0], b = v.axes[1], down = b === 2; // the top view: z grows down the page
    var dx = Math.max(box.hi[a] - box.lo[a], 1e-9), dy = Math.max(box.hi[b] - box.lo[b], 1e-9);
    var s2 = Math.min((w - 2 * m) / dx, (h - 2 * m - 16) / dy);
    var ox = w / 2 - s2 * (box.lo[a] + box.hi[a]) / 2, oy = (h - 16) / 2;
    var my = (box.lo[b] + box.hi[b]) / 2;
    return function (p) { return [ox + s2 * p[a], oy + (down ? 1 : -1) * s2 * (p[b] - my)]; };
  }
  function scaleOf(v) { var f = mapper(v), a = f([0, 0, 0]), b = f([1, 0, 0]); return Math.hypot(b[0] - a[0], b[1] - a[1]); }

  function orbit(v) {
    var drag = null;
    v.canvas.addEventListener("mousedown", function (e) { drag = [e.clientX, e.clientY]; e.preventDefault(); });
    window.addEventListener("mouseup", function () { drag = null; });
    window.addEventListener("mousemove", function (e) {
      if (!drag) return;
      state.yaw += (e.clientX - drag[0]) * 0.01;
      state.pitch = Math.max(-1.5, Math.min(1.5, state.pitch + (e.clientY - drag[1]) * 0.01));
      drag = [e.clientX, e.clientY];
      draw();
    });
    v.canvas.addEventListener("wheel", function (e) {
      e.preventDefault();
      state.zoom = Math.max(0.2, Math.min(20, state.zoom * Math.exp(-e.deltaY * 0.0015)));
      draw();
    }, { passive: false });
  }

  function fit(c, w, h) {
    var r = window.devicePixelRatio || 1;
    if (c.width !== Math.round(w * r) || c.height !== Math.round(h * r)) {
      c.width = Math.round(w * r); c.height = Math.round(h * r);
      c.style.width = w + "px"; c.style.height = h + "px";
    }
    var g = c.getContext("2d");
    g.setTransform(r, 0, 0, r, 0, 0);
    return g;
  }

  function drawView(v) {
    var w = v.canvas.parentNode.clientWidth || 600;
    var h = v.axes === "3d" || !D.spatial ? Math.round(Math.min(w * 0.72, 520)) : Math.round(w * 0.62);
    v.w = w; v.h = h;
    var g = fit(v.canvas, w, h), f = mapper(v), fr = state.frame;
    g.fillStyle = "#fff"; g.fillRect(0, 0, w, h);
    if (v.axes === "3d") floor(g, f);
    if (trailBox.checked) state.trails.forEach(function (i) {
      g.strokeStyle = TRAIL; g.lineWidth = 1.5; g.beginPath();
      for (var k = 0; k <= fr; k++) { var q = f(P(i, k)); if (k) g.lineTo(q[0], q[1]); else g.moveTo(q[0], q[1]); }
      g.stroke();
    });
    var pts = [];
    for (var i = 0; i < NP; i++) pts.push(f(P(i, fr)));
    g.lineCap = "round";
    function seg(list, color, width) {
      g.strokeStyle = color; g.lineWidth = width;
      list.forEach(function (s) { g.beginPath(); g.moveTo(pts[s[0]][0], pts[s[0]][1]); g.lineTo(pts[s[1]][0], pts[s[1]][1]); g.stroke(); });
    }
    seg(D.segments, LINK, 2.2);
    seg(D.loops, LOOP, 2.2);
    if (labelBox.checked) {
      g.fillStyle = "#343a40"; g.font = "12px Helvetica, Arial, sans-serif";
      for (i = 0; i < NP; i++) g.fillText(D.points[i].name, pts[i][0] + 6, pts[i][1] - 6);
    }
    g.fillStyle = POINT;
    for (i = 0; i < NP; i++) { g.beginPath(); g.arc(pts[i][0], pts[i][1], 4, 0, 2 * Math.PI); g.fill(); }
    scaleBar(g, scaleOf(v), h);
  }
  function floor(g, f) {
    // the plane y = lowest point, with a 5x5 grid, and the axes at the box's corner
    var y = box.lo[1], x0 = box.mid[0] - radius, x1 = box.mid[0] + radius, z0 = box.mid[2] - radius, z1 = box.mid[2] + radius;
    g.strokeStyle = "#e9ecef"; g.lineWidth = 1;
    for (var k = 0; k <= 5; k++) {
      var a = x0 + (x1 - x0) * k / 5, b = z0 + (z1 - z0) * k / 5;
      line(g, f([a, y, z0]), f([a, y, z1])); line(g, f([x0, y, b]), f([x1, y, b]));
    }
    var o = [x0, y, z0], L = radius / 4;
    [["x", "#c92a2a", [L, 0, 0]], ["y", "#2f9e44", [0, L, 0]], ["z", "#1971c2", [0, 0, L]]].forEach(function (ax) {
      var p = f(o), q = f([o[0] + ax[2][0], o[1] + ax[2][1], o[2] + ax[2][2]]);
      g.strokeStyle = ax[1]; g.lineWidth = 1.5; line(g, p, q);
      g.fillStyle = ax[1]; g.font = "11px Helvetica, Arial, sans-serif"; g.fillText(ax[0], q[0] + 3, q[1] - 3);
    });
  }
  function line(g, p, q) { g.beginPath(); g.moveTo(p[0], p[1]); g.lineTo(q[0], q[1]); g.stroke(); }
  function scaleBar(g, s, h) {
    var len = Math.pow(10, Math.floor(Math.log10(120 / s)));
    if (len * s < 40) len *= 5; else if (len * s < 60) len *= 2;
    g.strokeStyle = "#212529"; g.lineWidth = 2;
    line(g, [12, h - 12], [12 + len * s, h - 12]);
    g.fillStyle = "#212529"; g.font = "11px Helvetica, Arial, sans-serif";
    g.fillText(num(len) + " m", 18 + len * s, h - 8);
  }

  // ---- plots ----------------------------------------------------------------------------
  function makePlot(grp) {
    var box = el("div", { class: "dv-plot" }, plotsBox);
    el("div", { class: "dv-caption" }, box, grp.title + (grp.unit ? " [" + grp.unit + "]" : "") + (grp.log ? " (log scale)" : ""));
    var c = el("canvas", { class: "dv-canvas dv-plot-canvas" }, box);
    var legend = el("div", { class: "dv-legend" }, box);
    var items = grp.series.map(function (s, k) {
      var it = el("span", { class: "dv-item" }, legend);
      el("i", { style: "background:" + PALETTE[k % PALETTE.length] }, it);
      return el("span", {}, it, s.name);
    });
    var lo = Infinity, hi = -Infinity;
    grp.series.forEach(function (s) { s.y.forEach(function (y) { if (y !== null && isFinite(y) && (!grp.log || y > 0)) { lo = Math.min(lo, y); hi = Math.max(hi, y); } }); });
    if (!isFinite(lo)) { lo = grp.log ? 1e-16 : 0; hi = grp.log ? 1 : 1; }
    if (grp.log) { lo = Math.log10(lo); hi = Math.log10(hi); }
    if (hi - lo < 1e-12 * Math.max(1, Math.abs(hi))) { lo -= 0.5; hi += 0.5; } else { var pad = 0.06 * (hi - lo); lo -= pad; hi += pad; }
    var p = { grp: grp, canvas: c, items: items, lo: lo, hi: hi, cache: null, w: 0 };
    c.addEventListener("click", function (e) {
      var r = c.getBoundingClientRect(), t = D.t0 + (e.clientX - r.left - 50) / (r.width - 62) * span();
      setFrame(frameAt(t));
    });
    return p;
  }
  // round values (1, 2 or 5 times a power of ten) across lo .. hi, about five of them
  function ticks(lo, hi, least) {
    var raw = (hi - lo) / 5, p = Math.pow(10, Math.floor(Math.log10(raw))), r = raw / p;
    var step = Math.max((r < 1.5 ? 1 : r < 3.5 ? 2 : r < 7.5 ? 5 : 10) * p, least), out = [];
    for (var v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) out.push(Math.abs(v) < 1e-12 * step ? 0 : v);
    return out;
  }
  function plotMap(p, w, h) {
    var L = 50, R = 12, T = 8, B = 22;
    return {
      x: function (t) { return L + (t - D.t0) / span() * (w - L - R); },
      y: function (v) { if (p.grp.log) v = v > 0 ? Math.log10(v) : NaN; return T + (p.hi - v) / (p.hi - p.lo) * (h - T - B); },
      L: L, R: R, T: T, B: B
    };
  }
  function renderPlot(p, w, h) {
    // the curves, axes and event markers: drawn once per size, then copied at every frame
    var r = window.devicePixelRatio || 1, off = document.createElement("canvas");
    off.width = Math.round(w * r); off.height = Math.round(h * r);
    var g = off.getContext("2d"); g.setTransform(r, 0, 0, r, 0, 0);
    var m = plotMap(p, w, h);
    g.fillStyle = "#fff"; g.fillRect(0, 0, w, h);
    g.font = "10px Helvetica, Arial, sans-serif"; g.strokeStyle = "#dee2e6"; g.fillStyle = "#495057"; g.lineWidth = 1;
    ticks(p.lo, p.hi, p.grp.log ? 1 : 0).forEach(function (v) {
      var y = m.y(p.grp.log ? Math.pow(10, v) : v);
      line(g, [m.L, y], [w - m.R, y]);
      g.fillText(p.grp.log ? "1e" + Math.round(v) : num(v), 2, y + 3);
    });
    ticks(D.t0, D.t0 + span(), 0).forEach(function (t, k, all) {
      var x = m.x(t);
      line(g, [x, m.T], [x, h - m.B]);
      g.fillText(num(t) + (k === all.length - 1 ? " s" : ""), x - 6, h - 8);
    });
    if (D.stopped !== null && tEnd() < D.t_end_requested) {
      g.fillStyle = "rgba(134,142,150,0.25)"; g.fillRect(m.x(tEnd()), m.T, w - m.R - m.x(tEnd()), h - m.T - m.B);
      g.fillStyle = "#868e96"; g.fillText("run stopped", m.x(tEnd()) + 4, m.T + 12);
    }
    D.events.forEach(function (e) {
      var c = KIND[e.kind] || "#555", x0 = m.x(e.t_start);
      if (e.t_end !== null || e.kind === "bound" || e.kind === "range") {
        var x1 = m.x(e.t_end !== null ? e.t_end : tEnd());
        g.fillStyle = c; g.globalAlpha = 0.12; g.fillRect(x0, m.T, Math.max(x1 - x0, 1), h - m.T - m.B); g.globalAlpha = 1;
      }
      g.strokeStyle = c; g.setLineDash([4, 3]); line(g, [x0, m.T], [x0, h - m.B]); g.setLineDash([]);
      g.fillStyle = c; g.beginPath(); g.moveTo(x0 - 5, m.T); g.lineTo(x0 + 5, m.T); g.lineTo(x0, m.T + 7); g.fill();
    });
    p.grp.series.forEach(function (s, k) {
      g.strokeStyle = PALETTE[k % PALETTE.length]; g.lineWidth = 1.4; g.beginPath();
      var pen = false;
      for (var i = 0; i < N; i++) {
        var y = s.y[i] === null ? NaN : m.y(s.y[i]);
        if (!isFinite(y)) { pen = false; continue; }
        if (pen) g.lineTo(m.x(D.t[i]), y); else g.moveTo(m.x(D.t[i]), y);
        pen = true;
      }
      g.stroke();
    });
    return off;
  }
  function drawPlot(p) {
    var w = p.canvas.parentNode.clientWidth || 600, h = 150;
    if (!p.cache || p.w !== w) { p.cache = renderPlot(p, w, h); p.w = w; }
    var g = fit(p.canvas, w, h), m = plotMap(p, w, h);
    g.setTransform(1, 0, 0, 1, 0, 0); g.drawImage(p.cache, 0, 0);
    var r = window.devicePixelRatio || 1; g.setTransform(r, 0, 0, r, 0, 0);
    var x = m.x(D.t[state.frame]);
    g.strokeStyle = "#212529"; g.lineWidth = 1.5; line(g, [x, m.T], [x, h - m.B]);
    p.grp.series.forEach(function (s, k) {
      var v = s.y[state.frame];
      p.items[k].textContent = s.name + " = " + num(v);
      if (v === null) return;
      var y = m.y(v);
      if (isFinite(y)) { g.fillStyle = PALETTE[k % PALETTE.length]; g.beginPath(); g.arc(x, y, 3, 0, 2 * Math.PI); g.fill(); }
    });
  }

  // ---- time -----------------------------------------------------------------------------
  function frameAt(t) {
    var lo = 0, hi = N - 1;
    if (N === 0) return 0;
    while (lo < hi) { var mid = (lo + hi + 1) >> 1; if (D.t[mid] <= t + 1e-12) lo = mid; else hi = mid - 1; }
    return lo;
  }
  // the first frame at or after t (the last frame past the end)
  function frameFrom(t) { var f = frameAt(t); return f < N - 1 && D.t[f] < t - 1e-12 ? f + 1 : f; }
  function setFrame(f) {
    state.frame = Math.max(0, Math.min(N - 1, f | 0));
    state.clock = N ? D.t[state.frame] : 0;
    draw();
  }
  function draw() {
    if (!N) return;
    slider.value = String(state.frame);
    tlabel.textContent = "t = " + fmt(D.t[state.frame], 3) + " s / " + fmt(tEnd(), 3) + " s";
    views.forEach(drawView);
    plots.forEach(drawPlot);
    var t = D.t[state.frame], now = D.events.filter(function (e) {
      var end = e.t_end !== null ? e.t_end : e.kind === "bound" || e.kind === "range" ? Infinity : e.t_start;
      return t >= e.t_start - 1e-12 && (t < end || (end === e.t_start && state.frame === N - 1));
    });
    active.textContent = "";
    now.forEach(function (e) { el("p", { class: "dv-now", style: "border-color:" + (KIND[e.kind] || "#555") }, active, e.message); });
    active.style.display = now.length ? "" : "none";
  }
  function setPlaying(on) {
    if (on && state.frame >= N - 1) setFrame(0);
    state.playing = on && N > 1;
    play.textContent = state.playing ? "\u275a\u275a Pause" : "\u25b6 Play";
    state.last = null;
    if (state.playing) requestAnimationFrame(tick);
  }
  function tick(now) {
    if (!state.playing) return;
    if (state.last !== null) {
      state.clock += (now - state.last) / 1000 * state.speed;
      var f = frameAt(state.clock);
      if (f !== state.frame) { state.frame = f; draw(); }
      if (state.clock >= tEnd()) { setPlaying(false); return; }
    }
    state.last = now;
    requestAnimationFrame(tick);
  }
  function bump(k) {
    var o = speedSel.options, i = speedSel.selectedIndex + k;
    if (i >= 0 && i < o.length) { speedSel.selectedIndex = i; state.speed = Number(o[i].value); }
  }

  play.addEventListener("click", function () { setPlaying(!state.playing); });
  slider.addEventListener("input", function () { setFrame(Number(slider.value)); });
  speedSel.addEventListener("change", function () { state.speed = Number(speedSel.value); });
  labelBox.addEventListener("change", draw);
  trailBox.addEventListener("change", draw);
  if (resetBtn) resetBtn.addEventListener("click", function () { state.yaw = -0.6; state.pitch = 0.35; state.zoom = 1; draw(); });
  document.addEventListener("keydown", function (e) {
    if (e.target && (e.target.tagName === "SELECT" || (e.target.tagName === "INPUT" && e.target.type !== "range" && e.target.type !== "checkbox"))) return;
    var step = e.shiftKey ? 10 : 1, k = e.key;
    if (k === " ") setPlaying(!state.playing);
    else if (k === "ArrowRight") setFrame(state.frame + step);
    else if (k === "ArrowLeft") setFrame(state.frame - step);
    else if (k === "Home") setFrame(0);
    else if (k === "End") setFrame(N - 1);
    else if (k === "+" || k === "=") bump(1);
    else if (k === "-") bump(-1);
    else if (k === "l" || k === "L") { labelBox.checked = !labelBox.checked; draw(); }
    else if (k === "t" || k === "T") { trailBox.checked = !trailBox.checked; draw(); }
    else if ((k === "r" || k === "R") && resetBtn) resetBtn.click();
    else return;
    e.preventDefault();
  });
  window.addEventListener("resize", draw);

  // what the browser test reads: the data, the frame, and where a point is drawn
  window.draglineViewer = {
    data: D,
    frame: function () { return state.frame; },
    setFrame: setFrame,
    view: function () { return { yaw: state.yaw, pitch: state.pitch, zoom: state.zoom }; },
    screen: function (id, i, f) {
      var v = views.filter(function (x) { return x.canvas.id === id; })[0];
      return v ? mapper(v)(P(i, f === undefined ? state.frame : f)) : null;
    }
  };
  setFrame(0);
})();
