// evohw view: play, pause, speed (1x real time to 1000x), scrubber and single steps over a
// motion's states.
"use strict";

(function (EV) {
  class Player {
    // els: {play, back, fwd, speed, scrub}; onFrame(k) draws state k
    constructor(els, onFrame) {
      this.els = els;
      this.onFrame = onFrame;
      this.length = 0;
      this.dtMs = 1;
      this.k = 0;
      this.playing = false;
      this._carry = 0;
      this._then = null;
      els.play.addEventListener("click", () => this.toggle());
      els.back.addEventListener("click", () => { this.pause(); this.seek(this.k - 1); });
      els.fwd.addEventListener("click", () => { this.pause(); this.seek(this.k + 1); });
      els.scrub.addEventListener("input", () => this.seek(Number(els.scrub.value)));
      document.addEventListener("keydown", (e) => {
        // keys typed into other controls are theirs; the scrubber moves itself on arrows
        const field = ["INPUT", "SELECT", "TEXTAREA"].includes(e.target.tagName);
        if (!this.length || (field && e.target !== els.scrub)) return;
        if (e.key === " ") {
          e.preventDefault();
          this.toggle();
        } else if (e.target !== els.scrub && (e.key === "ArrowLeft" || e.key === "ArrowRight")) {
          this.pause();
          this.seek(this.k + (e.key === "ArrowLeft" ? -1 : 1));
        }
      });
    }

    get speed() { return Number(this.els.speed.value); }

    // A motion of `length` states, `dtMs` simulated ms apart.
    load(length, dtMs, keep) {
      this.length = length;
      this.dtMs = dtMs;
      this.els.scrub.max = String(Math.max(0, length - 1));
      const label = dtMs === 1 ? "1 ms" : "1 step";
      this.els.back.textContent = "\u22121 " + (dtMs === 1 ? "ms" : "step");
      this.els.fwd.textContent = "+" + label;
      this.seek(keep ? this.k : 0);
    }

    seek(k) {
      if (!this.length) return;
      this.k = Math.max(0, Math.min(this.length - 1, Math.round(k)));
      this.els.scrub.value = String(this.k);
      this.onFrame(this.k);
    }

    play() {
      if (!this.length) return;
      if (this.k >= this.length - 1) this.seek(0);
      this.playing = true;
      this._then = null;
      this._carry = 0;
      this.els.play.textContent = "\u275a\u275a pause";
      requestAnimationFrame((t) => this._tick(t));
    }

    pause() {
      this.playing = false;
      this.els.play.innerHTML = "&#9654; play";
    }

    toggle() { if (this.playing) this.pause(); else this.play(); }

    // Real time: `speed` simulated seconds per second.
    _tick(now) {
      if (!this.playing) return;
      if (this._then !== null) {
        this._carry += (now - this._then) * this.speed / this.dtMs;
        const whole = Math.floor(this._carry);
        if (whole > 0) {
          this._carry -= whole;
          this.seek(this.k + whole);
        }
        if (this.k >= this.length - 1) { this.pause(); return; }
      }
      this._then = now;
      requestAnimationFrame((t) => this._tick(t));
    }
  }

  EV.Player = Player;
})(window.EV);
