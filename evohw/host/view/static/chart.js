// evohw view: fitness vs generation (best as a step line over the offspring band), accepted
// offspring and mutation rate, from the server's downsampled curve (host/view/curve.py): the
// steps are every change of best, so the plateaus are drawn exactly.
"use strict";

(function (EV) {
  const W = 900, H = 440, LEFT = 74, RIGHT = 20;
  const PALETTE = ["rgb(31,111,235)", "rgb(230,120,20)", "rgb(20,150,70)", "rgb(200,30,30)",
                   "rgb(130,80,200)", "rgb(140,90,60)", "rgb(220,90,170)", "rgb(110,110,110)",
                   "rgb(160,170,20)", "rgb(20,170,190)"];

  function niceStep(span, count) {
    const raw = span / Math.max(1, count), mag = Math.pow(10, Math.floor(Math.log10(raw)));
    for (const m of [1, 2, 5, 10]) if (m * mag >= raw) return m * mag;
    return 10 * mag;
  }

  class Chart {
    constructor(canvas, stats) {
      this.canvas = canvas;
      this.stats = stats;
      this.surface = EV.setupCanvas(canvas, W, H);
      this.logX = true;
      this.logY = false;
      this.series = [];
      this.last = null;
      canvas.addEventListener("mousemove", (e) => this._hover(e));
    }

    // series: [{label, curve}] (one for a run, one per run for a set or an experiment)
    set(series) {
      this.series = series.filter((s) => s.curve && s.curve.entries > 0);
      this.empty = series.length > 0 && this.series.length === 0;
      this.draw();
    }

    _domain() {
      let gMax = 1, yMax = 0, yMin = Infinity, target = null;
      for (const { curve } of this.series) {
        const st = curve.steps;
        gMax = Math.max(gMax, st.generation[st.generation.length - 1]);
        for (const v of st.best) { yMax = Math.max(yMax, v); if (v > 0) yMin = Math.min(yMin, v); }
        if (curve.buckets) {
          for (const v of curve.buckets.band_max) yMax = Math.max(yMax, v);
          for (const v of curve.buckets.band_min) if (v > 0) yMin = Math.min(yMin, v);
        }
        if (curve.maximum) yMax = Math.max(yMax, curve.maximum);
        if (curve.target !== null && curve.target !== undefined) target = curve.target;
      }
      if (yMax <= 0) yMax = 1;
      if (!isFinite(yMin)) yMin = yMax / 10;
      const yLo = Math.pow(10, Math.floor(Math.log10(yMin)));
      return { gMax, yHi: yMax, yLo, target };
    }

    // generation -> px, value -> px of the fitness panel
    _x(g) {
      const a = this.axis, span = a.right - a.left;
      return this.logX ? a.left + Math.log10(g + 1) / Math.log10(a.gMax + 1) * span
                       : a.left + g / a.gMax * span;
    }
    _gen(px) {
      const a = this.axis, f = (px - a.left) / (a.right - a.left);
      return this.logX ? Math.pow(10, f * Math.log10(a.gMax + 1)) - 1 : f * a.gMax;
    }
    _y(v, top, bottom, lo, hi, log) {
      if (log) {
        const l = Math.log10(Math.max(v, lo));
        return bottom - (l - Math.log10(lo)) / (Math.log10(hi) - Math.log10(lo)) * (bottom - top);
      }
      return bottom - (v - lo) / (hi - lo) * (bottom - top);
    }

    draw() {
      const { ctx } = this.surface;
      ctx.clearRect(0, 0, W, H);
      ctx.fillStyle = "#fff";
      ctx.fillRect(0, 0, W, H);
      ctx.font = "12px system-ui, sans-serif";
      if (!this.series.length) {
        ctx.fillStyle = EV.COLORS.text;
        ctx.fillText("no generation logged yet", LEFT, 40);
        this.last = { vertices: [], axis: null };
        return;
      }
      const first = this.series[0].curve;
      const extra = this.series.length === 1 && first.buckets && first.buckets.accepted;
      const fitBottom = extra ? 262 : H - 46;
      const d = this._domain();
      this.axis = { left: LEFT, right: W - RIGHT, top: 14, bottom: fitBottom, gMax: d.gMax,
                    yLo: this.logY ? d.yLo : 0, yHi: d.yHi, logX: this.logX, logY: this.logY };
      const a = this.axis;
      const Y = (v) => this._y(v, a.top, a.bottom, a.yLo, a.yHi, this.logY);
      this._xAxis(ctx, extra ? 404 : a.bottom);
      this._yAxis(ctx, a.top, a.bottom, a.yLo, a.yHi, this.logY,
                  "fitness (" + (first.unit || "") + ")");
      const vertices = [];
      this.series.forEach(({ label, curve }, k) => {
        const color = PALETTE[k % PALETTE.length];
        if (this.series.length === 1 && curve.buckets) {
          ctx.fillStyle = EV.COLORS.band;
          const b = curve.buckets;
          for (let i = 0; i < b.first.length; i++) {
            const x0 = this._x(b.first[i]), x1 = Math.max(this._x(b.last[i]), x0 + 1);
            const y0 = Y(b.band_max[i]), y1 = Y(b.band_min[i]);
            ctx.fillRect(x0, y0, x1 - x0, Math.max(1, y1 - y0));
          }
        }
        const st = curve.steps, pts = [];
        ctx.strokeStyle = this.series.length === 1 ? EV.COLORS.best : color;
        ctx.lineWidth = 2;
        ctx.beginPath();
        for (let i = 0; i < st.generation.length; i++) {
          const x = this._x(st.generation[i]), y = Y(st.best[i]);
          if (i === 0) ctx.moveTo(x, y);
          else { ctx.lineTo(x, Y(st.best[i - 1])); ctx.lineTo(x, y); }
          pts.push({ g: st.generation[i], best: st.best[i], px: x, py: y });
        }
        ctx.stroke();
        vertices.push({ label, points: pts });
      });
      if (d.target !== null) {
        const y = Y(d.target);
        ctx.setLineDash([5, 4]);
        ctx.strokeStyle = "rgb(180,35,24)";
        ctx.lineWidth = 1;
        ctx.beginPath(); ctx.moveTo(a.left, y); ctx.lineTo(a.right, y); ctx.stroke();
        ctx.setLineDash([]);
        ctx.fillStyle = "rgb(180,35,24)";
        ctx.textAlign = "right";
        ctx.fillText("target " + EV.num(d.target) + " " + first.unit, a.right - 4, y - 4);
      }
      this._legend(ctx);
      if (extra) this._extra(ctx, first);
      this.last = { vertices: vertices.length ? vertices[0].points : [], series: vertices,
                    axis: Object.assign({}, a), ratio: this.surface.ratio };
      this._stats();
    }

    _legend(ctx) {
      ctx.textAlign = "left";
      ctx.font = "11px system-ui, sans-serif";
      if (this.series.length === 1) {
        const c = this.series[0].curve;
        ctx.fillStyle = EV.COLORS.best; ctx.fillRect(LEFT + 10, 20, 16, 3);
        ctx.fillStyle = EV.COLORS.text; ctx.fillText("best", LEFT + 30, 25);
        if (c.buckets) {
          ctx.fillStyle = EV.COLORS.band; ctx.fillRect(LEFT + 70, 16, 16, 10);
          ctx.fillStyle = EV.COLORS.text;
          ctx.fillText(c.band_label + " (lowest to highest)", LEFT + 90, 25);
        }
        return;
      }
      this.series.forEach(({ label }, k) => {
        const y = 20 + 14 * k;
        ctx.fillStyle = PALETTE[k % PALETTE.length]; ctx.fillRect(LEFT + 10, y, 16, 3);
        ctx.fillStyle = EV.COLORS.text; ctx.fillText(label, LEFT + 30, y + 5);
      });
    }

    _xAxis(ctx, y) {
      const a = this.axis;
      ctx.strokeStyle = "rgb(152,162,179)";
      ctx.lineWidth = 1;
      ctx.fillStyle = "rgb(102,112,133)";
      ctx.textAlign = "center";
      ctx.font = "11px system-ui, sans-serif";
      const ticks = [];
      if (this.logX) {
        ticks.push(0);
        for (let p = 1; Math.pow(10, p) <= a.gMax * 1.0001; p++) ticks.push(Math.pow(10, p));
      } else {
        const step = niceStep(a.gMax, 8);
        for (let g = 0; g <= a.gMax; g += step) ticks.push(g);
      }
      for (const g of ticks) {
        const x = this._x(g);
        ctx.strokeStyle = "rgb(234,236,240)";
        ctx.beginPath(); ctx.moveTo(x, a.top); ctx.lineTo(x, y); ctx.stroke();
        ctx.fillText(EV.short(g), x, y + 14);
      }
      ctx.fillText(this.logX ? "generation (log axis of generation + 1)" : "generation",
                   (a.left + a.right) / 2, y + 30);
    }

    _yAxis(ctx, top, bottom, lo, hi, log, title) {
      ctx.fillStyle = "rgb(102,112,133)";
      ctx.textAlign = "right";
      ctx.font = "11px system-ui, sans-serif";
      const ticks = [];
      const step = log ? 0 : niceStep(hi - lo, 5) || 1;
      for (let v = lo; v <= hi * 1.0001; v = log ? v * 10 : v + step) ticks.push(v);
      for (const v of ticks) {
        const y = this._y(v, top, bottom, lo, hi, log);
        ctx.strokeStyle = "rgb(234,236,240)";
        ctx.beginPath(); ctx.moveTo(LEFT, y); ctx.lineTo(W - RIGHT, y); ctx.stroke();
        ctx.fillText(Math.abs(v) >= 1000 ? EV.short(v) : EV.num(v, 2), LEFT - 6, y + 4);
      }
      ctx.strokeStyle = "rgb(152,162,179)";
      ctx.strokeRect(LEFT, top, W - RIGHT - LEFT, bottom - top);
      if (!title) return;
      ctx.save(); ctx.translate(14, (top + bottom) / 2); ctx.rotate(-Math.PI / 2);
      ctx.textAlign = "center"; ctx.fillText(title, 0, 0); ctx.restore();
    }

    // Accepted offspring (fraction per bucket) and the mutation rate (mean per bucket).
    _extra(ctx, curve) {
      const b = curve.buckets;
      const panels = [[280, 336, 0, 1, "accepted", (i) => b.accepted[i] / b.size[i]]];
      if (b.rate) {
        const units = Array.isArray(b.rate[1]) ? b.rate[1].length : 1;
        for (let u = 0; u < units; u++) {
          panels.push([350, 398, 0, 4, "rate", (i) => b.rate[i] === null ? null
                       : (units > 1 ? b.rate[i][u] : b.rate[i]), u]);
        }
      }
      const drawn = new Set();
      for (const [top, bottom, lo, hi, title, value, unit] of panels) {
        if (!drawn.has(title)) {
          this._yAxis(ctx, top, bottom, lo, hi, false, null);
          drawn.add(title);
        }
        const own = title === "rate" ? "rgb(130,80,200)" : "rgb(20,150,70)";
        ctx.strokeStyle = unit ? PALETTE[unit % PALETTE.length] : own;
        ctx.lineWidth = 1.5;
        ctx.beginPath();
        let started = false;
        for (let i = 0; i < b.first.length; i++) {
          const v = value(i);
          if (v === null) continue;
          const y = this._y(v, top, bottom, lo, hi, false);
          const x0 = this._x(b.first[i]), x1 = this._x(b.last[i] + 1);
          if (!started) { ctx.moveTo(x0, y); started = true; } else ctx.lineTo(x0, y);
          ctx.lineTo(x1, y);
        }
        ctx.stroke();
      }
      ctx.fillStyle = "rgb(102,112,133)"; ctx.textAlign = "left";
      ctx.fillText("accepted offspring (fitness \u2265 best): fraction per bucket", LEFT + 6, 292);
      if (b.rate) {
        ctx.fillText("mutation rate: points per mutation, mean per bucket" +
                     (Array.isArray(b.rate[1]) ? " (one line per GA unit)" : ""), LEFT + 6, 362);
      }
    }

    _stats(hover) {
      if (!this.stats) return;
      const lines = [];
      for (const { label, curve } of this.series) {
        const st = curve.steps, n = st.best.length, last = curve.last || {};
        let reached = n - 1;                // the step where best took its final value
        while (reached > 0 && st.best[reached - 1] === st.best[n - 1]) reached--;
        let text = (this.series.length > 1 ? label + ": " : "") + EV.int(curve.entries) +
          " generations logged (0 ... " + EV.int(st.generation[n - 1]) + "); best " +
          EV.num(st.best[n - 1]) + " " + curve.unit + ", reached at generation " +
          EV.int(st.generation[reached]);
        if (curve.accepted_total !== null && curve.accepted_total !== undefined) {
          text += "; accepted " + EV.int(curve.accepted_total) + " (" +
            EV.num(100 * curve.accepted_total / curve.entries, 1) + " %)";
        }
        if (this.series.length === 1) {
          text += "\ndrawn from " + EV.int(n) + " steps (every change of best) and " +
            EV.int(curve.buckets ? curve.buckets.first.length : 0) + " buckets";
        }
        lines.push(text);
      }
      if (hover) lines.push(hover);
      this.stats.textContent = lines.join("\n");
    }

    _hover(e) {
      if (!this.axis || !this.series.length) return;
      const rect = this.canvas.getBoundingClientRect();
      const x = (e.clientX - rect.left) * (W / rect.width);
      if (x < this.axis.left || x > this.axis.right) return;
      const g = Math.max(0, Math.round(this._gen(x)));
      const parts = this.series.map(({ label, curve }) => {
        const st = curve.steps;
        let i = 0;
        while (i + 1 < st.generation.length && st.generation[i + 1] <= g) i++;
        return (this.series.length > 1 ? label + " " : "") + EV.num(st.best[i]) + " " + curve.unit;
      });
      this._stats("at generation " + EV.int(g) + ": best " + parts.join(", "));
    }
  }

  EV.Chart = Chart;
})(window.EV);
