// fuzzyc serve's page: the editor, then every panel redrawn from the server's JSON for the last
// text that loads (debounced 150 ms). No network but this server.
"use strict";
const state = { name: null, version: null, good: null, inputs: [], outputs: [], point: {},
  editAt: null, timer: null, probeTimer: null, times: { firstLoad: null, editToSurface: [], phases: [] } };
window.fz = state;
const $ = (id) => document.getElementById(id);
const COLORS = ["#36c", "#c33", "#393", "#c90", "#939", "#099", "#666", "#e6a"];

async function api(path, body) {
  const r = await fetch(path, body === undefined ? {} :
    { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
  const isJson = (r.headers.get("content-type") || "").includes("json");
  const data = isJson ? await r.json() : await r.blob();
  if (!r.ok) { const e = new Error((data && data.error) || r.statusText); e.status = r.status; e.data = data; throw e; }
  return { data, headers: r.headers };
}
// two lines: what the last file action did (save, format, compile, fix) and what the linter
// says of the text; one line for both let a late analysis erase a refused save's message
function show(id, msg, bad) { const s = $(id); s.textContent = msg; s.style.color = bad ? "#f88" : "#cfc"; }
function status(msg, bad) { show("status", msg, bad); }
function lintStatus(msg, bad) { show("lint-status", msg, bad); }

function showDiagnostics(diags) {
  const ul = $("diagnostics"); ul.innerHTML = "";
  const marks = [];
  for (const d of diags) {
    const li = document.createElement("li");
    li.className = d.severity; li.dataset.line = d.line; li.dataset.code = d.code;
    const w = d.witness ? " at " + Object.entries(d.witness).map(([k, v]) => `${k}=${(+v).toPrecision(3)}`).join(", ") : "";
    li.textContent = `${d.line}:${d.column} ${d.severity} ${d.code}: ${d.message}${w}`;
    ul.appendChild(li);
    // the server's offsets are the editor's (UTF-16, as CodeMirror counts)
    marks.push({ from: d.from, to: Math.max(d.to, d.from + 1), severity: d.severity, fixes: d.fixes,
      message: `${d.code}: ${d.message}${w}${d.fix ? " — " + d.fix : ""}` });
  }
  state.editor.setDiagnostics(marks, (fix, applied) =>
    status(applied ? "fixed: " + fix.title : "the text changed since this fix was offered; try again", !applied));
}

function fillSelect(sel, names, keep) {
  const old = sel.value; sel.innerHTML = "";
  for (const n of names) { const o = document.createElement("option"); o.value = o.textContent = n; sel.appendChild(o); }
  if (names.includes(old)) sel.value = old; else if (keep !== undefined && names[keep]) sel.value = names[keep];
}

function buildSliders(inputs) {
  // a slider over the input's range and a box that takes any value: a value outside the range
  // is what the engine clamps, and the probe marks it
  const box = $("sliders");
  const sig = JSON.stringify(inputs.map((v) => [v.name, v.low, v.high]));
  if (box.dataset.sig === sig) return;
  box.innerHTML = ""; box.dataset.sig = sig;
  for (const v of inputs) {
    if (!(v.name in state.point)) state.point[v.name] = (v.low + v.high) / 2;
    const row = document.createElement("div"); row.className = "slider";
    row.innerHTML = `<label>${v.name}</label><input type="range" min="${v.low}" max="${v.high}" step="${(v.high - v.low) / 1000}" data-input="${v.name}"><input type="number" class="val" step="any" data-value-of="${v.name}">`;
    const inp = row.querySelector("input[type=range]"), num = row.querySelector("input.val");
    inp.value = state.point[v.name]; num.value = +(+state.point[v.name]).toPrecision(4);
    const changed = () => { clearTimeout(state.probeTimer); state.probeTimer = setTimeout(() => { probe(); surface(); }, 30); };
    inp.addEventListener("input", () => { state.point[v.name] = +inp.value; num.value = +(+inp.value).toPrecision(4); changed(); });
    num.addEventListener("change", () => {
      if (num.value === "" || !isFinite(+num.value)) return;
      state.point[v.name] = +num.value; inp.value = num.value; changed();
    });
    box.appendChild(row);
  }
}

function drawCurve(canvas, xs, series, lo, hi, marker) {
  const c = canvas.getContext("2d"), W = canvas.width, H = canvas.height;
  c.clearRect(0, 0, W, H);
  const px = (x) => ((x - lo) / (hi - lo || 1)) * (W - 10) + 5, py = (y) => H - 12 - y * (H - 20);
  series.forEach((s, i) => {
    c.strokeStyle = s.color || COLORS[i % COLORS.length]; c.fillStyle = c.strokeStyle; c.beginPath();
    xs.forEach((x, k) => (k ? c.lineTo(px(x), py(s.ys[k])) : c.moveTo(px(x), py(s.ys[k]))));
    if (s.fill) { c.lineTo(px(xs[xs.length - 1]), py(0)); c.lineTo(px(xs[0]), py(0)); c.globalAlpha = 0.35; c.fill(); c.globalAlpha = 1; }
    c.stroke();
    if (s.label) c.fillText(s.label, 6 + 60 * i, 10);
  });
  if (marker !== undefined) { c.strokeStyle = "#000"; c.beginPath(); c.moveTo(px(marker), 0); c.lineTo(px(marker), H); c.stroke(); }
  c.fillStyle = "#444"; c.fillText(String(lo), 2, H - 1); const t = String(hi); c.fillText(t, W - c.measureText(t).width - 2, H - 1);
}

function drawCurves(data) {
  const box = $("mfs"); box.innerHTML = "";
  for (const v of data.variables) {
    const div = document.createElement("div"); div.className = "mf";
    div.innerHTML = `<div>${v.kind} <b>${v.name}</b> [${v.low}, ${v.high}]${v.unit ? " " + v.unit : ""}</div>`;
    const cv = document.createElement("canvas"); cv.width = 320; cv.height = 90; cv.dataset.variable = v.name;
    div.appendChild(cv); box.appendChild(div);
    const series = v.terms.filter((t) => t.ys).map((t) => ({ ys: t.ys, label: t.name }));
    drawCurve(cv, v.xs, series, v.low, v.high);
  }
}

async function probe() {
  if (!state.good) return;
  drawProbe((await api("/api/probe", { text: state.good, name: state.name, inputs: state.point })).data);
}

function drawSugeno(cv, o) {
  // a Sugeno output's aggregate: a spike of height W_t at each term's value z_t, the output marked
  const spikes = o.sugeno.spikes, c = cv.getContext("2d"), W = cv.width, H = cv.height;
  const top = Math.max(1, ...spikes.map((s) => s.weight));
  const px = (x) => ((x - o.low) / (o.high - o.low || 1)) * (W - 10) + 5, py = (y) => H - 12 - (y / top) * (H - 20);
  c.clearRect(0, 0, W, H); c.strokeStyle = COLORS[0]; c.lineWidth = 3;
  for (const s of spikes) if (s.weight > 0) { c.beginPath(); c.moveTo(px(s.z), py(0)); c.lineTo(px(s.z), py(s.weight)); c.stroke(); }
  c.lineWidth = 1; c.strokeStyle = "#000"; c.beginPath(); c.moveTo(px(o.value), 0); c.lineTo(px(o.value), H); c.stroke();
  c.fillStyle = "#444"; c.fillText(String(o.low), 2, H - 1); const t = String(o.high); c.fillText(t, W - c.measureText(t).width - 2, H - 1);
}

function drawProbe(data) {
  const ol = $("rules"); ol.innerHTML = "";
  for (const r of data.rules.filter((r) => r.strength > 0).sort((a, b) => b.strength - a.strength)) {
    const li = document.createElement("li"); li.dataset.index = r.index; li.dataset.strength = r.strength;
    li.innerHTML = `<span class="bar" style="width:${Math.round(60 * r.strength)}px"></span>${r.strength.toFixed(3)}  line ${r.line}: `;
    li.appendChild(document.createTextNode(r.text)); ol.appendChild(li);
  }
  for (const [name, c] of Object.entries(data.clamped)) {
    const el = document.querySelector(`.slider input[data-value-of="${name}"]`);
    if (!el) continue;
    const v = state.inputs.find((x) => x.name === name);
    el.classList.toggle("clamped", c);
    el.title = c && v ? `outside [${v.low}, ${v.high}]: the engine clamps it to ${data.inputs[name] < v.low ? v.low : v.high}` : "";
  }
  const box = $("outputs"); box.innerHTML = "";
  for (const o of data.outputs) {
    const div = document.createElement("div"); div.className = "out";
    div.innerHTML = `<b>${o.name}</b> = <span class="value" id="out-${o.name}" data-value="${o.value}">${o.value.toPrecision(6)}</span>${o.fallback ? " (no rule fired: default)" : ""}`;
    if (o.aggregate || o.sugeno) {
      const cv = document.createElement("canvas"); cv.width = 320; cv.height = 60; cv.dataset.output = o.name; div.appendChild(cv);
      if (o.aggregate) drawCurve(cv, o.xs, [{ ys: o.aggregate, fill: true }], o.low, o.high, o.value);
      else {
        drawSugeno(cv, o);
        const ul = document.createElement("ul"); ul.className = "spikes";
        for (const sp of o.sugeno.spikes) {
          const li = document.createElement("li"); li.dataset.term = sp.term; li.dataset.z = sp.z; li.dataset.weight = sp.weight;
          li.textContent = `${sp.term}: z = ${sp.z.toPrecision(4)}, weight ${sp.weight.toFixed(3)}`; ul.appendChild(li);
        }
        div.appendChild(ul); div.appendChild(document.createTextNode(o.sugeno.defuzzifier));
      }
    }
    box.appendChild(div);
  }
}

function heat(t) { // blue → white → red
  const a = Math.max(0, Math.min(1, t));
  return a < 0.5 ? [Math.round(510 * a), Math.round(510 * a), 255] : [255, Math.round(510 * (1 - a)), Math.round(510 * (1 - a))];
}

async function surface() {
  if (!state.good || state.inputs.length < 2) { $("surface-range").textContent = state.inputs.length < 2 ? "the surface needs two inputs" : ""; return; }
  const x = $("sx").value, y = $("sy").value, output = $("sout").value;
  if (x === y) { $("surface-range").textContent = "choose two different inputs"; return; }
  drawSurface((await api("/api/surface", { text: state.good, name: state.name, x, y, output, fixed: state.point, n: 41 })).data);
}

function drawSurface(data) {
  const cv = $("surface"), c = cv.getContext("2d"), n = data.xs.length, m = data.ys.length;
  const img = c.createImageData(n, m);
  for (let j = 0; j < m; j++) for (let i = 0; i < n; i++) {
    const [r, g, b] = heat((data.z[j][i] - data.low) / (data.high - data.low || 1));
    const k = 4 * ((m - 1 - j) * n + i); img.data[k] = r; img.data[k + 1] = g; img.data[k + 2] = b; img.data[k + 3] = 255;
  }
  const tmp = document.createElement("canvas"); tmp.width = n; tmp.height = m; tmp.getContext("2d").putImageData(img, 0, 0);
  c.imageSmoothingEnabled = false; c.drawImage(tmp, 0, 0, cv.width, cv.height);
  $("surface-range").textContent = `${data.output} over ${data.x} (→) and ${data.y} (↑), ${data.low} blue … ${data.high} red`;
  cv.dataset.drawn = String(Date.now());
}

// One view request in flight at a time: an edit made meanwhile is sent when it returns, so a
// fast typist never queues work on the server and the last text is always the one drawn. This,
// not a long debounce, keeps the server to one view at a time.
const flight = { busy: false, again: false };

async function refresh(text) {
  if (flight.busy) { flight.again = true; return; }
  flight.busy = true;
  let ok = false;
  try { ok = await refreshView(text); } finally { flight.busy = false; }
  if (flight.again) {
    flight.again = false; const t = state.editor.getText();
    if (t !== text) { refresh(t); return; }
  }
  if (ok) analyse(text); // the linter's findings after the panels
}

async function refreshView(text) {
  // the panels in one answer: curves, probe and the surface an edit is waiting for
  const t0 = performance.now();
  let v = null;
  try {
    v = (await api("/api/view", { text, name: state.name, inputs: state.point,
      surface: { x: $("sx").value, y: $("sy").value, output: $("sout").value, n: 41 } })).data;
  } catch (e) { if (e.status !== 422) { status(e.message, true); return false; } }
  const t1 = performance.now();
  if (text !== state.editor.getText()) return false; // a newer edit is on its way
  if (v) {
    $("stale").hidden = true; state.good = text;
    const c = v.curves;
    state.inputs = c.variables.filter((x) => x.kind === "input");
    state.outputs = c.variables.filter((x) => x.kind === "output");
    Object.assign(state.point, v.probe.inputs);
    const names = state.inputs.map((x) => x.name);
    fillSelect($("sx"), names, 0); fillSelect($("sy"), names, 1); fillSelect($("sout"), state.outputs.map((x) => x.name), 0);
    buildSliders(state.inputs);
    if (v.surface) {
      $("sx").value = v.surface.x; $("sy").value = v.surface.y; $("sout").value = v.surface.output;
      drawSurface(v.surface);
      if (state.editAt !== null) {
        const done = performance.now();
        state.times.editToSurface.push(done - state.editAt);
        state.times.phases.push({ debounce: t0 - state.editAt, server: t1 - t0, draw: done - t1 });
        state.editAt = null;
      }
    } else $("surface-range").textContent = "the surface needs two inputs";
    drawProbe(v.probe);
    drawCurves(c);
  } else { $("stale").hidden = false; state.editAt = null; }
  return true;
}

async function analyse(text) {
  let a;
  try { a = (await api("/api/analyse", { text, name: state.name })).data; }
  catch (e) { lintStatus(e.message, true); return; }
  if (text !== state.editor.getText()) return;
  state.analysed = text;
  showDiagnostics(a.diagnostics);
  lintStatus(!a.ok ? "does not load" : a.diagnostics.length ? `${a.diagnostics.length} finding(s)` : "ok", !a.ok);
  document.body.dataset.analysed = String(Date.now());
}

const DEBOUNCE_MS = 50; // an edit waits this long for a next keystroke (a burst is drawn once)

function onEdit(text) {
  state.editAt = performance.now();
  clearTimeout(state.timer); state.timer = setTimeout(() => refresh(text), DEBOUNCE_MS);
}

async function open(name) {
  const { data } = await api("/api/file?name=" + encodeURIComponent(name));
  state.name = data.name; state.version = data.version;
  if (state.editor) state.editor.setText(data.text);
  else state.editor = FzEditor.create($("editor"), data.text, onEdit);
  state.editAt = null; clearTimeout(state.timer);
  await refresh(data.text);
}

async function save(force) {
  const text = state.editor.getText();
  try {
    const { data } = await api("/api/save", { name: state.name, text, version: state.version, force: !!force });
    state.version = data.version; status("saved " + data.name);
  } catch (e) {
    if (e.data && e.data.needs_force && !force) {
      if (confirm("The text does not parse. Save it anyway?")) return save(true);
      status("not saved: the text does not parse", true);
    } else status("not saved: " + e.message, true);
  }
}

async function download(target) {
  try {
    const { data, headers } = await api("/api/compile", { text: state.editor.getText(), name: state.name, target });
    const cd = headers.get("content-disposition") || ""; const m = /filename="([^"]+)"/.exec(cd);
    const a = document.createElement("a"); a.href = URL.createObjectURL(data); a.download = m ? m[1] : "out";
    a.click(); status("compiled: " + decodeURIComponent(headers.get("x-fuzzyc-recorded-error") || ""));
  } catch (e) { status("compile failed: " + e.message, true); }
}

