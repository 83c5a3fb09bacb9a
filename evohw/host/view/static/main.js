// evohw view: the page. It shows what the page data says (host/view/page.py) and nothing else;
// served by `evohw view` it also follows the run directory through server-sent events.
// window.evohwView exposes what is drawn (probe()) for the browser tests and the benchmark.
"use strict";

(function (EV) {
  const $ = (id) => document.getElementById(id);
  const view = window.evohwView = { ready: false, error: null, data: null, mode: null, run: "",
                                    curveUpdates: 0, beamEvents: 0, problems: [], reloads: 0 };
  let chart = null, beamView = null, pendulumView = null, tableView = null, circuitView = null;
  let player = null, motions = [], current = -1;
  const live = { fields: null, rows: [] };       // the board's live beam states
  const LIVE_MAX = 300001;                       // one 300 s evaluation (host/view/live_beam.py)

  const apiUrl = (name, extra) =>
    "api/" + name + "?run=" + encodeURIComponent(view.run) + (extra || "");

  async function fetchJSON(url) {
    const response = await fetch(url, { cache: "no-store" });
    const body = await response.json().catch(() => null);
    if (!response.ok) {
      throw new Error((body && body.error) || response.status + " " + response.statusText);
    }
    return body;
  }

  function showError(message) {
    const box = $("error");
    box.hidden = !message;
    box.textContent = message || "";
  }

  function setStatus(text, cls) {
    const s = $("status");
    s.textContent = text;
    s.className = cls || "";
  }

  function runStatus() {
    const d = view.data;
    if (!d) return;
    if (view.mode === "file") {
      setStatus("a static copy of the run directory (written by evohw view --html)");
      return;
    }
    if (d.summary === null && d.kind !== "experiment" && d.kind !== "set") {
      const n = d.curve ? d.curve.entries : 0;
      setStatus("running: following the run directory live (" + EV.int(n) +
                " log entries so far)", "live");
    } else {
      setStatus("following the run directory (it has finished)", "live");
    }
  }

  // ---- building the page from its data ------------------------------------------------------
  function build(d) {
    document.title = "evohw view: " + d.title;
    $("title").textContent = d.title;
    const kind = d.kind === "system" ? "evolution run (" + d.config_kind + ")" : d.kind;
    $("subtitle").textContent = kind + ", " + d.plant;
    $("dir").textContent = d.dir;
    $("notes").replaceChildren(...d.notes.map((n) => EV.el("li", { text: n })));
    $("files-panel").hidden = false;
    $("summary-json").textContent = d.summary ? JSON.stringify(d.summary, null, 2)
                                              : "(none yet: the run has not finished)";
    $("config-json").textContent = d.config ? JSON.stringify(d.config, null, 2)
                                            : "(an experiment directory has no config.json)";
    buildChart(d);
    buildChildren(d);
    buildTable(d);
    buildCircuit(d);
    return buildMotions(d);
  }

  function buildChart(d) {
    const series = d.curve ? [{ label: "best", curve: d.curve }]
                           : d.children.map((c) => ({ label: c.label, curve: c.curve }));
    $("chart-panel").hidden = series.length === 0;
    if (!chart) {
      chart = new EV.Chart($("chart-canvas"), $("chart-stats"));
      $("logx").addEventListener("change", (e) => { chart.logX = e.target.checked; chart.draw(); });
      $("logy").addEventListener("change", (e) => { chart.logY = e.target.checked; chart.draw(); });
    }
    chart.set(series);
  }

  function childHref(path) {
    const base = view.run ? view.run.replace(/\/$/, "") + "/" : "";
    return "?run=" + encodeURIComponent(base + path);
  }

  function buildChildren(d) {
    const table = $("children");
    $("children-panel").hidden = d.children.length === 0 && !view.run;
    const head = EV.el("tr", {}, ["run", "generations", "best", "solved / reached", "wall s"].map(
      (t) => EV.el("th", { text: t })));
    const rows = d.children.map((c) => {
      const s = c.summary || {};
      const name = view.mode === "server" ? EV.el("a", { href: childHref(c.path), text: c.label })
                                          : EV.el("span", { text: c.label + " (" + c.path + ")" });
      const best = s.best_fitness_ms !== undefined ? EV.int(s.best_fitness_ms) + " ms"
                 : s.best_fitness_s !== undefined ? EV.num(s.best_fitness_s) + " s" : "-";
      return EV.el("tr", {}, [EV.el("td", {}, [name]), EV.el("td", { text: EV.int(s.generations) }),
        EV.el("td", { text: best }),
        EV.el("td", { text: s.success === undefined ? "running" : s.success ? "yes" : "no" }),
        EV.el("td", { text: EV.num(s.wall_s, 2) })]);
    });
    table.replaceChildren(head, ...rows);
    if (view.mode === "server" && view.run) {
      const up = view.run.replace(/\/$/, "").split("/").slice(0, -1).join("/");
      const link = EV.el("a", { href: "?run=" + encodeURIComponent(up),
                                text: "\u2191 the directory above" });
      table.append(EV.el("tr", {}, [EV.el("td", {}, [link])]));
    }
  }

  function buildTable(d) {
    $("table-panel").hidden = !d.table;
    tableView = null;
    if (!d.table) return;
    $("table-title").textContent = d.table.kind !== "bits" ? "Lookup table (the best table)"
      : d.circuit ? "Equivalent lookup table of the circuit"
      : "The evolved RAM table (motor bit per sensor state)";
    $("table-source").textContent = d.table.source;
    tableView = new EV.TableView($("table-canvas"), d.table);
  }

  function buildCircuit(d) {
    $("circuit-panel").hidden = !d.circuit;
    circuitView = null;
    if (!d.circuit) return;
    const c = d.circuit;
    $("circuit-summary").textContent = c.arch + "-layer vFPGA: " + c.active_les + " of " +
      c.total_les + " LEs and " + c.active_inputs.length + " of 32 inputs in the cone (" +
      c.output + ")\ninputs: " + (c.active_inputs.map((i) => c.inputs[i]).join(", ") || "none");
    $("circuit-text").textContent = c.text;
    circuitView = new EV.CircuitView($("circuit"), c);
  }

  // A reload keeps what the user watches: the live states, or the same motion at the same state.
  async function buildMotions(d) {
    const before = current === "live" ? "live" : (current >= 0 ? motions[current] : null);
    const k = player ? player.k : 0;
    motions = d.motions.map(
      (m) => Object.assign({}, m, { columns: m.data ? EV.decodeColumns(m.data) : null }));
    const select = $("motion-select");
    select.replaceChildren(...motions.map((m, i) => EV.el("option", {
      value: String(i), text: m.label + " (" + EV.int(m.length) + " states)" })));
    if (live.rows.length) select.append(liveOption());
    $("motion-panel").hidden = motions.length === 0 && !live.rows.length;
    if (before === "live" && live.rows.length) { await selectMotion("live"); return; }
    current = -1;
    if (!motions.length) {
      if (live.rows.length) await selectMotion("live");
      return;
    }
    const same = !before ? -1
      : motions.findIndex((m) => m.label === before.label && m.length === before.length);
    await selectMotion(same >= 0 ? same : defaultMotion());
    if (same >= 0) player.seek(k);
  }

  // The longest motion first (for lookup tables: the start held longest).
  function defaultMotion() {
    let best = 0;
    motions.forEach((m, k) => { if (m.length > motions[best].length) best = k; });
    return best;
  }

  function liveOption() {
    return EV.el("option", { value: "live", text: "live: beam states as they arrive (" +
                                                  EV.int(live.rows.length) + ")" });
  }

  async function selectMotion(k) {
    if (!player) {
      player = new EV.Player({ play: $("play"), back: $("back"), fwd: $("fwd"), speed: $("speed"),
                               scrub: $("scrub") }, frame);
      $("motion-select").addEventListener("change", (e) => {
        selectMotion(e.target.value === "live" ? "live" : Number(e.target.value));
      });
    }
    $("motion-select").value = String(k);
    $("follow-label").hidden = k !== "live";
    if (k === "live") {
      current = "live";
      ensureBeamView(view.data.geometry.beam);
      player.load(live.rows.length, 1);
      player.seek(live.rows.length - 1);
      return;
    }
    const m = motions[k];
    if (!m.columns) {
      const body = await fetchJSON(apiUrl("motion", "&k=" + k));
      m.columns = EV.decodeColumns(body.columns);
    }
    current = k;
    $("motion-source").textContent = "from " + m.source;
    if (m.kind === "beam") ensureBeamView(view.data.geometry.beam);
    else ensurePendulumView(view.data.geometry.pendulum);
    player.load(m.length, m.dt_ms);
  }

  function ensureBeamView(geometry) {
    if (!beamView) beamView = new EV.BeamView($("motion-canvas"), geometry);
    pendulumView = null;
  }

  function ensurePendulumView(geometry) {
    if (!pendulumView) pendulumView = new EV.PendulumView($("motion-canvas"), geometry);
    beamView = null;
  }

  // ---- one state ---------------------------------------------------------------------------
  function beamState(k) {
    if (current === "live") {
      const r = live.rows[k], f = live.fields;
      const s = {};
      f.forEach((name, i) => { s[name] = r[i]; });
      return Object.assign(s, { motorKind: "bit", t0: live.rows[0][0], length: live.rows.length,
                                source: "live_beam.jsonl, state " + (k + 1) +
                                        " of this evaluation" });
    }
    const m = motions[current], c = m.columns;
    return { ms: m.t0 + k, x: c.x[k], v: c.v[k], b: c.b[k], ball: c.ball[k], speed: c.speed[k],
             beam: c.beam[k], motor: c.motor[k], done: c.done[k], motorKind: m.motor_kind,
             t0: m.t0, length: m.length,
             source: m.source === "replay.jsonl" ? "replay.jsonl row " + (k + 1) : m.source };
  }

  function frame(k) {
    const pendulum = current !== "live" && motions[current].kind === "pendulum";
    if (pendulum) {
      const m = motions[current], c = m.columns;
      const s = { k, t_ms: k * m.dt_ms, theta: c.theta[k], omega: c.omega[k], x: c.x[k], v: c.v[k],
                  u: c.u[k], length: m.length, done: k === m.length - 1 };
      pendulumView.draw(s);
      const cell = c.cell_angle[k] === 255 ? null                 // 255: no cell read here
                 : { angle: c.cell_angle[k], omega: c.cell_omega[k] };
      if (tableView) tableView.draw(cell);
      $("readout").textContent = "step " + k + "  t " + (s.t_ms / 1000).toFixed(3) + " s  angle " +
        (s.theta * 180 / Math.PI).toFixed(3) + " deg  x " + s.x.toFixed(4) + " m  u " +
        s.u.toFixed(2) + (cell ? "  cell [" + cell.angle + ", " + cell.omega + "]" : "");
      return;
    }
    const s = beamState(k);
    beamView.draw(s);
    if (tableView) tableView.draw({ ball: s.ball, beam: s.beam, speed: s.speed });
    $("readout").textContent = "ms " + s.ms + "  x " + s.x + "  v " + s.v + "  b " + s.b +
      "  ball " + s.ball + "  speed " + s.speed + "  beam " + s.beam + "  motor " + s.motor +
      "  done " + s.done + "   (" + s.source + ")";
  }

  // ---- following the run -------------------------------------------------------------------
  async function reload() {
    try {
      view.data = await fetchJSON(apiUrl("run"));
      showError(null);
      await build(view.data);
      view.reloads++;
    } catch (e) {
      showError("cannot show this run:\n" + (e.message || e));
    }
    runStatus();
  }

  function onBeam(event) {
    view.beamEvents++;
    if (!live.fields) live.fields = ["ms", "x", "v", "b", "ball", "speed", "beam", "motor", "done"];
    if (event.restart) live.rows = [];
    for (const r of event.rows) live.rows.push(r);
    if (live.rows.length > LIVE_MAX) live.rows.splice(0, live.rows.length - LIVE_MAX);
    if (!live.rows.length || !view.data || !view.data.geometry || !view.data.geometry.beam) return;
    const select = $("motion-select");
    const option = select.querySelector('option[value="live"]');
    if (option) option.textContent = liveOption().textContent; else select.append(liveOption());
    $("motion-panel").hidden = false;
    // While the run goes, the live states are what there is to watch.
    if (current === -1 || (current !== "live" && view.data.summary === null)) {
      selectMotion("live");
      return;
    }
    if (current === "live") {
      player.load(live.rows.length, 1, true);
      if ($("follow").checked) player.seek(live.rows.length - 1);
    }
  }

  function connect() {
    const events = new EventSource(apiUrl("events"));
    view.events = events;
    events.addEventListener("curve", (e) => {
      if (!view.data || !view.data.curve) return;
      view.data.curve = JSON.parse(e.data);
      view.curveUpdates++;
      chart.set([{ label: "best", curve: view.data.curve }]);
      runStatus();
    });
    events.addEventListener("changed", (e) => {
      // reload when the summaries differ from those the page's data was read with
      const now = JSON.stringify(JSON.parse(e.data).summaries);
      if (!view.data || now !== JSON.stringify(view.data.summaries)) reload();
    });
    events.addEventListener("beam", (e) => onBeam(JSON.parse(e.data)));
    events.addEventListener("problem", (e) => {
      const message = JSON.parse(e.data).message;
      view.problems.push(message);
      setStatus(message, "problem");
    });
    events.addEventListener("open", () => runStatus());
    events.addEventListener("error", () => {
      if (events.readyState !== EventSource.OPEN) {
        setStatus("the server is not reachable (has its command ended?); the page keeps what " +
                  "it has", "problem");
      }
    });
  }

  view.probe = () => ({
    motion: current, k: player ? player.k : null, playing: player ? player.playing : false,
    beam: beamView && beamView.last, pendulum: pendulumView && pendulumView.last,
    table: tableView && tableView.last, chart: chart && chart.last,
    circuit: circuitView && circuitView.last,
    live: live.rows.length, readout: $("readout").textContent,
  });
  view.seek = (k) => player.seek(k);
  // the state at simulated time ms (ms since the motion's first state)
  view.seekMs = (ms) => {
    const m = current === "live" ? { t0: live.rows[0][0], dt_ms: 1 } : motions[current];
    player.seek(Math.round((ms - m.t0) / m.dt_ms));
  };
  view.selectMotion = (k) => selectMotion(k);

  async function start() {
    const embedded = $("evohw-data");
    try {
      if (embedded) {
        view.mode = "file";
        view.data = JSON.parse(embedded.textContent);
      } else {
        view.mode = "server";
        view.run = new URLSearchParams(location.search).get("run") || "";
      }
      if (view.mode === "server") view.data = await fetchJSON(apiUrl("run"));
      await build(view.data);
      runStatus();
    } catch (e) {
      view.error = String(e.message || e);
      showError("cannot show this run:\n" + view.error);
    }
    if (view.mode === "server") connect();
    view.ready = true;
  }

  start();
})(window.EV);
