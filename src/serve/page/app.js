// photonscope's browser debugger. Every number shown comes from the server's API,
// which answers with the same JSON as `photonscope explain / trace / query --json`;
// every overlay is a PNG drawn by the server with `dump`'s drawing code.

const $ = (id) => document.getElementById(id);
const state = {
  info: null, run: "current", layer: "render", depth: 4, zoom: 1,
  radiance: {}, pixel: null, explain: null, query: null, step: 0,
  photon: null, polling: false, drawn: null,
};

async function api(path, options) {
  const res = await fetch(path, options);
  const type = res.headers.get("content-type") || "";
  const body = type.includes("json") ? await res.json() : null;
  if (!res.ok) {
    const message = body && body.error ? body.error : `${res.status} ${res.statusText}`;
    throw Object.assign(new Error(message), { status: res.status, body });
  }
  return body;
}

const fmt = (x) => (typeof x === "number" ? Number(x.toPrecision(6)).toString() : String(x));
const vec = (v) => (Array.isArray(v) ? "(" + v.map(fmt).join(", ") + ")" : fmt(v));
// Table cells: 4 significant digits.
const short = (x) => (typeof x === "number" ? Number(x.toPrecision(4)).toString() : String(x));
const svec = (v) => (Array.isArray(v) ? v.map(short).join(" ") : short(v));
const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === "class") e.className = v; else if (k.startsWith("on")) e.addEventListener(k.slice(2), v); else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  return e;
};
const runInfo = () => state.info && state.info[state.run];

// ---- loading signs ------------------------------------------------------------------
// Every card and layer shows one while its answer is on the way: nothing of an older
// answer stays under a newer title.
const loadingSign = (what) => el("div", { class: "loading" }, `loading ${what}…`);

// A picture of a card: fitted to the card (CSS), with a loading sign until it arrives;
// a click opens it at full size in the large view.
function picture(src, id, alt) {
  const img = el("img", { id, alt, src });
  const box = el("a", { class: "pic loading", href: src, title: "click for the picture at full size" }, img);
  img.addEventListener("load", () => box.classList.remove("loading"));
  img.addEventListener("error", () => { box.classList.remove("loading"); box.classList.add("failed"); });
  box.addEventListener("click", (ev) => { ev.preventDefault(); showLarge(src); });
  return box;
}

// The large view: one picture at its own size, in a dialog over the page.
function showLarge(src) {
  $("large-img").src = src;
  $("large-link").href = src;
  if (!$("large").open) $("large").showModal();
}
const runQuery = () => `run=${state.run}`;

// ---- the settings panel -------------------------------------------------------------
// The fields, their labels and the choices come from /api/info, which takes them from
// photonscope's one table of settings and its enums.
function buildForm(fields) {
  const CHOICES = state.info.choices;
  const LABELS = state.info.labels;
  // The search's orders, from the same enum as `query --order`.
  const order = $("search-order");
  if (!order.children.length) {
    for (const o of CHOICES.order) order.append(el("option", { value: o }, `${o} order`));
  }
  const box = $("fields");
  box.replaceChildren();
  for (const name of fields) {
    const input = CHOICES[name]
      ? el("select", { name, id: `f-${name}` }, ...CHOICES[name].map((c) => el("option", { value: c }, c)))
      : el("input", { name, id: `f-${name}`, type: "text", inputmode: "decimal" });
    box.append(el("div", { class: "field", id: `field-${name}` },
      el("label", { for: `f-${name}` }, LABELS[name] || name), input,
      el("p", { class: "error", id: `err-${name}` })));
  }
}

function fillForm(settings) {
  for (const [k, v] of Object.entries(settings)) {
    const input = $(`f-${k}`);
    if (input) input.value = String(v);
  }
}

function showFieldErrors(errors) {
  for (const f of document.querySelectorAll(".field")) f.classList.remove("bad");
  for (const p of document.querySelectorAll(".field .error")) p.textContent = "";
  $("form-error").textContent = "";
  for (const [k, m] of Object.entries(errors || {})) {
    const p = $(`err-${k}`);
    if (p) { p.textContent = m; $(`field-${k}`).classList.add("bad"); } else $("form-error").textContent = m;
  }
}

async function submitSettings(ev) {
  ev.preventDefault();
  // Only the fields changed from the latest run: the others keep its flags, so
  // the replay command stays short.
  const fields = {};
  const shown = (state.info.current || {}).settings || {};
  for (const name of state.info.fields) {
    const v = $(`f-${name}`).value;
    if (v.trim() !== String(shown[name])) fields[name] = v;
  }
  try {
    showFieldErrors({});
    $("form-error").textContent = "";
    await api("/api/render", { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(fields) });
    poll();
  } catch (e) {
    if (e.body && e.body.errors) showFieldErrors(e.body.errors); else $("form-error").textContent = e.message;
  }
}

// ---- progress -----------------------------------------------------------------------
async function poll() {
  if (state.polling) return;
  state.polling = true;
  try {
    for (;;) {
      const s = await api("/api/status");
      const j = s.job;
      if (j && j.state === "running") {
        $("progress").hidden = false;
        const pct = j.total ? (100 * j.done) / j.total : 0;
        $("bar").style.width = `${pct}%`;
        $("progress-text").textContent = `${j.stage} ${j.done}/${j.total} · ${fmt(j.seconds)} s`;
        if (s.current === null) drawFirstRunProgress(j, pct);
      } else {
        $("progress").hidden = true;
        // The last job started is the one shown: a run replaced by a newer one is
        // not reported, and a finished run clears the message of one before it.
        if (j && j.state === "stopped") $("form-error").textContent = j.error;
        if (j && j.state === "done") $("form-error").textContent = "";
        if (s.current !== state.drawn) await refresh();
        if (!j || j.state !== "running") break;
      }
      await new Promise((r) => setTimeout(r, 250));
    }
  } finally {
    state.polling = false;
  }
}

