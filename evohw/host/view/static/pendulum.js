// evohw view: the two-wheeled inverted pendulum, drawn to scale (host/view/geometry.py).
"use strict";

(function (EV) {
  const W = 900, H = 430;

  class PendulumView {
    constructor(canvas, geometry) {
      this.g = geometry;
      this.surface = EV.setupCanvas(canvas, W, H);
      const span = 2 * (geometry.x_limit_m + 0.12);
      this.scale = Math.min((W - 40) / span, (H - 130) / (geometry.body_height_m + 0.1));
      this.ox = W / 2;
      this.oy = H - 90;                            // the floor
      this.last = null;
    }

    px(x, y) { return [this.ox + this.scale * x, this.oy - this.scale * y]; }

    // state: {k, t_ms, theta, omega, x, v, u, length}
    draw(state) {
      const { ctx } = this.surface, g = this.g, C = EV.COLORS, s = this.scale;
      const r = g.wheel_radius_m, h = g.body_height_m, w = g.body_width_m;
      ctx.clearRect(0, 0, W, H);
      ctx.fillStyle = "#fff";
      ctx.fillRect(0, 0, W, H);
      // floor and the position limits
      ctx.strokeStyle = "rgb(152,162,179)";
      ctx.lineWidth = 2;
      ctx.beginPath(); ctx.moveTo(10, this.oy); ctx.lineTo(W - 10, this.oy); ctx.stroke();
      ctx.strokeStyle = C.stop;
      ctx.lineWidth = 3;
      for (const lim of [-g.x_limit_m, g.x_limit_m]) {
        const [lx, ly] = this.px(lim, 0);
        ctx.beginPath(); ctx.moveTo(lx, ly); ctx.lineTo(lx, ly - 40); ctx.stroke();
      }
      ctx.fillStyle = "rgb(102,112,133)";
      ctx.font = "11px system-ui, sans-serif";
      ctx.textAlign = "center";
      for (let m = -5; m <= 5; m++) {
        const [tx, ty] = this.px(m / 10, 0);
        ctx.fillRect(tx - 0.5, ty, 1, 5);
        if (m % 5 === 0) ctx.fillText((m / 10).toFixed(1) + " m", tx, ty + 18);
      }
      const axle = [state.x, r];
      const top = [state.x + h * Math.sin(state.theta), r + h * Math.cos(state.theta)];
      const [ax, ay] = this.px(axle[0], axle[1]);
      const [tx, ty] = this.px(top[0], top[1]);
      // the angle limits, as a faint wedge over the axle
      const lim = g.theta_limit_deg * Math.PI / 180;
      ctx.fillStyle = "rgba(200,30,30,0.06)";
      ctx.beginPath(); ctx.moveTo(ax, ay);
      ctx.arc(ax, ay, h * s * 1.1, -Math.PI / 2 - lim, -Math.PI / 2 + lim);
      ctx.closePath(); ctx.fill();
      // the body: a box of height h and width w, tilted by theta about the axle
      ctx.save();
      ctx.translate(ax, ay);
      ctx.rotate(state.theta);
      ctx.fillStyle = C.body;
      ctx.fillRect(-w * s / 2, -h * s, w * s, h * s);
      ctx.fillStyle = "rgb(255,255,255)";
      ctx.beginPath(); ctx.arc(0, -g.com_height_m * s, 3, 0, 2 * Math.PI); ctx.fill();
      ctx.restore();
      // the wheel, with a spoke that turns as it rolls (wheel angle x / r)
      ctx.fillStyle = C.wheel;
      ctx.beginPath(); ctx.arc(ax, ay, r * s, 0, 2 * Math.PI); ctx.fill();
      const spin = state.x / r;
      ctx.strokeStyle = "rgb(230,230,235)";
      ctx.lineWidth = 2;
      ctx.beginPath(); ctx.moveTo(ax, ay);
      ctx.lineTo(ax + r * s * 0.9 * Math.sin(spin), ay - r * s * 0.9 * Math.cos(spin));
      ctx.stroke();
      // text
      ctx.textAlign = "left";
      ctx.fillStyle = C.text;
      ctx.font = "bold 20px system-ui, sans-serif";
      const clock = "t = " + (state.t_ms / 1000).toFixed(3) + " s";
      ctx.fillText(clock, 14, 26);
      const after = 14 + ctx.measureText(clock).width + 12;
      ctx.font = "12px system-ui, sans-serif";
      ctx.fillStyle = "rgb(102,112,133)";
      ctx.fillText("simulated; step " + EV.int(state.k) + " of " + EV.int(state.length - 1) +
                   " (" + EV.num(g.dt_s * 1000) + " ms each)", after, 25);
      ctx.fillStyle = C.text;
      ctx.font = "13px ui-monospace, monospace";
      const deg = state.theta * 180 / Math.PI;
      const rate = state.omega * 180 / Math.PI;
      ctx.fillText("angle " + deg.toFixed(2) + " deg   rate " + rate.toFixed(1) + " deg/s   x " +
                   state.x.toFixed(3) + " m   v " + state.v.toFixed(3) + " m/s", 14, H - 40);
      ctx.fillStyle = C.motor;
      ctx.fillText("motor command u = " + state.u.toFixed(2) +
                   (state.u === 0 ? " (brake)"
                    : state.u > 0 ? " (wheels forward, +x)" : " (wheels back, -x)"),
                   14, H - 20);
      if (state.done) {
        ctx.fillStyle = C.stop;
        ctx.font = "bold 13px system-ui, sans-serif";
        ctx.fillText("done", 14, 46);
      }
      this.last = { k: state.k, theta: state.theta, x: state.x, axle: { x: ax, y: ay },
                    top: { x: tx, y: ty }, scale: s, ox: this.ox, oy: this.oy,
                    ratio: this.surface.ratio };
    }
  }

  EV.PendulumView = PendulumView;
})(window.EV);
