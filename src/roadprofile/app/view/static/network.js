/* The network overview of a survey table (roadprofile view segments.parquet): a strip per
 * section and track in the condition bands, the worst segments (sortable), the km per band,
 * and the numbers of a clicked segment. Every string is put in the page as text. */
(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("rp-data").textContent);
  if (D.kind !== "network") return;
  const U = D.units;
  const XF = U.distance_factor;
  const api = (window.rpView = { ready: false });

  function el(tag, attrs, text) {
    const e = document.createElement(tag);
    for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text !== undefined && text !== null) e.textContent = String(text);
    return e;
  }
  const fmt = (v, digits) => (v === null || v === undefined || !isFinite(v) ? "–" : v.toFixed(digits));
  const colourOf = {};
  for (const b of D.bands) colourOf[b.rating] = b.colour;

  const root = document.getElementById("rp-view");
  // km per band
  root.append(el("h2", {}, "Length per condition band"));
  const bands = el("table", { class: "bands", id: "rp-bands" });
  const total = Object.values(D.km_per_band).reduce((a, b) => a + b, 0);
  const bh = el("tr");
  for (const t of ["band", "km", "share"]) bh.append(el("th", {}, t));
  bands.append(bh);
  for (const b of D.bands) {
    const km = D.km_per_band[b.rating] || 0;
    const row = el("tr", { "data-band": b.rating });
    const name = el("td", { style: "border-left: 12px solid " + b.colour }, b.rating);
    row.append(name, el("td", { class: "km" }, fmt(km, 3)), el("td", {}, total ? fmt((100 * km) / total, 1) + " %" : "–"));
    bands.append(row);
  }
  root.append(bands);

  // the clicked segment's numbers
  const detail = el("table", { class: "segment", id: "rp-segment" });
  function show(section, track, s) {
    detail.textContent = "";
    const rows = [
      ["section", section], ["track", track], ["source", s.source],
      ["start [" + U.distance + "]", fmt(s.start * XF, 2)], ["end [" + U.distance + "]", fmt(s.end * XF, 2)],
      ["IRI [" + U.iri + "]", fmt(s.iri === null ? null : s.iri * U.iri_factor, U.iri_digits)],
      ["condition", s.rating || "–"], ["Ride Number", fmt(s.ride_number, 2)],
      ["MRI [" + U.iri + "]", fmt(s.mri === null ? null : s.mri * U.iri_factor, U.iri_digits)],
      ["HRI [" + U.iri + "]", fmt(s.hri === null ? null : s.hri * U.iri_factor, U.iri_digits)],
      ["ISO 8608 class", s.iso8608_class || "–"], ["filled [" + U.distance + "]", fmt(s.filled_m === null ? null : s.filled_m * XF, 2)],
    ];
    for (const [k, v] of rows) {
      const tr = el("tr");
      tr.append(el("th", {}, k), el("td", { "data-field": k }, v));
      detail.append(tr);
    }
  }

  // a strip per section and track
  root.append(el("h2", {}, "Sections (" + D.sections.length + ")"));
  const strips = el("div", { class: "strips" });
  root.append(strips, el("h2", {}, "Segment"), detail);
  const drawn = [];
  for (const section of D.sections) {
    for (const t of section.tracks) {
      const box = el("div", { class: "strip", "data-section": section.name, "data-track": t.track });
      box.append(el("div", { class: "name" }, section.name + " · " + t.track));
      const canvas = el("canvas");
      box.append(canvas);
      strips.append(box);
      drawn.push({ canvas, section, t });
      canvas.addEventListener("click", (e) => {
        const r = canvas.getBoundingClientRect();
        const segs = t.segments;
        const a = segs[0].start, b = segs[segs.length - 1].end;
        const x = a + ((e.clientX - r.left) / r.width) * (b - a);
        const s = segs.find((s) => x >= s.start && x <= s.end);
        if (s) show(section.name, t.track, s);
      });
    }
  }
  function paint() {
    for (const { canvas, t } of drawn) {
      const w = canvas.clientWidth, h = canvas.clientHeight, dpr = window.devicePixelRatio || 1;
      canvas.width = Math.round(w * dpr); canvas.height = Math.round(h * dpr);
      const ctx = canvas.getContext("2d");
      const segs = t.segments;
      if (!segs.length) continue;
      const a = segs[0].start, b = segs[segs.length - 1].end;
      for (const s of segs) {
        const x0 = ((s.start - a) / (b - a)) * canvas.width, x1 = ((s.end - a) / (b - a)) * canvas.width;
        ctx.fillStyle = s.rating ? colourOf[s.rating] : "#bbb";
        ctx.fillRect(x0, 0, Math.max(x1 - x0, 1), canvas.height);
      }
    }
  }

  // the worst segments, sortable
  const all = [];
  for (const section of D.sections) for (const t of section.tracks) for (const s of t.segments) all.push({ section: section.name, track: t.track, s });
  root.append(el("h2", {}, "Worst segments"));
  const worst = el("table", { class: "worst", id: "rp-worst" });
  const COLS = [
    ["section", (r) => r.section, (r) => r.section],
    ["track", (r) => r.track, (r) => r.track],
    ["start [" + U.distance + "]", (r) => r.s.start, (r) => fmt(r.s.start * XF, 1)],
    ["end [" + U.distance + "]", (r) => r.s.end, (r) => fmt(r.s.end * XF, 1)],
    ["IRI [" + U.iri + "]", (r) => r.s.iri, (r) => fmt(r.s.iri === null ? null : r.s.iri * U.iri_factor, U.iri_digits)],
    ["condition", (r) => r.s.rating || "", (r) => r.s.rating || "–"],
    ["Ride Number", (r) => r.s.ride_number, (r) => fmt(r.s.ride_number, 2)],
  ];
  let order = { col: 4, desc: true };
  const LIMIT = 50;
  function table() {
    worst.textContent = "";
    const head = el("tr");
    COLS.forEach(([name], i) => {
      const th = el("th", { "data-col": i }, name + (order.col === i ? (order.desc ? " ▼" : " ▲") : ""));
      th.addEventListener("click", () => {
        order = { col: i, desc: order.col === i ? !order.desc : true };
        table();
      });
      head.append(th);
    });
    const thead = el("thead");
    thead.append(head);
    worst.append(thead);
    const key = COLS[order.col][1];
    const rows = all.slice().sort((p, q) => {
      const a = key(p), b = key(q);
      const an = a === null || a === undefined || (typeof a === "number" && !isFinite(a));
      const bn = b === null || b === undefined || (typeof b === "number" && !isFinite(b));
      if (an || bn) return an - bn;
      const c = a < b ? -1 : a > b ? 1 : 0;
      return order.desc ? -c : c;
    });
    const body = el("tbody");
    for (const r of rows.slice(0, LIMIT)) {
      const tr = el("tr");
      for (const [, , text] of COLS) tr.append(el("td", {}, text(r)));
      tr.addEventListener("click", () => show(r.section, r.track, r.s));
      body.append(tr);
    }
    worst.append(body);
  }
  table();
  root.append(worst);
  if (all.length > LIMIT) root.append(el("p", {}, "the first " + LIMIT + " of " + all.length + " segments"));
  if (D.errors.length) {
    root.append(el("h2", {}, "Files that failed (" + D.errors.length + ")"));
    const ul = el("ul");
    for (const e of D.errors) ul.append(el("li", {}, e.source + ": " + e.error));
    root.append(ul);
  }
  window.addEventListener("resize", paint);
  paint();
  requestAnimationFrame(() => { api.ready = true; document.body.dataset.ready = "1"; });
})();
