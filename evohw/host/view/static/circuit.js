// evohw view: a virtual FPGA's evolved circuit as SVG, the active cone of the motor bit
// highlighted (sim/vfpga/analysis.py: which inputs and LEs can drive the motor).
"use strict";

(function (EV) {
  const NS = "http://www.w3.org/2000/svg";
  const W = 900, ROW = 14, TOP = 20, LE_W = 70, LE_H = 15;

  function svg(tag, attrs, text) {
    const node = document.createElementNS(NS, tag);
    for (const [k, v] of Object.entries(attrs || {})) node.setAttribute(k, v);
    if (text !== undefined) node.textContent = text;
    return node;
  }

  class CircuitView {
    constructor(container, circuit) {
      this.c = circuit;
      const n = circuit.inputs.length, height = TOP * 2 + n * ROW;
      const root = svg("svg", { viewBox: "0 0 " + W + " " + height, width: W, height: height,
                                role: "img", "aria-label": "evolved circuit" });
      const layers = circuit.layers, cols = layers.length + 2, colW = (W - 40) / (cols - 1);
      const inputY = (i) => TOP + i * ROW + ROW / 2;
      const leY = (k, j) => TOP + (j + 0.5) * (n * ROW) / layers[k].length;
      const colX = (c) => 20 + c * colW;
      const activeInputs = new Set(circuit.active_inputs);
      const edges = svg("g", { class: "edges" });
      root.append(edges);
      const active = [];
      let edgeCount = 0;
      const edge = (x0, y0, x1, y1) => {
        const mid = (x0 + x1) / 2;
        const d = `M${x0},${y0} C${mid},${y0} ${mid},${y1} ${x1},${y1}`;
        edges.append(svg("path", { class: "edge", d }));
        edgeCount++;
      };
      circuit.inputs.forEach((name, i) => {
        const cls = "input" + (activeInputs.has(i) ? " active" : "");
        const g = svg("g", { class: cls, "data-index": i });
        g.append(svg("text", { x: colX(0) + 44, y: inputY(i) + 3, "text-anchor": "end" }, name));
        root.append(g);
      });
      layers.forEach((les, k) => {
        const x = colX(k + 1);
        les.forEach((le, j) => {
          const y = leY(k, j);
          if (le.active) {
            active.push([k + 1, le.index]);
            for (const mux of le.used) {
              const s = le.sources[mux];
              if (k === 0 ? activeInputs.has(s) : layers[k - 1][s].active) {
                if (k === 0) edge(colX(0) + 48, inputY(s), x - LE_W / 2, y);
                else edge(colX(k) + LE_W / 2, leY(k - 1, s), x - LE_W / 2, y);
              }
            }
          }
          const g = svg("g", { class: "le" + (le.active ? " active" : ""), "data-layer": k + 1,
                               "data-index": le.index });
          g.append(svg("rect", { x: x - LE_W / 2, y: y - LE_H / 2, width: LE_W, height: LE_H,
                                 rx: 3 }));
          g.append(svg("text", { x: x, y: y + 3, "text-anchor": "middle" },
                       "L" + (k + 1) + "." + le.index + (le.function ? " " + le.function : "")));
          g.append(svg("title", {}, "L" + (k + 1) + "." + le.index + ": sources " +
                       le.sources.join(", ") + "; reads mux " + le.used.join(", ") +
                       (le.function ? "; function " + le.function : "; routes 3 input bits")));
          root.append(g);
        });
      });
      // the output
      const last = layers.length - 1, ox = colX(layers.length + 1) - 20, oy = TOP + n * ROW / 2;
      layers[last].forEach((le, j) => {
        if (le.active) edge(colX(last + 1) + LE_W / 2, leY(last, j), ox - 24, oy);
      });
      root.append(svg("text", { x: ox - 20, y: oy + 4, class: "output" }, "motor"));
      container.replaceChildren(root);
      this.last = { active, inputs: circuit.active_inputs.slice(), edges: edgeCount };
    }
  }

  EV.CircuitView = CircuitView;
})(window.EV);
