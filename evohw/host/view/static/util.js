// evohw view: shared helpers (the EV namespace). Plain JavaScript, no build step, no network.
"use strict";
window.EV = window.EV || {};

(function (EV) {
  const LITTLE = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;
  const TYPES = {
    i4: [Int32Array, 4, "getInt32"], u1: [Uint8Array, 1, "getUint8"],
    f4: [Float32Array, 4, "getFloat32"], f8: [Float64Array, 8, "getFloat64"],
  };

  // An encoded column (host.view.encode: base64 of a little-endian typed array) as a typed array.
  EV.decode = function (enc) {
    const spec = TYPES[enc.dtype];
    if (!spec) throw new Error("unknown column type " + enc.dtype);
    const bin = atob(enc.b64);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    const [Type, size, getter] = spec;
    if (bytes.length !== enc.length * size) {
      throw new Error("column of " + enc.length + " values has " + bytes.length + " bytes");
    }
    if (LITTLE || size === 1) return new Type(bytes.buffer);
    const out = new Type(enc.length), view = new DataView(bytes.buffer);
    for (let i = 0; i < enc.length; i++) out[i] = view[getter](i * size, true);
    return out;
  };

  EV.decodeColumns = function (encoded) {
    const out = {};
    for (const name of Object.keys(encoded)) out[name] = EV.decode(encoded[name]);
    return out;
  };

  // 1234567 -> "1,234,567"
  EV.int = (n) => (n === null || n === undefined) ? "-" : Math.round(n).toLocaleString("en-US");
  EV.num = function (v, digits) {
    if (v === null || v === undefined) return "-";
    const most = digits === undefined ? 3 : digits;
    return Number(v).toLocaleString("en-US", { maximumFractionDigits: most });
  };
  // generation count on an axis: 0, 10, 100, 1k, 10k, 100k, 1M
  EV.short = function (n) {
    if (n >= 1e6) return (n / 1e6).toLocaleString("en-US", { maximumFractionDigits: 1 }) + "M";
    if (n >= 1e3) return (n / 1e3).toLocaleString("en-US", { maximumFractionDigits: 1 }) + "k";
    return String(n);
  };

  EV.el = function (tag, attrs, children) {
    const node = document.createElement(tag);
    for (const [k, v] of Object.entries(attrs || {})) {
      if (k === "text") node.textContent = v; else node.setAttribute(k, v);
    }
    for (const c of children || []) node.append(c);
    return node;
  };

  // Blue (-1) - white (0) - red (+1), like matplotlib's coolwarm ends.
  EV.diverging = function (v) {
    const t = Math.max(-1, Math.min(1, v));
    const lo = [59, 76, 192], mid = [242, 242, 242], hi = [180, 4, 38];
    const [a, b, f] = t < 0 ? [mid, lo, -t] : [mid, hi, t];
    const c = a.map((x, i) => Math.round(x + (b[i] - x) * f));
    return "rgb(" + c.join(",") + ")";
  };

  // A canvas sized in CSS pixels, drawn at the device's pixel ratio.
  EV.setupCanvas = function (canvas, width, height) {
    const ratio = window.devicePixelRatio || 1;
    canvas.style.width = width + "px";
    canvas.style.height = height + "px";
    canvas.width = Math.round(width * ratio);
    canvas.height = Math.round(height * ratio);
    const ctx = canvas.getContext("2d");
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    return { ctx, width, height, ratio };
  };

  // "rgb(r,g,b)" -> [r, g, b]: the colours the tests look for in the drawn pixels.
  EV.COLORS = {
    ball: "rgb(230,120,20)", beam: "rgb(90,98,112)", stop: "rgb(200,30,30)",
    lit: "rgb(255,196,0)", unlit: "rgb(225,228,234)", best: "rgb(31,111,235)",
    band: "rgba(31,111,235,0.18)", marker: "rgb(0,0,0)", body: "rgb(70,110,160)",
    wheel: "rgb(40,40,48)", motor: "rgb(20,150,70)", text: "rgb(29,35,48)",
  };
})(window.EV);
