// mimesis studio: the page's script. Plain JavaScript, no libraries, nothing fetched but the
// studio's own JSON API (docs/formats.md, "Studio").
"use strict";

const SVG = "http://www.w3.org/2000/svg"; // the SVG namespace (a name, never fetched)
const $ = (id) => document.getElementById(id);
const state = {
  file: null,       // the rule file in the editor (API name)
  diagnostics: [],  // the editor file's diagnostics
  failing: null,    // [start, end] of a failing literal to highlight (characters)
  view: null,       // the scene document of /api/scene
  tasks: [],        // /api/tasks
  answer: null,     // the last /api/query answer
  selected: null,   // the selected object id
};

function status(text, error) {
  const s = $("status");
  s.textContent = text;
  s.className = error ? "error" : "";
}

// Calls the API; resolves to the JSON document, or rejects with the server's reason.
async function api(method, path, body) {
  const opts = { method, headers: {} };
  if (body !== undefined) {
    opts.headers["Content-Type"] = "application/json";
    opts.body = JSON.stringify(body);
  }
  const r = await fetch(path, opts);
  const doc = await r.json();
  if (!r.ok) {
    const e = new Error(doc.error || ("HTTP " + r.status));
    e.doc = doc;
    e.status = r.status;
    throw e;
  }
  return doc;
}

function el(tag, attrs, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs || {})) {
    if (k === "onclick") e.addEventListener("click", v);
    else if (k === "class") e.className = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function svg(tag, attrs, text) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs || {})) e.setAttribute(k, v);
  if (text !== undefined) e.textContent = text;
  return e;
}

// ---------------------------------------------------------------- rules editor

// Byte offset (UTF-8, as the engine counts) to a JavaScript string index.
function byteToIndex(text, bytes) {
  let b = 0, i = 0;
  for (const ch of text) {
    if (b >= bytes) break;
    const c = ch.codePointAt(0);
    b += c < 0x80 ? 1 : c < 0x800 ? 2 : c < 0x10000 ? 3 : 4;
    i += ch.length;
  }
  return i;
}

function escapeHtml(s) {
  return s.replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
}

// Draws the backdrop: the text with the diagnostics' spans underlined and the failing
// literal highlighted.
function paintBackdrop() {
  const text = $("text").value;
  const marks = [];
  for (const d of state.diagnostics) {
    let s = byteToIndex(text, d.start), e = byteToIndex(text, d.end);
    if (e <= s) e = Math.min(text.length, s + 1);
    marks.push([s, e, "err"]);
  }
  if (state.failing) marks.push([state.failing[0], state.failing[1], "fail"]);
  marks.sort((a, b) => a[0] - b[0]);
  let html = "", at = 0;
  for (const [s, e, cls] of marks) {
    if (s < at) continue;
    html += escapeHtml(text.slice(at, s)) + `<span class="${cls}">` + escapeHtml(text.slice(s, e) || " ") + "</span>";
    at = Math.max(e, s);
  }
  html += escapeHtml(text.slice(at)) + "\n";
  $("backdrop").innerHTML = html;
  $("backdrop").scrollTop = $("text").scrollTop;
}

function showDiagnostics(list, warnings, ok) {
  const ul = $("diagnostics");
  ul.replaceChildren();
  for (const d of list) ul.append(el("li", { "data-kind": d.kind }, d.rendered || d.message));
  for (const w of warnings || []) ul.append(el("li", { class: "warning" }, w.rendered || w.message));
  if (ok) ul.append(el("li", { class: "ok" }, ok));
}

let checkTimer = null;
let checkSeq = 0;
function scheduleCheck() {
  state.failing = null;
  clearTimeout(checkTimer);
  checkTimer = setTimeout(checkNow, 250);
}

async function checkNow() {
  if (!state.file) return;
  const seq = ++checkSeq;
  const text = $("text").value;
  try {
    const r = await api("POST", "/api/check", { file: state.file, text });
    if (seq !== checkSeq) return;
    const path = editorPath();
    state.diagnostics = r.diagnostics.filter((d) => d.file === path);
    const others = r.diagnostics.filter((d) => d.file !== path);
    showDiagnostics(r.diagnostics, r.warnings, r.loads ? "loads: no diagnostics" : null);
    if (others.length && !state.diagnostics.length) status("other files have diagnostics");
    paintBackdrop();
  } catch (e) {
    status(e.message, true);
  }
}

