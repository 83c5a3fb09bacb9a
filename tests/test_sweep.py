"""Sweeps: one result file per run, resume after an interruption (in process and by SIGINT to a
real `evohw sweep`), a changed configuration refused, the dask backend equal to local
processes, bad input named."""

import fcntl
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from evohw.host.cli import main
from evohw.host.records.record import RunRecord
from evohw.host.lab.sweeps.sweep import (
    SweepInterrupted,
    load_sweep_file,
    make_sweep,
    parse_seeds,
    parse_variant,
    result_path,
    run_sweep,
)
from evohw.host.lab.sweeps.runners import run_evolve

ROOT = Path(__file__).resolve().parent.parent
SEEDS = "1..3"
VARIANTS = {"base": dict(target_ms=20_000), "step2500": dict(target_ms=20_000, step=2500)}


def _sweep(variants=VARIANTS, seeds=SEEDS):
    return make_sweep({k: dict(v) for k, v in variants.items()}, seeds)


def _results(out):
    """{(variant, seed): (generations, best_fitness_ms)} of the result files in ``out``."""
    found = {}
    for path in sorted((Path(out) / "results").glob("*/seed-*.json")):
        r = json.loads(path.read_text())
        found[r["variant"], r["seed"]] = (r["generations"], r["best_fitness_ms"])
    return found


