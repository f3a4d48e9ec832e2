// The page of `svg360 serve` (docs/serve.md): uploads, the library, the turntable of the open
// family and its per-part controls. Every control is a POST of one edit to the JSON API; the
// server answers 202, runs it in a child, and says on /api/events when the new revision is done,
// whose views then replace the old ones (which stay on screen until then).
"use strict";
const $ = (id) => document.getElementById(id);
const state = { families: new Map(), open: null, views: [], revision: 0, current: 0, loading: 0, editStarted: 0 };
// Timings the browser test reads: ms from an edit's POST to its views on screen.
window.svg360Timings = { edits: [], uploads: [] };

async function api(method, path, body, headers) {
  const res = await fetch(path, { method, body, headers, credentials: "same-origin" });
  const text = await res.text();
  let json = null;
  try { json = JSON.parse(text); } catch (e) { json = { error: text }; }
  if (!res.ok) throw new Error(json.error || ("HTTP " + res.status));
  return json;
}
const familyPath = (id) => "/api/families/" + id;

// ---- uploads ----------------------------------------------------------------------------
async function upload(files) {
  for (const file of files) {
    $("upload-status").textContent = "uploading " + file.name + " …";
    const form = new FormData();
    form.append("file", file, file.name);
    const started = performance.now();
    try {
      const r = await api("POST", "/api/families", form);
      state.families.set(r.id, { id: r.id, name: r.name, status: "queued", revision: 0, uploadStarted: started });
      if (!state.open) openFamily(r.id);
      $("upload-status").textContent = "";
    } catch (e) {
      $("upload-status").textContent = file.name + ": " + e.message;
    }
    renderLibrary();
  }
}
$("file").addEventListener("change", (e) => upload([...e.target.files]));
const drop = $("drop");
drop.addEventListener("dragover", (e) => { e.preventDefault(); drop.classList.add("over"); });
drop.addEventListener("dragleave", () => drop.classList.remove("over"));
drop.addEventListener("drop", (e) => {
  e.preventDefault();
  drop.classList.remove("over");
  upload([...e.dataTransfer.files]);
});

// ---- the library --------------------------------------------------------------------------
function renderLibrary() {
  const list = $("library");
  list.replaceChildren();
  for (const f of [...state.families.values()].reverse()) {
    const li = document.createElement("li");
    li.dataset.id = f.id;
    if (state.open === f.id) li.classList.add("open");
    const img = document.createElement("img");
    img.alt = "";
    if (f.revision > 0) img.src = familyPath(f.id) + "/files/views/000_yaw000_pitch+00.svg?revision=" + f.revision;
    const name = document.createElement("span");
    name.className = "name";
    name.textContent = f.name;
    const status = document.createElement("span");
    status.className = "status" + (f.status === "failed" ? " failed" : "");
    status.textContent = f.status + (f.progress && f.status === "running" ? ": " + f.progress : f.message ? ": " + f.message : "");
    status.title = f.message || "";
    const text = document.createElement("div");
    text.style.flex = "1";
    text.style.minWidth = "0";
    text.append(name, document.createElement("br"), status);
    li.append(img, text);
    li.addEventListener("click", () => openFamily(f.id));
    list.append(li);
  }
}

function onFamilyEvent(f) {
  if (f.deleted) {
    state.families.delete(f.id);
    if (state.open === f.id) closeFamily();
  } else {
    const known = state.families.get(f.id) || {};
    if (!("progress" in f)) delete known.progress;  // a progress line lasts until the next change
    state.families.set(f.id, Object.assign(known, f));
    if (known.uploadStarted && f.revision > 0 && !known.uploadTimed) {
      known.uploadTimed = true;
      known.waitingFirstViews = true;
    }
    if (state.open === f.id) showFamily(state.families.get(f.id));
  }
  renderLibrary();
}

// ---- the open family ---------------------------------------------------------------------
function closeFamily() {
  state.open = null;
  $("stage").classList.add("hidden");
  $("parts-panel").classList.add("hidden");
}

async function openFamily(id) {
  state.open = id;
  state.revision = 0;
  $("stage").classList.remove("hidden");
  $("parts-panel").classList.remove("hidden");
  renderLibrary();
  try {
    showFamily(await api("GET", familyPath(id)));
  } catch (e) {
    $("family-status").textContent = e.message;
  }
}

function statusLine(f) {
  const pending = f.pending > 0 ? " · " + f.pending + " change" + (f.pending > 1 ? "s" : "") + " running" : "";
  const progress = f.progress && f.status === "running" ? " (" + f.progress + ")" : "";
  return "revision " + f.revision + " · " + f.status + progress + (f.message ? ": " + f.message : "") + pending;
}

