/* upsidedown explorer: drawing the results (verdict, numbers, map, robot, phases). Every
   number comes from the server; nothing here computes physics. */
"use strict";

window.ExplorerDraw = (function () {
  // the headline numbers of the top row; the others follow (labels from the server)
  const HEADLINE = new Set(["traction_margin", "master_wheel_normal_N", "master_skid_normal_N",
                            "slave_wheel_normal_N", "slave_skid_normal_N"]);
  const FORCE_COLOURS = {
    contact: "#1f5fa8", friction: "#e07b00", magnetic: "#7a1fa8", weight: "#555",
    bumper: "#8b5a00",
  };


  function g4(v) {  // Python's f"{v:.4g}", as the command line prints numbers
    if (v === null || v === undefined || !isFinite(v)) return "undefined";
    if (v === 0) return "0";
    const e = Math.floor(Math.log10(Math.abs(Number(v.toPrecision(4)))));
    if (e < -4 || e >= 4) {
      let [m, x] = v.toExponential(3).split("e");
      if (m.includes(".")) m = m.replace(/0+$/, "").replace(/\.$/, "");
      const sign = x[0] === "-" ? "-" : "+";
      const digits = x.replace(/^[+-]/, "");
      return `${m}e${sign}${digits.padStart(2, "0")}`;
    }
    return v.toFixed(Math.max(0, 3 - e)).replace(/(\.\d*?)0+$/, "$1").replace(/\.$/, "");
  }
  function el(tag, attrs, ...children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "class") node.className = v;
      else if (k === "text") node.textContent = v;
      else if (v !== null && v !== undefined && v !== false) node.setAttribute(k, v);
    }
    for (const c of children) if (c !== null && c !== undefined) node.append(c);
    return node;
  }

  function drawVerdict(p) {
    const box = document.getElementById("verdict");
    const word = document.getElementById("verdict-word");
    const text = document.getElementById("verdict-text");
    box.className = p.ok ? "works" : "fails";
    word.textContent = p.ok ? "works" : "FAILS";
    word.dataset.value = String(p.ok);
    const inp = p.inputs;
    const where = [`${inp.surface}`, `t = ${g4(inp.thickness_m * 1e3)} mm`, `ϑ = ${g4(inp.theta_deg)}°`];
    if (inp.surface === "cylinder") where.push(`ρ = ${g4(inp.bend_radius_m)} m, ${inp.face}`);
    if ("park_offset_m" in inp) where.push(`parked, master ${g4(inp.park_offset_m * 1e3)} mm ahead`);
    if (inp.ramp_angle_deg) where.push(`ramp γ = ${g4(inp.ramp_angle_deg)}°, L = ${g4(inp.travel_m * 1e3)} mm`);
    if ("heading_deg" in inp) where.push(`heading ψ = ${g4(inp.heading_deg)}° (three-dimensional model, point dipoles)`);
    text.replaceChildren(el("span", {text: `at ${where.join(", ")}: `}));
    if (p.ok) text.append("every operating condition holds");
    else {
      const list = el("ul", {style: "margin:4px 0 0; padding-left: 1em"});
      p.failures.forEach((name, i) => list.append(el("li", {}, el("b", {text: name.replace(/_/g, " ")}), `: ${p.explanations[i]}`)));
      text.append(list);
    }
  }

  function drawNumbers(p, pinned, outputs) {
    const box = document.getElementById("numbers");
    box.replaceChildren();
    for (const {key, label, unit, scale, symbol, description} of outputs) {
      const headline = HEADLINE.has(key);
      // the command line's label, its symbol as the paper prints it (T_mu -> T_μ)
      const name = symbol && /\s\S*_\S*$/.test(label) ? label.replace(/\s\S*$/, ` ${symbol}`) : label;
      if (!(key in p)) continue;
      if (key === "slave_angle_rad" && p[key] === null) continue;
      const v = p[key];
      const value = el("span", {class: "value", "data-quantity": key,
                                "data-value": v === null ? "" : String(v), text: v === null ? "undefined" : g4(v * scale)});
      if (v !== null && v <= 0 && (key === "traction_margin" || key.endsWith("normal_N"))) value.classList.add("negative");
      const card = el("div", {class: headline ? "num headline" : "num"},
                      el("span", {class: "name", text: name, title: `${label} (${key}): ${description}`}), value,
                      el("span", {class: "unit", text: unit}));
      if (pinned && key in pinned) {
        const pv = pinned[key];
        card.append(el("span", {class: "pinned", "data-pinned-quantity": key, "data-value": pv === null ? "" : String(pv),
                                text: `pinned: ${pv === null ? "undefined" : g4(pv * scale)}`}));
      }
      box.append(card);
    }
    if (pinned) {
      box.append(el("div", {class: "num"}, el("span", {class: "name", text: "pinned design here"}),
                    el("span", {class: "value", "data-pinned-quantity": "ok", "data-value": String(pinned.ok),
                                text: pinned.ok ? "works" : "FAILS"}),
                    el("span", {class: "pinned", text: pinned.failures.join(", ")})));
    }
  }

  const PLOT_CONFIG = {displaylogo: false, responsive: true,
                       modeBarButtonsToRemove: ["select2d", "lasso2d", "autoScale2d", "toggleSpikelines"]};

  let drawnMap = null;  // the map (its key) the plot shows; then only the marker moves

  function moveMarker(inp) {
    const div = document.getElementById("map");
    if (!inp || !div.data) return;
    const i = div.data.findIndex((t) => t.name === "this point");
    if (i >= 0) Plotly.restyle(div, {x: [[inp.theta_deg]], y: [[inp.thickness_m * 1e3]]}, [i]);
  }

  function drawMap(body, inp, onClick) {
    if (drawnMap === body.key) { moveMarker(inp); return; }
    drawnMap = body.key;
    const m = body.map;
    const x = m.theta_deg, y = m.t_m.map((t) => t * 1e3);
    const z = m.traction_margin;
    const other = m.failures.map((row, i) => row.map((f, j) => (f !== 0 && z[i][j] !== null && z[i][j] > 0 ? 1 : null)));
    const traces = [
      {type: "heatmap", x, y, z, zmin: -1, zmax: 1, zmid: 0, name: "T_μ",
       colorscale: [[0, "#8e1b1b"], [0.35, "#e8806f"], [0.5, "#f6f6f6"], [0.65, "#8fb8de"], [1, "#184d8a"]],
       colorbar: {title: {text: "T_μ", side: "right"}, thickness: 12, len: 0.9},
       hovertemplate: "ϑ = %{x}°<br>t = %{y:.3f} mm<br>T_μ = %{z:.4f}<extra></extra>"},
      {type: "heatmap", x, y, z: other, showscale: false, hoverinfo: "skip", name: "fails another condition",
       colorscale: [[0, "rgba(60,60,60,0.35)"], [1, "rgba(60,60,60,0.35)"]]},
      {type: "contour", x, y, z, showscale: false, hoverinfo: "skip", name: "T_μ = 0",
       contours: {start: 0, end: 0, size: 1, coloring: "none"}, line: {color: "#111", width: 1.6}},
    ];
    if (body.pinned) {
      traces.push({type: "contour", x, y, z: body.pinned.traction_margin, showscale: false, hoverinfo: "skip",
                   name: "pinned design: T_μ = 0", showlegend: true,
                   contours: {start: 0, end: 0, size: 1, coloring: "none"}, line: {color: "#7a1fa8", width: 2, dash: "dash"}});
    }
    if (inp) {
      traces.push({type: "scatter", mode: "markers", x: [inp.theta_deg], y: [inp.thickness_m * 1e3], name: "this point",
                   marker: {symbol: "cross-thin-open", size: 18, color: "#000", line: {width: 3, color: "#000"}},
                   hovertemplate: "this point<br>ϑ = %{x:.1f}°, t = %{y:.3f} mm<extra></extra>"});
    }
    const fixed = [];
    if (m.surface === "cylinder" && inp) fixed.push(`bend ρ = ${g4(inp.bend_radius_m)} m, ${inp.face}`);
    else if (m.mode === "parking") fixed.push("parked slave");
    else fixed.push("flat sheet");
    if (m.model === "three-dimensional") fixed.push(`heading ψ = ${g4(m.heading_deg)}°, three-dimensional model`);
    const layout = {
      margin: {l: 56, r: 10, t: 30, b: 46}, plot_bgcolor: "#bdbdbd",
      title: {text: `traction margin T_μ over inclination × thickness (${fixed.join(", ")})`, font: {size: 12}, x: 0.02},
      xaxis: {title: {text: "inclination ϑ (deg): −90 floor, 0 wall, +90 ceiling"}, dtick: 30, range: [-90, 90]},
      yaxis: {title: {text: "sheet thickness t (mm)"}, range: [y[0], y[y.length - 1]]},
      showlegend: !!body.pinned, legend: {orientation: "h", y: -0.2, font: {size: 10}},
    };
    const div = document.getElementById("map");
    Plotly.react(div, traces, layout, PLOT_CONFIG);
    if (!div.dataset.bound) {  // a click on the map moves the operating point there
      div.dataset.bound = "1";
      div.on("plotly_click", (ev) => {
        const pt = ev.points && ev.points[0];
        if (pt) onClick(pt.x, pt.y / 1e3);
      });
    }
    document.getElementById("map-caption").textContent =
      "Black line: T_μ = 0 (the wheel slips below it). Grey background: margin undefined (master wheel lifted or slave lost); " +
      "shaded: another condition fails. Click the map to move the operating point there.";
  }

  const SVG = "http://www.w3.org/2000/svg";
  function svg(tag, attrs, ...children) {
    const node = document.createElementNS(SVG, tag);
    for (const [k, v] of Object.entries(attrs || {})) if (v !== null && v !== undefined) node.setAttribute(k, v);
    for (const c of children) if (c !== null && c !== undefined) node.append(c);
    return node;
  }
  // the scene is in mm with y up; SVG's y points down
  const pt = (p) => `${p[0].toFixed(3)},${(-p[1]).toFixed(3)}`;
  const poly = (points) => points.map(pt).join(" ");

  function drawScene(p) {
    const sc = p.scene;
    const failing = new Set(sc.failing);
    const xs = [], ys = [];
    for (const part of sc.parts) {
      for (const q of part.polygon || [part.center]) { xs.push(q[0]); ys.push(q[1]); }
      if (part.radius) { xs.push(part.center[0] - part.radius, part.center[0] + part.radius); ys.push(part.center[1] - part.radius, part.center[1] + part.radius); }
    }
    const span = Math.max(Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys), 20);
    const fmax = Math.max(...sc.forces.map((f) => Math.hypot(f.vector[0], f.vector[1])), 1e-9);
    const k = 0.45 * span / fmax;  // mm of arrow per N
    const heads = sc.forces.map((f) => [f.at[0] + f.vector[0] * k, f.at[1] + f.vector[1] * k]);
    for (const h of heads) { xs.push(h[0]); ys.push(h[1]); }
    const pad = 0.1 * span;
    const x0 = Math.min(...xs) - pad, x1 = Math.max(...xs) + pad;
    const y0 = Math.min(...ys) - pad, y1 = Math.max(...ys) + pad;
    const fs = Math.max(x1 - x0, y1 - y0) / 45;  // font size, mm
    const root = svg("svg", {viewBox: `${x0} ${-y1} ${x1 - x0} ${y1 - y0}`, preserveAspectRatio: "xMidYMid meet",
                             class: "scene-svg", role: "img", "aria-label": "the robot at the operating point"});
    const defs = svg("defs");
    for (const [kind, colour] of Object.entries(FORCE_COLOURS)) {
      defs.append(svg("marker", {id: `head-${kind}`, viewBox: "0 0 10 10", refX: 9, refY: 5, markerWidth: 5,
                                 markerHeight: 5, orient: "auto-start-reverse"},
                      svg("path", {d: "M0,0 L10,5 L0,10 z", fill: colour})));
    }
    root.append(defs);
    // the sheet between the faces the carts ride on
    const sheet = sc.sheet.master_face.concat(sc.sheet.slave_face.slice().reverse());
    root.append(svg("polygon", {points: poly(sheet), fill: "#d8ccb0", stroke: "#9c8f70", "stroke-width": fs / 10},
                    svg("title", {}, "the sheet")));
    const colour = {master: ["#b4cbe6", "#4d6f96"], slave: ["#e6d6b0", "#8c7646"]};
    const bad = "#d01010";
    const order = {body: 0, magnet: 1, skid: 2, wheel: 3, tyre: 3, com: 4};
    const parts = sc.parts.slice().sort((a, b) => order[a.kind] - order[b.kind]);
    for (const part of parts) {
      const cart = part.id.split(".")[0];
      const failed = failing.has(part.id);
      const [fill, line] = colour[cart];
      const stroke = failed ? bad : line;
      const width = (failed ? 3 : 1) * fs / 8;
      const g = svg("g", {"data-part": part.id, class: failed ? "failing" : null}, svg("title", {}, part.id + (failed ? ": fails" : "")));
      if (part.kind === "body") {
        g.append(svg("polygon", {points: poly(part.polygon), fill: failed ? "#f7c4c4" : fill, "fill-opacity": 0.85, stroke, "stroke-width": width}));
      } else if (part.kind === "magnet") {
        g.append(svg("polygon", {points: poly(part.polygon), fill: failed ? bad : "#4a4a4a", stroke: "#222", "stroke-width": fs / 10}));
      } else if (part.kind === "wheel") {
        g.append(svg("circle", {cx: part.center[0], cy: -part.center[1], r: part.radius, fill: failed ? "rgba(208,16,16,0.25)" : "rgba(70,70,70,0.22)", stroke, "stroke-width": width}));
        g.append(svg("circle", {cx: part.center[0], cy: -part.center[1], r: fs / 5, fill: line}));
      } else if (part.kind === "tyre") {  // a wheel seen from above (the plan view)
        g.append(svg("polygon", {points: poly(part.polygon), fill: failed ? "rgba(208,16,16,0.45)" : "#555", stroke, "stroke-width": width}));
      } else if (part.kind === "skid") {
        g.append(svg("polygon", {points: poly(part.polygon), fill: failed ? bad : line, stroke, "stroke-width": width}));
      } else if (part.kind === "com") {
        const [cx, cy] = [part.center[0], -part.center[1]], r = fs / 2.2;
        g.append(svg("circle", {cx, cy, r, fill: "#fff", stroke: "#000", "stroke-width": fs / 12}),
                 svg("path", {d: `M${cx - r},${cy} L${cx + r},${cy} M${cx},${cy - r} L${cx},${cy + r}`, stroke: "#000", "stroke-width": fs / 12}));
      }
      if (failed && part.contact) {
        g.append(svg("circle", {cx: part.contact[0], cy: -part.contact[1], r: fs * 1.4, fill: "none", stroke: bad, "stroke-width": fs / 4}));
      }
      root.append(g);
    }
    sc.forces.forEach((f, i) => {
      const n = Math.hypot(f.vector[0], f.vector[1]);
      if (n < 1e-3 * fmax) return;
      const c = FORCE_COLOURS[f.kind] || "#000";
      const head = heads[i];
      const right = f.vector[0] >= 0;
      root.append(svg("g", {"data-force": f.id},
        svg("title", {}, `${f.id} (${f.label}): ${g4(n)} N`),
        svg("line", {x1: f.at[0], y1: -f.at[1], x2: head[0], y2: -head[1], stroke: c, "stroke-width": fs / 5,
                     "marker-end": `url(#head-${f.kind})`}),
        svg("text", {x: head[0] + (right ? 1 : -1) * fs * 0.3, y: -head[1] + (f.vector[1] >= 0 ? -fs * 0.2 : fs * 0.9),
                     "font-size": fs, fill: c, "text-anchor": right ? "start" : "end"}, f.label)));
    });
    // scale bar and gravity
    const bar = [10, 20, 50, 100, 200].find((b) => b > (x1 - x0) / 8) || 200;
    const bx = x0 + pad * 0.4, by = -y0 - pad * 0.4;
    root.append(svg("g", {class: "scale"},
      svg("line", {x1: bx, y1: by, x2: bx + bar, y2: by, stroke: "#333", "stroke-width": fs / 6}),
      svg("text", {x: bx + bar / 2, y: by - fs * 0.4, "font-size": fs, "text-anchor": "middle", fill: "#333"}, `${bar} mm`),
      svg("line", {x1: x1 - pad * 0.5, y1: -y1 + pad * 0.3, x2: x1 - pad * 0.5, y2: -y1 + pad * 0.3 + 3 * fs, stroke: "#555",
                   "stroke-width": fs / 6, "marker-end": "url(#head-weight)"}),
      svg("text", {x: x1 - pad * 0.5 - fs * 0.5, y: -y1 + pad * 0.3 + 2 * fs, "font-size": fs, "text-anchor": "end", fill: "#555"}, "g")));
    const box = document.getElementById("scene");
    const plan = sc.view === "plan";
    const title = plan ? `seen from the master's side, uphill up, master heading ψ = ${g4(sc.heading_deg)}° · in-plane forces: 1 N = ${g4(k)} mm`
                       : `robot to scale, gravity down · arrows: 1 N = ${g4(k)} mm`;
    box.replaceChildren(el("div", {class: "scene-title", text: title}), root);
    box.dataset.view = plan ? "plan" : "side";
    const lost = sc.slave_found ? "" : " The slave finds no equilibrium: drawn where it would be aligned, without its forces.";
    if (plan) {
      document.getElementById("scene-caption").textContent =
        "Plan view (three-dimensional model): the sheet's plane with the fall line down the page; blue: master, tan: slave " +
        "(on the far face, seen through the sheet), dark squares: magnets (every one of an array), ⊕ centres of mass, red: what fails. " +
        "Arrows: the forces' components in the sheet's plane: traction and side force of each driven wheel and the frictions (orange), " +
        "magnetic forces (purple), weights (grey); the slave's two rolling resistances and its side force are drawn as one force at its axle; hover for values. Wheel 0 is on the +z side." + lost;
      return;
    }
    document.getElementById("scene-caption").textContent =
      "Blue: master; tan: slave; dark: magnets; ⊕ centres of mass; red: the contact or part that fails. Arrows: contact normals (blue), " +
      "traction and friction (orange), magnetic forces (purple), weights (grey), the bumper (brown); hover for values. " +
      "Body outlines are schematic; contacts, wheels, magnets and centres of mass are to scale." + lost;
  }

  function drawPhases(body) {
    const table = document.getElementById("phases");
    const pinned = body.pinned || null;
    const head = ["phase", "verdict", "worst T_μ", "where", "which condition"];
    if (pinned) head.push("pinned: verdict", "pinned: worst T_μ");
    table.tHead.replaceChildren(el("tr", {}, ...head.map((h) => el("th", {text: h}))));
    const rows = body.phases.map((v, i) => {
      const cond = v.works ? el("span", {text: "every operating condition holds"}) : el("span");
      if (!v.works) v.failures.forEach((name, j) => cond.append(el("div", {}, el("b", {text: name.replace(/_/g, " ")}), `: ${v.explanations[j]}`)));
      const tr = el("tr", {"data-phase": v.phase},
        el("td", {}, el("b", {text: v.phase}), el("small", {text: v.description})),
        el("td", {class: v.works ? "works" : "fails", "data-works": String(v.works), text: v.works ? "works" : "FAILS"}),
        el("td", {class: "margin", "data-value": v.worst_margin === null ? "" : String(v.worst_margin),
                  text: v.worst_margin === null ? "undefined" : v.worst_margin.toFixed(3)}),
        el("td", {text: v.where}), el("td", {}, cond));
      if (pinned && pinned[i]) {
        const q = pinned[i];
        tr.append(el("td", {class: `pinned ${q.works ? "works" : "fails"}`, text: q.works ? "works" : "FAILS"}),
                  el("td", {class: "pinned margin", "data-value": q.worst_margin === null ? "" : String(q.worst_margin),
                            text: q.worst_margin === null ? "undefined" : q.worst_margin.toFixed(3)}));
      }
      return tr;
    });
    table.tBodies[0].replaceChildren(...rows);
  }

  return {g4, el, verdict: drawVerdict, numbers: drawNumbers, map: drawMap, scene: drawScene,
          phases: drawPhases};
})();