// Until the first run is done there is no render: the canvas shows the run's progress,
// the stage and its units as /api/status gives them.
function drawFirstRunProgress(j, pct) {
  const st = (state.info && state.info.running) || {};
  const canvas = $("picture");
  const w = Number(st.width) || 512, h = Number(st.height) || 512;
  if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
  const g = canvas.getContext("2d");
  g.fillStyle = "#101116";
  g.fillRect(0, 0, w, h);
  g.fillStyle = "#e6e6ea";
  g.font = `${Math.max(12, Math.round(w / 28))}px system-ui, sans-serif`;
  g.textAlign = "center";
  g.fillText(`run ${j.id} in progress: ${j.stage}`, w / 2, h / 2 - 24);
  g.fillText(`${j.done} / ${j.total} · ${fmt(j.seconds)} s`, w / 2, h / 2 + 44);
  const bw = Math.round(w * 0.7), bx = Math.round((w - bw) / 2);
  g.fillStyle = "#30333d";
  g.fillRect(bx, h / 2 - 8, bw, 20);
  g.fillStyle = "#3c82dc";
  g.fillRect(bx, h / 2 - 8, Math.round((bw * pct) / 100), 20);
  $("cursor").textContent = "the first run is being made";
}

// ---- the picture ----------------------------------------------------------------------
function loadImage(src) {
  return new Promise((resolve, reject) => {
    const img = new Image();
    img.onload = () => resolve(img);
    img.onerror = () => reject(new Error(`cannot load ${src}`));
    img.src = src;
  });
}

async function loadRadiance(which) {
  const res = await fetch(`/api/radiance?run=${which}`);
  state.radiance[which] = res.ok ? new Float32Array(await res.arrayBuffer()) : null;
}

// The settings panel and the scene's name, from /api/info: before the first run is
// done they show the settings it runs with.
async function loadInfo() {
  state.info = await api("/api/info");
  if (!$("fields").children.length) {
    buildForm(state.info.fields);
    $("depth").max = String(state.info.max_depth);
    fillForm(state.info.current ? state.info.current.settings : state.info.running || {});
  }
  $("scene").textContent = state.info.scene;
}

async function refresh() {
  await loadInfo();
  const cur = state.info.current;
  if (!cur) return;
  fillForm(cur.settings);
  // A new run: every answer about the old one goes at once, each card showing its
  // loading sign until the new run's answer is in.
  if (cur.id !== state.drawn) clearRunViews();
  state.drawn = cur.id;
  $("run-previous").disabled = !state.info.previous;
  $("layer-diff").disabled = !state.info.previous;
  // serve --photon-map: the other program's map beside every run, and its image.
  const om = state.info.other_map;
  $("run-other-label").hidden = !om;
  $("run-other").disabled = !state.info.other;
  $("other-title").hidden = !om;
  if (om) { $("other-title").textContent = om.title; $("run-other-name").textContent = `${om.name}'s map`; }
  $("layer-diff-image-label").hidden = !state.info.image;
  $("layer-diff-image").disabled = !state.info.image;
  if (!state.info.other && state.run === "other") setRun("current");
  // R, N and τ after the last iteration exist for an SPPM run only.
  const sppm = cur.settings.method === "sppm";
  for (const i of document.querySelectorAll(".sppm-layer")) i.disabled = !sppm;
  if (!sppm && state.layer.startsWith("sppm-")) { state.layer = "render"; $("layer-render").checked = true; }
  if (!state.info.previous && state.run === "previous") setRun("current");
  await Promise.all([loadRadiance("current"), state.info.previous ? loadRadiance("previous") : null,
    state.info.other ? loadRadiance("other") : null, state.info.image ? loadRadiance("image") : null]);
  await drawBase();
  showRun();
  $("cursor").textContent = "move over the image";
  if (state.pixel) await selectPixel(...state.pixel);
  if (state.photon) await followPhoton(state.photon.map, state.photon.id);
}

// Clears the views that belong to one run (the pixel's cards, its search, the photon)
// and shows the loading signs of those that will be asked again.
function clearRunViews() {
  state.explain = null; state.query = null; state.stepLegend = null; state.marksLegend = null;
  $("explain-body").replaceChildren();
  $("explain-panel").hidden = true;
  $("step-text").textContent = "";
  $("step-img").hidden = true;
  $("step-legend").replaceChildren();
  $("step-out").textContent = "";
  $("photon-body").replaceChildren(state.photon ? loadingSign("the photon's life") : "");
  $("photon-panel").hidden = !state.photon;
  if (state.pixel) {
    $("pixel-panel").replaceChildren(el("h2", {}, `Pixel ${state.pixel[0]},${state.pixel[1]}`), loadingSign("the new run's answers"));
    $("search-panel").hidden = false;
    $("step-text").replaceChildren(loadingSign("the search"));
  } else $("search-panel").hidden = true;
}

function showRun() {
  const r = runInfo();
  if (!r) return;
  $("runinfo").textContent = `run ${r.id} · ${r.settings.method} · ${r.width}×${r.height} · ${r.flags || "scene-file settings"}`;
  const t = $("timings");
  t.replaceChildren(el("tr", {}, el("th", {}, `timings, run ${r.id}`), el("th", {}, "s")));
  for (const row of r.timings) t.append(el("tr", {}, el("td", {}, row.stage), el("td", {}, fmt(row.seconds))));
}

