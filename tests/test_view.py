"""`evohw view`: the page data against the run files it comes from, bad input, the live server,
the GIF and HTML exports, and the page itself in a real browser (the system Chromium, driven by
Playwright; those tests skip when Chromium is not installed).

Every run shown here is a real, tiny run made by the test with the fast engine (or the software
GA); what the page draws is checked numerically against the rows of those runs' files.
"""

import io
import json
import math
import re
import shutil
import signal
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from rich.console import Console

from evohw.host.cli import main
from evohw.host.engines.registry import make_engine
from evohw.host.engines.recorded_run import create_run, run_recorded
from evohw.host.lab.studies.experiment import run_experiment
from evohw.host.records.record import LOG, REPLAY, RunRecord, read_replay
from evohw.host.view.browser import find_chromium
from evohw.host.view.curve import bucket_starts, fitness_curve, step_indices
from evohw.host.view.encode import decode_array, encode_array
from evohw.host.view.gif import write_gif
from evohw.host.view.html import write_html
from evohw.host.view.live import start_live_server
from evohw.host.view.live_beam import LIVE_BEAM, LiveBeamReader, LiveBeamWriter
from evohw.host.view.page import load_run, page_data
from evohw.params.systems import get_system
from evohw.sim.beam.continuous import K_B, K_X
from evohw.sim.lut.beam import BeamTask
from evohw.sim.lut.pendulum import PendulumTask
from evohw.sim.lut.pendulum import trace as pendulum_trace
from evohw.sim.vfpga.analysis import active_cone
from evohw.sim.vfpga.codec import read_chromosome
from evohw.sim.vfpga.fast import equivalent_table

TARGET_MS = 3000
ROOT = Path(__file__).resolve().parent.parent


# ---- real tiny runs, made once per module ---------------------------------------------------

@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """One directory holding a run of every kind (the page server serves it as its root)."""
    root = tmp_path_factory.mktemp("runs")
    quiet = dict(file=io.StringIO())
    assert main(["evolve", "--engine", "fast", "--seed", "3", "--target-ms", str(TARGET_MS),
                 "--out", str(root / "ch9"), "--json"]) == 0
    assert main(["evolve", "--engine", "fast", "--system", "ch8", "--seed", "3",
                 "--target-ms", str(TARGET_MS), "--out", str(root / "ch8"), "--json"]) == 0
    assert main(["lut", "--plant", "beam", "--seed", "1", "--generations", "5",
                 "--out", str(root / "lut")]) == 0
    assert main(["lut", "--plant", "pendulum", "--seed", "1", "--generations", "3",
                 "--out", str(root / "pend")]) == 0
    run_experiment("ch9", runs=2, max_generations=2000, out=root / "exp",
                   console=Console(**quiet))
    return root


def _copy(runs, name, tmp_path):
    """A copy of a run to damage."""
    return shutil.copytree(runs / name, tmp_path / name)


def _steps(values):
    """Independent of evohw.host.view.curve: the entries where the best changes, first and last."""
    values = list(values)
    keep = [0] + [i for i in range(1, len(values)) if values[i] != values[i - 1]]
    if keep[-1] != len(values) - 1:
        keep.append(len(values) - 1)
    return keep


def _replay_columns(record):
    rows = read_replay(record)
    return {f: np.array([r[f] for r in rows]) for f in rows[0]}


# ---- the downsampled curve ------------------------------------------------------------------

