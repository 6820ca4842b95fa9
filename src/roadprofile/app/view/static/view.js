/* The interactive viewer of road profiles (roadprofile view): uPlot panels on one distance
 * axis, drawn from the min/max pyramid the page carries (roadprofile.app.view.pack).
 * Every string of the data (titles, channel names, paths) is put in the page as text
 * (textContent), never as markup. */
(function () {
  "use strict";
  const holder = document.getElementById("rp-data");
  const D = JSON.parse(holder.textContent);
  if (D.kind !== "profile") return;
  holder.remove();  // eleven megabytes of text the page no longer needs
  const U = D.units;
  const XF = U.distance_factor;
  const api = (window.rpView = { ready: false, redraws: [], lastRedrawMs: null, marks: { parsed: performance.now() } });

  // -- small helpers ------------------------------------------------------------------------
  function el(tag, attrs, text) {
    const e = document.createElement(tag);
    for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined && text !== null) e.textContent = String(text);
    return e;
  }
  function bytes(b64) {
    const s = atob(b64);
    const a = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) a[i] = s.charCodeAt(i);
    return a.buffer;
  }
  const f32 = (b) => new Float32Array(bytes(b));
  function scaled(b, step) {  // uint16 multiples of step; 65535: no value
    const c = new Uint16Array(bytes(b)), out = new Float32Array(c.length);
    for (let i = 0; i < c.length; i++) out[i] = c[i] === 65535 ? NaN : c[i] * step;
    return out;
  }
  const u32 = (b) => new Uint32Array(bytes(b));
  function lowerBound(a, v) {
    let lo = 0, hi = a.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (a[mid] < v) lo = mid + 1; else hi = mid;
    }
    return lo;
  }
  const fmt = (v, digits) => (v === null || !isFinite(v) ? "–" : v.toFixed(digits));
  const dist = (m) => fmt(m * XF, XF === 1 ? 2 : 2) + " " + U.distance;

  function decode(g) {
    const y = g.scale ? (b) => scaled(b, g.scale) : f32;
    return {
      start: g.start, dx: g.dx, n: g.n, names: g.names, offsets: g.offsets,
      raw: g.raw ? g.raw.map(y) : null,
      levels: g.levels.map((l) => ({ bin: l.bin, idx: u32(l.idx), y: l.y.map(y) })),
    };
  }
  const colour = {};
  D.series.forEach((s) => (colour[s.name] = s.colour));
  const elevation = D.elevation.map(decode);
  const continuous = D.continuous.map(decode);
  const segments = D.segments;
  api.marks.decoded = performance.now();
  // the stretches, from their compact rows [kind code, track index, start, end, detail]
  const stretches = D.stretches.map((r) => ({
    kind: D.stretch_kinds[r[0]], track: D.series[r[1]].name, start: r[2], end: r[3], detail: r[4],
  }));
  let longest = 0;
  for (const s of stretches) longest = Math.max(longest, s.end - s.start);
  let lo = Infinity, hi = -Infinity;
  for (const g of elevation) {
    lo = Math.min(lo, g.start);
    hi = Math.max(hi, g.start + (g.n - 1) * g.dx);
  }
  const finestDx = Math.min(...elevation.map((g) => g.dx));
  const MIN_WINDOW = Math.max(4 * finestDx, 0.5);

  // -- the state, and the URL fragment that holds it ----------------------------------------
  const S = { x0: lo, x1: hi, hidden: new Set(), panels: new Set() };
  function readHash() {
    const p = new URLSearchParams(location.hash.replace(/^#/, ""));
    S.hidden.clear();
    S.panels.clear();
    const r = (p.get("range") || "").split(",").map(Number);
    if (r.length === 2 && r.every(isFinite) && r[1] > r[0]) { S.x0 = r[0]; S.x1 = r[1]; }
    for (const n of (p.get("hide") || "").split("|")) if (n) S.hidden.add(n);
    for (const n of (p.get("off") || "").split(",")) if (n) S.panels.add(n);
  }
  readHash();
  let hashTimer = null;
  function writeHash() {
    clearTimeout(hashTimer);
    hashTimer = setTimeout(() => {
      const p = new URLSearchParams();
      p.set("range", S.x0.toFixed(3) + "," + S.x1.toFixed(3));
      if (S.hidden.size) p.set("hide", [...S.hidden].join("|"));
      if (S.panels.size) p.set("off", [...S.panels].join(","));
      history.replaceState(null, "", "#" + p.toString());
    }, 100);
  }

  // -- the data a panel draws for the current range -----------------------------------------
  function slice(g, x0, x1, width) {
    const i0 = Math.max(0, Math.floor((x0 - g.start) / g.dx) - 1);
    const i1 = Math.min(g.n - 1, Math.ceil((x1 - g.start) / g.dx) + 1);
    const m = i1 - i0 + 1;
    let level = null;
    // the widest bins that still give a bin per pixel column: each keeps its first, lowest,
    // highest and last sample (M4), so every column's stroke reaches its extremes
    for (const l of g.levels) if (m / l.bin >= width) level = l;
    if (!level && !g.raw) level = g.levels[0] || null;
    let a = i0, b = i1 + 1;
    if (level) {
      a = Math.max(0, lowerBound(level.idx, i0) - 1);
      b = Math.min(level.idx.length, lowerBound(level.idx, i1 + 1) + 1);
    }
    const k = Math.max(b - a, 0);
    const xs = new Float64Array(k);
    const out = [xs];
    const ys = level ? level.y : g.raw;
    for (let s = 0; s < ys.length; s++) {
      const y = new Float64Array(k), src = ys[s], off = g.offsets[s], f = g.yf;
      let gaps = false;
      for (let j = 0; j < k; j++) {
        const v = src[a + j];
        if (v !== v) gaps = true;
        y[j] = (v + off) * f;
      }
      // a gap (NaN: a track shorter than the others) as null, which uPlot leaves undrawn
      out.push(gaps ? Array.from(y, (v) => (v === v ? v : null)) : y);
    }
    for (let j = 0; j < k; j++) xs[j] = (g.start + (level ? level.idx[a + j] : a + j) * g.dx) * XF;
    return out;
  }
  function valueAt(g, s, x) {
    const i = Math.round((x - g.start) / g.dx);
    if (i < 0 || i >= g.n) return null;
    let v;
    if (g.raw) v = g.raw[s][i];
    else {
      const l = g.levels[0];
      const j = Math.min(l.idx.length - 1, lowerBound(l.idx, i));
      v = l.y[s][j];
    }
    return isFinite(v) ? (v + g.offsets[s]) * g.yf : null;
  }

  // -- the page -------------------------------------------------------------------------------
  const root = document.getElementById("rp-view");
  const controls = el("div", { class: "controls" });
  const readout = el("table", { class: "readout", id: "rp-readout" });
  const panelsDiv = el("div", { class: "panels" });
  const side = el("div", { class: "side" });
  root.append(controls, readout, panelsDiv, side);
  readout.append(el("tr", {}, ""));
  readout.firstChild.append(el("td", { class: "hint" }, "readout: move the cursor over a panel"));
  if (D.decimated) root.insertBefore(el("p", { class: "decimated", id: "rp-decimated" }, D.decimated), controls);

  const PANELS = { elevation: "Elevation", iri: "IRI per segment", continuous: "Continuous IRI", stretches: "Stretches" };
  const toggles = el("div", { class: "toggles" });
  controls.append(toggles);
  function toggle(label, checked, onChange, data) {
    const lab = el("label", data);
    const box = el("input", { type: "checkbox" });
    box.checked = checked;
    box.addEventListener("change", () => onChange(box.checked));
    lab.append(box, document.createTextNode(" " + label));
    toggles.append(lab);
    return box;
  }
  const rangeText = el("span", { class: "range", id: "rp-range" });
  const reset = el("button", { type: "button", id: "rp-reset" }, "whole run");
  reset.addEventListener("click", () => setRange(lo, hi));
  controls.append(rangeText, reset, el("span", { class: "help" },
    "wheel: zoom · drag: zoom to a box · shift+drag or ←/→: pan · ↑/↓: zoom · double-click: whole run"));

  // -- uPlot panels ---------------------------------------------------------------------------
  const plots = [];
  const AXIS = 72;
  // a generic family: looking up system-ui's fallbacks costs the first frame a lot
  const FONT = "12px sans-serif", LABEL_FONT = "bold 12px sans-serif";
  function width() { return Math.max(300, panelsDiv.clientWidth - 4); }
  let cursorX = null;
  let panning = null;
  let selectLock = false;

  const SHADES = { localized: "rgba(255,152,0,0.28)", bump: "rgba(198,40,40,0.35)", gap: "rgba(110,110,110,0.30)", exclusion: "rgba(33,150,243,0.22)" };
  function shade(u) {
    // one path per kind, over the stretches in range only (sorted by start)
    if (S.panels.has("stretches")) return;
    const top = u.bbox.top, h = u.bbox.height, paths = {};
    let i = Math.max(0, lowerBoundBy(stretches, S.x0 - longest));
    for (; i < stretches.length && stretches[i].start <= S.x1; i++) {
      const s = stretches[i];
      if (S.hidden.has(s.track) || s.end < S.x0) continue;
      const a = u.valToPos(s.start * XF, "x", true), b = u.valToPos(s.end * XF, "x", true);
      (paths[s.kind] || (paths[s.kind] = new Path2D())).rect(a, top, Math.max(b - a, 1), h);
    }
    const ctx = u.ctx;
    ctx.save();
    clip(u, ctx);
    for (const k in paths) { ctx.fillStyle = SHADES[k]; ctx.fill(paths[k]); }
    ctx.restore();
  }
  function clip(u, ctx) {  // draw inside the plotting area only
    const b = u.bbox;
    ctx.beginPath();
    ctx.rect(b.left, b.top, b.width, b.height);
    ctx.clip();
  }
  function lowerBoundBy(a, v) {
    let lo = 0, hi = a.length;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (a[mid].start < v) lo = mid + 1; else hi = mid;
    }
    return lo;
  }
  function hooks(extra) {
    return Object.assign({
      drawClear: [shade],
      setSelect: [(u) => {
        // the synced panels repeat the selection: the first of them zooms, once
        const s = u.select;
        if (selectLock) return;
        selectLock = true;
        setTimeout(() => (selectLock = false), 0);
        for (const p of all) if (p.u !== u) p.u.setSelect({ left: 0, top: 0, width: 0, height: 0 }, false);
        if (s.width > 4 && !panning) {
          const a = u.posToVal(s.left, "x") / XF, b = u.posToVal(s.left + s.width, "x") / XF;
          setRange(a, b);
        }
        u.setSelect({ left: 0, top: 0, width: 0, height: 0 }, false);
      }],
      setCursor: [(u) => {
        const l = u.cursor.left;
        if (l === null || l < 0) return;
        const x = u.posToVal(l, "x") / XF;
        if (x !== cursorX) { cursorX = x; showReadout(x); }
      }],
    }, extra || {});
  }
  function makePlot(title, ylabel, height, series, extraHooks, yRange) {
    const box = el("div", { class: "panel" });
    const opts = {
      width: width(), height,
      title,
      legend: { show: false },
      scales: { x: { time: false, auto: false }, y: yRange ? { range: yRange } : { auto: true } },
      cursor: {
        sync: { key: "rp", setSeries: false },
        drag: { x: true, y: false, setScale: false },
        bind: { dblclick: () => () => { setRange(lo, hi); return null; } },
        points: { show: false },
      },
      axes: [
        { label: "distance [" + U.distance + "]", size: 40, font: FONT, labelFont: LABEL_FONT },
        { label: ylabel, size: AXIS, font: FONT, labelFont: LABEL_FONT },
      ],
      series: [{}].concat(series),
      hooks: hooks(extraHooks),
    };
    const empty = [[]].concat(series.map(() => []));
    const u = new uPlot(opts, empty, box);
    wire(u);
    return { u, box };
  }
  function wire(u) {
    const over = u.over;
    over.addEventListener("wheel", (e) => {
      e.preventDefault();
      const r = over.getBoundingClientRect();
      const f = Math.min(Math.max((e.clientX - r.left) / r.width, 0), 1);
      const c = S.x0 + f * (S.x1 - S.x0);
      const k = e.deltaY < 0 ? 0.8 : 1.25;
      setRange(c - (c - S.x0) * k, c + (S.x1 - c) * k);
    }, { passive: false });
    over.addEventListener("mousedown", (e) => {
      if (!e.shiftKey) return;
      panning = { x: e.clientX, x0: S.x0, x1: S.x1, w: over.getBoundingClientRect().width };
      e.stopImmediatePropagation();  // no box: uPlot's own listener does not see it
      e.preventDefault();
    }, true);
  }
  window.addEventListener("mousemove", (e) => {
    if (!panning) return;
    const d = ((panning.x - e.clientX) / panning.w) * (panning.x1 - panning.x0);
    setRange(panning.x0 + d, panning.x1 + d);
  });
  window.addEventListener("mouseup", () => { panning = null; });
  document.addEventListener("keydown", (e) => {
    if (e.target && (e.target.tagName === "INPUT" || e.target.tagName === "BUTTON") && e.key === " ") return;
    const w = S.x1 - S.x0, c = (S.x0 + S.x1) / 2;
    if (e.key === "ArrowLeft") setRange(S.x0 - 0.2 * w, S.x1 - 0.2 * w);
    else if (e.key === "ArrowRight") setRange(S.x0 + 0.2 * w, S.x1 + 0.2 * w);
    else if (e.key === "ArrowUp" || e.key === "+") setRange(c - 0.4 * w, c + 0.4 * w);
    else if (e.key === "ArrowDown" || e.key === "-") setRange(c - 0.625 * w, c + 0.625 * w);
    else return;
    e.preventDefault();
  });

  const seriesOf = (names) => names.map((n) => ({ label: n, stroke: colour[n], width: 1, spanGaps: false }));
  const elevPlots = elevation.map((g) => {
    g.yf = U.elevation_factor;
    const p = makePlot("Elevation", "elevation [" + U.elevation + "]", 260, seriesOf(g.names));
    p.grid = g; p.panel = "elevation";
    return p;
  });
  const ciriPlots = continuous.map((g) => {
    g.yf = U.iri_factor;
    const threshold = (u) => {
      const y = u.valToPos(D.threshold_m_per_km * U.iri_factor, "y", true);
      const ctx = u.ctx;
      ctx.save();
      ctx.strokeStyle = "#c62828"; ctx.setLineDash([6, 4]); ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.moveTo(u.bbox.left, y); ctx.lineTo(u.bbox.left + u.bbox.width, y); ctx.stroke();
      ctx.restore();
    };
    const yr = (u, a, b) => [0, Math.max(b, D.threshold_m_per_km * U.iri_factor) * 1.08 || 1];
    const p = makePlot("Continuous IRI (base length " + dist(D.base_length_m) + "; threshold " + D.threshold + ")",
      "IRI [" + U.iri + "]", 180, seriesOf(g.names), { draw: [threshold] }, yr);
    p.grid = g; p.panel = "continuous";
    return p;
  });

  // IRI per segment: bars coloured by condition band, the tracks side by side
  function bandOf(v) {
    for (const b of D.bands) if (b.upper_m_per_km === null || v <= b.upper_m_per_km) return b;
    return D.bands[D.bands.length - 1];
  }
  function drawBars(u) {
    // one path per colour and one outline per track: a canvas call per bar is slow
    const ctx = u.ctx, shown = segments.filter((s) => !S.hidden.has(s.track));
    const k = shown.length || 1;
    const y0 = u.valToPos(0, "y", true);
    const fills = {};
    ctx.save();
    clip(u, ctx);
    shown.forEach((s, j) => {
      const outline = new Path2D();
      for (let i = 0; i < s.start.length; i++) {
        if (s.end[i] < S.x0 || s.start[i] > S.x1 || !isFinite(s.iri[i])) continue;
        const a = u.valToPos(s.start[i] * XF, "x", true), b = u.valToPos(s.end[i] * XF, "x", true);
        const w = (b - a) / k;
        const y = u.valToPos(s.iri[i] * U.iri_factor, "y", true);
        const key = bandOf(s.iri[i]).colour + (s.excluded && s.excluded[i] ? "|0.3" : "|0.85");
        const path = fills[key] || (fills[key] = new Path2D());
        path.rect(a + j * w, y, Math.max(w - 1, 1), y0 - y);
        if (w > 3) outline.rect(a + j * w, y, Math.max(w - 1, 1), y0 - y);
      }
      for (const key in fills) {
        const [c, alpha] = key.split("|");
        ctx.globalAlpha = +alpha;
        ctx.fillStyle = c;
        ctx.fill(fills[key]);
        delete fills[key];
      }
      ctx.globalAlpha = 1;
      ctx.strokeStyle = colour[s.track];
      ctx.lineWidth = 1;
      ctx.stroke(outline);
    });
    // the bands' limits
    ctx.setLineDash([2, 3]);
    for (const b of D.bands) {
      if (b.upper_m_per_km === null) continue;
      const y = u.valToPos(b.upper_m_per_km * U.iri_factor, "y", true);
      ctx.strokeStyle = b.colour;
      ctx.beginPath(); ctx.moveTo(u.bbox.left, y); ctx.lineTo(u.bbox.left + u.bbox.width, y); ctx.stroke();
    }
    ctx.restore();
  }
  let iriPlot = null;
  if (segments.length) {
    const xs = [];
    const seen = new Set();
    for (const s of segments) for (const v of s.start.concat(s.end)) if (!seen.has(v)) { seen.add(v); xs.push(v); }
    xs.sort((a, b) => a - b);
    const data = [xs.map((v) => v * XF)];
    for (const s of segments) {
      data.push(xs.map((x) => {
        const i = lowerBound(s.start, x + 1e-9) - 1;
        return i >= 0 && x < s.end[i] + 1e-9 ? s.iri[i] * U.iri_factor : null;
      }));
    }
    const maxIri = Math.max(...segments.flatMap((s) => s.iri.filter(isFinite)), 0);
    const yr = () => [0, Math.max(maxIri * U.iri_factor, (D.bands[1].upper_m_per_km || 1) * U.iri_factor) * 1.1];
    const series = segments.map((s) => ({ label: s.track, stroke: "transparent", width: 0, paths: () => null }));
    iriPlot = makePlot("IRI per " + dist(D.segment_length_m) + " segment, in the condition bands (FHWA)",
      "IRI [" + U.iri + "]", 170, series, { draw: [drawBars] }, yr);
    iriPlot.panel = "iri";
    iriPlot.data = data;
    iriPlot.u.setData(data, false);
  }
  const all = [...elevPlots, ...(iriPlot ? [iriPlot] : []), ...ciriPlots];
  for (const p of all) { p.box.dataset.panel = p.panel; panelsDiv.append(p.box); }
  api.plots = all;

  // -- toggles: tracks and panels -------------------------------------------------------------
  const boxes = { track: {}, panel: {} };
  for (const s of D.series) {
    boxes.track[s.name] = toggle(s.name, !S.hidden.has(s.name), (on) => {
      if (on) S.hidden.delete(s.name); else S.hidden.add(s.name);
      applyVisibility(); redraw(); writeHash();
    }, { "data-track": s.name, style: "color:" + s.colour });
  }
  for (const key in PANELS) {
    boxes.panel[key] = toggle(PANELS[key], !S.panels.has(key), (on) => {
      if (on) S.panels.delete(key); else S.panels.add(key);
      applyVisibility(); redraw(); writeHash();
    }, { "data-panel-toggle": key });
  }
  function applyVisibility() {
    for (const n in boxes.track) boxes.track[n].checked = !S.hidden.has(n);
    for (const k in boxes.panel) boxes.panel[k].checked = !S.panels.has(k);
    for (const p of all) {
      p.box.style.display = S.panels.has(p.panel) ? "none" : "";
      const names = p.panel === "iri" ? segments.map((s) => s.track) : p.grid.names;
      names.forEach((n, i) => {
        const show = !S.hidden.has(n);
        if (p.u.series[i + 1].show !== show) p.u.setSeries(i + 1, { show });
      });
    }
    side.style.display = S.panels.has("stretches") ? "none" : "";
  }

  // -- the readout ----------------------------------------------------------------------------
  function segmentAt(s, x) {
    const i = lowerBound(s.start, x + 1e-12) - 1;
    return i >= 0 && x <= s.end[i] ? i : -1;
  }
  function showReadout(x) {
    readout.textContent = "";
    const head = el("tr");
    head.append(el("th", {}, "distance"), el("td", { id: "rp-cursor", colspan: 3 }, dist(x)));
    readout.append(head);
    const cols = el("tr");
    for (const t of ["track", "elevation [" + U.elevation + "]", "IRI of the segment [" + U.iri + "]", "continuous IRI [" + U.iri + "]"]) cols.append(el("th", {}, t));
    readout.append(cols);
    for (const s of D.series) {
      if (S.hidden.has(s.name)) continue;
      const row = el("tr", { "data-series": s.name });
      let z = null, c = null, iri = "–";
      for (const g of elevation) { const k = g.names.indexOf(s.name); if (k >= 0) z = valueAt(g, k, x); }
      for (const g of continuous) { const k = g.names.indexOf(s.name); if (k >= 0) c = valueAt(g, k, x); }
      const seg = segments.find((t) => t.track === s.name);
      if (seg) {
        const i = segmentAt(seg, x);
        if (i >= 0) iri = fmt(seg.iri[i] * U.iri_factor, U.iri_digits) + " (" + fmt(seg.start[i] * XF, 1) + "–" + fmt(seg.end[i] * XF, 1) + " " + U.distance + (seg.excluded && seg.excluded[i] ? ", excluded: " + seg.excluded[i] : "") + ")";
      }
      row.append(el("td", { class: "track", style: "color:" + s.colour }, s.name),
        el("td", { class: "elevation" }, fmt(z, U.elevation_factor === 1000 ? 2 : 3)),
        el("td", { class: "iri" }, iri), el("td", { class: "continuous" }, fmt(c, U.iri_digits - 1)));
      readout.append(row);
    }
  }

  // -- the list of stretches --------------------------------------------------------------------
  const KINDS = { localized: "localized roughness", bump: "must-grind bump", gap: "filled gap", exclusion: "excluded" };
  const LIST_MAX = 2000;
  // built after the first frame: a long table's layout would delay it
  function listStretches() {
    side.append(el("h2", {}, "Stretches (" + stretches.length + ")"));
    const list = el("table", { class: "stretches", id: "rp-stretches" });
    const hr = el("tr");
    for (const t of ["kind", "track", "start [" + U.distance + "]", "end [" + U.distance + "]", "detail"]) hr.append(el("th", {}, t));
    list.append(hr);
    stretches.slice(0, LIST_MAX).forEach((s, i) => {
      const row = el("tr", { class: "stretch " + s.kind, "data-index": i, tabindex: 0 });
      let detail = "";
      if (s.kind === "localized") detail = "peak " + fmt(s.detail * U.iri_factor, U.iri_digits) + " " + U.iri;
      else if (s.kind === "bump") detail = "height " + fmt(s.detail * U.elevation_factor, 2) + " " + U.elevation;
      else if (s.kind === "exclusion") detail = s.detail;
      row.append(el("td", {}, KINDS[s.kind]), el("td", {}, s.track), el("td", {}, fmt(s.start * XF, 2)),
        el("td", {}, fmt(s.end * XF, 2)), el("td", {}, detail));
      const go = () => {
        const pad = Math.max((s.end - s.start) * 0.5, 5 * finestDx, 1);
        setRange(s.start - pad, s.end + pad);
      };
      row.addEventListener("click", go);
      row.addEventListener("keydown", (e) => { if (e.key === "Enter") go(); });
      list.append(row);
    });
    if (stretches.length > LIST_MAX) side.append(el("p", {}, "the first LIST_MAX are listed"));
    side.append(list);
  }

  // -- drawing ------------------------------------------------------------------------------------
  function redraw() {
    const t0 = performance.now();
    const w = width();
    api.panelMs = [];
    if (!api.firstRedraw) api.firstRedraw = api.panelMs;
    for (const p of all) {
      const tp = performance.now();
      if (p.box.style.display === "none") continue;
      if (p.u.width !== w) p.u.setSize({ width: w, height: p.u.height });
      p.u.batch(() => {
        if (p.grid) p.u.setData(slice(p.grid, S.x0, S.x1, w - AXIS), false);
        p.u.setScale("x", { min: S.x0 * XF, max: S.x1 * XF });
      });
      api.panelMs.push(performance.now() - tp);
    }
    const ms = performance.now() - t0;
    api.lastRedrawMs = ms;
    api.redraws.push(ms);
    rangeText.textContent = dist(S.x0) + " – " + dist(S.x1) + " (" + dist(S.x1 - S.x0) + ")";
  }
  function setRange(a, b) {
    let w = Math.max(b - a, MIN_WINDOW);
    w = Math.min(w, hi - lo || MIN_WINDOW);
    let x0 = (a + b) / 2 - w / 2;
    x0 = Math.min(Math.max(x0, lo), hi - w);
    S.x0 = x0; S.x1 = x0 + w;
    redraw();
    writeHash();
  }
  api.setRange = setRange;
  api.range = () => [S.x0, S.x1];
  api.pixelOf = (x, k) => {
    const u = all[k || 0].u;
    const r = u.over.getBoundingClientRect();
    return r.left + u.valToPos(x * XF, "x");
  };
  window.addEventListener("resize", () => redraw());
  window.addEventListener("hashchange", () => { readHash(); applyVisibility(); redraw(); });

  api.marks.built = performance.now();
  applyVisibility();
  setRange(S.x0, S.x1);
  requestAnimationFrame(() => {
    api.firstFrameMs = performance.now();
    setTimeout(() => {
      listStretches();
      api.ready = true;
      document.body.dataset.ready = "1";
    }, 0);
  });
})();