def _stamps(out):
    """Bytes and mtime of every result file."""
    return {p: (p.read_bytes(), p.stat().st_mtime_ns)
            for p in (Path(out) / "results").glob("*/seed-*.json")}


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted sweep on local processes."""
    out = tmp_path_factory.mktemp("sweep") / "reference"
    summary = run_sweep(_sweep(), out, jobs=2)
    return out, summary


def test_seeds_and_variants_parse():
    assert parse_seeds("1..3") == (1, 2, 3)
    assert parse_seeds("1,2,5") == (1, 2, 5)
    assert parse_seeds("5,1..3,2") == (1, 2, 3, 5)
    assert parse_seeds([3, 1]) == (1, 3)
    assert parse_variant("step2500:step=2500,replay=true,controller=ram-table") == (
        "step2500", dict(step=2500, replay=True, controller="ram-table"))
    assert parse_variant("plain") == ("plain", {})
    for bad, message in (("1..", r"'1\.\.' is not a seed or a range"),
                         ("3..1", "is empty"), ("a", "'a' is not a seed"),
                         ("1,,", "'' is not a seed"), ("4294967295", "seeds are integers")):
        with pytest.raises(ValueError, match=message):
            parse_seeds(bad)
    with pytest.raises(ValueError, match="'step' is not key=value"):
        parse_variant("v:step")
    with pytest.raises(ValueError, match="variant name 'a/b'"):
        parse_variant("a/b:step=2500")


@pytest.mark.parametrize("options, message", [
    (dict(colour=3), "variant 'v': unknown key 'colour'"),
    (dict(step=1000), "variant 'v': key 'step': expected one of 1250, 2500, 5000, 10000"),
    (dict(target_ms=400_000), "variant 'v': key 'target_ms': at most 300000"),
    (dict(target_ms="fast"), "variant 'v': key 'target_ms': expected a positive integer"),
    (dict(system="ch7"), "variant 'v': key 'system'"),
    (dict(system="ch8", vfpga="pipelined"), "variant 'v': key 'vfpga': applies to system ch9"),
    (dict(runner="nope"), "variant 'v': key 'runner': unknown runner 'nope'"),
    (dict(controller="nope"), "variant 'v': key 'controller'"),
])
def test_a_bad_variant_is_refused_naming_it_and_the_key(options, message):
    with pytest.raises(ValueError, match=message):
        make_sweep({"v": options}, "1")


def test_one_result_file_per_run_a_manifest_and_a_summary(reference):
    out, summary = reference
    assert set(_results(out)) == {(v, s) for v in VARIANTS for s in (1, 2, 3)}
    for variant in VARIANTS:
        for seed in (1, 2, 3):
            result = json.loads(result_path(out, variant, seed).read_text())
            run_dir = out / result["run_dir"]
            assert json.loads((run_dir / "summary.json").read_text())["generations"] \
                == result["generations"]
            assert result["success"] and result["best_fitness_ms"] == 20_000
            assert (run_dir / "evolution.png").exists()
    step = json.loads((out / "runs/step2500/seed-1/config.json").read_text())
    assert step["config"]["spec"]["beam"]["step"] == 2500
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["config"]["seeds"] == [1, 2, 3]
    assert set(manifest["config"]["variants"]) == set(VARIANTS)
    assert {"evohw", "python", "numpy", "numba"} <= set(manifest["versions"])
    assert manifest["backend"] == "local" and manifest["started"] and manifest["finished"]
    assert manifest["git"] is None or {"commit", "dirty"} <= set(manifest["git"])
    base = summary["variants"]["base"]
    assert base["runs"] == base["successes"] == 3
    gens = sorted(r["generations"] for r in summary["runs"]["base"])
    assert base["generations_q1_median_q3"][1] == gens[1]
    for name in ("summary.json", "summary.md", "ecdf-generations.png", "ecdf-evaluations.png",
                 "ecdf-wall.png"):
        assert (out / name).stat().st_size > 0


def test_a_rerun_keeps_every_finished_run_and_a_changed_config_is_refused(reference):
    out, _ = reference
    before = _stamps(out)
    run_sweep(_sweep(), out, jobs=2)
    assert _stamps(out) == before
    changed = dict(VARIANTS, step2500=dict(target_ms=20_000, step=5000))
    with pytest.raises(ValueError, match=r"variant 'step2500' has another configuration "
                                         r"\(config hash \w+ there, \w+ now: step 2500 there, "
                                         r"5000 now\)"):
        run_sweep(_sweep(changed), out, jobs=2)
    assert _stamps(out) == before
    with open(out / "sweep.lock", "a") as lock:          # a sweep running there already
        fcntl.flock(lock, fcntl.LOCK_EX)
        with pytest.raises(ValueError, match="another evohw sweep is running in this directory"):
            run_sweep(_sweep(), out, jobs=2)


def test_an_interrupted_sweep_resumes_without_redoing_finished_runs(reference, tmp_path):
    out = tmp_path / "sweep"

    def should_stop():
        return len(list((out / "results").glob("*/*.json"))) >= 2

    with pytest.raises(SweepInterrupted, match=f"continue with: evohw sweep --out {out}"):
        run_sweep(_sweep(), out, jobs=2, should_stop=should_stop)
    kept = _stamps(out)
    assert 2 <= len(kept) < 6
    run_sweep(_sweep(), out, jobs=2)
    after = _stamps(out)
    assert {p: after[p] for p in kept} == kept
    assert _results(out) == _results(reference[0])


def test_ctrl_c_stops_a_real_sweep_with_130_and_the_same_command_finishes_it(reference,
                                                                            tmp_path):
    out = tmp_path / "sweep"
    command = [sys.executable, "-m", "evohw.host.cli", "sweep", "--seeds", "1..6", "--jobs", "2",
               "--set", "target_ms=20000", "--variant", "base", "--out", str(out)]
    code, output = _interrupt_when_results_appear(command, out)    # as Ctrl-C at a terminal
    assert code == 130, output
    assert f"continue with: evohw sweep --out {out}\n" in output
    kept = _stamps(out)
    assert 1 <= len(kept) < 6
    assert subprocess.run([sys.executable, "-m", "evohw.host.cli", "sweep", "--out", str(out)],
                          cwd=ROOT, capture_output=True, text=True).returncode == 0
    after = _stamps(out)
    assert {p: after[p] for p in kept} == kept
    results = _results(out)
    assert len(results) == 6
    reference_results = _results(reference[0])
    assert {k: v for k, v in results.items() if k[1] <= 3} == \
        {k: v for k, v in reference_results.items() if k[0] == "base"}


def test_the_dask_backend_gives_the_results_of_local_processes(reference, tmp_path):
    pytest.importorskip("distributed", reason="dask.distributed not installed "
                                              "(pip install -e '.[cluster]')")
    out = tmp_path / "dask"
    summary = run_sweep(_sweep(seeds="1..2"), out, backend="dask", jobs=2)
    assert _results(out) == {k: v for k, v in _results(reference[0]).items() if k[1] <= 2}
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["backend"] == "dask" and manifest["sessions"][0]["workers"] == 2
    assert summary["variants"]["base"]["runs"] == 2


def _interrupt_when_results_appear(command, out):
    """Start ``command`` in its own process group, Ctrl-C it (SIGINT to the group) once a
    result file exists; returns ``(exit code, stdout + stderr)``."""
    child = subprocess.Popen(command, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             text=True, start_new_session=True)
    deadline = time.monotonic() + 120
    while not list((out / "results").glob("*/*.json")) and time.monotonic() < deadline:
        time.sleep(0.05)
    os.killpg(child.pid, signal.SIGINT)
    output, _ = child.communicate(timeout=120)
    return child.returncode, output


@pytest.mark.slow
def test_ctrl_c_stops_a_dask_sweep_and_a_real_scheduler_finishes_it(reference, tmp_path):
    pytest.importorskip("distributed", reason="dask.distributed not installed "
                                              "(pip install -e '.[cluster]')")
    out = tmp_path / "sweep"
    code, output = _interrupt_when_results_appear(
        [sys.executable, "-m", "evohw.host.cli", "sweep", "--seeds", "1..8", "--jobs", "2",
         "--set", "target_ms=20000", "--variant", "base", "--out", str(out),
         "--backend", "dask"], out)
    assert code == 130, output
    assert f"continue with: evohw sweep --out {out} --backend dask" in output
    kept = _stamps(out)
    assert 1 <= len(kept) < 8
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    scheduler = subprocess.Popen([*dask, "--host", "127.0.0.1", "--port", str(port),
                                  "--dashboard-address", ":0"], stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
    worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address,
                               "--nworkers", "2", "--nthreads", "1"], cwd=ROOT,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        done = subprocess.run([sys.executable, "-m", "evohw.host.cli", "sweep", "--out", str(out),
                               "--backend", "dask", "--address", address], cwd=ROOT,
                              capture_output=True, text=True, timeout=300)
    finally:
        for process in (worker, scheduler):
            process.terminate()
            process.wait(timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr
    after = _stamps(out)
    assert {p: after[p] for p in kept} == kept
    results = _results(out)
    assert len(results) == 8
    assert {k: v for k, v in results.items() if k[1] <= 3} == \
        {k: v for k, v in _results(reference[0]).items() if k[0] == "base"}
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["sessions"][-1]["address"] == address


def test_dask_missing_says_how_to_install_it(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)
    monkeypatch.delitem(sys.modules, "evohw.host.lab.sweeps.dask_backend", raising=False)
    with pytest.raises(ValueError, match=r"pip install -e '\.\[cluster\]'"):
        run_sweep(_sweep(seeds="1"), tmp_path / "sweep", backend="dask", jobs=1)


def test_a_corrupt_result_file_is_named(reference, tmp_path, capsys):
    out = tmp_path / "copy"
    subprocess.run(["cp", "-r", str(reference[0]), str(out)], check=True)
    bad = result_path(out, "base", 3)
    bad.write_text('{"variant": "base", "seed": 3')
    sessions = len(json.loads((out / "manifest.json").read_text())["sessions"])
    assert main(["sweep", "--out", str(out)]) == 1
    assert f"{bad}: corrupt result file" in capsys.readouterr().err
    assert len(json.loads((out / "manifest.json").read_text())["sessions"]) == sessions
    bad.write_text(json.dumps(dict(variant="base", seed=3)))
    with pytest.raises(ValueError, match=f"{bad}: corrupt result file \\(no 'config_hash'\\); "
                                         "delete it to run seed 3 of variant 'base' again"):
        run_sweep(_sweep(), out, jobs=1)


def test_the_command_line_describes_sweeps_and_redraws_a_summary(reference, tmp_path, capsys):
    assert main(["sweep", "--variant", "a:target_ms=20000", "--seeds", "1..",
                 "--out", str(tmp_path / "x")]) == 1
    assert "seeds '1..': '1..' is not a seed or a range" in capsys.readouterr().err
    assert main(["sweep", "--variant", "a:colour=red", "--seeds", "1",
                 "--out", str(tmp_path / "x")]) == 1
    assert "variant 'a': unknown key 'colour'" in capsys.readouterr().err
    config = tmp_path / "sweep.toml"
    config.write_text('seeds = "1..2"\n[defaults]\ntarget_ms = 20000\n'
                      '[variants.base]\n[variants.step2500]\nstep = 2500\n')
    data = load_sweep_file(config)
    assert data["seeds"] == "1..2" and data["variants"]["step2500"] == dict(step=2500)
    (tmp_path / "bad.toml").write_text("seeds = [1,\n")
    assert main(["sweep", str(tmp_path / "bad.toml")]) == 1
    assert "bad.toml: not valid TOML" in capsys.readouterr().err
    out = tmp_path / "copy"
    subprocess.run(["cp", "-r", str(reference[0]), str(out)], check=True)
    for name in ("summary.json", "summary.md", "ecdf-generations.png", "ecdf-wall.png"):
        (out / name).unlink()
    assert main(["sweep", "--summary-only", str(out), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert printed["variants"]["step2500"]["successes"] == 3
    assert (out / "ecdf-wall.png").stat().st_size > 0
    # the same description from a file, on an existing sweep directory: nothing is redone
    before = _stamps(out)
    config.write_text(f'seeds = "1..3"\nout = "{out}"\n[defaults]\ntarget_ms = 20000\n'
                      '[variants.base]\n[variants.step2500]\nstep = 2500\n')
    assert main(["sweep", str(config), "--jobs", "1"]) == 0
    assert _stamps(out) == before
    # more seeds for the sweep recorded there: only the new runs are made
    assert main(["sweep", "--out", str(out), "--seeds", "1..4", "--jobs", "2"]) == 0
    after = _stamps(out)
    assert {p: after[p] for p in before} == before and len(after) == len(before) + 2
    assert json.loads((out / "manifest.json").read_text())["config"]["seeds"] == [1, 2, 3, 4]


def test_the_evolve_runner_resumes_a_stopped_run_and_restarts_one_without_a_checkpoint(
        reference, tmp_path):
    options = dict(target_ms=20_000)
    calls = []

    def stop_after_three_chunks():
        calls.append(1)
        return len(calls) > 3

    stopped = run_evolve(options, 1, tmp_path / "run", stop_after_three_chunks)
    assert stopped["interrupted"] and (tmp_path / "run" / "checkpoint.json").exists()
    assert 0 < stopped["generations"] < 14_000
    resumed = run_evolve(options, 1, tmp_path / "run", lambda: False)
    assert not resumed.get("interrupted")
    expected = json.loads(result_path(reference[0], "base", 1).read_text())
    assert (resumed["generations"], resumed["best_fitness_ms"]) == \
        (expected["generations"], expected["best_fitness_ms"])
    assert run_evolve(options, 1, tmp_path / "run", lambda: True) == resumed   # finished: kept
    (tmp_path / "run" / "checkpoint.json").unlink()        # as if killed before a checkpoint
    (tmp_path / "run" / "summary.json").unlink()
    again = run_evolve(options, 1, tmp_path / "run", lambda: False)
    assert again["generations"] == expected["generations"]


def test_a_run_that_misses_the_target_counts_as_a_failure(tmp_path):
    summary = run_sweep(make_sweep({"short": dict(generations=50, plots=False)}, "7"),
                        tmp_path / "s", jobs=1)
    (result,) = summary["runs"]["short"]
    assert not (tmp_path / "s" / result["run_dir"] / "evolution.png").exists()
    assert result["generations"] == 50 and not result["success"]
    variant = summary["variants"]["short"]
    assert variant["runs"] == 1 and variant["successes"] == 0
    assert tuple(variant["generations_q1_median_q3"]) == (None, None, None)


def _children(pid):
    """The PIDs whose parent is ``pid`` (from /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(stat.parent.name))
    return found