// --- Drive: a scenario with the current rule base, animated -----------------------------------
const run = { data: null, frame: 0, playing: false, last: 0 };

function drawWorld() {
  const d = run.data; if (!d) return;
  const cv = $("world"), c = cv.getContext("2d"), W = cv.width, H = cv.height;
  const xs = [...d.x, 0, d.target[0]], ys = [...d.y, 0, d.target[1]];
  for (const o of d.obstacles) if (o.circle) { xs.push(o.circle[0] - o.circle[2], o.circle[0] + o.circle[2]); ys.push(o.circle[1] - o.circle[2], o.circle[1] + o.circle[2]); }
  const pad = 0.4, x0 = Math.min(...xs) - pad, x1 = Math.max(...xs) + pad, y0 = Math.min(...ys) - pad, y1 = Math.max(...ys) + pad;
  const s = Math.min(W / (x1 - x0), H / (y1 - y0));
  const px = (x) => (x - x0) * s, py = (y) => H - (y - y0) * s;
  c.clearRect(0, 0, W, H);
  c.fillStyle = "#999";
  for (const o of d.obstacles) {
    c.beginPath();
    if (o.circle) c.arc(px(o.circle[0]), py(o.circle[1]), o.circle[2] * s, 0, 2 * Math.PI);
    else o.polygon.forEach(([x, y], k) => (k ? c.lineTo(px(x), py(y)) : c.moveTo(px(x), py(y))));
    c.fill();
  }
  c.strokeStyle = "#c33"; c.beginPath(); c.arc(px(d.target[0]), py(d.target[1]), 4, 0, 2 * Math.PI); c.stroke();
  const k = run.frame;
  c.strokeStyle = "#36c"; c.beginPath();
  for (let i = 0; i <= k; i++) (i ? c.lineTo(px(d.x[i]), py(d.y[i])) : c.moveTo(px(d.x[i]), py(d.y[i])));
  c.stroke();
  const rx = px(d.x[k]), ry = py(d.y[k]), phi = d.phi[k], R = d.radius * s;
  c.strokeStyle = d.mode[k] ? "#c90" : "#000"; c.beginPath(); c.arc(rx, ry, R, 0, 2 * Math.PI); c.stroke();
  c.beginPath(); c.moveTo(rx, ry); c.lineTo(rx + R * Math.cos(phi), ry - R * Math.sin(phi)); c.stroke();
  c.strokeStyle = "rgba(200,0,0,0.5)"; // the five front IR rays, longer for a higher voltage
  [0, 1, 2, 7, 8].forEach((i) => { const a = phi + (i * 40 * Math.PI) / 180, v = d.ir[k][i], L = R + 4 + 12 * v;
    c.beginPath(); c.moveTo(rx + R * Math.cos(a), ry - R * Math.sin(a)); c.lineTo(rx + L * Math.cos(a), ry - L * Math.sin(a)); c.stroke(); });
  const sp = $("speeds"), g = sp.getContext("2d"); g.clearRect(0, 0, sp.width, sp.height);
  const n = d.t.length, tx = (i) => (i / Math.max(n - 1, 1)) * (sp.width - 4) + 2;
  [["vx", "#36c", 0.4], ["vy", "#393", 0.4], ["omega", "#c33", 1.5]].forEach(([key, col, scale]) => {
    g.strokeStyle = col; g.beginPath();
    d[key].forEach((v, i) => { const y = sp.height / 2 - (v / scale) * (sp.height / 2 - 4); i ? g.lineTo(tx(i), y) : g.moveTo(tx(i), y); });
    g.stroke();
  });
  g.strokeStyle = "#000"; g.beginPath(); g.moveTo(tx(k), 0); g.lineTo(tx(k), sp.height); g.stroke();
  $("scrub").value = k;
  $("world").dataset.frame = k;
}

