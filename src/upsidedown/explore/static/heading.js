/* upsidedown explorer: what the page shows of the three-dimensional model (a heading): the
   lateral numbers, the model's statement and the traction margin over every heading. Every
   number and every verdict comes from the server; nothing here computes physics. */
"use strict";

window.ExplorerHeading = (function () {
  const {g4, el} = window.ExplorerDraw;
  const PLOT_CONFIG = {displaylogo: false, responsive: true,
                       modeBarButtonsToRemove: ["select2d", "lasso2d", "autoScale2d", "toggleSpikelines"]};

  // the numbers across the track at a heading (labels and units from the server), or a note
  function drawLateral(p, pinned, specs) {
    const box = document.getElementById("lateral");
    box.replaceChildren();
    if (!p.lateral) {
      box.hidden = true;
      return;
    }
    box.hidden = false;
    box.append(el("h3", {}, "Across the track ", el("small", {text: `three-dimensional model at ψ = ${g4(p.inputs.heading_deg)}°, point dipoles`})));
    const grid = el("div", {class: "lateral-grid"});
    for (const {key, label, unit, scale, symbol, description} of specs) {
      if (!(key in p.lateral)) continue;
      const v = p.lateral[key];
      const value = el("span", {class: "value", "data-quantity": key, "data-value": v === null ? "" : String(v),
                                text: v === null ? "undefined" : g4(v * scale)});
      if (v !== null && ((key.endsWith("margin") && v <= 0) || (key.endsWith("normal_N") && v <= 0) ||
                         (key.endsWith("usage") && v >= 1))) value.classList.add("negative");
      const card = el("div", {class: "num"},
                      el("span", {class: "name", text: symbol ? `${label} ${symbol}` : label, title: `${key}: ${description}`}),
                      value, el("span", {class: "unit", text: unit}));
      if (pinned && pinned.lateral && key in pinned.lateral) {
        const pv = pinned.lateral[key];
        card.append(el("span", {class: "pinned", "data-pinned-quantity": key, "data-value": pv === null ? "" : String(pv),
                                text: `pinned: ${pv === null ? "undefined" : g4(pv * scale)}`}));
      }
      grid.append(card);
    }
    box.append(grid);
    box.append(el("p", {class: "models", "data-models": ""},
                    el("b", {text: "traction margin: "}), p.models.side_split, ". ",
                    el("b", {text: "slave: "}), p.models.slave,
                    " (its yaw follows the master's heading: the couple that would hold it is the residual above, about 0)."));
  }

  let drawnCurve = null;

  let span = [-1.05, 1.05];  // the curve's vertical range, for the marker
  function marker(heading) {
    return {type: "scatter", mode: "lines", name: "this heading", x: [heading, heading], y: span,
            line: {color: "#000", width: 2, dash: "dot"}, hoverinfo: "skip", showlegend: false};
  }

  // the margin over every heading at the point's inclination, the failing headings shaded
  function drawCurve(body, heading, onClick) {
    const div = document.getElementById("headings");
    const caption = document.getElementById("headings-caption");
    const verdictBox = document.getElementById("heading-verdict");
    const c = body.headings;
    if (!c.applies) {
      drawnCurve = null;
      Plotly.purge(div);
      div.replaceChildren(el("div", {class: "plot-note", text: `No curve over headings here: ${c.reason}.`}));
      verdictBox.textContent = "";
      verdictBox.className = "";
      caption.textContent = "";
      return;
    }
    if (drawnCurve === body.key && div.data) {
      const i = div.data.findIndex((t) => t.name === "this heading");
      if (i >= 0) Plotly.deleteTraces(div, i);
      if (heading !== null) Plotly.addTraces(div, marker(heading));
      return;
    }
    if (!div.data) div.replaceChildren();
    drawnCurve = body.key;
    const x = c.heading_deg;
    const failing = c.failures.map((f) => (f.length ? 1 : null));
    const finite = c.traction_margin.filter((v) => v !== null);
    const lo = Math.min(-1.05, ...finite.map((v) => v * 1.05)), hi = Math.max(1.05, ...finite.map((v) => v * 1.05));
    span = [lo, hi];
    const names = c.failures.map((f) => (f.length ? f.join(", ") : "works"));
    const traces = [
      {type: "bar", x, y: failing.map((f) => (f ? hi - lo : null)), base: lo, width: c.verdict.step_deg,
       marker: {color: "rgba(208,16,16,0.15)"}, name: "fails", hoverinfo: "skip", showlegend: true},
      {type: "scatter", mode: "lines", x, y: c.traction_margin, name: "T_μ", customdata: names,
       line: {color: "#184d8a", width: 2},
       hovertemplate: "ψ = %{x}°<br>T_μ = %{y:.4f}<br>%{customdata}<extra></extra>"},
    ];
    if (body.pinned && body.pinned.applies) {
      traces.push({type: "scatter", mode: "lines", x: body.pinned.heading_deg, y: body.pinned.traction_margin,
                   name: "pinned design", line: {color: "#7a1fa8", width: 2, dash: "dash"}, hoverinfo: "skip"});
    }
    if (heading !== null) traces.push(marker(heading));
    const layout = {
      margin: {l: 56, r: 10, t: 30, b: 46},
      title: {text: `traction margin T_μ over heading (ϑ = ${g4(c.theta_deg)}°, t = ${g4(c.thickness_m * 1e3)} mm, three-dimensional model)`,
              font: {size: 12}, x: 0.02},
      xaxis: {title: {text: "heading ψ (deg): 0 up, 90 across, 180 down"}, dtick: 45, range: [x[0], x[x.length - 1]]},
      yaxis: {title: {text: "T_μ"}, range: [lo, hi], zeroline: true, zerolinecolor: "#111"},
      bargap: 0, showlegend: true, legend: {orientation: "h", y: -0.22, font: {size: 10}},
    };
    Plotly.react(div, traces, layout, PLOT_CONFIG);
    if (!div.dataset.bound) {  // a click on the curve sets the heading there
      div.dataset.bound = "1";
      div.on("plotly_click", (ev) => {
        const pt = ev.points && ev.points[0];
        if (pt) onClick(pt.x);
      });
    }
    const v = c.verdict;
    verdictBox.className = v.works ? "works" : "fails";
    verdictBox.dataset.works = String(v.works);
    verdictBox.replaceChildren(el("b", {text: v.works ? "works" : "FAILS"}), `: ${v.verdict}`);
    const worst = c.worst;
    caption.textContent = `Worst heading ψ = ${g4(worst.heading_deg)}° (T_μ = ${g4(worst.margin)}` +
      `${worst.failures.length ? `; ${worst.failures.join(", ")}` : ""}). Shaded: a condition fails at that heading. ` +
      (c.symmetric ? "The design is its own mirror image: ψ and −ψ mirror each other, 0 to 180° says all. " : "") +
      "Click the curve to drive at that heading.";
  }

  return {lateral: drawLateral, curve: drawCurve};
})();