let filePaths = {};
function editorPath() {
  return filePaths[state.file] || null;
}

async function loadFiles(select) {
  const r = await api("GET", "/api/rules");
  const sel = $("rule-file");
  sel.replaceChildren();
  filePaths = {};
  for (const f of r.files) {
    filePaths[f.name] = f.path;
    sel.append(el("option", { value: f.name }, f.name));
  }
  const want = select || state.file || (r.files[0] && r.files[0].name);
  if (want) {
    if (!filePaths[want]) sel.append(el("option", { value: want }, want));
    sel.value = want;
    await openFile(want);
  }
}

// Unsaved texts by file, so that switching files loses no edit.
const drafts = {};

async function openFile(name, keepText) {
  if (state.file && state.file !== name) drafts[state.file] = $("text").value;
  state.file = name;
  $("rule-file").value = name;
  if (!keepText && drafts[name] !== undefined) {
    $("text").value = drafts[name];
  } else if (!keepText) {
    try {
      const r = await api("GET", "/api/rules/" + name);
      $("text").value = r.text;
      filePaths[name] = r.path;
    } catch (e) {
      if (e.status !== 404) throw e;
      $("text").value = "";
    }
  }
  state.diagnostics = [];
  paintBackdrop();
  await checkNow();
}

async function save() {
  try {
    // Ask first: a text that does not load is refused here, without a failing request.
    const c = await api("POST", "/api/check", { file: state.file, text: $("text").value });
    if (!c.saveable) {
      state.diagnostics = c.diagnostics.filter((d) => d.file === editorPath());
      showDiagnostics(c.diagnostics, c.warnings);
      paintBackdrop();
      return status(`${state.file} does not load; nothing was written`, true);
    }
    const r = await api("PUT", "/api/rules/" + state.file, { text: $("text").value });
    delete drafts[r.file];
    status("saved " + r.file);
    showDiagnostics([], r.warnings, "saved: it loads");
    await loadFiles(state.file);
    await loadTasks();
    await loadKb();
  } catch (e) {
    status(e.message.split("\n")[0], true);
    if (e.doc && e.doc.diagnostics) {
      state.diagnostics = e.doc.diagnostics.filter((d) => d.file === editorPath());
      showDiagnostics(e.doc.diagnostics);
      paintBackdrop();
    }
  }
}

// ---------------------------------------------------------------- scenes

function readFile(input, as) {
  const f = input.files && input.files[0];
  if (!f) return Promise.reject(new Error("choose a file for " + input.id));
  return new Promise((ok, fail) => {
    const r = new FileReader();
    r.onload = () => ok(r.result);
    r.onerror = () => fail(r.error);
    if (as === "text") r.readAsText(f);
    else r.readAsDataURL(f);
  });
}

function extOf(input) {
  const n = (input.files && input.files[0] && input.files[0].name) || "";
  const m = n.match(/\.([A-Za-z0-9]+)$/);
  return m ? m[1].toLowerCase() : "avi";
}

async function sceneRequest() {
  const src = $("scene-source").value;
  if (src === "seed") {
    const req = { source: "seed", seed: Number($("seed").value || 0) };
    if ($("objects").value !== "") req.objects = Number($("objects").value);
    if ($("world-task").value) req.task = $("world-task").value;
    return req;
  }
  if (src === "json") return { source: "json", scene: JSON.parse(await readFile($("scene-file"), "text")) };
  if (src === "image") {
    return { source: "image", image: await readFile($("image-file")),
             calibration: JSON.parse(await readFile($("image-calib"), "text")) };
  }
  return { source: "demo", video: await readFile($("demo-video")), ext: extOf($("demo-video")),
           calibration: JSON.parse(await readFile($("demo-calib"), "text")) };
}

async function loadScene() {
  try {
    status("loading the scene…");
    state.view = await api("POST", "/api/scene", await sceneRequest());
    state.answer = null;
    state.selected = null;
    $("answer").replaceChildren();
    $("stills").replaceChildren();
    drawScene();
    const n = state.view.scene.objects.length;
    const roles = state.view.roles.map((r) => `${r.role}=${r.object}`).join(" ");
    $("scene-info").textContent = `${n} objects, ${state.view.scene.zones ? state.view.scene.zones.length : 0} zones` +
      (roles ? `; roles ${roles}` : "") + (state.view.motions.length ? `; ${state.view.motions.length} motions` : "");
    status("scene loaded");
  } catch (e) {
    status(e.message, true);
  }
}