def _running(pid):
    """The process exists and is not a zombie (an orphan's zombie waits for PID 1 to reap)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_the_workers_of_a_sweep_killed_with_sigkill_stop_and_free_its_lock(tmp_path):
    """SIGKILL of the sweep's process: its workers (one in a long run, one maybe idle) used to
    run on for ever as orphans, ignore SIGTERM and hold sweep.lock. Now they stop at their
    run's next safe point (a checkpoint is written) and exit, and the lock is free."""
    out = tmp_path / "sweep"
    # (the fixed-layer controller from seed 1 takes 9.5 M generations, over a minute)
    parent = subprocess.Popen(
        [sys.executable, "-m", "evohw.host.cli", "sweep", "--seeds", "1..2", "--jobs", "2",
         "--set", "controller=fixed", "--variant", "fixed", "--out", str(out)],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    run = out / "runs" / "fixed" / "seed-1"
    deadline = time.monotonic() + 60
    while not (run / "log.bin").exists():
        assert parent.poll() is None and time.monotonic() < deadline, "the sweep did not start"
        time.sleep(0.05)
    workers = _children(parent.pid)
    assert len(workers) >= 2, workers
    parent.kill()
    parent.wait()
    deadline = time.monotonic() + 30
    while any(_running(w) for w in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = [w for w in workers if _running(w)]
    for w in left:
        os.kill(w, signal.SIGKILL)
    assert not left, f"workers {left} outlived the sweep"
    assert (run / "checkpoint.json").exists() and RunRecord.open(run).summary()["interrupted"]
    with open(out / "sweep.lock", "a") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)          # free


def test_a_lock_held_by_what_a_dead_sweep_left_is_taken_over_with_a_message(reference,
                                                                         tmp_path, capsys):
    out = tmp_path / "copy"
    subprocess.run(["cp", "-r", str(reference[0]), str(out)], check=True)
    gone = subprocess.Popen(["true"])
    gone.wait()                                   # a PID that is no longer running
    (out / "sweep.lock").write_text(f"{gone.pid} {socket.gethostname()} -\n")
    # an orphan of that sweep, still holding the lock
    holder = subprocess.Popen([sys.executable, "-c", "import fcntl, sys, time\n"
                               f"f = open({str(out / 'sweep.lock')!r}, 'a')\n"
                               "fcntl.flock(f, fcntl.LOCK_EX)\nprint('locked', flush=True)\n"
                               "time.sleep(120)"], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline() == "locked\n"
        capsys.readouterr()
        run_sweep(_sweep(), out, jobs=1)
        err = capsys.readouterr().err
        assert f"the sweep that held it (PID {gone.pid}) is gone" in err and "taking it over" \
            in err
        assert (out / "sweep.lock").read_text().split()[0] == str(os.getpid())
    finally:
        holder.kill()
        holder.wait()