async function drawBase() {
  const r = runInfo();
  if (!r) return;
  const canvas = $("picture");
  canvas.width = r.width;
  canvas.height = r.height;
  const ctx = canvas.getContext("2d");
  if (state.layer === "diff-image") drawImageDifference(ctx, r);
  else {
    const img = await loadImage(`/api/render.png?${runQuery()}&id=${r.id}`);
    ctx.drawImage(img, 0, 0);
  }
  await drawOverlay();
  setZoom(state.zoom);
}

// The colour maps' stops, the same as the server's (crates/inspect/src/figure/palette.rs).
const PALETTES = {
  viridis: [[68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141], [39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37]],
  cividis: [[0, 32, 77], [65, 77, 107], [124, 123, 120], [188, 175, 111], [255, 234, 70]],
  coolwarm: [[59, 76, 192], [141, 176, 254], [221, 221, 221], [244, 154, 123], [180, 4, 38]],
};
function ramp(stops, t) {
  const x = Math.min(Math.max(t, 0), 1) * (stops.length - 1);
  const i = Math.min(Math.floor(x), stops.length - 2), f = x - i;
  return stops[i].map((a, k) => Math.round(a + f * (stops[i + 1][k] - a)));
}

// A colour bar: a strip of the palette with the ends and ticks labelled.
function colourBar(palette, lo, hi, ticks, caption, scale) {
  const c = el("canvas", { width: "240", height: "12", class: "bar" });
  const g = c.getContext("2d");
  for (let x = 0; x < 240; x++) {
    const [r, gg, b] = ramp(PALETTES[palette] || PALETTES.viridis, x / 239);
    g.fillStyle = `rgb(${r},${gg},${b})`;
    g.fillRect(x, 0, 1, 12);
  }
  const marks = el("div", { class: "ticks" });
  // Each tick at its place along the bar; the ends' labels stay inside the bar, and a
  // tick whose label would come within 4 px of a label already kept (the ends first) is
  // left out, so that no two labels overlap. A label's width is measured in the ticks'
  // own font (11 px, the style sheet's).
  // On a log bar a value sits at its logarithm's place, as the server's bar draws it.
  const f = scale === "log" && lo > 0 ? Math.log10 : (v) => v;
  const at = (t) => (hi > lo ? (100 * (f(Math.max(t, lo)) - f(lo))) / (f(hi) - f(lo)) : 0);
  g.font = "11px system-ui, sans-serif";
  const extent = (t) => {
    const x = (at(t) / 100) * 240, w = g.measureText(short(t)).width;
    const left = at(t) <= 0 ? x : at(t) >= 100 ? x - w : x - w / 2;
    return [left, left + w];
  };
  const apart = (a, b) => { const [p, q] = [extent(a), extent(b)]; return p[1] + 4 <= q[0] || q[1] + 4 <= p[0]; };
  const ends = ticks.filter((t) => t === lo || t === hi);
  const kept = [...ends];
  for (const t of ticks) {
    if (!kept.includes(t) && kept.every((k) => apart(k, t))) kept.push(t);
  }
  for (const t of kept.sort((a, b) => a - b)) {
    const span = el("span", {}, short(t));
    span.style.left = `${at(t)}%`;
    if (at(t) <= 0) span.style.transform = "none";
    else if (at(t) >= 100) span.style.transform = "translateX(-100%)";
    marks.append(span);
  }
  return el("div", { class: "colourbar" }, el("div", {}, caption), c, marks);
}

// serve --image: photonscope's render of the run shown (its own map, or the other
// program's map in photonscope's eye pass) minus the other program's image, in luminance,
// on a diverging scale symmetric about 0 (red: the render brighter).
function drawImageDifference(ctx, r) {
  const a = state.radiance[state.run], b = state.radiance.image;
  const im = state.info.image;
  const img = ctx.createImageData(r.width, r.height);
  if (!a || !b || im.width !== r.width || im.height !== r.height) {
    $("legend").textContent = `The difference needs the image (${im.width}×${im.height}) and the run to be of the same size.`;
    ctx.putImageData(img, 0, 0);
    return;
  }
  const lum = (v, i) => 0.2126 * v[i] + 0.7152 * v[i + 1] + 0.0722 * v[i + 2];
  const d = new Float32Array(r.width * r.height);
  for (let p = 0; p < d.length; p++) d[p] = lum(a, 3 * p) - lum(b, 3 * p);
  // The bar ends at the 99th percentile of |difference|: a path tracer's few fireflies
  // would otherwise leave every other pixel grey. Beyond it the colour stays at the end.
  const sorted = Float32Array.from(d, Math.abs).sort();
  const max = sorted.length ? sorted[Math.min(sorted.length - 1, Math.floor(0.99 * sorted.length))] : 0;
  for (let p = 0; p < d.length; p++) {
    const c = ramp(PALETTES.coolwarm, max > 0 ? 0.5 + d[p] / (2 * max) : 0.5);
    img.data.set([c[0], c[1], c[2], 255], 4 * p);
  }
  ctx.putImageData(img, 0, 0);
  const whose = state.run === "other" ? `the render from ${state.info.other_map.name}'s map` : `photonscope's render (run ${r.id})`;
  $("legend").replaceChildren(
    el("div", { class: "title", id: "diff-image-title" }, `Difference of ${whose} and ${im.name}`),
    colourBar("coolwarm", -max, max, [-max, 0, max], `luminance render − luminance ${im.name}, W/(m² sr)`),
    el("div", { class: "note" }, "The bar ends at the 99th percentile of the difference's size; larger differences take its end colours."));
}