// The drawing frame: image pixels when there is an image (or a calibration), else the table
// seen from above (x right, y up, 1 m = 500 units).
function frame() {
  const v = state.view;
  if (v.image_size && v.outlines.every((o) => o.image)) {
    return { w: v.image_size[0], h: v.image_size[1], pts: (o) => o.image };
  }
  const s = 500, w = 1.2 * s, h = 0.8 * s;
  return { w, h, pts: (o) => o.table.map(([x, y]) => [x * s, h - y * s]), table: true };
}

function drawScene() {
  const v = state.view, g = $("scene");
  g.replaceChildren();
  if (!v) return;
  const f = frame();
  g.setAttribute("viewBox", `0 0 ${f.w} ${f.h}`);
  if (v.image) g.append(svg("image", { href: v.image, x: 0, y: 0, width: f.w, height: f.h }));
  else if (f.table) g.append(svg("rect", { x: 0, y: 0, width: f.w, height: f.h, fill: "#d9cdb4" }));
  for (const z of v.zones) {
    const p = f.pts(z);
    g.append(svg("polygon", { class: "zone", points: p.map((q) => q.join(",")).join(" ") }));
    g.append(svg("text", { class: "label", x: p[0][0] + 3, y: p[0][1] - 3 }, z.zone));
  }
  const best = bestObjects(), closest = closestObjects();
  for (const o of v.outlines) {
    const p = f.pts(o);
    const rgb = o.rgb.map((c) => Math.round(c * 255)).join(",");
    let cls = "obj";
    if (best[o.object]) cls += " best";
    else if (closest.has(o.object)) cls += " closest";
    if (state.selected === o.object) cls += " selected";
    const poly = svg("polygon", { class: cls, points: p.map((q) => q.join(",")).join(" "),
                                  fill: `rgb(${rgb})`, "data-object": o.object });
    poly.addEventListener("click", () => selectObject(o.object));
    g.append(poly);
    const cx = p.reduce((a, q) => a + q[0], 0) / p.length, cy = p.reduce((a, q) => a + q[1], 0) / p.length;
    g.append(svg("text", { class: "label", x: cx - 8, y: cy + 4 }, o.object));
    if (best[o.object]) g.append(svg("text", { class: "role", x: cx - 8, y: cy - 14 }, best[o.object]));
  }
}

// Object → the variable(s) the best binding gives it.
function bestObjects() {
  const a = state.answer, out = {};
  if (!a || !a.can_do || !a.bindings.length) return out;
  for (const [k, v] of Object.entries(a.bindings[0].vars)) out[v] = out[v] ? out[v] + "," + k : k;
  return out;
}

function closestObjects() {
  const a = state.answer, out = new Set();
  if (!a || a.can_do || !a.explanation) return out;
  for (const c of a.explanation.closest) {
    out.add(c.object);
    for (const v of Object.values(c.vars)) out.add(v);
  }
  return out;
}

// ---------------------------------------------------------------- ask

async function loadTasks() {
  const sel = $("task-pick");
  try {
    const r = await api("GET", "/api/tasks");
    state.tasks = r.tasks;
  } catch (e) {
    state.tasks = [];
    status("the rules do not load: " + e.message.split("\n")[0], true);
  }
  const keep = sel.value;
  sel.replaceChildren(el("option", { value: "" }, "pick a task…"));
  for (const t of state.tasks) sel.append(el("option", { value: t.name }, `${t.name}(${t.params.join(", ")})`));
  if (state.tasks.some((t) => t.name === keep)) sel.value = keep;
}

function taskOf(query) {
  return query.split("(")[0].trim();
}

function sym(text, symbol) {
  return el("span", { class: "sym", "data-symbol": symbol, onclick: () => ground(symbol) }, text);
}

async function ask() {
  const query = $("query").value.trim();
  if (!state.view) return status("load a scene first", true);
  if (!query) return status("type a query or pick a task", true);
  try {
    const t0 = performance.now();
    state.answer = await api("POST", "/api/query", { query, scene: state.view.scene });
    status(`answered in ${Math.round(performance.now() - t0)} ms`);
  } catch (e) {
    state.answer = null;
    status(e.message.split("\n")[0], true);
    $("answer").replaceChildren(el("pre", { class: "cannot" }, e.message));
    drawScene();
    return;
  }
  showAnswer(query);
  drawScene();
}