def test_the_curve_keeps_every_step_of_best_and_buckets_every_entry():
    rng = np.random.default_rng(7)
    n = 200_000
    best = np.maximum.accumulate(rng.integers(0, 10_000, n) * (rng.random(n) < 0.001))
    fitness = rng.integers(0, 20_000, n)
    rate = np.where(np.arange(n) == 0, 0, rng.integers(1, 5, n))
    columns = dict(generation=np.arange(n), fitness=fitness, best=best,
                   accepted=fitness >= np.concatenate([[0], best[:-1]]), rate=rate)
    curve = fitness_curve(columns, buckets=500)
    keep = _steps(best)
    assert curve["steps"]["generation"] == keep
    assert curve["steps"]["best"] == best[keep].tolist()
    b = curve["buckets"]
    assert sum(b["size"]) == n and b["first"][0] == 0 and b["last"][-1] == n - 1
    assert all(b["last"][i] + 1 == b["first"][i + 1] for i in range(len(b["first"]) - 1))
    assert 300 < len(b["first"]) <= 502
    for i in (0, 1, 7, len(b["first"]) // 2, len(b["first"]) - 1):
        part = slice(b["first"][i], b["last"][i] + 1)
        assert b["band_min"][i] == fitness[part].min() and b["band_max"][i] == fitness[part].max()
        assert b["accepted"][i] == columns["accepted"][part].sum()
        if i:
            assert b["rate"][i] == pytest.approx(rate[part].mean(), abs=1e-4)
    assert b["rate"][0] is None                     # generation 0 has no rate
    assert curve["accepted_total"] == int(columns["accepted"].sum())


def test_curve_helpers_on_small_cases():
    assert step_indices([1, 1, 2, 2, 2, 5, 5]).tolist() == [0, 2, 5, 6]
    assert step_indices([3]).tolist() == [0]
    assert bucket_starts(5, 10).tolist() == [0, 1, 2, 3, 4]
    starts = bucket_starts(10**6, 100)
    assert starts[:2].tolist() == [0, 1] and np.all(np.diff(starts) > 0) and starts[-1] < 10**6
    ch8 = dict(generation=np.arange(3), fitness=np.array([1, 2, 3]), best=np.array([1, 2, 3]),
               accepted=np.ones(3, bool), rate=np.array([[0, 0, 0, 0], [1, 2, 3, 4], [4, 3, 2, 1]]))
    assert fitness_curve(ch8)["buckets"]["rate"] == [None, [1, 2, 3, 4], [4, 3, 2, 1]]
    assert fitness_curve({})["entries"] == 0


def test_encoded_columns_round_trip():
    for values in (np.array([-5, 0, 2**31 - 1], np.int32), np.arange(3, dtype=np.uint8),
                   np.array([0.5, -1.25], np.float32)):
        np.testing.assert_array_equal(decode_array(encode_array(values)), values)
    with pytest.raises(TypeError, match="cannot encode"):
        encode_array(np.zeros((2, 2), np.int32))


# ---- page data against the run files ---------------------------------------------------------

@pytest.mark.parametrize("name", ["ch9", "ch8"])
def test_system_page_data_is_the_runs_files(runs, name):
    record = RunRecord.open(runs / name)
    loaded = load_run(runs / name)
    data = loaded.page()
    assert data["kind"] == "system" and data["summary"] == record.summary() and not data["notes"]
    # the replay, column by column
    expected = _replay_columns(record)
    columns = {k: decode_array(v) for k, v in loaded.motion(0).items()}
    assert data["motions"][0]["length"] == len(expected["ms"]) == TARGET_MS + 1
    for field in ("x", "v", "b", "ball", "speed", "beam", "motor", "done"):
        np.testing.assert_array_equal(columns[field], expected[field], err_msg=field)
    # the curve: every change of best in the log
    log = record.read_log_columns()
    keep = _steps(log["best"])
    assert data["curve"]["steps"]["generation"] == log["generation"][keep].tolist()
    assert data["curve"]["steps"]["best"] == log["best"][keep].tolist()
    assert data["curve"]["entries"] == len(log["generation"])
    # the circuit and its table
    arch, bits = read_chromosome(record.path("best.chrom"))
    cone = active_cone(arch, bits)
    circuit = data["circuit"]
    assert circuit["active_inputs"] == list(cone.inputs)
    assert [[le["index"] for le in layer if le["active"]] for layer in circuit["layers"]] \
        == [list(layer) for layer in cone.les]
    assert data["table"]["labels"] == equivalent_table(arch, bits).ravel().tolist()


def test_lookup_table_pages_trace_the_recorded_table(runs):
    for name, plant in (("lut", "beam"), ("pend", "pendulum")):
        data = page_data(runs / name / "s1")
        summary = RunRecord.open(runs / name / "s1").summary()
        assert data["kind"] == "lut" and data["plant"] == plant
        held = summary["best_per_start_s"]
        dt = 1e-3 if plant == "beam" else 0.005
        assert [round((m["length"] - 1) * dt, 9) for m in data["motions"]] \
            == [round(s, 9) for s in held]
        assert data["table"]["labels"] == np.load(runs / name / "s1" / "best_table.npy") \
            .ravel().tolist()
        group = page_data(runs / name)
        assert group["kind"] == "set" and [c["path"] for c in group["children"]] == ["s1"]


def test_experiment_page_lists_its_runs_with_their_curves(runs):
    data = page_data(runs / "exp")
    assert data["kind"] == "experiment" and data["config"] is None
    assert [c["path"] for c in data["children"]] == ["runs/reducing/seed-1",
                                                     "runs/reducing/seed-2"]
    for child in data["children"]:
        log = RunRecord.open(runs / "exp" / child["path"]).read_log_columns()
        assert child["curve"]["steps"]["best"] == log["best"][_steps(log["best"])].tolist()
    run = page_data(runs / "exp" / "runs" / "reducing" / "seed-1")
    assert run["motions"] == [] and "recorded without one" in run["notes"][0]


# ---- bad input: a clear message naming the file, never made-up data -------------------------

def _refused(path, capsys, needle):
    assert main(["view", str(path), "--html", str(path.parent / "out.html")]) == 1
    err = capsys.readouterr().err
    assert needle in err, err
    assert not (path.parent / "out.html").exists()
    return err


def test_missing_and_foreign_directories_are_refused(tmp_path, capsys):
    _refused(tmp_path / "nowhere", capsys, "no such directory")
    (tmp_path / "empty").mkdir()
    _refused(tmp_path / "empty", capsys, "not a run directory")
    (tmp_path / "odd").mkdir()
    (tmp_path / "odd" / "config.json").write_text('{"kind": "poem", "config": {}}')
    _refused(tmp_path / "odd", capsys, "kind 'poem' is not one evohw view shows")
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "config.json").write_text('{"kind": "evol')
    _refused(tmp_path / "bad", capsys, "config.json: corrupt JSON")