// The layer's file: the caustic map's pictures are prefixed `caustic-`.
function layerFile() {
  const perMap = ["kdtree.png", "radius.png", "count.png", "estimate.png", "bound.png"];
  return $("layer-map").value === "caustic" && perMap.includes(state.layer) ? `caustic-${state.layer}` : state.layer;
}

// The marks' legends, from the server's description of each marks picture (its words and
// colours are the ones gather.png and path.png draw).
async function showMarksLegend(urls) {
  const box = $("marks-legend");
  const key = urls.join(" ");
  if (state.marksLegend === key) return;
  state.marksLegend = key;
  if (urls.length) box.replaceChildren(loadingSign("the marks' legend")); else box.replaceChildren();
  try {
    const ds = await Promise.all(urls.map((u) => api(u)));
    if (state.marksLegend !== key) return;
    box.replaceChildren(...ds.flatMap((d) => [el("div", { class: "title" }, d.title), ...legendItems(d)]));
  } catch (err) {
    box.textContent = err.message;
  }
}

// A figure description's legend entries, each with the picture's own colour.
function legendItems(d) {
  return d.legend.map((e) => {
    const sw = el("span", { class: "swatch" });
    sw.style.background = e.colour;
    return el("div", {}, sw, e.label);
  });
}

// The figure's own description (title, legend, colour bar, notes), beside the picture.
async function showLegend(url) {
  const box = $("legend");
  // Only the latest layer's legend is shown, whichever answer comes back first.
  const token = (state.legendToken = (state.legendToken || 0) + 1);
  try {
    const d = await api(url);
    if (token !== state.legendToken) return;
    const items = [el("div", { class: "title" }, d.title), el("div", {}, d.subtitle), ...legendItems(d)];
    const b = d.colour_bar;
    if (b) items.push(colourBar(b.palette, b.min, b.max, b.ticks || [b.min, b.max], `${b.label} (${b.unit}${b.scale === "log" ? ", log scale" : ""})`, b.scale));
    for (const n of d.notes) items.push(el("div", { class: "note" }, n));
    box.replaceChildren(...items);
  } catch (err) {
    box.textContent = err.message;
  }
}

async function drawOverlay() {
  const r = runInfo();
  const ov = $("overlay");
  if (state.layer === "render" || state.layer === "diff-image" || !r) {
    ov.hidden = true;
    $("layer-loading").hidden = true;
    if (state.layer === "render") $("legend").textContent = "The render of the run shown, nearest-neighbour zoom; the cursor reads its radiance.";
  } else {
    // The difference of A and B is the server's picture too, of the two latest runs.
    const query = `name=${layerFile()}&depth=${state.depth}&${runQuery()}&id=${r.id}`;
    const [src, about] = state.layer === "diff"
      ? [`/api/difference.png?id=${state.info.current.id}`, `/api/difference.json?id=${state.info.current.id}`]
      : [`/api/overlay.png?${query}`, `/api/overlay.json?${query}`];
    if (ov.getAttribute("src") !== src) {
      // The old layer goes at once; the sign stays until the new one is drawn.
      ov.hidden = true;
      $("layer-loading").hidden = false;
      $("legend").replaceChildren(loadingSign("the layer's legend"));
      ov.src = src;
    } else ov.hidden = !ov.complete;
    showLegend(about);
  }
  drawMarks();
}

function drawMarks() {
  const g = $("mark-gather-img"), p = $("mark-path-img");
  const r = runInfo();
  const id = r ? r.id : 0;
  if (state.pixel && $("mark-gather").checked) {
    g.src = `/api/gather.png?x=${state.pixel[0]}&y=${state.pixel[1]}&legend=0&${runQuery()}&id=${id}`; g.hidden = false;
  } else g.hidden = true;
  const legends = [];
  if (state.pixel && $("mark-gather").checked) legends.push(`/api/gather.json?x=${state.pixel[0]}&y=${state.pixel[1]}&${runQuery()}&id=${id}`);
  if (state.photon && $("mark-path").checked) {
    p.src = `/api/path.png?photon=${state.photon.id}&map=${state.photon.map}&legend=0&${runQuery()}&id=${id}`; p.hidden = false;
    legends.push(`/api/path.json?photon=${state.photon.id}&map=${state.photon.map}&${runQuery()}&id=${id}`);
  } else p.hidden = true;
  showMarksLegend(legends);
}

function setZoom(z) {
  const r = runInfo();
  if (!r) return;
  state.zoom = Math.min(Math.max(z, 0.25), 64);
  const w = `${r.width * state.zoom}px`, h = `${r.height * state.zoom}px`;
  for (const e of [$("picture"), $("overlay"), $("mark-gather-img"), $("mark-path-img")]) { e.style.width = w; e.style.height = h; }
  $("zoom-text").textContent = `${fmt(state.zoom)}×`;
}

function fitZoom() {
  const r = runInfo();
  if (!r) return;
  const v = $("viewport");
  const z = Math.min((v.clientWidth - 24) / r.width, (v.clientHeight - 24) / r.height);
  setSlack(0, 0, 0, 0);
  setZoom(z);
}

// The next power of two up or down, so that each render pixel covers whole screen pixels.
function zoomStep(dir) {
  const k = Math.log2(state.zoom);
  return 2 ** (dir > 0 ? Math.floor(k + 1e-9) + 1 : Math.ceil(k - 1e-9) - 1);
}