function tick(now) {
  if (!run.playing || !run.data) return;
  if (now - run.last > 30) { run.last = now; run.frame = Math.min(run.frame + 1, run.data.t.length - 1); drawWorld(); }
  if (run.frame >= run.data.t.length - 1) { run.playing = false; $("play").textContent = "Play"; $("world").dataset.done = "1"; return; }
  requestAnimationFrame(tick);
}

function fillScenarios(data) {
  // built-in scenarios by name, the served scenario files as "file:NAME" in their own group
  const sel = $("scenario"); sel.innerHTML = "";
  const group = (label, names, prefix) => {
    const g = document.createElement("optgroup"); g.label = label;
    for (const n of names) { const o = document.createElement("option"); o.value = prefix + n; o.textContent = n; g.appendChild(o); }
    if (names.length) sel.appendChild(g);
  };
  group("built-in", data.scenarios, ""); group("files", data.files || [], "file:");
  if (data.scenarios.includes("obstacle_left_2000_1500_phi40")) sel.value = "obstacle_left_2000_1500_phi40";
}

async function driveRun() {
  $("drive-status").textContent = "running…"; $("world").dataset.done = ""; $("drive-error").hidden = true;
  const choice = $("scenario").value;
  const which = choice.startsWith("file:") ? { file: choice.slice(5) } : { scenario: choice };
  try {
    const { data } = await api("/api/drive", { text: state.editor.getText(), name: state.name, ...which });
    run.data = data; run.frame = 0; run.playing = true;
    $("scrub").max = data.t.length - 1; $("scrub").disabled = false; $("play").disabled = false; $("play").textContent = "Pause";
    $("drive-status").textContent = `${data.controller}: ${data.reason} after ${data.time.toFixed(1)} s, ${data.collisions} collision(s)`;
    requestAnimationFrame(tick);
  } catch (e) {
    // the simulator's own located message (file:line:col, the line, a caret) in monospace
    $("drive-status").textContent = "drive failed"; $("drive-error").textContent = e.message; $("drive-error").hidden = false;
  }
}