def test_a_half_written_log_is_named_with_its_place(runs, tmp_path, capsys):
    run = _copy(runs, "ch9", tmp_path)
    size = (run / LOG).stat().st_size
    with open(run / LOG, "ab") as f:                  # a chunk begun, not finished
        f.write((run / LOG).read_bytes()[:40])
    _refused(run, capsys, f"{LOG}: the last chunk is cut short at byte {size}")


def test_a_replay_of_another_run_is_refused(runs, tmp_path, capsys):
    run = _copy(runs, "ch9", tmp_path)
    shutil.copy(runs / "ch8" / REPLAY, run / REPLAY)
    _refused(run, capsys, "the replay is not this run's")
    shutil.copy(runs / "pend" / "s1" / LOG, run / REPLAY)
    _refused(run, capsys, "not a beam replay")


def test_a_cut_short_or_corrupt_replay_is_refused(runs, tmp_path, capsys):
    run = _copy(runs, "ch9", tmp_path)
    whole = (run / REPLAY).read_bytes()
    (run / REPLAY).write_bytes(whole[:len(whole) // 2])
    _refused(run, capsys, f"{REPLAY}: the last chunk is cut short at byte 0")
    damaged = bytearray(whole)
    damaged[len(whole) // 2] ^= 0xFF
    (run / REPLAY).write_bytes(bytes(damaged))
    _refused(run, capsys, f"{REPLAY}: the chunk at byte 0 fails its checksum")
    (run / REPLAY).write_bytes(b"not a column file")
    _refused(run, capsys, f"{REPLAY}: not an evohw column file")


def test_damaged_artefacts_are_refused(runs, tmp_path, capsys):
    run = _copy(runs, "ch9", tmp_path)
    (run / "best.chrom").write_text("evohw-chromosome 1\narch reducing\npart 1 xyz\n")
    _refused(run, capsys, "best.chrom line 3")
    shutil.copy(runs / "ch8" / "best.chrom", run / "best.chrom")
    _refused(run, capsys, "a fixed-layer chromosome, but the run's system ch9")
    lut = _copy(runs, "lut", tmp_path)
    np.save(lut / "s1" / "best_table.npy", np.zeros((13, 13), np.uint8))
    _refused(lut / "s1", capsys, "best_table.npy: expected uint8 levels")
    np.save(lut / "s1" / "best_table.npy", np.zeros((19, 10, 3), np.uint8))
    _refused(lut / "s1", capsys, "the table is not this run's")


def test_a_run_without_a_replay_says_so(runs, tmp_path):
    run = _copy(runs, "ch9", tmp_path)
    (run / REPLAY).unlink()
    (run / "summary.json").unlink()
    data = page_data(run)
    assert data["motions"] == [] and data["summary"] is None
    assert "still going" in " ".join(data["notes"])


# ---- exports ---------------------------------------------------------------------------------

def test_the_html_file_holds_the_page_and_the_runs_data(runs, tmp_path, capsys):
    out = tmp_path / "page.html"
    assert main(["view", str(runs / "ch9"), "--html", str(out)]) == 0
    text = out.read_text()
    assert "http://" not in text.replace("http://www.w3.org/2000/svg", "")   # offline
    data = json.loads(text.split('<script id="evohw-data" type="application/json">')[1]
                      .split("</script>")[0])
    rows = read_replay(RunRecord.open(runs / "ch9"))
    x = decode_array(data["motions"][0]["data"]["x"])
    assert x.tolist() == [r["x"] for r in rows]


@pytest.mark.parametrize("name,duration,fps", [("ch9", 1.5, 10), ("pend/s1", 0.8, 5)])
def test_the_gif_has_the_frames_of_the_requested_duration(runs, tmp_path, name, duration, fps):
    out = tmp_path / "run.gif"
    info = write_gif(runs / name, out, duration_s=duration, fps=fps, speed=1)
    with Image.open(out) as gif:
        assert gif.format == "GIF" and gif.is_animated
        assert gif.n_frames == info["frames"] == round(duration * fps)
        total = 0
        for k in range(gif.n_frames):
            gif.seek(k)
            total += gif.info["duration"]
        assert total == pytest.approx(duration * 1000)


def test_gif_timing_that_does_not_fit_is_refused(runs, tmp_path, capsys):
    out = str(tmp_path / "x.gif")
    assert main(["view", str(runs / "ch9"), "--gif", out, "--fps", "30"]) == 1
    assert "--fps must be one of" in capsys.readouterr().err
    assert main(["view", str(runs / "ch9"), "--gif", out, "--duration", "10", "--speed", "1"]) \
        == 1
    assert "ends at 3 s" in capsys.readouterr().err
    assert main(["view", str(runs / "exp" / "runs" / "reducing" / "seed-1"), "--gif",
                 out]) == 1
    assert "nothing to animate" in capsys.readouterr().err


# ---- the live beam states and the server ----------------------------------------------------

def test_the_live_beam_reader_takes_complete_lines_and_restarts(tmp_path):
    path = tmp_path / LIVE_BEAM
    reader = LiveBeamReader(path)
    assert reader.read_new() == ([], False, [])
    row = dict(ms=0, x=1, v=2, b=3, ball=4, speed=1, beam=5, motor=1, done=0)
    with LiveBeamWriter(tmp_path) as writer:
        writer.write([row, dict(row, ms=1)])
    with open(path, "a") as f:
        f.write('{"ms": 2, "x"')                 # being written
    new, restarted, problems = reader.read_new()
    assert [r[0] for r in new] == [0, 1] and not restarted and not problems
    with open(path, "a") as f:
        f.write(': 5, "v": 0, "b": 0, "ball": 0, "speed": 0, "beam": 0, "motor": 0, "done": 0}\n'
                'not json\n')
    new, _, problems = reader.read_new()
    assert [r[:2] for r in new] == [(2, 5)] and "line 4 is not JSON" in problems[0]
    with LiveBeamWriter(tmp_path) as writer:
        writer.write([row])                      # ms 0 again: a new evaluation
    new, restarted, _ = reader.read_new()
    assert restarted and reader.rows == [tuple(row.values())]


def _get(url):
    try:
        with urllib.request.urlopen(url, timeout=10) as r:
            return r.status, json.loads(r.read())
    except urllib.error.HTTPError as exc:
        return exc.code, json.loads(exc.read() or b"null")


def test_the_server_serves_runs_under_its_root_only(runs):
    url, stop = start_live_server(runs)
    try:
        status, data = _get(url + "api/run?run=ch9")
        assert status == 200 and data["title"].startswith("ch9, seed 3")
        assert data["motions"][0]["data"] is None            # columns come on request
        status, motion = _get(url + "api/motion?run=ch9&k=0")
        assert status == 200 and decode_array(motion["columns"]["x"]).size == TARGET_MS + 1
        assert _get(url + "api/run?run=../..")[0] == 404
        status, data = _get(url + "api/run")
        assert status == 422 and "not a run directory" in data["error"]
        assert _get(url + "api/motion?run=ch9&k=7")[0] == 404
        with urllib.request.urlopen(url) as r:
            page = r.read().decode()
        assert 'src="static/main.js"' in page
    finally:
        stop()


def _get_with(url, headers):
    try:
        with urllib.request.urlopen(urllib.request.Request(url, headers=headers),
                                    timeout=10) as r:
            return r.status, r.read()
    except urllib.error.HTTPError as exc:
        return exc.code, exc.read()


def test_the_server_reads_only_regular_files_inside_and_answers_bad_requests_with_4xx(
        runs, tmp_path):
    """A file link out of a run (it used to serve the file's content), a NUL byte in run=
    (it used to answer 500 with a traceback) and a foreign Host header (DNS rebinding: it
    used to answer) are refused; loopback names with a port are served."""
    root = tmp_path / "root"
    root.mkdir()
    shutil.copytree(runs / "ch9", root / "inside")
    secret = tmp_path / "secret.json"
    secret.write_text(json.dumps(dict(secret="the user's file", generations=1,
                                      best_fitness_ms=1, success=True)))
    leak = shutil.copytree(runs / "ch9", root / "leak")
    (leak / "summary.json").unlink()
    (leak / "summary.json").symlink_to(secret)
    (root / "inside" / "same.json").symlink_to(root / "inside" / "config.json")  # inside: fine
    url, stop = start_live_server(root)
    port = url.rstrip("/").rsplit(":", 1)[1]
    try:
        status, body = _get_with(url + "api/run?run=leak", {})
        assert status == 403 and b"outside the served directory" in body
        assert b"the user's file" not in body
        for query in ("run=%00", "run=inside%00x", "run=" + "x" * 5000):
            status, body = _get_with(url + "api/run?" + query, {})
            assert status == 400 and b"is not a directory name" in body, (query, status)
            assert _get_with(url + "api/motion?" + query, {})[0] == 400
        assert _get_with(url + "api/run?run=inside", {})[0] == 200
        for host in (f"localhost:{port}", f"127.0.0.1:{port}", f"[::1]:{port}", "localhost"):
            assert _get_with(url + "api/run?run=inside", {"Host": host})[0] == 200, host
        for host in (f"evil.example:{port}", "evil.example", f"127.0.0.1.evil.example:{port}",
                     ""):
            for route in ("", "api/run?run=inside", "static/main.js", "api/events?run=inside"):
                status, body = _get_with(url + route, {"Host": host})
                assert status == 403 and b"answers only to" in body, (host, route, status)
    finally:
        stop()


def test_server_sent_events_follow_a_growing_log(runs, tmp_path):
    run = _copy(runs, "ch9", tmp_path)
    entries = RunRecord.open(run).read_log()
    record = RunRecord.open(run)
    record.truncate_log(3)
    url, stop = start_live_server(run)
    try:
        stream = urllib.request.urlopen(url + "api/events", timeout=10)
        seen = []

        def read():
            event = None
            for raw in stream:
                line = raw.decode().strip()
                if line.startswith("event: "):
                    event = line[7:]
                elif line.startswith("data: ") and event == "curve":
                    seen.append(json.loads(line[6:])["entries"])
                    if seen[-1] == len(entries):
                        return

        reader = threading.Thread(target=read, daemon=True)
        reader.start()
        time.sleep(0.8)
        record.log_many(entries[3:])
        reader.join(10)
        assert seen[0] == 3 and seen[-1] == len(entries)
    finally:
        stop()


# ---- the page in a real browser ------------------------------------------------------------

CHROMIUM = find_chromium()
needs_chromium = pytest.mark.skipif(CHROMIUM is None, reason="the system Chromium is not "
                                    "installed (apt-get install chromium)")
BALL_RGB = (230, 120, 20)
BEST_RGB = (31, 111, 235)


@pytest.fixture(scope="module")
def browser():
    from evohw.host.view.browser import chromium_page
    with chromium_page() as page:
        yield page.context


@pytest.fixture
def page(browser):
    page = browser.new_page()
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    yield page
    page.close()
    assert not errors, errors


@pytest.fixture(scope="module")
def server(runs):
    url, stop = start_live_server(runs)
    yield url
    stop()


def _open(page, url):
    page.goto(url)
    page.wait_for_function("window.evohwView && window.evohwView.ready", timeout=30_000)
    assert page.evaluate("window.evohwView.error") is None
    return page


def _probe(page):
    return page.evaluate("window.evohwView.probe()")


def _pixel(page, canvas, x, y):
    """The drawn colour at CSS pixel (x, y) of a canvas."""
    return tuple(page.evaluate(
        "([id, x, y]) => { const c = document.getElementById(id); const r = window.devicePixelRatio"
        " || 1; return Array.from(c.getContext('2d').getImageData(Math.round(x * r), "
        "Math.round(y * r), 1, 1).data.slice(0, 3)); }", [canvas, x, y]))


def _scrub(page, k):
    page.locator("#scrub").evaluate(
        "(el, k) => { el.value = String(k); el.dispatchEvent(new Event('input')); }", k)


def _check_ball(page, row):
    """The ball is drawn where the row puts it: its centre, mapped back to metres, is the
    documented geometry of x and b (docs/viewer.md), and the pixel there is the ball's."""
    beam = _probe(page)["beam"]
    assert beam["ms"] == row["ms"] and beam["x"] == row["x"] and beam["b"] == row["b"]
    radius = 9.81 / (12 * 1.4)                    # A = g / (R (1 + 2/5)) = 12 1/s^2
    r = radius / K_X
    theta, phi = row["x"] / 1e4 / K_X, row["b"] / 1e4 / K_B
    expected = (-radius * math.sin(phi) + (radius + r) * math.sin(theta + phi),
                -radius * math.cos(phi) + (radius + r) * math.cos(theta + phi))
    cx, cy = beam["ball"]["cx"], beam["ball"]["cy"]
    drawn = ((cx - beam["ox"]) / beam["scale"], (beam["oy"] - cy) / beam["scale"])
    assert drawn == pytest.approx(expected, abs=1e-9)
    assert beam["ball"]["r"] == pytest.approx(r * beam["scale"])
    assert _pixel(page, "motion-canvas", cx, cy) == BALL_RGB
    assert _pixel(page, "motion-canvas", cx, cy - 2.5 * beam["ball"]["r"]) != BALL_RGB
    lit = beam["lamps"]
    for kind in ("ball", "speed", "beam"):
        x, y, w, h = lit[kind][row[kind]]
        assert _pixel(page, "motion-canvas", x + 3, y + 2) == (255, 196, 0), kind
        other = lit[kind][(row[kind] + 1) % len(lit[kind])]
        assert _pixel(page, "motion-canvas", other[0] + 3, other[1] + 2) != (255, 196, 0)


@needs_chromium
def test_the_drawn_ball_is_the_replay_row_while_scrubbing_stepping_and_playing(runs, server,
                                                                               page):
    rows = read_replay(RunRecord.open(runs / "ch9"))
    _open(page, server + "?run=ch9")
    _check_ball(page, rows[0])
    _scrub(page, 1234)
    _check_ball(page, rows[1234])
    assert f"ms 1234  x {rows[1234]['x']}  v {rows[1234]['v']}" in _probe(page)["readout"]
    table = _probe(page)["table"]
    assert table["marked"] == {k: rows[1234][k] for k in ("ball", "beam", "speed")}
    page.click("#fwd")
    _check_ball(page, rows[1235])
    page.click("#back")
    page.click("#back")
    _check_ball(page, rows[1233])
    page.focus("#scrub")
    page.keyboard.press("ArrowRight")             # the scrubber's own keys scrub too
    _check_ball(page, rows[1234])
    # play at 1x real time, pause, then play the rest at 1000x
    page.select_option("#speed", "1")
    t0 = time.monotonic()
    page.click("#play")
    page.wait_for_function("window.evohwView.probe().k > 1334")
    page.click("#play")                           # pause
    elapsed_ms = (time.monotonic() - t0) * 1000
    k = _probe(page)["k"]
    assert 1334 < k <= 1234 + elapsed_ms + 50     # no faster than real time
    time.sleep(0.3)
    assert _probe(page)["k"] == k and not _probe(page)["playing"]
    _check_ball(page, rows[k])
    page.select_option("#speed", "1000")
    page.click("#play")
    page.wait_for_function("!window.evohwView.probe().playing", timeout=10_000)
    assert _probe(page)["k"] == len(rows) - 1      # played to the end, then stopped
    _check_ball(page, rows[-1])
    page.screenshot(path=str(runs / "view_beam.png"), full_page=True)


@needs_chromium
def test_the_fitness_chart_has_the_logged_steps(runs, server, page):
    log = RunRecord.open(runs / "ch9").read_log_columns()
    keep = _steps(log["best"])
    _open(page, server + "?run=ch9")
    for logx in (True, False):
        if not logx:
            page.uncheck("#logx")
        chart = _probe(page)["chart"]
        points, axis = chart["vertices"], chart["axis"]
        assert [(p["g"], p["best"]) for p in points] \
            == [(int(log["generation"][i]), int(log["best"][i])) for i in keep]
        span = axis["right"] - axis["left"]
        for p in points:
            f = (math.log10(p["g"] + 1) / math.log10(axis["gMax"] + 1) if logx
                 else p["g"] / axis["gMax"])
            assert p["px"] == pytest.approx(axis["left"] + f * span)
            assert p["py"] == pytest.approx(axis["bottom"] - p["best"] / axis["yHi"]
                                            * (axis["bottom"] - axis["top"]))
        # the longest plateau is drawn in the best line's colour
        k = max(range(len(points) - 1), key=lambda i: points[i + 1]["px"] - points[i]["px"])
        mid = (points[k]["px"] + points[k + 1]["px"]) / 2
        # the 2-px line covers the whole pixel row at floor(py)
        assert _pixel(page, "chart-canvas", mid, math.floor(points[k]["py"])) == BEST_RGB
    stats = page.text_content("#chart-stats")
    assert f"{len(log['generation']):,} generations logged" in stats


@needs_chromium
def test_the_circuit_shows_the_active_cone(runs, server, page):
    arch, bits = read_chromosome(runs / "ch9" / "best.chrom")
    cone = active_cone(arch, bits)
    _open(page, server + "?run=ch9")
    drawn = _probe(page)["circuit"]
    assert drawn["active"] == [[n + 1, i] for n, layer in enumerate(cone.les) for i in layer]
    assert drawn["inputs"] == list(cone.inputs)
    assert page.locator("#circuit .le.active").count() == cone.active
    page.locator("#circuit-panel").screenshot(path=str(runs / "view_circuit.png"))


@needs_chromium
def test_the_pendulum_is_drawn_where_its_trace_puts_it(runs, server, page):
    record = RunRecord.open(runs / "pend" / "s1")
    table = np.load(record.path("best_table.npy"))
    task = PendulumTask(18)
    _open(page, server + "?run=pend/s1")
    motion = _probe(page)["motion"]
    start = task.starts_deg[motion]
    tr = pendulum_trace(table, start)
    k = (len(tr["t"]) - 1) // 2
    _scrub(page, k)
    drawn = _probe(page)["pendulum"]
    s = drawn["scale"]
    axle = ((drawn["axle"]["x"] - drawn["ox"]) / s, (drawn["oy"] - drawn["axle"]["y"]) / s)
    top = ((drawn["top"]["x"] - drawn["ox"]) / s, (drawn["oy"] - drawn["top"]["y"]) / s)
    assert axle == pytest.approx((tr["x"][k], 0.04), abs=1e-6)
    assert math.atan2(top[0] - axle[0], top[1] - axle[1]) == pytest.approx(tr["theta"][k],
                                                                           abs=1e-6)
    assert _probe(page)["table"]["marked"] == dict(zip(("angle", "omega"),
                                                       tr["cells"][k // 2].tolist()))
    page.screenshot(path=str(runs / "view_pendulum.png"), full_page=True)


@needs_chromium
def test_the_beam_table_marks_the_cell_of_the_traced_state(runs, server, page):
    _open(page, server + "?run=lut/s1")
    k = _probe(page)["motion"]
    tr = BeamTask(2, 4).traces(np.load(runs / "lut" / "s1" / "best_table.npy"))[k]
    n = 100
    cell = int(tr["cell"][n])                     # (ball * 10 + beam) * 3 + speed
    bins = dict(ball=cell // 30, beam=cell // 3 % 10, speed=cell % 3)
    _scrub(page, n)
    assert _probe(page)["table"]["marked"] == bins
    _check_ball(page, dict(ms=n, x=int(tr["x"][n]), b=int(tr["b"][n]), **bins))
    page.screenshot(path=str(runs / "view_lut.png"), full_page=True)


@needs_chromium
def test_the_experiment_page_links_its_runs(runs, server, page):
    _open(page, server + "?run=exp")
    series = _probe(page)["chart"]["series"]
    assert [s["label"] for s in series] == ["reducing seed 1", "reducing seed 2"]
    # The predicate runs in whichever document is current: right after the click that is the
    # new page before main.js has defined window.evohwView, so every wait after a navigation
    # checks that it exists first.
    with page.expect_navigation():
        page.click("#children a >> text=reducing seed 2")
    page.wait_for_function(
        "window.evohwView && window.evohwView.ready && window.evohwView.data.kind === 'system'")
    assert page.evaluate("window.evohwView.data.summary.seed") == 2
    page.goto(server + "?run=exp")
    page.wait_for_function("window.evohwView && window.evohwView.ready")
    page.screenshot(path=str(runs / "view_experiment.png"), full_page=True)


@needs_chromium
def test_the_html_file_works_offline(runs, tmp_path, page):
    out = tmp_path / "page.html"
    write_html(runs / "ch9", out)
    requests = []
    page.on("request", lambda r: requests.append(r.url))
    _open(page, out.as_uri())
    rows = read_replay(RunRecord.open(runs / "ch9"))
    _scrub(page, 2000)
    _check_ball(page, rows[2000])
    assert all(u.startswith(("file:", "data:")) for u in requests), requests


@needs_chromium
def test_a_damaged_run_shows_its_error_and_nothing_else(runs, tmp_path, page):
    run = _copy(runs, "ch9", tmp_path)
    shutil.copy(runs / "ch8" / REPLAY, run / REPLAY)
    url, stop = start_live_server(run)
    try:
        page.goto(url)
        page.wait_for_function("window.evohwView && window.evohwView.ready")
        assert "the replay is not this run's" in page.text_content("#error")
        assert page.is_hidden("#motion-panel") and page.is_hidden("#chart-panel")
    finally:
        stop()


@needs_chromium
def test_a_live_run_updates_its_page(tmp_path, page):
    # seed 3 reaches 10 s after 3,322 generations: about a second on the model engine
    spec = get_system("ch9").with_(beam=get_system("ch9").beam.with_(max_fitness=10_000))
    engine = make_engine("model")
    record = create_run(spec, 3, engine, out=tmp_path / "live")
    url, stop = start_live_server(record.dir)
    try:
        _open(page, url)
        assert _probe(page)["chart"]["vertices"] == []          # nothing logged yet
        assert "running" in page.text_content("#status")
        run = threading.Thread(target=run_recorded, args=(record, spec, 3, engine), daemon=True)
        run.start()
        seen = set()
        while run.is_alive():
            seen.add(page.evaluate("window.evohwView.data.curve.entries"))
            time.sleep(0.1)
        page.wait_for_function("window.evohwView.reloads > 0 && window.evohwView.probe().beam",
                               timeout=20_000)
        log = record.read_log_columns()
        assert page.evaluate("window.evohwView.data.curve.entries") == len(log["generation"])
        assert len(seen - {0, len(log["generation"])}) >= 1, seen     # it grew while running
        keep = _steps(log["best"])
        assert [p["best"] for p in _probe(page)["chart"]["vertices"]] == log["best"][keep].tolist()
        # the board's beam states, as they arrive
        rows = read_replay(record)
        with LiveBeamWriter(record.dir) as writer:
            writer.write(rows[:400])
            page.wait_for_function("window.evohwView.probe().live === 400")
            page.select_option("#motion-select", "live")   # the run has finished: its replay
            _check_ball(page, rows[399])                    # was shown; now the live states
            writer.write(rows[400:700])
            page.wait_for_function("window.evohwView.probe().live === 700")
            _check_ball(page, rows[699])
            writer.write(rows[:5])                                    # a new evaluation
            page.wait_for_function("window.evohwView.probe().live === 5")
            _check_ball(page, rows[4])
        page.screenshot(path=str(tmp_path / "view_live.png"), full_page=True)
    finally:
        stop()


# ---- the commands, as a user runs them -----------------------------------------------------

def _serving(argv, stream_name):
    """Start an evohw command; return (process, URL) once it prints the page's URL."""
    process = subprocess.Popen([sys.executable, "-m", "evohw.host.cli", *argv],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
    stream = getattr(process, stream_name)
    for line in stream:
        found = re.search(r"(http://127\.0\.0\.1:\d+/)", line)
        if found:
            return process, found.group(1)
    process.wait(10)
    raise AssertionError(f"no URL printed: {process.stderr.read()}")


def _interrupt(process):
    process.send_signal(signal.SIGINT)
    try:
        return process.wait(15)
    finally:
        if process.poll() is None:
            process.kill()


def test_evolve_view_serves_the_run_until_ctrl_c(tmp_path):
    out = tmp_path / "run"
    process, url = _serving(["evolve", "--engine", "fast", "--seed", "3", "--target-ms",
                             str(TARGET_MS), "--out", str(out), "--view", "--json"], "stderr")
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            status, data = _get(url + "api/run")
            if status == 200 and data["summary"] is not None:
                break
            time.sleep(0.2)
        assert data["summary"]["best_fitness_ms"] == TARGET_MS
        assert data["motions"][0]["length"] == TARGET_MS + 1
    finally:
        assert _interrupt(process) == 0
    assert json.loads(process.stdout.read().strip().splitlines()[-1])["success"]


def test_view_serves_a_run_directory_until_ctrl_c(runs):
    process, url = _serving(["view", str(runs / "lut" / "s1"), "--no-browser"], "stdout")
    try:
        status, data = _get(url + "api/run")
        assert status == 200 and data["kind"] == "lut"
    finally:
        assert _interrupt(process) == 0