// Room added around the picture (beyond its 10 px margin) so that the wheel can keep a
// pixel near the picture's edge under the cursor: a scroll cannot go past the content.
const slack = { top: 0, left: 0, bottom: 0, right: 0 };

function setSlack(top, left, bottom, right) {
  Object.assign(slack, { top, left, bottom, right });
  const s = $("stage").style;
  s.marginTop = `${10 + top}px`;
  s.marginLeft = `${10 + left}px`;
  s.marginBottom = `${10 + bottom}px`;
  s.marginRight = `${10 + right}px`;
}

// Scrolls the viewport so that the point `f` pixels into the picture (x or y) sits at
// the cursor's `client` coordinate, growing the slack on the side the scroll would pass.
function keepUnder(axis, client, f) {
  const v = $("viewport"), vr = v.getBoundingClientRect();
  const x = axis === "x";
  const start = x ? "left" : "top", end = x ? "right" : "bottom";
  const pr = $("picture").getBoundingClientRect();
  const scroll0 = x ? v.scrollLeft : v.scrollTop;
  const inner = x ? vr.left + v.clientLeft : vr.top + v.clientTop;
  // The point's place in the viewport's content, and the scroll that puts it at `client`.
  const content = (x ? pr.left : pr.top) - inner + scroll0 + f * state.zoom;
  let scroll = content - (client - inner);
  const grow = { ...slack };
  if (scroll < 0) { grow[start] += -scroll; scroll = 0; }
  const max = (x ? v.scrollWidth - v.clientWidth : v.scrollHeight - v.clientHeight) + grow[start] - slack[start];
  if (scroll > max) grow[end] += scroll - max;
  setSlack(grow["top"], grow["left"], grow["bottom"], grow["right"]);
  if (x) v.scrollLeft = scroll; else v.scrollTop = scroll;
}

// The wheel doubles or halves the zoom, keeping the pixel under the cursor in place.
function onWheel(ev) {
  ev.preventDefault();
  const [fx, fy] = pixelOf(ev);
  const zoom = zoomStep(ev.deltaY < 0 ? 1 : -1);
  // Zoomed out until the picture fits, nothing needs the slack any more.
  const r = runInfo(), v = $("viewport");
  if (r && r.width * zoom <= v.clientWidth && r.height * zoom <= v.clientHeight) setSlack(0, 0, 0, 0);
  setZoom(zoom);
  keepUnder("x", ev.clientX, fx);
  keepUnder("y", ev.clientY, fy);
}

function pixelOf(ev) {
  const rect = $("picture").getBoundingClientRect();
  return [(ev.clientX - rect.left) / state.zoom, (ev.clientY - rect.top) / state.zoom];
}

function onMove(ev) {
  const r = runInfo();
  if (!r) return;
  const [fx, fy] = pixelOf(ev);
  const x = Math.floor(fx), y = Math.floor(fy);
  if (x < 0 || y < 0 || x >= r.width || y >= r.height) return;
  const L = state.radiance[state.run];
  const i = 3 * (y * r.width + x);
  $("cursor").textContent = L ? `pixel ${x},${y}  L = (${fmt(L[i])}, ${fmt(L[i + 1])}, ${fmt(L[i + 2])})` : `pixel ${x},${y}`;
}

async function onClick(ev) {
  const r = runInfo();
  if (!r) return;
  const [fx, fy] = pixelOf(ev);
  if (ev.shiftKey) {
    for (const map of ["caustic", "global"]) {
      try { const f = await api(`/api/photon-at?x=${fx}&y=${fy}&map=${map}&${runQuery()}`); return followPhoton(f.map, f.photon); } catch (e) { /* try the other map */ }
    }
    return;
  }
  await selectPixel(Math.floor(fx), Math.floor(fy));
}

// ---- the pixel panel -------------------------------------------------------------------
function card(title, ...children) { return el("div", { class: "card" }, el("h3", {}, title), ...children); }

// Every number and sentence below comes from the explain model (/api/explain is
// `explain --json`); the page lays them out and computes nothing.
function lines(text) { return el("div", { class: "mono lines" }, (text || []).map((l) => l.trim()).filter(Boolean).join("\n")); }

function gatherCard(e) {
  const photons = e.photons || [];
  const traceable = state.run !== "other";
  const rowAttrs = (p) => (traceable ? { class: "click", title: "follow this photon", onclick: () => followPhoton(e.map, p.emission) } : {});
  const rows = photons.slice(0, 10).map((p) => el("tr", rowAttrs(p),
    el("td", {}, p.photon), el("td", {}, p.emission), el("td", {}, short(p.distance)), el("td", {}, svec(p.power)), el("td", {}, svec(p.contribution)), el("td", {}, `${short(p.share)}%`)));
  return card(`${e.map} map estimate`,
    lines(e.search),
    // The search's lines say what was refused within r; this adds the evictions.
    el("div", { class: "muted", id: `gather-refused-${e.map}` }, `${e.evicted} pushed out by nearer ones`),
    el("div", { class: "formula", id: `gather-formula-${e.map}` }, (e.formula.lines || []).join("\n")),
    el("div", { class: "muted mono" }, e.formula.text),
    photons.length ? el("table", { class: "data nowrap" }, el("tr", {}, el("th", {}, "photon"), el("th", {}, "emission"), el("th", {}, "d"), el("th", {}, "Φ_p (rgb)"), el("th", {}, "term (rgb)"), el("th", {}, "share")), ...rows) : "",
    photons.length > 10 ? el("div", { class: "muted" }, `nearest 10 of ${photons.length} photons used (all are in the JSON)${traceable ? "; click a row to follow the photon" : ""}`) : "");
}