async function main() {
  const { data } = await api("/api/files");
  fillSelect($("file"), data.files, 0);
  $("file").addEventListener("change", () => open($("file").value));
  for (const id of ["sx", "sy", "sout"]) $(id).addEventListener("change", () => surface());
  $("save").addEventListener("click", () => save(false));
  $("format").addEventListener("click", async () => {
    try { const { data } = await api("/api/format", { text: state.editor.getText(), name: state.name }); state.editor.setText(data.text); }
    catch (e) { status("format: " + e.message, true); }
  });
  $("dl-lut").addEventListener("click", () => download("lut"));
  $("dl-c").addEventListener("click", () => download("c"));
  $("drive").addEventListener("click", driveRun);
  $("play").addEventListener("click", () => { if (!run.data) return; run.playing = !run.playing; $("play").textContent = run.playing ? "Pause" : "Play";
    if (run.playing) { if (run.frame >= run.data.t.length - 1) run.frame = 0; requestAnimationFrame(tick); } });
  $("scrub").addEventListener("input", () => { run.playing = false; $("play").textContent = "Play"; run.frame = +$("scrub").value; drawWorld(); });
  api("/api/scenarios").then(({ data }) => fillScenarios(data));
  if (data.files.length) await open(data.files[0]); else status("no .fz files here", true);
  state.times.firstLoad = performance.now();
  document.body.dataset.ready = "1";
}
main().catch((e) => status(e.message, true));