// A value as the query language writes it: a number, a plain symbol, or a quoted one.
function term(v) {
  return typeof v === "number" || /^[a-z][A-Za-z0-9_]*$/.test(v) ? String(v) : `"${v}"`;
}

// A relation's tuples (a query of a relation, not a task): each one a fact to prove.
function showTuples(query, a) {
  const box = $("answer"), n = a.bindings.length;
  box.append(el("p", {}, el("b", {}, `${query}: `), n ? `${n} tuple${n === 1 ? "" : "s"}` : "no tuple holds"));
  const m = query.match(/\((.*)\)/);
  const qargs = m ? m[1].split(",").map((x) => x.trim()).filter(Boolean) : [];
  a.bindings.slice(0, 50).forEach((b) => {
    const args = qargs.map((x) => (b.vars[x] !== undefined ? term(b.vars[x]) : x));
    const lit = `${taskOf(query)}(${args.join(", ")})`;
    box.append(el("div", { class: "binding" },
      el("span", { class: "sym derived", "data-literal": lit, onclick: () => prove(lit) }, lit)));
  });
  if (n > 50) box.append(el("p", {}, `… and ${n - 50} more`));
}

function showAnswer(query) {
  const a = state.answer, box = $("answer");
  box.replaceChildren();
  if (a.can_do === undefined) return showTuples(query, a);
  if (a.can_do) {
    box.append(el("p", {}, el("b", {}, `${query}: can do`), ` — ${a.bindings.length} binding${a.bindings.length === 1 ? "" : "s"}, best first`));
    a.bindings.slice(0, 20).forEach((b, i) => {
      const vars = Object.entries(b.vars).map(([k, v]) => `${k} = ${v}`).join(", ");
      const d = el("div", { class: "binding" + (i === 0 ? " best" : "") },
        el("div", {}, el("b", {}, vars), ` (score ${b.score.toFixed(3)})`),
        el("div", {}, "plan: ", el("code", {}, b.plan.join(", "))));
      const lits = el("div", {}, "because: ");
      for (const l of instantiated(query, b)) {
        const ground = !/\b[A-Z_][A-Za-z0-9_]*\b/.test(l.replace(/'[^']*'/g, ""));
        const p = predicateOf(l);
        const anchored = state.kb && Object.values(state.kb.concepts).some((ns) => ns.includes(p));
        if (!ground || l.startsWith("not ") || /[<>=!]/.test(l)) lits.append(el("code", {}, l + " "));
        else if (anchored) lits.append(sym(l, p));
        else lits.append(el("span", { class: "sym derived", "data-literal": l, onclick: () => prove(l) }, l));
      }
      d.append(lits);
      const gr = el("div", {});
      for (const g of b.grounding) {
        gr.append(sym(`${g.symbol}(${g.object}) ${g.typicality.toFixed(2)}`, g.symbol));
      }
      d.append(gr);
      box.append(d);
    });
  } else {
    const e = a.explanation;
    const d = el("div", { class: "cannot" }, el("p", {}, el("b", {}, `${query}: cannot do it here`), "; it needs a demonstration"));
    if (e) {
      d.append(el("p", {}, "no binding survives ", sym(e.literal, predicateOf(e.literal)),
        ` (${e.survivors} binding${e.survivors === 1 ? "" : "s"} satisfy what comes before it)`));
      for (const c of e.closest) {
        const vars = Object.entries(c.vars).map(([k, v]) => `${k} = ${v}`).join(", ");
        d.append(el("div", {}, `closest: ${vars} (typicality ${c.typicality.toFixed(3)}) misses `,
          ...c.missing.map((m) => sym(m, predicateOf(m)))));
      }
      highlightFailing(taskOf(query), e.literal);
    }
    box.append(d);
  }
}

// The task's precondition literals with the binding's values for its parameters.
function instantiated(query, b) {
  const t = state.tasks.find((x) => x.name === taskOf(query));
  if (!t) return [];
  const m = query.match(/\((.*)\)/);
  const qargs = m ? m[1].split(",").map((a) => a.trim()).filter(Boolean) : [];
  const sub = {};
  t.params.forEach((p, i) => {
    const a = qargs[i];
    sub[p] = a === undefined ? p : /^[A-Z_]/.test(a) ? (b.vars[a] !== undefined ? b.vars[a] : a) : a;
  });
  return t.literals.map((l) => l.text.replace(/\b[A-Z_][A-Za-z0-9_]*\b/g, (v) => (sub[v] !== undefined ? sub[v] : v)));
}

// How a derived literal holds: its proof, rule by rule down to the scene's facts.
async function prove(literal) {
  const box = $("proof");
  try {
    const r = await api("POST", "/api/proof", { literal, scene: state.view.scene });
    box.replaceChildren(el("h3", {}, "proof of " + literal));
    if (!r.proof) box.append(el("p", {}, literal + " does not hold here"));
    else box.append(el("ul", {}, proofItem(r.proof)));
  } catch (e) {
    status(e.message, true);
  }
}

function proofItem(p) {
  const how = p.how + (p.score !== null && p.score !== undefined ? ` ${p.score.toFixed(3)}` : "") + (p.rule ? ` by the rule at ${p.rule}` : "");
  const li = el("li", { "data-how": p.how }, p.fact, el("span", { class: "how" }, how));
  if (p.premises.length) li.append(el("ul", {}, ...p.premises.map(proofItem)));
  return li;
}

function predicateOf(literal) {
  return literal.replace(/^not\s+/, "").split("(")[0].trim();
}

// Opens the task's file in the editor with the failing literal highlighted.
async function highlightFailing(task, literal) {
  const t = state.tasks.find((x) => x.name === task);
  if (!t || !t.file) return;
  const p = predicateOf(literal);
  const lit = t.literals.find((l) => l.text === literal) || t.literals.find((l) => predicateOf(l.text) === p);
  if (!lit) return;
  if (state.file !== t.file) await openFile(t.file);
  const text = $("text").value;
  state.failing = [byteToIndex(text, lit.start), byteToIndex(text, lit.end)];
  paintBackdrop();
}

async function imitate() {
  const task = taskOf($("query").value || $("task-pick").value);
  if (!state.view) return status("load a scene first", true);
  if (!task) return status("type a query or pick a task", true);
  status("imitating " + task + " on the simulated arm…");
  $("stills").replaceChildren();
  try {
    const o = await api("POST", "/api/imitate", { task, scene: state.view.scene });
    const verdict = o.goal_holds ? "done, the goal holds" : o.executed ? "executed, but the goal does not hold" : "not executed";
    const vars = Object.entries(o.binding || {}).map(([k, v]) => `${k} = ${v}`).join(", ");
    $("stills").append(el("p", {}, el("b", {}, `${task}: ${o.can_do === false ? "cannot" : verdict}`), vars ? ` (${vars})` : ""));
    if (o.explanation) $("stills").append(el("pre", {}, JSON.stringify(o.explanation, null, 1)));
    for (const s of o.stills || []) $("stills").append(el("img", { src: s, alt: "a still of the execution" }));
    status("imitation finished");
  } catch (e) {
    status(e.message.split("\n")[0], true);
  }
}

// ---------------------------------------------------------------- grounding

async function selectObject(id) {
  state.selected = id;
  drawScene();
  // The symbol the best binding grounds this object with, or its most typical colour.
  let symbol = null;
  const a = state.answer;
  if (a && a.can_do && a.bindings.length) {
    const g = a.bindings[0].grounding.find((x) => x.object === id);
    if (g) symbol = g.symbol;
  }
  if (!symbol) symbol = await bestConcept(id, "color");
  if (symbol) await ground(symbol);
}

async function bestConcept(id, domain) {
  const names = (state.kb && state.kb.concepts[domain]) || [];
  let best = null;
  for (const n of names) {
    try {
      const g = await api("POST", "/api/ground", { symbol: n, scene: state.view.scene });
      const p = g.scene_points.find((x) => x.object === id);
      if (p && (!best || p.typicality > best[1])) best = [n, p.typicality];
    } catch (e) { /* a concept without a region: skip it */ }
  }
  return best && best[0];
}

async function ground(symbol) {
  $("symbol").value = symbol;
  try {
    const g = await api("POST", "/api/ground", state.view ? { symbol, scene: state.view.scene } : { symbol });
    drawSpace(g);
  } catch (e) {
    status(e.message, true);
  }
}

// The concept's region in the domain's first two dimensions: the ellipse of its covariance
// at its radius, its member points, its prototype, and the scene's objects as points.
function drawSpace(g) {
  const s = $("space");
  s.replaceChildren();
  s.setAttribute("data-symbol", g.symbol);
  const regions = Array.isArray(g.region) ? g.region : [g.region];
  const pts = [];
  for (const r of regions) {
    pts.push(r.prototype);
    for (const m of r.members) pts.push(m.point);
    const b = r.bounds;
    pts.push([b[0][0], b[1][0]], [b[0][1], b[1][1]]);
  }
  for (const p of g.scene_points) pts.push(p.point);
  let x0 = Math.min(...pts.map((p) => p[0])), x1 = Math.max(...pts.map((p) => p[0]));
  let y0 = Math.min(...pts.map((p) => p[1])), y1 = Math.max(...pts.map((p) => p[1]));
  const padx = (x1 - x0 || 1) * 0.1, pady = (y1 - y0 || 1) * 0.1;
  x0 -= padx; x1 += padx; y0 -= pady; y1 += pady;
  const W = 420, H = 320, L = 40, B = 30;
  const sx = (x) => L + (x - x0) / (x1 - x0) * (W - L - 10);
  const sy = (y) => H - B - (y - y0) / (y1 - y0) * (H - B - 10);
  s.append(svg("line", { class: "axis", x1: L, y1: H - B, x2: W - 10, y2: H - B }));
  s.append(svg("line", { class: "axis", x1: L, y1: 10, x2: L, y2: H - B }));
  s.append(svg("text", { class: "axis-label", x: W / 2, y: H - 8 }, g.dimensions[0] || "dim 1"));
  s.append(svg("text", { class: "axis-label", x: 4, y: 20 }, g.dimensions[1] || "dim 2"));
  for (const r of regions) {
    // Ellipse of (x - p)ᵀ Σ⁻¹ (x - p) = r² in the first two dimensions.
    const c = r.covariance, a = c[0][0], bb = c[0][1], d = c[1][1];
    const tr = a + d, det = a * d - bb * bb, disc = Math.sqrt(Math.max(0, tr * tr / 4 - det));
    const l1 = tr / 2 + disc, l2 = Math.max(tr / 2 - disc, 0);
    const ang = Math.abs(bb) < 1e-15 ? (a >= d ? 0 : Math.PI / 2) : Math.atan2(l1 - a, bb);
    const path = [];
    for (let k = 0; k <= 72; k++) {
      const t = k / 72 * 2 * Math.PI;
      const u = r.radius * Math.sqrt(l1) * Math.cos(t), v = r.radius * Math.sqrt(l2) * Math.sin(t);
      const x = r.prototype[0] + u * Math.cos(ang) - v * Math.sin(ang);
      const y = r.prototype[1] + u * Math.sin(ang) + v * Math.cos(ang);
      path.push(`${k ? "L" : "M"}${sx(x).toFixed(1)},${sy(y).toFixed(1)}`);
    }
    s.append(svg("path", { class: "region", d: path.join(" ") + "Z" }));
    for (const m of r.members) s.append(svg("circle", { class: "member", cx: sx(m.point[0]), cy: sy(m.point[1]), r: 2 }));
    s.append(svg("circle", { class: "proto", cx: sx(r.prototype[0]), cy: sy(r.prototype[1]), r: 6 }));
  }
  for (const p of g.scene_points) {
    const cls = "pt" + (p.member ? " in" : "") + (p.object === state.selected ? " selected" : "");
    const c = svg("circle", { class: cls, cx: sx(p.point[0]), cy: sy(p.point[1]), r: 5, "data-object": p.object });
    c.addEventListener("click", () => { state.selected = p.object; drawScene(); drawSpace(g); });
    s.append(c);
    s.append(svg("text", { class: "axis-label", x: sx(p.point[0]) + 7, y: sy(p.point[1]) + 4 }, p.object));
  }
  const sel = g.scene_points.find((p) => p.object === state.selected);
  const holds = g.holds_for.map((h) => `${h.object} (${h.typicality.toFixed(2)})`).join(", ") || "nothing here";
  $("ground-info").textContent = `${g.symbol}: a concept of the ${g.domain} domain; holds for ${holds}` +
    (sel ? `; ${sel.object}: typicality ${sel.typicality.toFixed(3)}${sel.member ? "" : " (outside the region)"}` : "");
}

// ---------------------------------------------------------------- kb

async function loadKb() {
  try {
    state.kb = await api("GET", "/api/kb");
  } catch (e) {
    status(e.message, true);
    return;
  }
  const c = $("concepts");
  c.replaceChildren();
  for (const [d, names] of Object.entries(state.kb.concepts)) {
    c.append(el("div", {}, el("b", {}, d + ": "), ...names.map((n) => sym(n, n))));
  }
  const ul = $("learned");
  ul.replaceChildren();
  if (!state.kb.tasks.length) ul.append(el("li", {}, "none yet"));
  for (const t of state.kb.tasks) {
    ul.append(el("li", {}, el("code", {}, t),
      el("button", { type: "button", onclick: () => openFile(`tasks/${t}.rules`) }, "edit"),
      el("button", { type: "button", "data-forget": t, onclick: () => forget(t) }, "forget")));
  }
}

async function forget(name) {
  try {
    await api("DELETE", "/api/kb/tasks/" + encodeURIComponent(name));
    status("forgot " + name);
    await loadKb();
    await loadTasks();
    await loadFiles();
  } catch (e) {
    status(e.message, true);
  }
}

async function learn() {
  const out = $("learn-progress");
  try {
    const req = { name: $("learn-name").value.trim(), video: await readFile($("learn-video")),
                  ext: extOf($("learn-video")), calibration: JSON.parse(await readFile($("learn-calib"), "text")) };
    const { job } = await api("POST", "/api/kb/learn", req);
    const bar = el("progress", {});
    out.replaceChildren(bar, el("span", {}, " observing…"));
    for (;;) {
      await new Promise((ok) => setTimeout(ok, 500));
      const j = await api("GET", "/api/jobs/" + job);
      if (j.state === "running") {
        out.replaceChildren(bar, el("span", {}, ` ${j.stage}, ${j.elapsed.toFixed(1)} s`));
        continue;
      }
      if (j.state === "failed") {
        out.replaceChildren(el("pre", { class: "cannot" }, j.error));
      } else {
        out.replaceChildren(el("p", {}, `${j.result.widened ? "widened" : "learned"} ${j.result.task}`),
                            el("pre", {}, j.result.rules));
        await loadKb();
        await loadTasks();
        await loadFiles();
      }
      break;
    }
  } catch (e) {
    out.replaceChildren(el("pre", { class: "cannot" }, e.message));
  }
}

// ---------------------------------------------------------------- wiring

function showSource() {
  const src = $("scene-source").value;
  for (const s of document.querySelectorAll(".src")) s.hidden = !s.classList.contains("src-" + src);
}

async function start() {
  $("text").addEventListener("input", () => { paintBackdrop(); scheduleCheck(); });
  $("text").addEventListener("scroll", () => { $("backdrop").scrollTop = $("text").scrollTop; });
  $("rule-file").addEventListener("change", () => openFile($("rule-file").value));
  $("new-file-btn").addEventListener("click", () => {
    const n = $("new-file").value.trim();
    if (n) { $("text").value = ""; openFile(n, true); }
  });
  $("save").addEventListener("click", save);
  $("scene-source").addEventListener("change", showSource);
  $("load-scene").addEventListener("click", loadScene);
  $("task-pick").addEventListener("change", () => {
    const t = state.tasks.find((x) => x.name === $("task-pick").value);
    if (t) { $("query").value = `${t.name}(${t.params.join(", ")})`; ask(); }
  });
  $("query").addEventListener("keydown", (e) => { if (e.key === "Enter") ask(); });
  $("ask-btn").addEventListener("click", ask);
  $("imitate-btn").addEventListener("click", imitate);
  $("ground-btn").addEventListener("click", () => ground($("symbol").value.trim()));
  $("symbol").addEventListener("keydown", (e) => { if (e.key === "Enter") ground($("symbol").value.trim()); });
  $("learn-btn").addEventListener("click", learn);
  showSource();
  try {
    await Promise.all([loadFiles(), loadTasks(), loadKb()]);
    $("world-task").value = "place_next_to";
    await loadScene();
    document.body.dataset.ready = "1";
  } catch (e) {
    status(e.message, true);
  }
}

start();