// serve --photon-map: the clicked pixel's gathers in photonscope's map and in the other
// program's, side by side, with the same columns (both from explain --json).
function sideBySideCard(own, other, name) {
  const gathers = (e) => e.events.filter((s) => s.event === "gather");
  const noGlobal = (e) => (gathers(e).some((g) => g.map === "global") ? ""
    : el("div", { class: "note" }, "no global-map search at this pixel in this run (final gathering reads the precomputed irradiance instead)"));
  const column = (title, e, id) => el("div", { class: "side", id },
    el("h4", {}, title),
    el("div", { class: "mono" }, `L = ${svec(e.radiance)}`),
    noGlobal(e),
    ...gathers(e).filter((g) => g.found > 0 || g.map === "global").map((g) => el("div", {},
      el("div", { class: "muted" }, `${g.map} map: n = ${g.n}, r = ${short(g.r)}, found ${g.found} (${g.bound}), L = ${svec(g.estimate)}`),
      el("table", { class: "data nowrap" },
        el("tr", {}, el("th", {}, "photon"), el("th", {}, "d"), el("th", {}, "Φ_p (rgb)"), el("th", {}, "share")),
        ...(g.photons || []).slice(0, 8).map((p) => el("tr", {}, el("td", {}, p.photon), el("td", {}, short(p.distance)), el("td", {}, svec(p.power)), el("td", {}, `${short(p.share)}%`)))))));
  return card(`this pixel in both maps: photonscope's and ${name}'s`,
    el("div", { class: "muted" }, other.photon_map ? other.photon_map.replaces : ""),
    el("div", { class: "sides", id: "side-by-side" },
      column("photonscope's map", own, "side-own"), column(`${name}'s map`, other, "side-other")));
}

function lookupCard(e) {
  const recs = e.records || [];
  return card("irradiance cache lookup", lines(e.text),
    el("div", { class: "muted mono lines" }, recs.slice(0, 6).map((r) => r.text.trim()).join("\n") + (recs.length > 6 ? `\n… ${recs.length - 6} more records` : "")),
    el("div", { class: "mono" }, `E = Σ w E_i / Σ w = ${vec(e.irradiance)}`));
}

function sppmCard(s) {
  const it = s.iterations || [];
  const show = it.length <= 8 ? it : [...it.slice(0, 4), ...it.slice(-4)];
  return card(`SPPM: this pixel over ${it.length} iterations`, el("div", { class: "muted mono" }, s.formula),
    el("table", { class: "data nowrap" }, el("tr", {}, el("th", {}, "i"), el("th", {}, "R_i"), el("th", {}, "M_i"), el("th", {}, "N"), el("th", {}, "R"), el("th", {}, "L (rgb)")),
      ...show.map((r) => el("tr", {}, el("td", {}, r.iteration), el("td", {}, short(r.r_gather)), el("td", {}, r.m), el("td", {}, short(r.n)), el("td", {}, short(r.r)), el("td", {}, svec(r.radiance))))));
}

function eventCard(e) {
  switch (e.event) {
    case "camera_ray": return card("camera ray", lines(e.text));
    case "hit": return card(`hit ${e.depth}: ${e.object_name}`, lines(e.text));
    // A search that found nothing (the Cornell box's caustic map has no photons) has
    // no card: the model's own two lines say what it looked for and found.
    case "gather": return e.found > 0 ? gatherCard(e) : el("div", { class: "muted mono lines empty-gather" }, (e.search || []).slice(0, 2).map((l) => l.trim()).join("\n"));
    case "cache_lookup": return lookupCard(e);
    case "shadow_ray": case "final_gather_ray": return null;
    default: return (e.text && e.text.some((l) => l.trim())) ? card(e.event.replace(/_/g, " "), lines(e.text)) : null;
  }
}

// Where a gather's light came from: one row per origin with the model's shares
// (final-gather rays by the surface reached, or photons by the bounce that sent them).
function originsTable(o, id, photons) {
  if (!o || !o.rows || !o.rows.length) return "";
  const head = photons ? ["sent by", "path", "photons"] : ["reached", "rays", "Σ L (rgb)"];
  const cells = (r) => (photons ? [r.sent_by, r.path, r.photons] : [r.reached, r.rays, svec(r.sum)]);
  return el("div", { class: "origins" },
    el("div", { class: "muted" }, o.text),
    el("table", { class: "data origins-table", id },
      el("tr", {}, ...head.map((h) => el("th", {}, h)), el("th", {}, "share of the red, green, blue")),
      ...o.rows.map((r) => el("tr", {}, ...cells(r).map((c) => el("td", {}, c)), el("td", { class: "nowrap" }, svec(r.share))))));
}

// Jensen's gather beside final gathering: the global map read directly at the same
// point (what --final-gather 0 would read), its photons by origin and why it differs.
function jensenGatherCard(j, k) {
  const g = j.gather;
  return card("the global map read directly here: what --final-gather 0 would read (this pixel uses final gathering)",
    el("div", { class: "jensen-gather", id: `jensen-gather-${k}` },
      lines(j.text),
      lines(g.search),
      el("div", { class: "formula" }, (g.formula.lines || []).join("\n")),
      originsTable(g.origins, `jensen-origins-${k}`, true)));
}

