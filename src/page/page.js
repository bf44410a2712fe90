// The sweep report page: draws everything from the JSON in #data (built by
// src/page). Plain DOM, SVG and a 2-D canvas; no library, nothing fetched.
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
const C = D.columns;
const NS = "http://www.w3.org/2000/svg";
let sys = D.units;
let chosen = null; // the design id whose card is open
const brushes = new Map(); // plotted index -> [lo, hi] in SI

// ---- values and their text ----
const isNum = (v) => typeof v === "number" && isFinite(v);
function fmt(v) {
  if (!isNum(v)) return "–";
  const a = Math.abs(v);
  if (a !== 0 && (a >= 1e6 || a < 1e-3)) return v.toExponential(3);
  return String(+v.toPrecision(5));
}
const label = (c) => C[c][sys][0];
// a column's value in the shown unit (a category's index stays)
const shown = (c, v) => (isNum(v) && !C[c].categories ? v / C[c][sys][1] : v);
function text(c, v) {
  if (!isNum(v)) return "–";
  if (C[c].categories) return C[c].categories[v] ?? String(v);
  return fmt(v / C[c][sys][1]);
}
for (const c of C) if (!c.categories || !c.categories.length) c.categories = null;

function el(tag, attrs, parent, ns) {
  const e = ns ? document.createElementNS(NS, tag) : document.createElement(tag);
  for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
const svgEl = (tag, attrs, parent) => el(tag, attrs, parent, true);
function txt(parent, x, y, s, attrs) {
  const t = svgEl("text", Object.assign({ x, y }, attrs || {}), parent);
  t.textContent = s;
  return t;
}

// "nice" ticks over [lo, hi]
function ticks(lo, hi, n) {
  if (!(hi > lo)) return [lo];
  const step0 = (hi - lo) / n;
  const p = Math.pow(10, Math.floor(Math.log10(step0)));
  const step = [1, 2, 5, 10].map((m) => m * p).find((s) => s >= step0);
  const out = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(+v.toPrecision(12));
  return out;
}
function extent(vals) {
  let lo = Infinity, hi = -Infinity;
  for (const v of vals) if (isNum(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
  if (lo === Infinity) return [0, 1];
  if (lo === hi) { const d = Math.abs(lo) * 0.05 || 1; return [lo - d, hi + d]; }
  const pad = (hi - lo) * 0.04;
  return [lo - pad, hi + pad];
}

// ---- the designs ----
const ds = D.designs;
const nDesigns = ds.ids.length;
const nFront = D.front.rank.length;
const plottedPos = new Map(D.plotted.map((c, j) => [c, j]));
const objectiveKeys = (D.summary.objectives || []).map((s) => s.split("=")[0]);
const objectives = objectiveKeys.map((k) => C.findIndex((c) => c.key === k)).filter((c) => c >= 0);
const axes = C.map((c, i) => i).filter((i) => C[i].role === "axis");
const value = (i, c) => ds.values[plottedPos.get(c)][i];
const frontIndex = new Map(); // design id -> index into D.front
for (let i = 0; i < nFront; i++) frontIndex.set(ds.ids[i], i);

function insideBrushes(i) {
  for (const [j, [lo, hi]] of brushes) {
    const v = ds.values[j][i];
    if (!(isNum(v) && v >= lo && v <= hi)) return false;
  }
  return true;
}

// ---- the tooltip ----
const tip = document.getElementById("tip");
function tipText(i) {
  const kind = ["on the front", "dominated", "infeasible"][ds.kind[i]];
  const lines = [`design ${ds.ids[i]} (${kind})`];
  for (const c of D.plotted) lines.push(`${label(c)}: ${text(c, value(i, c))}`);
  return lines.join("\n");
}
function showTip(ev, s) {
  tip.textContent = s;
  tip.hidden = false;
  tip.style.left = ev.clientX + 14 + "px";
  tip.style.top = Math.max(0, ev.clientY - 10) + "px";
}
const hideTip = () => (tip.hidden = true);

// ---- summary ----
function drawSummary() {
  const s = D.summary;
  const body = document.querySelector("#summary .body");
  body.innerHTML = "";
  const grid = el("div", { class: "cardgrid" }, body);
  const t = el("table", {}, el("div", {}, grid));
  const row = (k, v) => {
    const r = el("tr", {}, t);
    el("td", {}, r).textContent = k;
    el("td", { style: "text-align:left" }, r).textContent = v;
  };
  row("folder", D.folder);
  row("tire", s.tire);
  row("designs", `${s.designs_total} in the sweep, ${s.designs_in_shard} here (shard ${s.shard})`);
  row("ok / failed", `${s.designs_ok} ok, ${s.designs_failed} failed; ${s.designs_feasible} feasible, ${s.pareto_designs} on the front`);
  for (const f of s.failures || [])
    row("  failed", `${f.count} x ${f.reason} (first: design ${f.first_design_id})`);
  for (const k in s.constraint_removed || {}) row("  outside " + k, String(s.constraint_removed[k]));
  row("objectives", (s.objectives || []).join(", ") || "none");
  row("kinematics", s.kinematics);
  row("backend", `${s.backend} (${s.adapter}), ${s.threads} threads, batch ${s.batch_size}`);
  row("time", `${fmt(s.seconds)} s, ${fmt(s.designs_per_second)} designs/s`);
  row("discretisation", `N = ${s.meridional_terms}, ${s.harmonics} harmonics, ${s.quadrature_points} quadrature points, tread ${s.tread_cells.join(" x ")} cells`);
  if (D.others_shown < D.others)
    row("drawn", `the front whole (${nFront}) and ${D.others_shown} of the ${D.others} other ok designs, sampled at random (the page draws at most ${D.others_shown} off the front)`);
  else row("drawn", `every ok design (${nDesigns})`);
  const file = el("div", { class: "sweepfile" }, grid);
  el("h3", {}, file).textContent = "The sweep file";
  el("pre", {}, file).textContent = D.sweep_file;
}

// ---- the front: a scatter per pair of objectives ----
function scatter(parent, cx, cy) {
  const W = 400, H = 330, m = { l: 64, r: 12, t: 10, b: 42 };
  const svg = svgEl("svg", { width: W, height: H, class: "front-view" }, parent);
  const xs = extent(ds.values[plottedPos.get(cx)].map((v) => shown(cx, v)));
  const ys = extent(ds.values[plottedPos.get(cy)].map((v) => shown(cy, v)));
  const X = (v) => m.l + ((v - xs[0]) / (xs[1] - xs[0])) * (W - m.l - m.r);
  const Y = (v) => H - m.b - ((v - ys[0]) / (ys[1] - ys[0])) * (H - m.t - m.b);
  const ax = svgEl("g", { class: "axis" }, svg);
  svgEl("path", { d: `M${m.l},${m.t}V${H - m.b}H${W - m.r}`, fill: "none" }, ax);
  for (const v of ticks(xs[0], xs[1], 5)) {
    svgEl("line", { x1: X(v), x2: X(v), y1: H - m.b, y2: H - m.b + 4 }, ax);
    txt(ax, X(v), H - m.b + 15, fmt(v), { "text-anchor": "middle" });
  }
  for (const v of ticks(ys[0], ys[1], 5)) {
    svgEl("line", { x1: m.l - 4, x2: m.l, y1: Y(v), y2: Y(v) }, ax);
    txt(ax, m.l - 6, Y(v) + 4, fmt(v), { "text-anchor": "end" });
  }
  txt(ax, (m.l + W - m.r) / 2, H - 6, label(cx), { "text-anchor": "middle" });
  txt(ax, 12, (m.t + H - m.b) / 2, label(cy), { "text-anchor": "middle", transform: `rotate(-90 12 ${(m.t + H - m.b) / 2})` });
  const g = svgEl("g", {}, svg);
  // infeasible under dominated under the front
  for (const k of [2, 1, 0]) {
    for (let i = 0; i < nDesigns; i++) {
      if (ds.kind[i] !== k) continue;
      const x = shown(cx, value(i, cx)), y = shown(cy, value(i, cy));
      if (!isNum(x) || !isNum(y)) continue;
      svgEl("circle", { cx: X(x).toFixed(1), cy: Y(y).toFixed(1), r: k === 0 ? 4 : 2.5, class: "k" + k + (ds.ids[i] === chosen ? " chosen" : ""), "data-i": i }, g);
    }
  }
  g.addEventListener("mousemove", (ev) => {
    const i = ev.target.getAttribute && ev.target.getAttribute("data-i");
    if (i === null || i === undefined) return hideTip();
    showTip(ev, tipText(+i));
  });
  g.addEventListener("mouseleave", hideTip);
  g.addEventListener("click", (ev) => {
    const i = ev.target.getAttribute && ev.target.getAttribute("data-i");
    if (i !== null && i !== undefined) openCard(ds.ids[+i]);
  });
}
function drawFront() {
  const views = document.querySelector("#front .views");
  views.innerHTML = "";
  const obj = objectives.slice(0, 4);
  if (obj.length === 0) {
    views.textContent = "The sweep names no objectives: no front.";
    return;
  }
  // one objective: against each axis
  const pairs = [];
  if (obj.length === 1) for (const a of axes) pairs.push([a, obj[0]]);
  for (let a = 0; a < obj.length; a++) for (let b = a + 1; b < obj.length; b++) pairs.push([obj[a], obj[b]]);
  for (const [x, y] of pairs) scatter(views, x, y);
}

// ---- every design: parallel coordinates ----
function drawParallel() {
  const box = document.querySelector("#parallel .plot");
  box.innerHTML = "";
  const cols = D.plotted;
  const W = Math.max(640, Math.min(1440, 160 * cols.length)), H = 380, m = { l: 110, r: 110, t: 46, b: 30 };
  box.style.height = H + "px";
  box.style.width = W + "px";
  const canvas = el("canvas", { width: W, height: H }, box);
  const svg = svgEl("svg", { width: W, height: H }, box);
  const step = cols.length > 1 ? (W - m.l - m.r) / (cols.length - 1) : 0;
  const ranges = cols.map((c, j) => extent(ds.values[j]));
  const X = (j) => m.l + j * step;
  const Y = (j, v) => H - m.b - ((v - ranges[j][0]) / (ranges[j][1] - ranges[j][0])) * (H - m.t - m.b);
  const ctx = canvas.getContext("2d");
  const paint = () => {
    ctx.clearRect(0, 0, W, H);
    const style = [["rgba(214,39,40,0.85)", 1.2], ["rgba(120,170,210,0.35)", 0.8], ["rgba(150,150,150,0.3)", 0.8]];
    for (const pass of [2, 1, 0, -1]) {
      for (let i = 0; i < nDesigns; i++) {
        const inside = insideBrushes(i);
        // brushed-out lines first and faint; the rest by kind, front on top
        if (pass === -1 ? inside : !inside || ds.kind[i] !== pass) continue;
        ctx.strokeStyle = pass === -1 ? "rgba(200,200,200,0.15)" : style[pass][0];
        ctx.lineWidth = pass === -1 ? 0.6 : style[pass][1];
        if (ds.ids[i] === chosen) { ctx.strokeStyle = "#000"; ctx.lineWidth = 2.5; }
        ctx.beginPath();
        let pen = false;
        for (let j = 0; j < cols.length; j++) {
          const v = ds.values[j][i];
          if (!isNum(v)) { pen = false; continue; }
          if (pen) ctx.lineTo(X(j), Y(j, v)); else ctx.moveTo(X(j), Y(j, v));
          pen = true;
        }
        ctx.stroke();
      }
    }
  };
  paint();
  cols.forEach((c, j) => {
    const g = svgEl("g", { class: "axis" }, svg);
    svgEl("line", { x1: X(j), x2: X(j), y1: m.t, y2: H - m.b }, g);
    const name = label(c) + (C[c].sense ? ` (${C[c].sense})` : "");
    txt(g, X(j), m.t - 24 - (j % 2) * 12, name, { "text-anchor": "middle" });
    for (const v of C[c].categories ? C[c].categories.map((_, k) => k) : ticks(...ranges[j].map((r) => shown(c, r)), 4)) {
      const si = C[c].categories ? v : v * C[c][sys][1];
      if (si < ranges[j][0] || si > ranges[j][1]) continue;
      svgEl("line", { x1: X(j) - 3, x2: X(j), y1: Y(j, si), y2: Y(j, si) }, g);
      txt(g, X(j) - 5, Y(j, si) + 4, C[c].categories ? C[c].categories[v] : fmt(v), { "text-anchor": "end" });
    }
    const w = C[c].window;
    if (w) {
      const lo = isNum(w[0]) ? Math.max(w[0], ranges[j][0]) : ranges[j][0];
      const hi = isNum(w[1]) ? Math.min(w[1], ranges[j][1]) : ranges[j][1];
      if (hi > lo) svgEl("line", { class: "window", x1: X(j) + 3, x2: X(j) + 3, y1: Y(j, lo), y2: Y(j, hi) }, g);
    }
    const b = brushes.get(j);
    if (b) svgEl("rect", { class: "brush", x: X(j) - 8, width: 16, y: Y(j, b[1]), height: Math.max(1, Y(j, b[0]) - Y(j, b[1])) }, g);
    // the brush zone: drag to set a range, click to clear
    const zone = svgEl("rect", { x: X(j) - 12, width: 24, y: m.t, height: H - m.t - m.b, fill: "transparent", style: "cursor: ns-resize" }, g);
    zone.addEventListener("mousedown", (ev) => {
      ev.preventDefault();
      const top = svg.getBoundingClientRect().top;
      const y0 = ev.clientY - top;
      const inv = (y) => ranges[j][0] + ((H - m.b - y) / (H - m.t - m.b)) * (ranges[j][1] - ranges[j][0]);
      let moved = false;
      const move = (e) => {
        const y1 = e.clientY - top;
        if (Math.abs(y1 - y0) < 3) return;
        moved = true;
        const a = inv(y0), z = inv(y1);
        brushes.set(j, [Math.min(a, z), Math.max(a, z)]);
      };
      const up = () => {
        window.removeEventListener("mousemove", move);
        window.removeEventListener("mouseup", up);
        if (!moved) brushes.delete(j);
        saveAddress();
        drawParallel();
        drawTable();
      };
      window.addEventListener("mousemove", move);
      window.addEventListener("mouseup", up);
    });
  });
}

// ---- the front's table ----
let sortBy = { c: "rank", dir: 1 };
const TABLE_ROWS = 1000;
function drawTable() {
  const table = document.getElementById("front-table");
  const head = table.tHead, body = table.tBodies[0];
  head.innerHTML = "";
  body.innerHTML = "";
  const cols = D.plotted;
  const hr = el("tr", {}, head);
  const header = (key, name) => {
    const th = el("th", {}, hr);
    th.textContent = name + (sortBy.c === key ? (sortBy.dir > 0 ? " ▲" : " ▼") : "");
    th.addEventListener("click", () => {
      sortBy = { c: key, dir: sortBy.c === key ? -sortBy.dir : 1 };
      drawTable();
    });
  };
  header("id", "design_id");
  header("rank", "front_rank");
  for (const c of cols) header(c, label(c));
  let rows = [];
  for (let i = 0; i < nFront; i++) if (insideBrushes(i)) rows.push(i);
  const key = (i) => (sortBy.c === "id" ? ds.ids[i] : sortBy.c === "rank" ? D.front.rank[i] : D.front.values[sortBy.c][i]);
  rows.sort((a, b) => {
    const x = key(a), y = key(b);
    if (!isNum(x)) return 1;
    if (!isNum(y)) return -1;
    return sortBy.dir * (x - y) || ds.ids[a] - ds.ids[b];
  });
  const n = rows.length;
  rows = rows.slice(0, TABLE_ROWS);
  for (const i of rows) {
    const id = ds.ids[i];
    const tr = el("tr", { "data-id": id, class: id === chosen ? "chosen" : "" }, body);
    el("td", {}, tr).textContent = id;
    el("td", {}, tr).textContent = D.front.rank[i];
    for (const c of cols) el("td", {}, tr).textContent = text(c, D.front.values[c][i]);
    tr.addEventListener("click", () => openCard(id));
  }
  const count = document.querySelector("#table .count");
  count.textContent = `${n} of the ${nFront} front designs` + (brushes.size ? " inside the brushes" : "") + (n > TABLE_ROWS ? `; the first ${TABLE_ROWS} shown (sort or brush to narrow)` : "") + ". Click a header to sort, a row for the design's card.";
}

// ---- a design's card ----
function colour(t) {
  // a perceptual ramp, dark blue -> green -> yellow
  const stops = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];
  const x = Math.min(1, Math.max(0, t)) * (stops.length - 1), k = Math.min(stops.length - 2, Math.floor(x)), f = x - k;
  return "rgb(" + stops[k].map((a, n) => Math.round(a + f * (stops[k + 1][n] - a))).join(",") + ")";
}
// pictures come in whole steps (src/page/extras.rs): back to SI
const LENGTH_STEP = 1e-4, PRESSURE_STEP = 100;
function pictureSi(p) {
  const l = (v) => v.map((x) => x * LENGTH_STEP);
  return { x: l(p.x), y: l(p.y), p: p.p.map((x) => x * PRESSURE_STEP), half: p.half.map((h) => h * LENGTH_STEP), z: l(p.z), rho: l(p.rho), z1: l(p.z1), rho1: l(p.rho1) };
}
function footprint(parent, pic) {
  const len = sys === "us" ? [0.0254, "in"] : [0.001, "mm"];
  const prs = sys === "us" ? [6894.757293168361, "psi"] : [1000, "kPa"];
  const W = 460, H = 300, m = { l: 50, r: 70, t: 24, b: 36 };
  const svg = svgEl("svg", { width: W, height: H, class: "footprint" }, parent);
  const [hx, hy] = pic.half;
  const xr = Math.max(...pic.x.map(Math.abs), 0) + hx, yr = Math.max(...pic.y.map(Math.abs), 0) + hy;
  const r = Math.max((2 * xr) / (W - m.l - m.r), (2 * yr) / (H - m.t - m.b)) * 1.05 || 1;
  const X = (x) => m.l + (W - m.l - m.r) / 2 + x / r, Y = (y) => m.t + (H - m.t - m.b) / 2 - y / r;
  const pmax = Math.max(...pic.p, 1);
  pic.x.forEach((x, k) => {
    const rect = svgEl("rect", { x: X(x - hx), y: Y(pic.y[k] + hy), width: (2 * hx) / r, height: (2 * hy) / r, fill: colour(pic.p[k] / pmax) }, svg);
    svgEl("title", {}, rect).textContent = fmt(pic.p[k] / prs[0]) + " " + prs[1];
  });
  txt(svg, m.l, 14, `footprint: contact pressure, max ${fmt(pmax / prs[0])} ${prs[1]}`);
  txt(svg, (m.l + W - m.r) / 2, H - 6, `along the road (${len[1]})`, { "text-anchor": "middle" });
  const ax = svgEl("g", { class: "axis" }, svg);
  for (const v of ticks(-xr / len[0], xr / len[0], 4)) txt(ax, X(v * len[0]), H - m.b + 14, fmt(v), { "text-anchor": "middle" });
  for (const v of ticks(-yr / len[0], yr / len[0], 4)) txt(ax, m.l - 4, Y(v * len[0]) + 4, fmt(v), { "text-anchor": "end" });
  // colour bar
  for (let k = 0; k < 20; k++) svgEl("rect", { x: W - 50, y: m.t + ((19 - k) * (H - m.t - m.b)) / 20, width: 14, height: (H - m.t - m.b) / 20 + 0.5, fill: colour(k / 19) }, svg);
  txt(svg, W - 32, m.t + 8, fmt(pmax / prs[0]));
  txt(svg, W - 32, H - m.b, "0 " + prs[1]);
}
function midline(parent, pic) {
  const len = sys === "us" ? [0.0254, "in"] : [0.001, "mm"];
  const W = 360, H = 300, m = { l: 54, r: 12, t: 24, b: 36 };
  const svg = svgEl("svg", { width: W, height: H, class: "midline" }, parent);
  const zs = extent(pic.z.concat(pic.z1, pic.z.map((z) => -z))), rs = extent(pic.rho.concat(pic.rho1));
  const r = Math.max((zs[1] - zs[0]) / (W - m.l - m.r), (rs[1] - rs[0]) / (H - m.t - m.b));
  const X = (z) => m.l + (W - m.l - m.r) / 2 + z / r, Y = (p) => H - m.b - (p - rs[0]) / r;
  const line = (z, p, stroke) => svgEl("path", { d: z.map((v, k) => (k ? "L" : "M") + X(v).toFixed(1) + "," + Y(p[k]).toFixed(1)).join(""), fill: "none", stroke, "stroke-width": 1.5 }, svg);
  line(pic.z, pic.rho, "#1f77b4");
  line(pic.z1, pic.rho1, "#d62728");
  txt(svg, m.l - 40, 14, "midline at the patch centre (blue: undeformed, red: loaded)");
  const ax = svgEl("g", { class: "axis" }, svg);
  for (const v of ticks(zs[0] / len[0], zs[1] / len[0], 4)) txt(ax, X(v * len[0]), H - m.b + 14, fmt(v), { "text-anchor": "middle" });
  for (const v of ticks(rs[0] / len[0], rs[1] / len[0], 5)) txt(ax, m.l - 4, Y(v * len[0]) + 4, fmt(v), { "text-anchor": "end" });
  txt(svg, (m.l + W - m.r) / 2, H - 6, `lateral z and radius rho (${len[1]})`, { "text-anchor": "middle" });
}
function openCard(id, scroll = true) {
  chosen = id;
  saveAddress();
  const sec = document.getElementById("card");
  sec.hidden = false;
  const body = sec.querySelector(".body");
  body.innerHTML = "";
  const fi = frontIndex.get(id);
  const di = ds.ids.indexOf(id);
  const h = el("h3", {}, body);
  h.textContent = `design ${id}` + (fi !== undefined ? `, on the front (front_rank ${D.front.rank[fi]})` : di >= 0 ? ` (${["", "dominated", "infeasible"][ds.kind[di]]})` : "");
  const grid = el("div", { class: "cardgrid" }, body);
  const listing = (title, cols, val, wide) => {
    const box = el("div", { class: wide ? "listing wide" : "listing" }, grid);
    el("h3", {}, box).textContent = title;
    for (const c of cols) {
      const kv = el("div", { class: "kv" }, box);
      el("span", {}, kv).textContent = label(c);
      el("span", {}, kv).textContent = text(c, val(c));
    }
  };
  if (fi !== undefined) {
    listing("inputs (axes; the rest is the sweep's tire and [load])", axes, (c) => D.front.values[c][fi]);
    const pic = D.pictures[id] && pictureSi(D.pictures[id]);
    const pics = el("div", {}, grid);
    if (pic) { footprint(pics, pic); midline(pics, pic); }
    else el("p", { class: "note" }, pics).textContent = D.pictures_note || "No pictures for this design.";
    listing("every output", C.map((_, i) => i).filter((i) => C[i].role !== "axis"), (c) => D.front.values[c][fi], true);
  } else if (di >= 0) {
    listing("inputs and drawn outputs", D.plotted, (c) => value(di, c));
    el("p", { class: "note" }, body).textContent = "The page keeps every output of the front designs only.";
  }
  el("p", { class: "note" }, body).textContent = `Every output and a tire file that reproduces it: tiresweep design ${D.folder} --id ${id} --export design-${id}.toml`;
  drawFront();
  drawParallel();
  drawTable();
  if (scroll) sec.scrollIntoView();
}

// ---- sensitivity and refine ----
// a hidden section shown, its body emptied
function sectionBody(id) {
  const sec = document.getElementById(id);
  sec.hidden = false;
  const body = sec.querySelector(".body");
  body.innerHTML = "";
  return body;
}
function drawSensitivity() {
  const s = D.sensitivity;
  if (!s) return;
  const body = sectionBody("sensitivity");
  el("p", { class: "note" }, body).textContent = s.note + (s.constant.length ? `; constant, no indices: ${s.constant.join(", ")}` : "");
  if (!s.rows.length) return;
  const t = el("table", {}, body);
  const hr = el("tr", {}, el("thead", {}, t));
  for (const h of ["output", "axis", "S1", "S1 95 %", "ST", "ST 95 %", ""]) el("th", {}, hr).textContent = h;
  const tb = el("tbody", {}, t);
  for (const r of s.rows) {
    const tr = el("tr", {}, tb);
    for (const v of [r.output, r.axis, fmt(r.S1), `[${fmt(r.S1_low)}, ${fmt(r.S1_high)}]`, fmt(r.ST), `[${fmt(r.ST_low)}, ${fmt(r.ST_high)}]`]) el("td", {}, tr).textContent = v;
    const svg = svgEl("svg", { width: 160, height: 14 }, el("td", {}, tr));
    const w = (v) => Math.max(0, Math.min(1, v)) * 150;
    svgEl("rect", { class: "bar", x: 0, y: 1, height: 5, width: w(r.S1) }, svg);
    svgEl("rect", { class: "bar total", x: 0, y: 8, height: 5, width: w(r.ST) }, svg);
  }
}
function drawRefine() {
  const r = D.refine;
  if (!r) return;
  const body = sectionBody("refine");
  const s = r.summary;
  el("p", {}, body).textContent = `${s.candidates} candidates near the linear front (margin ${s.margin}) solved in the nonlinear mode: front of ${s.nonlinear_front} designs, ${s.kept_on_front} of the linear front's ${s.linear_front} kept, ${s.new_on_front} new; ${s.nonlinear_failed} failed, ${s.nonlinear_infeasible} now infeasible` + (s.rounds ? `; ${s.rounds} rounds, ${s.added_by_shifts} designs added by the measured shifts. Guarantee: ${s.guarantee}.` : ".");
  const cols = r.objectives.map((k) => C.findIndex((c) => c.key === k));
  const t = el("table", {}, body);
  const hr = el("tr", {}, el("thead", {}, t));
  for (const h of ["design_id", "front_rank (linear)"]) el("th", {}, hr).textContent = h;
  for (const c of cols) for (const h of ["linear", "nonlinear", "shift"]) el("th", {}, hr).textContent = `${label(c)} ${h}`;
  const tb = el("tbody", {}, t);
  r.ids.forEach((id, i) => {
    const tr = el("tr", {}, tb);
    el("td", {}, tr).textContent = id;
    el("td", {}, tr).textContent = `${fmt(r.rank[i])} (${isNum(r.rank_linear[i]) ? r.rank_linear[i] : "–"})`;
    cols.forEach((c, k) => {
      const a = r.linear[k][i], b = r.nonlinear[k][i];
      el("td", {}, tr).textContent = text(c, a);
      el("td", {}, tr).textContent = text(c, b);
      el("td", {}, tr).textContent = isNum(a) && isNum(b) && a !== 0 ? ((100 * (b - a)) / Math.abs(a)).toFixed(1) + " %" : "–";
    });
    if (frontIndex.has(id)) tr.addEventListener("click", () => openCard(id));
  });
}

function drawAll() {
  drawSummary();
  drawFront();
  drawParallel();
  drawTable();
  drawSensitivity();
  drawRefine();
  if (chosen !== null) openCard(chosen, false);
}
// The address keeps the view, so that a link reopens it:
// report.html#units=us&design=107&brush=load_N:5000:8000 (brush ranges SI).
function saveAddress() {
  const parts = [`units=${sys}`];
  if (chosen !== null) parts.push(`design=${chosen}`);
  for (const [j, [lo, hi]] of brushes) parts.push(`brush=${C[D.plotted[j]].key}:${+lo.toPrecision(6)}:${+hi.toPrecision(6)}`);
  history.replaceState(null, "", "#" + parts.join("&"));
}
for (const part of location.hash.slice(1).split("&")) {
  const [k, v] = part.split("=");
  if (k === "units" && (v === "si" || v === "us")) sys = v;
  if (k === "brush" && v) {
    const [key, lo, hi] = decodeURIComponent(v).split(":");
    const j = D.plotted.findIndex((c) => C[c].key === key);
    if (j >= 0 && isFinite(+lo) && isFinite(+hi)) brushes.set(j, [Math.min(+lo, +hi), Math.max(+lo, +hi)]);
  }
}
for (const r of document.querySelectorAll('input[name="units"]')) {
  r.checked = r.value === sys;
  r.addEventListener("change", () => {
    sys = r.value;
    saveAddress();
    drawAll();
  });
}
const asked = /design=(\d+)/.exec(location.hash);
drawAll();
if (asked && ds.ids.includes(+asked[1])) openCard(+asked[1], false);
document.body.setAttribute("data-ready", "1");
