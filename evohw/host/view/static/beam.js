// evohw view: the ball on the curved beam, drawn to scale (host/view/geometry.py has the
// equations), with the sensor bins lit as the controller sees them.
"use strict";

(function (EV) {
  const W = 900, H = 430, BEAM_H = 292;          // canvas size; the beam's part of it
  const THICK = 0.012;                           // beam thickness drawn, m

  class BeamView {
    constructor(canvas, geometry) {
      this.canvas = canvas;
      this.g = geometry;
      this.surface = EV.setupCanvas(canvas, W, H);
      this.phiMax = geometry.limit / geometry.SCALE / geometry.K_B;
      this._layout();
      this.last = null;
    }

    // World (m, pivot at the origin, y up) -> canvas px: chosen so that every tilt fits.
    _layout() {
      const g = this.g, R = g.radius_m, r = g.ball_radius_m, h = g.half_angle;
      let x0 = 0, x1 = 0, y0 = 0, y1 = 0;
      for (const phi of [-this.phiMax, 0, this.phiMax]) {
        for (let k = 0; k <= 20; k++) {
          const a = phi - h + (2 * h * k) / 20;
          for (const rho of [R - THICK, R + 2 * r]) {
            const x = -R * Math.sin(phi) + rho * Math.sin(a);
            const y = -R * Math.cos(phi) + rho * Math.cos(a);
            x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
          }
        }
      }
      this.base = y0 - 0.01;                       // the stand's foot
      const s = Math.min((W - 40) / (x1 - x0), (BEAM_H - 50) / (y1 - this.base));
      this.scale = s;
      this.ox = W / 2 - s * (x0 + x1) / 2;
      this.oy = 40 + s * y1;
    }

    px(x, y) { return [this.ox + this.scale * x, this.oy - this.scale * y]; }

    // The arc's centre of curvature and the ball's centre (world) for state x, b.
    centres(x, b) {
      const g = this.g, R = g.radius_m, r = g.ball_radius_m;
      const theta = x / g.SCALE / g.K_X, phi = b / g.SCALE / g.K_B;
      const cx = -R * Math.sin(phi), cy = -R * Math.cos(phi);
      return { theta, phi, c: [cx, cy],
               ball: [cx + (R + r) * Math.sin(theta + phi), cy + (R + r) * Math.cos(theta + phi)] };
    }

    // Canvas arc angle of a direction alpha measured clockwise from the vertical (world).
    static _angle(alpha) { return alpha - Math.PI / 2; }

    _arc(ctx, c, rho, a0, a1) {
      const [cx, cy] = this.px(c[0], c[1]);
      ctx.beginPath();
      ctx.arc(cx, cy, rho * this.scale, BeamView._angle(a0), BeamView._angle(a1));
    }

    // state: {ms, x, v, b, ball, speed, beam, motor, done, motorKind, length, t0}
    draw(state) {
      const { ctx } = this.surface, g = this.g, C = EV.COLORS;
      const R = g.radius_m, r = g.ball_radius_m, h = g.half_angle;
      const { theta, phi, c, ball } = this.centres(state.x, state.b);
      ctx.clearRect(0, 0, W, H);
      ctx.fillStyle = "#fff";
      ctx.fillRect(0, 0, W, H);
      // the stand, from the beam's underside at its centre to the floor
      const top = [c[0] + (R - THICK) * Math.sin(phi), c[1] + (R - THICK) * Math.cos(phi)];
      const [tx, ty] = this.px(top[0], top[1]);
      const [, by] = this.px(0, this.base);
      ctx.fillStyle = "rgb(208,213,221)";
      ctx.beginPath(); ctx.moveTo(tx, ty); ctx.lineTo(tx - 26, by); ctx.lineTo(tx + 26, by);
      ctx.closePath(); ctx.fill();
      ctx.fillRect(this.ox - 90, by, 180, 4);
      // the beam: a band between R - THICK and R, over the beam angles -h ... +h
      ctx.strokeStyle = C.beam;
      ctx.lineWidth = THICK * this.scale;
      this._arc(ctx, c, R - THICK / 2, phi - h, phi + h);
      ctx.stroke();
      // its sensor strip: the 19 ball bins at their ball angles, the current one lit
      const edges = g.ball_edges.map((e) => e / g.SCALE / g.K_X);
      const bounds = [-h, ...edges, h];
      ctx.lineWidth = THICK * 0.45 * this.scale;
      for (let k = 0; k < bounds.length - 1; k++) {
        ctx.strokeStyle = k === state.ball ? C.lit : "rgb(150,156,168)";
        this._arc(ctx, c, R - THICK / 2, phi + bounds[k] + 0.002, phi + bounds[k + 1] - 0.002);
        ctx.stroke();
      }
      // end-stops: the ball is finished once its centre passes them
      ctx.strokeStyle = C.stop;
      ctx.lineWidth = 3;
      for (const stop of g.stops) {
        const a = phi + stop / g.SCALE / g.K_X;
        const p0 = this.px(c[0] + R * Math.sin(a), c[1] + R * Math.cos(a));
        const p1 = this.px(c[0] + (R + 2.4 * r) * Math.sin(a), c[1] + (R + 2.4 * r) * Math.cos(a));
        ctx.beginPath(); ctx.moveTo(p0[0], p0[1]); ctx.lineTo(p1[0], p1[1]); ctx.stroke();
      }
      // the ball
      const [bx, by2] = this.px(ball[0], ball[1]);
      ctx.fillStyle = C.ball;
      ctx.beginPath(); ctx.arc(bx, by2, r * this.scale, 0, 2 * Math.PI); ctx.fill();
      this._text(state);
      const lamps = this._lamps(state);
      this.last = { ms: state.ms, x: state.x, b: state.b, theta, phi,
                    ball: { cx: bx, cy: by2, r: r * this.scale },
                    scale: this.scale, ox: this.ox, oy: this.oy, ratio: this.surface.ratio,
                    lit: { ball: state.ball, speed: state.speed, beam: state.beam }, lamps };
    }

    _text(state) {
      const { ctx } = this.surface, C = EV.COLORS;
      ctx.fillStyle = C.text;
      ctx.font = "bold 20px system-ui, sans-serif";
      ctx.textAlign = "left";
      const clock = "t = " + (state.ms / 1000).toFixed(3) + " s";
      ctx.fillText(clock, 14, 26);
      const after = 14 + ctx.measureText(clock).width + 12;
      ctx.font = "12px system-ui, sans-serif";
      ctx.fillStyle = "rgb(102,112,133)";
      const lastMs = state.t0 + state.length - 1;
      ctx.fillText("simulated; ms " + EV.int(state.ms) + " of " + EV.int(lastMs), after, 25);
      if (state.done) {
        ctx.fillStyle = C.stop;
        ctx.font = "bold 13px system-ui, sans-serif";
        ctx.fillText("done", 14, 46);
      }
    }

    // The sensor bins as lamps (ball, speed, beam) and the motor's direction.
    _lamps(state) {
      const { ctx } = this.surface, C = EV.COLORS, rects = { ball: [], speed: [], beam: [] };
      const lamp = (kind, x, y, w, label, on) => {
        ctx.fillStyle = on ? C.lit : C.unlit;
        ctx.fillRect(x, y, w, 18);
        ctx.fillStyle = C.text;
        ctx.font = "10px system-ui, sans-serif";
        ctx.textAlign = "center";
        ctx.fillText(label, x + w / 2, y + 13);
        rects[kind].push([x, y, w, 18]);
      };
      const head = (text, x, y) => {
        ctx.fillStyle = C.text; ctx.font = "bold 11px system-ui, sans-serif";
        ctx.textAlign = "left"; ctx.fillText(text, x, y + 13);
      };
      let y = BEAM_H + 14;
      head("ball bin", 14, y);
      for (let k = 0; k < 19; k++) lamp("ball", 80 + k * 42, y, 38, String(k), k === state.ball);
      y += 30;
      head("speed", 14, y);
      ["0 left", "1 slow", "2 right"].forEach(
        (t, k) => lamp("speed", 80 + k * 58, y, 54, t, k === state.speed));
      head("beam bin", 270, y);
      for (let k = 0; k < 10; k++) lamp("beam", 336 + k * 34, y, 30, String(k), k === state.beam);
      y += 30;
      head("motor", 14, y);
      ctx.textAlign = "left";
      ctx.font = "bold 12px system-ui, sans-serif";
      ctx.fillStyle = C.motor;
      let text;
      if (state.motorKind === "bit") {
        text = "bit " + state.motor + (state.motor
          ? "  \u21bb beam turning: left side up (b rises)"
          : "  \u21ba beam turning: right side up (b falls)");
      } else {
        const f = state.motor / this.g.step;
        text = f === 0 ? "stop" : (f > 0 ? "\u21bb left side up, " : "\u21ba right side up, ") +
               EV.num(Math.abs(f), 2) + " of full speed (" + EV.int(state.motor) + " per ms)";
      }
      ctx.fillText(text, 80, y + 13);
      ctx.fillStyle = "rgb(102,112,133)";
      ctx.font = "11px system-ui, sans-serif";
      ctx.fillText("x " + EV.int(state.x) + "   v " + EV.int(state.v) + "   b " + EV.int(state.b) +
                   "   (x10\u2074 spacings, spacings/s, pulses)", 500, y + 13);
      return rects;
    }
  }

  EV.BeamView = BeamView;
})(window.EV);