// Final gathering: each cache record whose gather explain made again (the lookup's
// heaviest, or one made at this pixel), its rays by outcome and by origin; then the
// global map's gather at the same point, which the pixel does not use; and explain
// --out's two pictures of the gather, drawn by the server.
function finalGatherCards(e, x, y) {
  const records = [...(e.cache_records_used || []), ...(e.cache_records_made || [])];
  const cards = records.map((r) => card(`cache record ${r.record}'s gather: what this pixel uses`,
    el("div", { class: "mono lines gather-outcomes", "data-rays": r.outcomes.rays, "data-counts": JSON.stringify(r.outcomes.outcomes.map((o) => o.rays)) },
      [...r.text, r.result].map((l) => l.trim()).join("\n")),
    originsTable(r.origins, `fg-origins-${r.record}`, false)));
  cards.push(...(e.jensen_gathers || []).map(jensenGatherCard));
  const looked = e.events.some((s) => s.event === "cache_lookup" && s.records.length > 0);
  const gathered = records.length > 0 || e.events.some((s) => s.event === "final_gather");
  const run = runInfo() ? runInfo().id : 0;
  const url = (which) => `/api/final-gather.png?x=${x}&y=${y}&which=${which}&${runQuery()}&id=${run}`;
  const pic = (which, id, alt) => picture(url(which), id, alt);
  const pics = [];
  if (gathered) pics.push(pic("gather", "final-gather-img", "one gather's rays by outcome"));
  if (looked) pics.push(pic("lookup", "cache-lookup-img", "the cache records around the pixel"));
  if (pics.length) cards.push(card("final gathering, drawn (explain --out)", ...pics));
  return cards;
}

async function selectPixel(x, y) {
  state.pixel = [x, y];
  const r = runInfo();
  const panel = $("pixel-panel");
  // The latest click wins: an answer to an earlier one is dropped.
  const token = (state.pixelToken = (state.pixelToken || 0) + 1);
  panel.replaceChildren(el("h2", {}, `Pixel ${x},${y} · run ${r.id}`), loadingSign("the explanation"));
  $("explain-body").replaceChildren(loadingSign("the cards"));
  const search = loadSearch();
  try {
    const e = await api(`/api/explain?x=${x}&y=${y}&${runQuery()}`);
    if (token !== state.pixelToken) return;
    state.explain = e;
    panel.replaceChildren(el("h2", {}, `Pixel ${x},${y} · run ${r.id}`),
      el("div", {}, "radiance L = ", el("span", { class: "big", id: "pixel-radiance", "data-radiance": JSON.stringify(e.radiance) }, e.radiance.map(fmt).join(" "))),
      el("div", { class: "muted" }, `sRGB ${e.srgb8.join(", ")} at exposure ${fmt(e.exposure)}; ${e.samples} sample(s), showing sample ${e.sample}`),
      el("div", { class: "muted mono" }, `photonscope explain ${state.info.scene} --pixel ${x},${y} ${r.flags}${state.run === "other" ? ` --photon-map ${state.info.other_map.file}` : ""} --json`));
    const cards = [];
    if (state.info.other && state.run !== "previous") {
      const [own, other] = state.run === "other"
        ? [await api(`/api/explain?x=${x}&y=${y}&run=current`), e]
        : [e, await api(`/api/explain?x=${x}&y=${y}&run=other`)];
      cards.push(sideBySideCard(own, other, state.info.other_map.name));
    }
    cards.push(...e.events.map(eventCard).filter(Boolean));
    cards.push(...finalGatherCards(e, x, y));
    if (e.sppm) cards.push(sppmCard(e.sppm));
    cards.push(card("the pixel", lines(e.summary)));
    $("explain-body").replaceChildren(...cards);
    $("explain-panel").hidden = false;
  } catch (err) {
    if (token !== state.pixelToken) return;
    panel.replaceChildren(el("h2", {}, `Pixel ${x},${y}`), el("p", { class: "error" }, err.message));
    $("explain-panel").hidden = true;
  }
  drawMarks();
  await search;
}

// ---- stepping the search ---------------------------------------------------------------
async function loadSearch() {
  const map = $("search-map").value;
  const [x, y] = state.pixel;
  const token = (state.searchToken = (state.searchToken || 0) + 1);
  state.query = null;
  $("search-panel").hidden = false;
  $("step-text").replaceChildren(loadingSign("the search"));
  $("step-out").textContent = "";
  $("step-img").hidden = true;
  $("step-legend").replaceChildren();
  state.stepLegend = null;
  try {
    const q = await api(`/api/query?x=${x}&y=${y}&map=${map}&order=${$("search-order").value}&${runQuery()}`);
    if (token !== state.searchToken) return;
    state.query = q;
  } catch (err) {
    if (token !== state.searchToken) return;
    state.query = null;
    $("search-panel").hidden = false;
    $("step-text").textContent = err.message;
    $("step-img").hidden = true;
    return;
  }
  $("search-panel").hidden = false;
  $("step-img").hidden = false;
  $("step").max = String(state.query.steps.length);
  setStep(0);
}

// The step's sentence is the query model's (query's text prints the same one).
function describeStep(s) {
  if (!s) return state.query ? state.query.header.join("\n") : "";
  return s.text.trim();
}

