// evohw view: a lookup table (or a vFPGA's equivalent table) as a heat map, the cell in use
// marked. Beam tables are (19, 10, 3) [ball, beam, speed]: one panel per speed bin.
// Pendulum tables are (13, 13) [angle, omega].
"use strict";

(function (EV) {
  const W = 900, H = 300;

  class TableView {
    constructor(canvas, table) {
      this.t = table;
      this.surface = EV.setupCanvas(canvas, W, H);
      this.beam = table.shape.length === 3;
      this.marked = null;
      this.last = null;
      this.draw(null);
    }

    value(i) { return this.t.values[i]; }
    label(i) { return this.t.labels[i]; }

    // cell: {ball, beam, speed} (beam) or {angle, omega} (pendulum) or null
    draw(cell) {
      const { ctx } = this.surface;
      ctx.clearRect(0, 0, W, H);
      ctx.fillStyle = "#fff";
      ctx.fillRect(0, 0, W, H);
      this.marked = cell;
      this.markRect = null;
      if (this.beam) this._beam(ctx, cell); else this._pendulum(ctx, cell);
      this.last = { marked: cell, rect: this.markRect, ratio: this.surface.ratio };
    }

    _cell(ctx, x, y, w, h, i, text, mark) {
      ctx.fillStyle = EV.diverging(this.value(i));
      ctx.fillRect(x, y, w - 1, h - 1);
      if (text) {
        ctx.fillStyle = "rgb(52,64,84)";
        ctx.fillText(String(this.label(i)), x + w / 2, y + h / 2 + 3);
      }
      if (mark) this.markRect = [x, y, w - 1, h - 1];
    }

    _outline(ctx) {
      if (!this.markRect) return;
      const [x, y, w, h] = this.markRect;
      ctx.strokeStyle = EV.COLORS.marker;
      ctx.lineWidth = 3;
      ctx.strokeRect(x - 1.5, y - 1.5, w + 3, h + 3);
    }

    _beam(ctx, cell) {
      const [nBall, nBeam, nSpeed] = this.t.shape, cw = 13, ch = 21, top = 34;
      const names = ["ball moving left (speed 0)", "ball slow (speed 1)",
                     "ball moving right (speed 2)"];
      ctx.font = "9px system-ui, sans-serif";
      ctx.textAlign = "center";
      for (let s = 0; s < nSpeed; s++) {
        const left = 40 + s * (nBall * cw + 24);
        ctx.fillStyle = EV.COLORS.text;
        ctx.font = "bold 11px system-ui, sans-serif";
        ctx.fillText(names[s], left + nBall * cw / 2, 18);
        ctx.font = "9px system-ui, sans-serif";
        for (let ball = 0; ball < nBall; ball++) {
          for (let beam = 0; beam < nBeam; beam++) {
            const i = (ball * nBeam + beam) * nSpeed + s;
            const mark = cell && cell.ball === ball && cell.beam === beam && cell.speed === s;
            const y = top + (nBeam - 1 - beam) * ch;
            this._cell(ctx, left + ball * cw, y, cw, ch, i, false, mark);
          }
        }
        ctx.fillStyle = "rgb(102,112,133)";
        for (let ball = 0; ball < nBall; ball += 3) {
          ctx.fillText(String(ball), left + ball * cw + cw / 2, top + nBeam * ch + 11);
        }
        ctx.fillText("ball bin \u2192", left + nBall * cw / 2, top + nBeam * ch + 25);
        if (s === 0) {
          for (let beam = 0; beam < nBeam; beam++) {
            ctx.fillText(String(beam), left - 10, top + (nBeam - 1 - beam) * ch + ch / 2 + 3);
          }
          ctx.save(); ctx.translate(14, top + nBeam * ch / 2); ctx.rotate(-Math.PI / 2);
          ctx.fillText("beam bin \u2192", 0, 0); ctx.restore();
        }
      }
      this._outline(ctx);
      this._legend(ctx, top + nBeam * ch + 40);
    }

    _pendulum(ctx, cell) {
      const [nA, nW] = this.t.shape, cw = 40, ch = 17, left = 110, top = 10;
      ctx.font = "10px system-ui, sans-serif";
      ctx.textAlign = "center";
      for (let a = 0; a < nA; a++) {
        for (let w = 0; w < nW; w++) {
          const mark = cell && cell.angle === a && cell.omega === w;
          this._cell(ctx, left + w * cw, top + (nA - 1 - a) * ch, cw, ch, a * nW + w, true, mark);
        }
      }
      ctx.fillStyle = "rgb(102,112,133)";
      for (let w = 0; w < nW; w++) {
        ctx.fillText(String(this.t.omegas_deg[w]), left + w * cw + cw / 2, top + nA * ch + 12);
      }
      ctx.fillText("angular velocity (deg/s) \u2192", left + nW * cw / 2, top + nA * ch + 26);
      ctx.textAlign = "right";
      for (let a = 0; a < nA; a++) {
        ctx.fillText(String(this.t.angles_deg[a]), left - 6, top + (nA - 1 - a) * ch + ch / 2 + 3);
      }
      ctx.save(); ctx.translate(40, top + nA * ch / 2); ctx.rotate(-Math.PI / 2);
      ctx.textAlign = "center"; ctx.fillText("angle (deg) \u2192", 0, 0); ctx.restore();
      this._outline(ctx);
      this._legend(ctx, top + nA * ch + 40, left + nW * cw + 30);
    }

    _legend(ctx, y, x) {
      const left = x === undefined ? 40 : x, top = x === undefined ? y : 40;
      const bits = this.t.kind === "bits";
      ctx.font = "11px system-ui, sans-serif";
      ctx.textAlign = "left";
      const items = bits ? [[-1, "motor 0: right side up"], [1, "motor 1: left side up"]]
        : this.beam ? [[-1, "right side up, full speed"], [0, "stop"],
                       [1, "left side up, full speed"]]
        : [[-1, "full reverse"], [0, "stop (brake)"], [1, "full forward"]];
      items.forEach(([v, text], k) => {
        const yy = x === undefined ? top : top + k * 22;
        const xx = x === undefined ? left + k * 190 : left;
        ctx.fillStyle = EV.diverging(v);
        ctx.fillRect(xx, yy, 16, 14);
        ctx.fillStyle = EV.COLORS.text;
        ctx.fillText(text, xx + 22, yy + 11);
      });
      if (this.markRect) {
        const yy = x === undefined ? top : top + items.length * 22;
        const xx = x === undefined ? left + items.length * 190 : left;
        ctx.strokeStyle = EV.COLORS.marker; ctx.lineWidth = 3;
        ctx.strokeRect(xx + 1, yy + 1, 14, 12);
        ctx.fillText("the cell in use now", xx + 22, yy + 11);
      }
    }
  }

  EV.TableView = TableView;
})(window.EV);