// Shows `f` (the API's family JSON); loads its views when its revision is new.
async function showFamily(f) {
  $("family-title").textContent = f.name;
  $("family-status").textContent = statusLine(f);
  $("undo").disabled = !(f.revisions > 1) || f.pending > 0;
  for (const [id, what] of [["dl-zip", "family.zip"], ["dl-sprites", "sprites.png"], ["dl-glb", "model.glb"]]) {
    $(id).href = familyPath(f.id) + "/download/" + what;
    $(id).classList.toggle("hidden", !(f.revision > 0));
  }
  if (!(f.revision > 0) || f.revision === state.revision) return;
  const ticket = ++state.loading;
  const full = f.manifest ? f : await api("GET", familyPath(f.id));
  if (!full.manifest || full.revision !== f.revision) return;
  const parser = new DOMParser();
  const texts = await Promise.all(full.manifest.views.map((v) =>
    fetch(familyPath(f.id) + "/files/" + v.file + "?revision=" + full.revision).then((r) => r.text())));
  if (ticket !== state.loading || state.open !== f.id) return;  // a newer revision or family won
  state.manifest = full.manifest;
  state.edits = full.edits || [];
  state.views = full.manifest.views.map((v, i) => ({ meta: v, doc: parser.parseFromString(texts[i], "image/svg+xml") }));
  state.revision = full.revision;
  showNearest();
  renderParts();
  const known = state.families.get(f.id);
  const now = performance.now();
  if (state.editStarted) {
    window.svg360Timings.edits.push(now - state.editStarted);
    state.editStarted = 0;
  } else if (known && known.waitingFirstViews) {
    window.svg360Timings.uploads.push(now - known.uploadStarted);
    known.waitingFirstViews = false;
  }
  $("view").dataset.revision = String(full.revision);
}

// ---- the turntable -----------------------------------------------------------------------
function direction(yaw, pitch) {  // the paper's u(yaw, pitch)
  const y = yaw * Math.PI / 180, p = pitch * Math.PI / 180;
  return [Math.cos(p) * Math.cos(y), Math.sin(p), Math.cos(p) * Math.sin(y)];
}
function nearestView(yaw, pitch) {
  const u = direction(yaw, pitch);
  let best = 0, bestDot = -2;
  state.views.forEach((v, i) => {
    const w = direction(v.meta.yaw, v.meta.pitch);
    const d = u[0] * w[0] + u[1] * w[1] + u[2] * w[2];
    if (d > bestDot + 1e-9) { bestDot = d; best = i; }
  });
  return best;
}
function showNearest() {
  if (!state.views.length) return;
  const yaw = +$("yaw").value, pitch = +$("pitch").value;
  $("yawv").textContent = yaw;
  $("pitchv").textContent = pitch;
  state.current = nearestView(yaw, pitch);
  const v = state.views[state.current];
  $("view").replaceChildren(document.importNode(v.doc.documentElement, true));
  $("view").dataset.view = String(state.current);
  $("view").dataset.yaw = String(v.meta.yaw);
}
$("yaw").addEventListener("input", showNearest);
$("pitch").addEventListener("input", showNearest);
let drag = null;
$("view").addEventListener("pointerdown", (e) => {
  drag = { x: e.clientX, y: e.clientY, yaw: +$("yaw").value, pitch: +$("pitch").value };
  $("view").setPointerCapture(e.pointerId);
});
$("view").addEventListener("pointermove", (e) => {
  if (!drag) return;
  $("yaw").value = String(((Math.round(drag.yaw - (e.clientX - drag.x) * 0.6) % 360) + 360) % 360);
  $("pitch").value = String(Math.max(-90, Math.min(90, Math.round(drag.pitch + (e.clientY - drag.y) * 0.6))));
  showNearest();
});
$("view").addEventListener("pointerup", () => { drag = null; });
$("view").addEventListener("keydown", (e) => {
  const step = { ArrowLeft: [-15, 0], ArrowRight: [15, 0], ArrowUp: [0, 15], ArrowDown: [0, -15] }[e.key];
  if (!step) return;
  e.preventDefault();
  $("yaw").value = String((+$("yaw").value + step[0] + 360) % 360);
  $("pitch").value = String(Math.max(-90, Math.min(90, +$("pitch").value + step[1])));
  showNearest();
});