function setStep(k) {
  const q = state.query;
  if (!q) return;
  state.step = Math.min(Math.max(k, 0), q.steps.length);
  $("step").value = String(state.step);
  $("step-out").textContent = `${state.step} / ${q.steps.length}`;
  $("step-text").textContent = describeStep(q.steps[state.step - 1]);
  // SPPM's own search at a pixel (its grid, the last iteration's photons) has its
  // steps in the model but no kd-tree to draw: no step picture, no legend.
  const pictured = q.order !== "sppm-grid";
  $("step-img").hidden = !pictured;
  $("step-legend").hidden = !pictured;
  if (!pictured) return;
  const [x, y] = state.pixel;
  // The run's id makes each run's pictures their own URLs: a new run's step 0 is not
  // the browser's cached step 0 of the run before.
  const id = runInfo() ? runInfo().id : 0;
  const src = `/api/step.png?x=${x}&y=${y}&map=${q.map}&order=${$("search-order").value}&step=${state.step}&plane=${$("search-plane").value}&${runQuery()}&id=${id}`;
  // The page shows the legend beside the picture (from step.json), so the picture
  // comes without it; the link opens the picture as query --steps draws it, legend and all.
  if ($("step-img").getAttribute("src") !== `${src}&legend=0`) {
    $("step-link").classList.add("loading");
    $("step-img").src = `${src}&legend=0`;
  }
  $("step-link").href = src;
  showStepLegend(src.replace("/api/step.png", "/api/step.json"));
}

// The step picture's legend, from its description (so its colours are the picture's);
// fetched once per search, as the entries do not change from step to step.
async function showStepLegend(url) {
  const key = url.replace(/&step=\d+/, "");
  if (state.stepLegend === key) return;
  state.stepLegend = key;
  try {
    $("step-legend").replaceChildren(...legendItems(await api(url)));
  } catch (err) {
    $("step-legend").textContent = err.message;
  }
}

// ---- following a photon ----------------------------------------------------------------
async function followPhoton(map, id) {
  state.photon = { map, id };
  const panel = $("photon-panel");
  panel.hidden = false;
  const body = $("photon-body");
  body.replaceChildren(loadingSign("the photon's life"));
  try {
    const t = await api(`/api/trace?photon=${id}&map=${map}&${runQuery()}`);
    const rows = t.events.map((e) => el("tr", {}, el("td", {}, e.event), el("td", { class: "mono lines" }, e.text.map((l) => l.trim()).join("\n"))));
    body.replaceChildren(el("div", {}, `photon ${t.emission} of the ${t.map} pass (${t.emitted} emitted); ${t.stored.length} stored`),
      el("div", { class: "muted" }, t.header.join(" ")),
      el("table", { class: "data" }, el("tr", {}, el("th", {}, "step"), el("th", {}, "what happened")), ...rows),
      el("div", { class: "muted mono" }, `photonscope trace ${state.info.scene} --photon ${id} --map ${map} ${runInfo().flags} --json`));
  } catch (err) {
    body.replaceChildren(el("p", { class: "error" }, err.message));
  }
  drawMarks();
}

// ---- wiring ----------------------------------------------------------------------------
function setRun(which) {
  state.run = which;
  for (const i of document.querySelectorAll("input[name=run]")) i.checked = i.value === which;
}

function wire() {
  $("overlay").addEventListener("load", () => {
    $("layer-loading").hidden = true;
    // Shown unless the layer has changed to one the page draws itself meanwhile.
    $("overlay").hidden = ["render", "diff-image"].includes(state.layer);
  });
  $("overlay").addEventListener("error", () => { $("layer-loading").hidden = true; });
  $("large-close").addEventListener("click", () => $("large").close());
  $("large").addEventListener("click", (ev) => { if (ev.target === $("large")) $("large").close(); });
  $("step-img").addEventListener("load", () => $("step-link").classList.remove("loading"));
  $("step-link").addEventListener("click", (ev) => { ev.preventDefault(); showLarge($("step-link").href); });
  for (const i of document.querySelectorAll("input[name=layer]")) i.addEventListener("change", async () => { state.layer = i.value; await drawBase(); });
  for (const i of document.querySelectorAll("input[name=run]")) i.addEventListener("change", async () => {
    setRun(i.value); showRun(); await drawBase(); if (state.pixel) await selectPixel(...state.pixel);
  });
  $("depth").addEventListener("input", () => { $("depth-out").textContent = $("depth").value; });
  $("depth").addEventListener("change", async () => { state.depth = Number($("depth").value); await drawOverlay(); });
  $("layer-map").addEventListener("change", drawOverlay);
  $("mark-gather").addEventListener("change", drawMarks);
  $("mark-path").addEventListener("change", drawMarks);
  $("zoom-in").addEventListener("click", () => setZoom(zoomStep(1)));
  $("zoom-out").addEventListener("click", () => setZoom(zoomStep(-1)));
  $("zoom-fit").addEventListener("click", fitZoom);
  $("stage").addEventListener("mousemove", onMove);
  $("stage").addEventListener("click", onClick);
  $("viewport").addEventListener("wheel", onWheel, { passive: false });
  $("settings").addEventListener("submit", submitSettings);
  $("step").addEventListener("input", () => setStep(Number($("step").value)));
  $("step-prev").addEventListener("click", () => setStep(state.step - 1));
  $("step-next").addEventListener("click", () => setStep(state.step + 1));
  $("search-map").addEventListener("change", loadSearch);
  $("search-order").addEventListener("change", loadSearch);
  $("search-plane").addEventListener("change", () => setStep(state.step));
  document.addEventListener("keydown", (ev) => {
    if (ev.target instanceof HTMLInputElement && ev.target.type === "text") return;
    if (ev.key === "ArrowRight") { setStep(state.step + 1); ev.preventDefault(); }
    else if (ev.key === "ArrowLeft") { setStep(state.step - 1); ev.preventDefault(); }
    else if (ev.key === "+") setZoom(zoomStep(1));
    else if (ev.key === "-") setZoom(zoomStep(-1));
  });
}

wire();
loadInfo().catch((e) => { $("form-error").textContent = e.message; }).then(poll).then(fitZoom);
