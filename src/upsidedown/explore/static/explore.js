/* upsidedown explorer: the page. It holds the state (the URL's query), draws the controls
   and the results; every number comes from the server, which calls the library. */
"use strict";

(function () {
  const Draw = window.ExplorerDraw;  // draw.js: the results on the page
  const Heading = window.ExplorerHeading;  // heading.js: the three-dimensional model's
  const {g4, el} = Draw;
  const CLIENT = Math.random().toString(36).slice(2, 10);
  const POINT_KEYS = ["t", "theta", "surface", "rho", "face", "gamma", "travel", "park_offset", "heading"];
  let controls = null;
  const state = new Map();       // key -> text, as in the URL
  let pin = null;                // the pinned design (a query of design fields) or null
  let version = 0;
  const changedAt = {};
  const applied = {point: -1, map: -1, phases: -1, headings: -1};
  const timings = [];            // {version, ms} from a change to every result shown
  const shownAfter = [];         // {version, name, ms} from a change to each kind shown
  let lastPoint = null, lastMap = null, lastPhases = null, lastHeadings = null, lastErrors = {};
  const fields = {};             // key -> {row, slider, entry, spec}

  // for machines (the tests): what the page shows and how long each update took
  window.explorer = {
    timings, shownAfter, state, client: CLIENT, g4,
    get version() { return version; },
    results: () => ({point: lastPoint, map: lastMap, phases: lastPhases, headings: lastHeadings, errors: lastErrors}),
  };

  // ------------------------------------------------------------------ formatting

  function shortText(v) {  // a value not typed by the user, as an entry shows it
    if (v === null || v === undefined) return "none";
    if (typeof v !== "number") return String(v);
    if (v !== 0 && (Math.abs(v) < 1e-4 || Math.abs(v) >= 1e6)) return v.toExponential(5).replace(/\.?0+e/, "e");
    return String(Number(v.toPrecision(6)));
  }
  function round4(v) { return v === 0 ? 0 : Number(v.toPrecision(4)); }

  // ------------------------------------------------------------------ state and URL

  function query(withPin = true, designOnly = false) {
    const p = new URLSearchParams();
    if (!designOnly) for (const k of POINT_KEYS) if (state.has(k)) p.append(k, state.get(k));
    for (const [k, v] of state) if (!POINT_KEYS.includes(k)) p.append(k, v);
    if (withPin && pin !== null) p.append("pin", pin);
    return p.toString();
  }

  function changed() {
    version += 1;
    changedAt[version] = performance.now();
    document.body.dataset.version = String(version);
    const q = query();
    history.replaceState(null, "", q ? `?${q}` : location.pathname);
    const files = query(false);
    const suffix = files ? `?${files}` : "";
    document.getElementById("download-design").href = `/download/design.toml${suffix}`;
    document.getElementById("download-csv").href = `/download/map.csv${suffix}`;
    document.getElementById("download-nc").href = `/download/map.nc${suffix}`;
    document.getElementById("unpin").hidden = pin === null;
    setStatus("computing…", "busy");
    for (const ch of Object.values(channels)) ch.request(q, version);
    refreshFieldClasses();
  }

  function setValue(key, text) {
    if (text === null || text === "") state.delete(key); else state.set(key, String(text));
  }

  // ------------------------------------------------------------------ requests

  class Channel {
    constructor(name, apply) {
      Object.assign(this, {name, apply, pending: null, busy: false, seq: 0, have: null});
    }
    request(q, v) { this.pending = {q, v}; if (!this.busy) this.run(); }
    async run() {
      this.busy = true;
      while (this.pending) {
        const {q, v} = this.pending;
        this.pending = null;
        this.seq += 1;
        let url = `/api/${this.name}?${q}${q ? "&" : ""}client=${CLIENT}&seq=${this.seq}`;
        if (this.have) url += `&have=${this.have}`;
        let status = 0, body = null;
        try {
          const r = await fetch(url);
          status = r.status;
          body = await r.json();
        } catch (err) {
          body = {error: `no answer from the server (${err})`};
        }
        if (body && body.superseded) continue;
        try { this.apply(status, body, v); } catch (err) { console.error(err); }
        done(this.name, v);
      }
      this.busy = false;
    }
  }

  const channels = {
    point: new Channel("point", applyPoint),
    map: new Channel("map", applyMap),
    phases: new Channel("phases", applyPhases),
    headings: new Channel("headings", applyHeadings),
  };

  function done(name, v) {
    if (v === version && applied[name] < v) shownAfter.push({version: v, name, ms: performance.now() - changedAt[v]});
    applied[name] = Math.max(applied[name], v);
    const all = Math.min(applied.point, applied.map, applied.phases, applied.headings);
    if (all === version && document.body.dataset.applied !== String(version)) {
      const ms = performance.now() - changedAt[version];
      timings.push({version, ms});
      document.body.dataset.applied = String(version);
      if (Object.keys(lastErrors).length) setStatus("invalid input: see the fields in red", "bad");
      else setStatus(`updated in ${Math.round(ms)} ms`, "");
    }
  }

  function setStatus(text, cls) {
    const s = document.getElementById("status");
    s.textContent = text;
    s.className = cls || "";
  }

  function showErrors(status, body) {
    const errors = status === 400 ? body.errors : {};
    if (status !== 200 && status !== 400) errors[""] = body && body.error ? body.error : `server answered ${status}`;
    lastErrors = errors;
    document.querySelectorAll("[data-error-for]").forEach((m) => { m.textContent = ""; });
    document.querySelectorAll(".field.invalid").forEach((f) => f.classList.remove("invalid"));
    const general = [];
    for (const [key, message] of Object.entries(errors)) {
      const target = document.querySelector(`[data-error-for="${CSS.escape(key)}"]`);
      if (target && key !== "") {
        target.textContent = message;
        const row = target.closest(".field");
        if (row) row.classList.add("invalid");
      } else general.push(key && !target ? `${key}: ${message}` : message);
    }
    document.querySelector('[data-error-for=""]').textContent = general.join("\n");
    const bad = Object.keys(errors).length > 0;
    document.getElementById("errors-banner").hidden = !bad;
    document.getElementById("results").classList.toggle("stale", bad);
    return bad;
  }

  // ------------------------------------------------------------------ controls

  function sliderPos(spec, value) {
    const {min, max, scale} = spec;
    if (!isFinite(value)) return 0;
    const f = scale === "log" ? Math.log(value / min) / Math.log(max / min) : (value - min) / (max - min);
    return Math.round(1000 * Math.min(1, Math.max(0, f)));
  }
  function sliderValue(spec, pos) {
    const {min, max, scale} = spec;
    const f = pos / 1000;
    return round4(scale === "log" ? min * Math.pow(max / min, f) : min + f * (max - min));
  }

  function fieldRow(key, spec, label, sub) {
    const id = `f-${key.replace(/\W/g, "-")}`;
    const row = el("div", {class: "field", "data-key": key});
    const lab = el("label", {for: id, title: spec.description || label}, label, el("code", {text: sub}));
    let input, slider = null;
    if (spec.kind === "choice") {
      input = el("select", {id, class: "entry", "data-entry": key});
      for (const c of spec.choices) input.append(el("option", {value: c, text: c}));
      input.addEventListener("change", () => { onChoice(key, input.value); });
      row.append(lab, el("span"), input);
    } else if (spec.kind === "text") {
      input = el("input", {id, class: "entry", type: "text", "data-entry": key, spellcheck: "false"});
      input.addEventListener("change", () => { setValue(key, input.value); changed(); });
      row.append(lab, el("span"), input);
    } else {
      slider = el("input", {type: "range", min: 0, max: 1000, step: 1, "data-slider": key,
                            "aria-label": `${label} slider`});
      input = el("input", {id, class: "entry", type: "text", "data-entry": key, spellcheck: "false",
                           inputmode: "decimal"});
      slider.addEventListener("input", () => {
        const v = sliderValue(spec.slider, Number(slider.value));
        input.value = String(v);
        setValue(key, String(v));
        changed();
      });
      input.addEventListener("change", () => { setValue(key, input.value.trim()); changed(); });
      row.append(lab, slider, input);
    }
    const reset = el("button", {class: "reset", type: "button", title: "back to the default"}, "↺");
    reset.addEventListener("click", () => { state.delete(key); changed(); });
    row.append(el("span", {class: "unit", text: spec.unit || ""}), reset);
    row.append(el("span", {class: "badge"}));
    row.append(el("div", {class: "msg error", "data-error-for": key}));
    row.append(el("div", {class: "msg warning", "data-warning-for": key}));
    fields[key] = {row, slider, entry: input, spec};
    return row;
  }

  function onChoice(key, value) {
    if (key === "mode") {
      for (const k of ["gamma", "travel", "park_offset", "heading"]) state.delete(k);  // heading: driving only
      if (value === "ramp") {
        const ramp = currentDesignValue("sheet.ramp_angle_deg");
        state.set("gamma", String(ramp === null ? 10 : ramp));
      } else if (value === "parking") state.set("park_offset", "0.01");
    } else if (key === "surface") {
      for (const k of ["gamma", "travel", "park_offset", "rho", "face", "heading"]) state.delete(k);
      if (value === "cylinder") state.set("surface", "cylinder"); else state.delete("surface");
    } else setValue(key, value);
    changed();
  }

  function currentDesignValue(path) {
    if (state.has(path)) { const v = Number(state.get(path)); return isFinite(v) ? v : null; }
    const row = lastPoint && lastPoint.design.find((r) => r.path === path);
    return row ? row.value : null;
  }

  function mode() {
    if (state.get("surface") === "cylinder") return "cylinder";
    if (state.has("park_offset")) return "parking";
    if (state.has("gamma") || state.has("travel")) return "ramp";
    return "driving";
  }

  function buildControls() {
    const pointBox = document.getElementById("point-fields");
    const specs = Object.fromEntries(controls.point.map((c) => [c.key, c]));
    pointBox.append(fieldRow("surface", specs.surface, "surface", "--surface"));
    pointBox.append(fieldRow("mode", {kind: "choice", choices: ["driving", "ramp", "parking"]},
                             "flat sheet: phase", "driving, ramp or parking"));
    for (const c of controls.point) {
      if (c.key === "surface") continue;
      pointBox.append(fieldRow(c.key, c, c.symbol ? `${c.label} ${c.symbol}` : c.label, c.option));
    }
    const box = document.getElementById("design-controls");
    for (const group of controls.design) {
      const sec = el("details", {class: "group", open: "", "data-group": group.group},
                     el("summary", {}, group.title, " ",
                        el("small", {text: group.group ? `[${group.group}]` : "top level"})));
      sec.append(el("div", {class: "msg error", "data-error-for": group.group || "(design)"}));
      let sub = "";
      for (const f of group.fields) {
        if (f.subgroup !== sub) { sub = f.subgroup; if (sub) sec.append(el("div", {class: "subgroup", text: sub})); }
        const leaf = f.path.split(".").pop();
        sec.append(fieldRow(f.path, f, f.label, f.symbol ? `${leaf} · ${f.symbol}` : leaf));
      }
      box.append(sec);
    }
  }

  function refreshFieldClasses() {
    for (const [key, f] of Object.entries(fields)) f.row.classList.toggle("changed", state.has(key));
    fields.mode.row.classList.remove("changed");
    const m = mode();
    const flat = m !== "cylinder";
    // the heading (the three-dimensional model) applies while driving on a flat sheet; shown
    // elsewhere only when the URL gives one, to say why it does not apply
    const show = {rho: !flat, face: !flat, mode: flat, gamma: m === "ramp", travel: m === "ramp",
                  park_offset: m === "parking", heading: m === "driving" || state.has("heading")};
    for (const [k, visible] of Object.entries(show)) fields[k].row.hidden = !visible;
    fields.mode.entry.value = flat ? m : "driving";
    fields.surface.entry.value = flat ? "flat" : "cylinder";
  }

  function showValue(key, value) {
    const f = fields[key];
    if (!f) return;
    // an unset heading is the planar model: an empty entry (its placeholder says so)
    const text = state.has(key) ? state.get(key) : (key === "heading" && value === null ? "" : shortText(value));
    if (document.activeElement !== f.entry) f.entry.value = text;
    if (f.slider) {
      const v = state.has(key) ? Number(state.get(key)) : Number(value);
      f.slider.value = String(sliderPos(f.spec.slider, v));
      f.slider.classList.toggle("unset", value === null && !state.has(key));
    }
  }

  // ------------------------------------------------------------------ results

  function applyPoint(status, body) {
    if (showErrors(status, body)) return;
    lastPoint = body;
    const p = body.point;
    const inp = p.inputs;
    document.getElementById("design-name").textContent = (body.design.find((r) => r.path === "name") || {}).value || "";
    for (const row of body.design) {
      showValue(row.path, row.value);
      const f = fields[row.path];
      if (!f) continue;
      const badge = f.row.querySelector(".badge");
      badge.className = row.assumed ? "badge assumed" : "badge";
      badge.title = row.assumed || "";
    }
    document.querySelectorAll("[data-warning-for]").forEach((m) => {
      m.textContent = body.warnings[m.dataset.warningFor] || "";
    });
    showValue("t", inp.thickness_m);
    showValue("theta", inp.theta_deg);
    if (inp.surface === "cylinder") { showValue("rho", inp.bend_radius_m); showValue("face", inp.face); }
    if ("ramp_angle_deg" in inp) { showValue("gamma", inp.ramp_angle_deg); showValue("travel", inp.travel_m); }
    if ("park_offset_m" in inp) showValue("park_offset", inp.park_offset_m);
    showValue("heading", "heading_deg" in inp ? inp.heading_deg : null);
    refreshFieldClasses();
    Draw.verdict(p);
    Draw.numbers(p, body.pinned || null, controls.outputs);
    Heading.lateral(p, body.pinned || null, controls.lateral);
    Draw.scene(p);
    if (lastMap) Draw.map(lastMap, inp, moveTo);
    if (lastHeadings) Heading.curve(lastHeadings, currentHeading(), moveHeading);
  }

  function currentHeading() {
    const inp = lastPoint && lastPoint.point.inputs;
    return inp && "heading_deg" in inp ? inp.heading_deg : null;
  }

  // the map and the phases come with a key: the server sends them only when they changed
  function fresh(name, status, body) {
    if (status !== 200 || body.unchanged) return false;
    channels[name].have = body.key;
    return true;
  }
  function applyMap(status, body) {
    if (fresh("map", status, body)) { lastMap = body; Draw.map(body, lastPoint && lastPoint.point.inputs, moveTo); }
  }
  function applyPhases(status, body) { if (fresh("phases", status, body)) { lastPhases = body; Draw.phases(body); } }
  function applyHeadings(status, body) {
    if (fresh("headings", status, body)) { lastHeadings = body; Heading.curve(body, currentHeading(), moveHeading); }
  }
  function moveHeading(heading) {  // a click on the curve over headings
    state.set("heading", String(round4(heading)));
    changed();
  }
  function moveTo(theta, t) {  // a click on the map
    state.set("theta", String(round4(theta)));
    state.set("t", String(round4(t)));
    changed();
  }

  // ------------------------------------------------------------------ start

  async function init() {
    const r = await fetch("/api/controls");
    controls = await r.json();
    const search = location.search.replace(/^\?/, "");
    for (const [k, v] of new URLSearchParams(search || controls.start)) {
      if (k === "pin") pin = v; else state.set(k, v);
    }
    buildControls();
    fields.heading.entry.placeholder = "none: planar model";
    document.getElementById("pin").addEventListener("click", () => { pin = query(false, true); changed(); });
    document.getElementById("unpin").addEventListener("click", () => { pin = null; changed(); });
    document.getElementById("copy-link").addEventListener("click", async () => {
      try { await navigator.clipboard.writeText(location.href); setStatus("link copied", ""); }
      catch (err) { window.prompt("Link to this view:", location.href); }
    });
    changed();
  }

  document.addEventListener("DOMContentLoaded", () => {
    init().catch((err) => setStatus(`cannot start: ${err}`, "bad"));
  });
})();