// ---- per-part controls --------------------------------------------------------------------
async function sendEdit(edit) {
  state.editStarted = performance.now();
  $("family-status").textContent = "applying " + JSON.stringify(edit) + " …";
  try {
    await api("POST", familyPath(state.open) + "/edits", JSON.stringify(edit), { "Content-Type": "application/json" });
  } catch (e) {
    state.editStarted = 0;
    $("family-status").textContent = e.message;
  }
}
// What the edits so far set for each part (the manifest has the colours, names and depth).
function partSettings() {
  const s = {};
  for (const e of state.edits) {
    const p = (s[e.part] = s[e.part] || {});
    if ("shape" in e) p.shape = e.shape;
    if ("flat" in e) p.flat = e.flat;
  }
  return s;
}
// Thickness slider: -2..2 in steps of 0.1 stands for a factor 2^v (0.25x to 4x).
const depthToSlider = (d) => String(Math.round(Math.log2(d || 1) * 10) / 10);
const sliderToDepth = (v) => Math.round(Math.pow(2, +v) * 1000) / 1000;

function control(tag, attrs, onChange, event = "change") {
  const el = document.createElement(tag);
  Object.assign(el, attrs);
  el.addEventListener(event, () => onChange(el));
  return el;
}
function renderParts() {
  const settings = partSettings();
  const box = $("parts");
  box.replaceChildren();
  for (const part of state.manifest.parts) {
    const set = settings[part.id] || {};
    const div = document.createElement("div");
    div.className = "part";
    div.dataset.part = part.id;
    const top = document.createElement("div");
    top.className = "row";
    const role = document.createElement("span");
    role.className = "role";
    role.textContent = part.id + " · " + (part.role === "body" ? part.shape : "sticker") + (part.removed ? " · hidden" : "");
    top.append(
      control("input", { type: "color", value: part.color, title: "colour in every view", className: "fill" },
              (el) => sendEdit({ part: part.id, fill: el.value })),
      control("input", { type: "text", value: part.name, title: "name in every view", className: "name" },
              (el) => el.value && sendEdit({ part: part.id, name: el.value })),
      role);
    const lift = document.createElement("div");
    lift.className = "row";
    const hide = control("input", { type: "checkbox", checked: !!part.removed, disabled: !!part.removed, className: "hide" },
                         (el) => el.checked && sendEdit({ part: part.id, remove: true }));
    const hideLabel = document.createElement("label");
    hideLabel.append(hide, " hide");
    // A part the lift itself paints on another is a sticker already (and stays one).
    const liftSticker = part.role !== "body" && !part.flat;
    const flat = control("input", { type: "checkbox", checked: liftSticker || !!(set.flat ?? part.flat), disabled: liftSticker,
                                    className: "flat", title: liftSticker ? "painted on the part under it by the lift" : "a sticker on the part under it" },
                         (el) => sendEdit({ part: part.id, flat: el.checked }));
    const flatLabel = document.createElement("label");
    flatLabel.append(flat, " sticker");
    lift.append(hideLabel, flatLabel);
    if (part.role === "body") {
      const shape = control("select", { className: "shape", title: "shape of this part" }, (el) => sendEdit({ part: part.id, shape: el.value }));
      for (const s of ["auto", "inflate", "revolve", "extrude", "round"]) shape.append(new Option(s, s, false, s === (set.shape || "auto")));
      const depth = control("input", { type: "range", min: -2, max: 2, step: 0.1, value: depthToSlider(part.depth), className: "depth",
                                       title: "thickness (0.25x to 4x)" },
                            (el) => sendEdit({ part: part.id, depth: sliderToDepth(el.value) }));
      const depthValue = document.createElement("span");
      depthValue.textContent = "×" + (part.depth || 1);
      depth.addEventListener("input", () => { depthValue.textContent = "×" + sliderToDepth(depth.value); });
      lift.append(shape, depth, depthValue);
    }
    div.append(top, lift);
    box.append(div);
  }
}

$("undo").addEventListener("click", async () => {
  state.editStarted = performance.now();
  try {
    showFamily(await api("POST", familyPath(state.open) + "/undo"));
  } catch (e) {
    $("family-status").textContent = e.message;
  }
});
$("delete").addEventListener("click", async () => {
  if (!state.open || !confirm("Delete this family and all its revisions?")) return;
  try { await api("DELETE", familyPath(state.open)); } catch (e) { $("family-status").textContent = e.message; }
});

// ---- start: the library, then live events ------------------------------------------------
(async () => {
  const list = await api("GET", "/api/families");
  for (const f of list.families) state.families.set(f.id, f);
  renderLibrary();
  const events = new EventSource("/api/events");
  events.addEventListener("family", (e) => onFamilyEvent(JSON.parse(e.data)));
  window.svg360Ready = true;
})();
