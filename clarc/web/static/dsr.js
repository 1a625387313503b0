/* The DSR viewer of the clinician's console: a session's graph at any instant.
 *
 * Data: GET /api/sessions/{id}/dsr?t=SECONDS (without t: the latest) gives
 *   {time, span: [t0, t1], nodes: [{id, type, attrs, x, y}],
 *    edges: [{src, dst, label, attrs, rt}], groups: [{type, x, y}],
 *    firings: [{time, agent, rule, text, kind}]}
 * with positions in abstract units (clarc/web/dsrview.py lays the graph out).
 *
 * Everything that comes from the data reaches the page as text (textContent,
 * createElementNS, setAttribute on attributes that are not URLs): a patient's
 * name or a spoken sentence may contain markup. No inline script or style
 * (the Content-Security-Policy is script-src 'self', style-src 'self').
 */
(function () {
  "use strict";

  const SVG_NS = "http://www.w3.org/2000/svg";
  const X_UNIT = 120;          // pixels per layout column
  const Y_UNIT = 100;          // pixels per layout row or tree level
  const RADIUS = 16;           // a node's circle
  const LIVE_POLL_MS = 1500;   // how often "live" asks for the latest graph
  const PLAY_TICK_MS = 250;    // how often "play" moves the slider
  const ID_CHARS = 22;         // a node's label is cut after this many characters

  // The palette of clarc/dsr/draw.py, so that the console and the figures agree.
  const COLOURS = {
    world: "#9e9e9e", room: "#bcaaa4", robot: "#4e79a7", person: "#f28e2b",
    clinician: "#e15759", status: "#76b7b2", test: "#59a14f", test_part: "#8cd17d",
    item: "#edc948", option: "#f1ce63", device: "#b07aa1", place: "#d4a6c8",
    joint: "#ff9da7", plan: "#9c755f", plan_action: "#c9b18f",
  };
  const OTHER = ["#a0cbe8", "#ffbe7d", "#86bcb6", "#fabfd2", "#d7b5a6"];
  const KINDS = new Set(["firing", "say", "plan", "error", "note", "patient", "voice", "session"]);

  const root = document.getElementById("dsr-viewer");
  if (!root) return;
  const byId = (id) => document.getElementById(id);
  const ui = {
    svg: byId("dsr-svg"), viewport: byId("dsr-viewport"), slider: byId("dsr-slider"),
    clock: byId("dsr-clock"), play: byId("dsr-play"), speed: byId("dsr-speed"), live: byId("dsr-live"),
    search: byId("dsr-search"), fit: byId("dsr-fit"), status: byId("dsr-status"),
    types: byId("dsr-types"), labels: byId("dsr-labels"), attrs: byId("dsr-attrs"),
    firings: byId("dsr-firings"), firingsAt: byId("dsr-firings-at"),
  };
  const sessionId = root.dataset.session || "";

  const state = {
    data: null,              // the last answer of the API
    selected: null,          // {kind: "node", id} or {kind: "edge", key}
    hiddenTypes: new Set(),
    hiddenLabels: new Set(),
    typeBoxes: new Map(),    // type -> {input, count}
    labelBoxes: new Map(),   // label -> {input, count}
    rendered: [],            // [{el, kind, item}] of the current drawing, for the search
    view: null,              // the SVG viewBox {x, y, w, h}
    fittedEmpty: false,      // the view was fitted to an empty graph: fit again when it fills
    wanted: undefined,       // the instant to load next (null: the latest); undefined: none
    loading: false,
    playTimer: null,
    drag: null,              // a pan in progress
    dragged: false,          // the last press moved the view: not a click
  };
  const itemOf = new WeakMap(); // a drawn element -> {kind, item}

  // ------------------------------------------------------------- helpers --

  function svgEl(name, attrs) {
    const el = document.createElementNS(SVG_NS, name);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (v !== null && v !== undefined) el.setAttribute(k, String(v));
    }
    return el;
  }

  function htmlEl(name, className, text) {
    const el = document.createElement(name);
    if (className) el.className = className;
    if (text !== undefined) el.textContent = text;
    return el;
  }

  function clear(el) {
    while (el.firstChild) el.removeChild(el.firstChild);
  }

  function colourOf(type) {
    if (Object.prototype.hasOwnProperty.call(COLOURS, type)) return COLOURS[type];
    let sum = 0;
    for (const ch of type) sum += ch.codePointAt(0); // as Python's sum(map(ord, type))
    return OTHER[sum % OTHER.length];
  }

  function clock(t) { // mm:ss.s, as the transcript writes times
    const tenths = Math.round(Math.max(t, 0) * 10);
    const minutes = Math.floor(tenths / 600);
    const rest = tenths % 600;
    const pad = (n) => String(n).padStart(2, "0");
    return `${pad(minutes)}:${pad(Math.floor(rest / 10))}.${rest % 10}`;
  }

  function shorten(text, chars) {
    return text.length <= chars ? text : text.slice(0, chars - 1) + "…";
  }

  function valueText(v) {
    return typeof v === "string" ? v : JSON.stringify(v);
  }

  function edgeKey(e) {
    return JSON.stringify([e.src, e.dst, e.label]);
  }

  function setStatus(text, isError) {
    ui.status.textContent = text;
    ui.status.classList.toggle("error", Boolean(isError));
  }

  // ------------------------------------------------------------- loading --

  function request(t) { // t: session seconds, or null for the latest
    state.wanted = t;
    if (!state.loading) pump();
  }

  // One request at a time; while it runs, only the last instant asked for waits.
  async function pump() {
    state.loading = true;
    try {
      while (state.wanted !== undefined) {
        const t = state.wanted;
        state.wanted = undefined;
        try {
          show(await load(t), t);
        } catch (err) {
          setStatus(`Cannot load the graph: ${err.message}`, true);
        }
      }
    } finally {
      state.loading = false;
    }
  }

  async function load(t) {
    let url = `/api/sessions/${encodeURIComponent(sessionId)}/dsr`;
    if (t !== null) url += `?t=${encodeURIComponent(t.toFixed(3))}`;
    const res = await fetch(url, {headers: {Accept: "application/json"}, credentials: "same-origin"});
    let body = null;
    try {
      body = await res.json();
    } catch (e) {
      body = null;
    }
    if (!res.ok || !body || !Array.isArray(body.nodes)) {
      throw new Error((body && body.error) || `${res.status} ${res.statusText}`);
    }
    return body;
  }

  function show(data, requested) {
    // The same number of change sets is the same graph: keep the drawing (and the focus in it).
    const same = state.data !== null && typeof data.changesets === "number" &&
                 state.data.changesets === data.changesets;
    state.data = data;
    const [t0, t1] = data.span;
    ui.slider.min = String(Math.floor(t0 * 10) / 10);
    ui.slider.max = String(Math.ceil(t1 * 10) / 10);
    if (requested === null && ui.live.checked) ui.slider.value = ui.slider.max;
    ui.clock.textContent = `${clock(data.time)} / ${clock(t1)}`;
    learnFilters(data);
    if (!same) render();
    showFirings(data.firings || [], data.time);
    showAttrs();
    setStatus(`${data.nodes.length} nodes, ${data.edges.length} edges at ${clock(data.time)}` +
              (ui.search.value ? ` · ${countMatches()} match(es)` : ""));
  }

  // ------------------------------------------------------------- filters --

  // A checkbox per node type (with its colour: the legend) and per edge label,
  // for every one seen so far, so that the lists do not jump as time moves.
  function learnFilters(data) {
    const types = new Map(), labels = new Map();
    for (const n of data.nodes) types.set(n.type, (types.get(n.type) || 0) + 1);
    for (const e of data.edges) labels.set(e.label, (labels.get(e.label) || 0) + 1);
    addBoxes(ui.types, state.typeBoxes, state.hiddenTypes, types, true);
    addBoxes(ui.labels, state.labelBoxes, state.hiddenLabels, labels, false);
  }

  function addBoxes(fieldset, boxes, hidden, counts, swatch) {
    const fresh = [...counts.keys()].filter((k) => !boxes.has(k));
    for (const name of fresh) {
      const label = htmlEl("label", "dsr-check");
      const input = document.createElement("input");
      input.type = "checkbox";
      input.checked = !hidden.has(name);
      input.addEventListener("change", () => {
        if (input.checked) hidden.delete(name); else hidden.add(name);
        render();
        showAttrs();
      });
      label.appendChild(input);
      if (swatch) {
        const mark = svgEl("svg", {width: 12, height: 12, "aria-hidden": "true", class: "dsr-swatch"});
        mark.appendChild(svgEl("circle", {cx: 6, cy: 6, r: 5.5, fill: colourOf(name)}));
        label.appendChild(mark);
      }
      label.appendChild(htmlEl("span", "dsr-name", name));
      const count = htmlEl("span", "dsr-count muted");
      label.appendChild(count);
      boxes.set(name, {input, count, label});
    }
    if (fresh.length) { // keep the list in alphabetical order
      for (const name of [...boxes.keys()].sort()) fieldset.appendChild(boxes.get(name).label);
    }
    for (const [name, box] of boxes) {
      const n = counts.get(name) || 0;
      box.count.textContent = ` (${n})`;
      box.label.classList.toggle("dsr-absent", n === 0);
    }
  }

  // ------------------------------------------------------------- drawing --

  function render() {
    const data = state.data;
    if (!data) return;
    clear(ui.viewport);
    state.rendered = [];
    const nodes = new Map(data.nodes.map((n) => [n.id, n]));
    const shown = (id) => nodes.has(id) && !state.hiddenTypes.has(nodes.get(id).type);
    const groups = svgEl("g", {class: "dsr-groups"});
    const edges = svgEl("g", {class: "dsr-edges"});
    const dots = svgEl("g", {class: "dsr-nodes"});

    for (const grp of data.groups || []) {
      if (state.hiddenTypes.has(grp.type)) continue;
      const label = svgEl("text", {x: grp.x * X_UNIT, y: grp.y * Y_UNIT, class: "dsr-group"});
      label.textContent = grp.type;
      groups.appendChild(label);
    }
    const lanes = new Map(); // how many edges already join the same two nodes (they bend apart)
    for (const e of data.edges) {
      if (!shown(e.src) || !shown(e.dst) || state.hiddenLabels.has(e.label)) continue;
      const pair = JSON.stringify([e.src, e.dst].sort());
      const lane = lanes.get(pair) || 0;
      lanes.set(pair, lane + 1);
      edges.appendChild(drawEdge(e, nodes.get(e.src), nodes.get(e.dst), lane));
    }
    for (const n of data.nodes) {
      if (shown(n.id)) dots.appendChild(drawNode(n));
    }
    ui.viewport.append(groups, edges, dots);
    if (!state.view || state.fittedEmpty) fit();
    markSelected();
    applySearch();
  }

  function drawNode(n) {
    const g = svgEl("g", {class: "dsr-node", transform: `translate(${n.x * X_UNIT},${n.y * Y_UNIT})`,
                          tabindex: 0, role: "button", "aria-label": `${n.id} (${n.type})`});
    g.appendChild(svgEl("circle", {r: RADIUS, fill: colourOf(n.type)}));
    const label = svgEl("text", {y: RADIUS + 14, class: "dsr-node-id"});
    label.textContent = shorten(n.id, ID_CHARS);
    g.appendChild(label);
    const title = svgEl("title");
    title.textContent = `${n.id} (${n.type})`;
    g.appendChild(title);
    remember(g, "node", n);
    return g;
  }

  function drawEdge(e, a, b, lane) {
    const x1 = a.x * X_UNIT, y1 = a.y * Y_UNIT, x2 = b.x * X_UNIT, y2 = b.y * Y_UNIT;
    const g = svgEl("g", {class: e.rt ? "dsr-edge dsr-rt" : "dsr-edge", tabindex: 0, role: "button",
                          "aria-label": `${e.src} ${e.label} ${e.dst}`});
    let d, lx = 0, ly = 0;
    if (e.rt) { // a tree line, parent above child
      d = `M${x1},${y1} L${x2},${y2}`;
    } else {
      // A quadratic curve bent to the left of its direction (so a -> b and b -> a
      // part), more for each further edge between the same two nodes; it ends at
      // the circle's border so that the arrowhead shows.
      const dx = x2 - x1, dy = y2 - y1, len = Math.hypot(dx, dy) || 1;
      const bend = (0.12 + 0.18 * lane) * len;
      const cx = (x1 + x2) / 2 + (dy / len) * bend, cy = (y1 + y2) / 2 - (dx / len) * bend;
      const tx = x2 - cx, ty = y2 - cy, tl = Math.hypot(tx, ty) || 1;
      const ex = x2 - (tx / tl) * (RADIUS + 2), ey = y2 - (ty / tl) * (RADIUS + 2);
      d = `M${x1},${y1} Q${cx},${cy} ${ex},${ey}`;
      lx = 0.25 * x1 + 0.5 * cx + 0.25 * ex;
      ly = 0.25 * y1 + 0.5 * cy + 0.25 * ey;
    }
    g.appendChild(svgEl("path", {d, class: "dsr-hit"})); // a wide invisible stroke to click on
    g.appendChild(svgEl("path", {d, class: "dsr-line", "marker-end": e.rt ? null : "url(#dsr-arrow)"}));
    if (!e.rt) {
      const label = svgEl("text", {x: lx, y: ly, class: "dsr-edge-label"});
      label.textContent = e.label;
      g.appendChild(label);
    }
    const title = svgEl("title");
    title.textContent = `${e.src} -${e.label}-> ${e.dst}`;
    g.appendChild(title);
    remember(g, "edge", e);
    return g;
  }

  function remember(el, kind, item) {
    itemOf.set(el, {kind, item});
    state.rendered.push({el, kind, item});
  }

  // ------------------------------------------------------------- selection --

  function isSelected(kind, item) {
    const s = state.selected;
    if (!s || s.kind !== kind) return false;
    return kind === "node" ? s.id === item.id : s.key === edgeKey(item);
  }

  function markSelected() {
    for (const r of state.rendered) r.el.classList.toggle("dsr-selected", isSelected(r.kind, r.item));
  }

  function select(found) {
    state.selected = !found ? null :
      found.kind === "node" ? {kind: "node", id: found.item.id} : {kind: "edge", key: edgeKey(found.item)};
    markSelected();
    showAttrs();
  }

  function findItem(target) {
    for (let el = target; el && el !== ui.svg; el = el.parentNode) {
      const found = itemOf.get(el);
      if (found) return found;
    }
    return null;
  }

  // The attributes of the selected node or edge at the current instant.
  function showAttrs() {
    const box = ui.attrs;
    clear(box);
    box.appendChild(htmlEl("h2", "", "Attributes"));
    const s = state.selected, data = state.data;
    if (!s || !data) {
      box.appendChild(htmlEl("p", "muted", "Click a node or an edge."));
      return;
    }
    let title, item;
    if (s.kind === "node") {
      item = data.nodes.find((n) => n.id === s.id);
      title = item ? `${item.id} (${item.type})` : s.id;
    } else {
      item = data.edges.find((e) => edgeKey(e) === s.key);
      const [src, dst, label] = JSON.parse(s.key);
      title = `${src} -${label}-> ${dst}`;
    }
    box.appendChild(htmlEl("h3", "dsr-attrs-title", title));
    if (!item) {
      box.appendChild(htmlEl("p", "muted", "Not in the DSR at this instant."));
      return;
    }
    const entries = Object.entries(item.attrs || {});
    if (!entries.length) {
      box.appendChild(htmlEl("p", "muted", "No attributes."));
      return;
    }
    const dl = htmlEl("dl", "dsr-attr-list");
    for (const [k, v] of entries) {
      dl.appendChild(htmlEl("dt", "", k));
      dl.appendChild(htmlEl("dd", "", valueText(v)));
    }
    box.appendChild(dl);
  }

  // ------------------------------------------------------------- search --

  function matches(kind, item, q) {
    const words = kind === "node" ? [item.id, item.type] : [item.label, item.src, item.dst];
    for (const [k, v] of Object.entries(item.attrs || {})) words.push(k, valueText(v));
    return words.some((w) => String(w).toLowerCase().includes(q));
  }

  function applySearch() {
    const q = ui.search.value.trim().toLowerCase();
    for (const r of state.rendered) {
      const hit = q !== "" && matches(r.kind, r.item, q);
      r.el.classList.toggle("dsr-match", hit);
      r.el.classList.toggle("dsr-dim", q !== "" && !hit);
    }
  }

  function countMatches() {
    return state.rendered.filter((r) => r.el.classList.contains("dsr-match")).length;
  }

  // ------------------------------------------------------------- firings --

  function showFirings(list, t) {
    clear(ui.firings);
    ui.firingsAt.textContent = clock(t);
    if (!list.length) {
      ui.firings.appendChild(htmlEl("li", "muted", "Nothing recorded within 5 s of this instant."));
      return;
    }
    for (const f of list) {
      const kind = KINDS.has(f.kind) ? f.kind : "firing";
      const li = htmlEl("li", `dsr-kind-${kind} ${f.time <= t + 1e-9 ? "dsr-past" : "dsr-future"}`);
      li.tabIndex = 0;
      li.dataset.time = String(Number(f.time));
      li.title = "Show the graph at this instant";
      li.appendChild(htmlEl("span", "dsr-when", clock(f.time)));
      li.appendChild(htmlEl("span", "dsr-who", `${f.agent}.${f.rule}`));
      li.appendChild(htmlEl("span", "dsr-what", f.text));
      ui.firings.appendChild(li);
    }
  }

  function goTo(t) { // the exact instant: the slider's steps could fall just before it
    stopPlaying();
    setLive(false);
    ui.slider.value = String(t);
    request(t);
  }

  // ------------------------------------------------------------- time --

  function setLive(on) {
    ui.live.checked = on;
    if (on) {
      stopPlaying();
      request(null);
    }
  }

  function stopPlaying() {
    if (state.playTimer !== null) clearInterval(state.playTimer);
    state.playTimer = null;
    ui.play.textContent = "Play";
    ui.play.setAttribute("aria-pressed", "false");
  }

  function startPlaying() {
    setLive(false);
    if (Number(ui.slider.value) >= Number(ui.slider.max)) ui.slider.value = ui.slider.min;
    ui.play.textContent = "Pause";
    ui.play.setAttribute("aria-pressed", "true");
    state.playTimer = setInterval(() => {
      const step = Number(ui.speed.value) * PLAY_TICK_MS / 1000;
      const end = Number(ui.slider.max);
      const t = Math.min(Number(ui.slider.value) + step, end);
      ui.slider.value = String(t);
      request(Number(ui.slider.value));
      if (t >= end) stopPlaying();
    }, PLAY_TICK_MS);
  }

  // ------------------------------------------------------------- pan and zoom --

  function setView(v) {
    state.view = v;
    ui.svg.setAttribute("viewBox", `${v.x} ${v.y} ${v.w} ${v.h}`);
  }

  function fit() {
    const data = state.data;
    state.fittedEmpty = !data || !data.nodes.length;
    if (state.fittedEmpty) {
      setView({x: -X_UNIT, y: -Y_UNIT, w: 8 * X_UNIT, h: 6 * Y_UNIT});
      return;
    }
    const xs = data.nodes.map((n) => n.x * X_UNIT), ys = data.nodes.map((n) => n.y * Y_UNIT);
    for (const grp of data.groups || []) ys.push(grp.y * Y_UNIT);
    const margin = 70;
    const x = Math.min(...xs) - margin, y = Math.min(...ys) - margin;
    setView({x, y, w: Math.max(...xs) + margin - x, h: Math.max(...ys) + margin - y});
  }

  function toSvg(clientX, clientY) {
    const ctm = ui.svg.getScreenCTM();
    if (!ctm) return null;
    const p = ui.svg.createSVGPoint();
    p.x = clientX;
    p.y = clientY;
    return p.matrixTransform(ctm.inverse());
  }

  function onWheel(ev) {
    if (!state.view) return;
    ev.preventDefault();
    const p = toSvg(ev.clientX, ev.clientY);
    if (!p) return;
    const v = state.view;
    const k = Math.min(Math.max(Math.exp(ev.deltaY * 0.0015), 0.5), 2);
    if ((k < 1 && v.w < 2 * X_UNIT) || (k > 1 && v.w > 200 * X_UNIT)) return;
    setView({x: p.x - (p.x - v.x) * k, y: p.y - (p.y - v.y) * k, w: v.w * k, h: v.h * k});
  }

  function onPointerDown(ev) {
    if (ev.button !== 0 || !state.view) return;
    const ctm = ui.svg.getScreenCTM();
    state.drag = {x: ev.clientX, y: ev.clientY, view: state.view, scale: ctm ? ctm.a : 1, id: ev.pointerId,
                  moving: false};
    state.dragged = false;
  }

  function onPointerMove(ev) {
    const d = state.drag;
    if (!d || ev.pointerId !== d.id) return;
    const dx = ev.clientX - d.x, dy = ev.clientY - d.y;
    if (!d.moving && Math.hypot(dx, dy) < 4) return; // a click, so far
    if (!d.moving) {
      d.moving = true;
      ui.svg.setPointerCapture(ev.pointerId); // only now: capturing retargets the click
      ui.svg.classList.add("dsr-panning");
    }
    setView({...d.view, x: d.view.x - dx / d.scale, y: d.view.y - dy / d.scale});
  }

  function onPointerUp(ev) {
    const d = state.drag;
    if (!d || ev.pointerId !== d.id) return;
    state.dragged = d.moving;
    state.drag = null;
    ui.svg.classList.remove("dsr-panning");
  }

  // ------------------------------------------------------------- wiring --

  ui.svg.addEventListener("wheel", onWheel, {passive: false});
  ui.svg.addEventListener("pointerdown", onPointerDown);
  ui.svg.addEventListener("pointermove", onPointerMove);
  ui.svg.addEventListener("pointerup", onPointerUp);
  ui.svg.addEventListener("pointercancel", onPointerUp);
  ui.svg.addEventListener("click", (ev) => {
    if (state.dragged) {
      state.dragged = false;
      return;
    }
    select(findItem(ev.target));
  });
  ui.svg.addEventListener("keydown", (ev) => {
    if (ev.key !== "Enter" && ev.key !== " ") return;
    const found = findItem(ev.target);
    if (found) {
      ev.preventDefault();
      select(found);
    }
  });

  ui.slider.addEventListener("input", () => {
    stopPlaying();
    setLive(false);
    ui.clock.textContent = `${clock(Number(ui.slider.value))} / ${clock(Number(ui.slider.max))}`;
    request(Number(ui.slider.value));
  });
  ui.play.addEventListener("click", () => {
    if (state.playTimer !== null) stopPlaying(); else startPlaying();
  });
  ui.live.addEventListener("change", () => setLive(ui.live.checked));
  ui.search.addEventListener("input", () => {
    applySearch();
    if (state.data) {
      setStatus(ui.search.value.trim() ? `${countMatches()} match(es)` :
        `${state.data.nodes.length} nodes, ${state.data.edges.length} edges at ${clock(state.data.time)}`);
    }
  });
  ui.fit.addEventListener("click", fit);
  ui.firings.addEventListener("click", (ev) => {
    const li = ev.target.closest("li[data-time]");
    if (li) goTo(Number(li.dataset.time));
  });
  ui.firings.addEventListener("keydown", (ev) => {
    const li = ev.target.closest("li[data-time]");
    if (li && (ev.key === "Enter" || ev.key === " ")) {
      ev.preventDefault();
      goTo(Number(li.dataset.time));
    }
  });

  setInterval(() => {
    if (ui.live.checked && !document.hidden) request(null);
  }, LIVE_POLL_MS);

  const t1 = Number(root.dataset.t1);
  request(ui.live.checked || !Number.isFinite(t1) ? null : t1);
})();
