"""Every long run stops when asked (SIGINT), writes what it has, and resumes where it can; the
options of ``evohw evolve`` are checked together; seeds have one range everywhere.

The SIGINT tests run the real command line in a child process and signal it mid-run."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from evohw.hdl.export import BUILD_DIR
from evohw.host.cli import main
from evohw.host.control.program import comparable
from evohw.host.engines.registry import make_engine
from evohw.host.engines.program_run import run_fast
from evohw.host.engines.recorded_run import create_run, open_run
from evohw.host.records.record import RunFileError, RunRecord, read_replay
from evohw.params.systems import system_spec

CH9 = system_spec("ch9")


def _start(*argv):
    return subprocess.Popen([sys.executable, "-m", "evohw.host.cli", "evolve", *argv],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _wait_for(process, directory, ready, timeout=120):
    """Poll the run's log until ``ready(last entry)``; fail if the process ends first."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        assert process.poll() is None, process.communicate()[0]
        try:
            entry = RunRecord.open(directory).last_log_entry()
        except (OSError, RunFileError, ValueError):
            entry = None
        if entry is not None and ready(entry):
            return entry
        time.sleep(0.05)
    process.kill()
    raise AssertionError(f"the run did not get there in {timeout} s")


def _interrupt(process, timeout=15):
    """SIGINT, then the exit code and output; the run must end within ``timeout`` s."""
    t0 = time.monotonic()
    process.send_signal(signal.SIGINT)
    out, _ = process.communicate(timeout=timeout)
    return process.returncode, out, time.monotonic() - t0


def _interrupted_files(directory):
    record = RunRecord.open(directory)
    summary = record.summary()
    assert summary["interrupted"]
    for name in ("best.chrom", "units.npy", "evolution.png", "summary.json"):
        assert record.path(name).exists(), name
    return record, summary


def test_sigint_stops_the_model_engine_and_the_run_resumes_to_the_same_end(tmp_path):
    out = tmp_path / "run"
    process = _start("--engine", "model", "--seed", "3", "--generations", "12000",
                     "--no-replay", "--out", str(out))
    _wait_for(process, out, lambda e: e["generation"] >= 1500)
    code, text, seconds = _interrupt(process)
    assert code == 130 and seconds < 5, text
    assert f"evohw evolve --resume {out}" in text
    record, summary = _interrupted_files(out)
    assert summary["resumable"] and 1500 <= summary["generations"] < 12000
    assert main(["evolve", "--resume", str(out)]) == 0
    whole, _, _ = run_fast(CH9, 3, max_generations=12000, replay=False)
    assert comparable(record.read_log()) == comparable(whole.log)
    assert "interrupted" not in record.summary()
    # and now it is finished: a second --resume says so and succeeds
    assert main(["evolve", "--resume", str(out)]) == 0


def test_sigterm_stops_a_run_as_ctrl_c_does_with_130(tmp_path):
    """The convention: SIGTERM is a stop request like Ctrl-C (the records written, exit
    130)."""
    out = tmp_path / "run"
    process = _start("--engine", "model", "--seed", "3", "--generations", "12000",
                     "--no-replay", "--out", str(out))
    _wait_for(process, out, lambda e: e["generation"] >= 300)
    process.send_signal(signal.SIGTERM)
    text, _ = process.communicate(timeout=15)
    assert process.returncode == 130, text
    _, summary = _interrupted_files(out)
    assert summary["resumable"]


def test_sigint_after_the_fast_engines_evolution_is_not_swallowed(tmp_path):
    """Once the target is reached only the replay and the plots are left: a stop then either
    ends the run before its replay (resume finishes it) or finds it finished; either way the
    exit code says it was stopped (it used to exit 0)."""
    out = tmp_path / "run"
    process = _start("--engine", "fast", "--seed", "3", "--out", str(out))
    while True:                            # the window is about a second: poll closely
        if process.poll() is not None:
            pytest.skip("the run ended before the signal could be sent")
        try:
            entry = RunRecord.open(out).last_log_entry()
        except (OSError, RunFileError, ValueError):
            entry = None
        if entry is not None and entry["best"] >= CH9.target_ms:
            break
        time.sleep(0.005)
    code, text, seconds = _interrupt(process)
    assert code == 130 and seconds < 5, text
    record = RunRecord.open(out)
    _, whole, rows = run_fast(CH9, 3)
    if record.summary().get("interrupted"):
        assert read_replay(record) is None
        assert main(["evolve", "--resume", str(out)]) == 0
    else:
        assert "its records are complete" in text
    assert read_replay(record) == rows
    assert record.summary()["generations"] == whole["generations"]


def test_the_replay_is_the_clear_models_run_state_by_state():
    from evohw.host.control.lines import Observation
    from evohw.host.records.outcome import replay_rows
    from evohw.sim.beam.model import BeamModel
    from evohw.sim.vfpga.fast import equivalent_table
    rng = np.random.default_rng(11)
    engine, _, _ = run_fast(CH9, 3, replay=False)
    candidates = [[engine.parent[0]]] + [[rng.integers(0, 2, CH9.unit_length).astype(np.uint8)]
                                         for _ in range(20)]
    for units in candidates:
        table = equivalent_table(CH9.controller, CH9.vfpga_config(units))
        beam, expected = BeamModel(CH9.beam), []
        while True:
            ball, speed, beam_bin = beam.fields
            motor = int(table[ball, beam_bin, speed])
            s = beam.state
            expected.append(Observation(beam.fitness, s.x, s.v, s.b, beam.word, motor,
                                        int(beam.done)).row())
            if beam.done:
                break
            beam.step(motor)
        assert replay_rows(CH9, units) == expected


def test_sigint_stops_the_verilator_engine_cleanly_and_says_it_cannot_resume(tmp_path, capsys):
    out = tmp_path / "run"
    process = _start("--engine", "verilator", "--vfpga", "combinational", "--seed", "3",
                     "--out", str(out))
    _wait_for(process, out, lambda e: e["generation"] >= 200, timeout=300)
    code, text, seconds = _interrupt(process)
    assert code == 130 and seconds < 5, text
    assert "cannot be resumed" in text
    _, summary = _interrupted_files(out)
    assert not summary["resumable"] and summary["readback_ok"]
    assert main(["evolve", "--resume", str(out)]) == 1
    assert "cannot load a GA state into the hardware" in capsys.readouterr().err
    # the Verilated build keeps its library, not the ~180 MB of objects it was linked from
    # (the combinational system with the incremental evaluation unit, the engine's default)
    builds = list((BUILD_DIR / "verilated").glob("system_ch9_incremental-harness-*"))
    assert builds and all((b / "libharness.so").exists() and not (b / "obj").exists()
                          for b in builds)


def test_resuming_a_finished_run_says_so_and_succeeds(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["evolve", "--engine", "fast", "--seed", "2", "--generations", "50",
                 "--no-replay", "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["evolve", "--resume", str(out)]) == 0
    assert "this run is finished" in capsys.readouterr().out


def test_a_fast_run_resumes_from_its_last_checkpoint_after_a_crash(tmp_path):
    """As after a full disk or SIGKILL: a checkpoint and no summary. (This crashed with a
    TypeError when the checkpoint was at the run's end.)"""
    spec = CH9
    engine = make_engine("fast", checkpoint_every=1000)
    record = create_run(spec, 3, engine, replay=False, out=tmp_path / "run")
    run_fast(spec, 3, record=record, checkpoint_every=1000, replay=False)
    record.path("summary.json").unlink()
    record, *rest = open_run(record.dir)
    assert main(["evolve", "--resume", str(record.dir)]) == 0
    assert record.summary()["success"]


def test_runs_on_engines_that_cannot_load_a_ga_state_are_refused_at_resume(tmp_path):
    engine = make_engine("verilator")
    record = create_run(CH9, 1, engine, out=tmp_path / "run")
    with pytest.raises(ValueError, match="cannot load a GA state into the hardware"):
        open_run(record.dir)


@pytest.mark.parametrize("argv,needle", [
    (["--system", "ch9", "--pulse-ms", "2", "--seed", "1"], "--pulse-ms: applies to system "
                                                            "ch8, not to ch9"),
    (["--system", "ch8", "--vfpga", "combinational", "--seed", "1"],
     "--vfpga: applies to system ch9, not to ch8"),
    (["--system", "ch9", "--step", "3", "--seed", "1"], "argument --step: invalid choice: 3"),
    (["--system", "ch8", "--pulse-ms", "2", "--step", "1250", "--seed", "1"],
     "--step: give step or pulse_ms, not both"),
    (["--engine", "fast", "--simulator", "icarus", "--seed", "1"],
     "--simulator: applies to --engine rtl, not to --engine fast"),
    (["--engine", "model", "--checkpoint-every", "5", "--seed", "1"],
     "--checkpoint-every: applies to --engine fast, not to --engine model"),
    (["--resume", "x", "--seed", "1", "--engine", "fast"], "--engine, --seed: not with --resume"),
    (["--seed", "-1"], "seeds are integers 0..4294967294, got -1"),
    (["--seed", "4294967295"], "seeds are integers 0..4294967294"),
])
def test_options_that_do_not_apply_are_named(argv, needle):
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "evolve", *argv],
                          capture_output=True, text=True)
    assert proc.returncode != 0
    assert needle in proc.stderr


@pytest.mark.parametrize("argv,needle", [
    (["lut", "--plant", "beam", "--seed", "-1"],
     "argument --seed: seeds are integers 0..4294967294"),
    (["lut", "--plant", "beam", "--seed", "4294967294", "--runs", "2"],
     "reaches seed 4294967295"),
    (["lut", "--plant", "beam", "--seed", "1", "--spread", "0"],
     "--spread must be more than 0 and less than 90 degrees"),
    (["experiment", "ch9", "--seed-base", "-3"], "argument --seed-base: seeds are integers"),
])
def test_seeds_have_one_range_in_every_command(argv, needle):
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", *argv], capture_output=True,
                          text=True)
    assert proc.returncode != 0
    assert needle in proc.stderr


def test_a_missing_simulator_is_named_before_any_run_directory_is_made(tmp_path, monkeypatch,
                                                                      capsys):
    import evohw.host.engines.registry as registry
    monkeypatch.setattr(registry, "have_simulator", lambda name: False)
    out = tmp_path / "run"
    assert main(["evolve", "--engine", "rtl", "--simulator", "icarus", "--seed", "1",
                 "--out", str(out)]) == 1
    assert "simulator icarus: not installed here" in capsys.readouterr().err
    assert not out.exists()
    # the library says the same (the engine checks it, not the command)
    with pytest.raises(ValueError, match="simulator icarus: not installed here"):
        registry.make_engine("rtl", simulator="icarus")


def test_the_progress_is_plain_lines_without_a_terminal(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "evolve", "--engine", "model",
                           "--seed", "2", "--generations", "30", "--no-replay",
                           "--out", str(tmp_path / "run")],
                          capture_output=True, text=True, env={**os.environ, "COLUMNS": "60"})
    assert proc.returncode == 0, proc.stderr
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("ch9 on model: gen ")]
    assert lines and lines[-1].startswith("ch9 on model: gen 30, best ")
    assert "…" not in proc.stdout and "ETA ?" not in proc.stdout


def test_sigint_stops_an_experiment_and_the_same_command_keeps_finished_runs(tmp_path):
    out = tmp_path / "exp"
    # (the trace calibration: its runs take seconds, the default's up to a minute)
    argv = [sys.executable, "-m", "evohw.host.cli", "experiment", "ch9", "--runs", "10",
            "--calibration", "trace", "--out", str(out)]
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True)
    t0 = time.monotonic()
    while not list(out.glob("runs/reducing/seed-*/summary.json")):
        assert process.poll() is None and time.monotonic() - t0 < 120, process.communicate()[0]
        time.sleep(0.02)
    code, text, seconds = _interrupt(process)
    assert code == 130 and seconds < 10, text
    assert f"--out {out}" in text
    before = {p.parent.name: (p.read_bytes(), p.stat().st_mtime_ns)
              for p in out.glob("runs/reducing/seed-*/summary.json")}
    kept = {name for name, (data, _) in before.items() if b'"interrupted"' not in data}
    stopped = set(before) - kept
    assert kept and len(before) < 10 and not (out / "summary.json").exists()
    assert subprocess.run(argv, capture_output=True).returncode == 0
    for name in kept:                                  # finished runs are not run again
        path = out / "runs" / "reducing" / name / "summary.json"
        assert (path.read_bytes(), path.stat().st_mtime_ns) == before[name]
    for name in stopped:                               # stopped runs end as if never stopped
        seed = int(name.split("-")[1])
        _, whole, _ = run_fast(system_spec(calibration="trace"), seed, replay=False)
        resumed = RunRecord.open(out / "runs" / "reducing" / name).summary()
        assert resumed["generations"] == whole["generations"] and "interrupted" not in resumed
    assert len(list(out.glob("runs/reducing/seed-*/summary.json"))) == 10


def test_sigint_stops_lut_with_its_best_table_and_the_same_command_resumes_exactly(tmp_path):
    from evohw.host.lab.swga.lut_runs import make_task, run_one
    out = tmp_path / "set"
    argv = [sys.executable, "-m", "evohw.host.cli", "lut", "--plant", "beam", "--seed", "1",
            "--speeds", "5", "--pulse-ms", "8", "--generations", "120", "--no-plots",
            "--out", str(out)]
    process = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                               text=True)
    _wait_for(process, out / "s1", lambda e: e["generation"] >= 20)
    code, text, seconds = _interrupt(process)
    assert code == 130 and seconds < 5, text
    assert f"--out {out}" in text
    run = RunRecord.open(out / "s1")
    assert run.summary()["interrupted"] and run.path("best_table.npy").exists()
    assert run.checkpoint_path.exists()
    proc = subprocess.run(argv, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    task, ga = make_task("beam", speeds=5, pulse_ms=8)
    whole = run_one(task, ga.with_(generations=120), 1)
    strip = [{k: v for k, v in e.items() if k != "wall_s"} for e in whole["history"]]
    assert [{k: v for k, v in e.items() if k != "wall_s"} for e in run.read_log()] == strip
    assert run.summary()["best_fitness_s"] == whole["best_fitness_s"]


def test_evohw_plot_redraws_a_runs_plots_and_exports_its_log(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["evolve", "--engine", "fast", "--seed", "2", "--generations", "50",
                 "--out", str(out)]) == 0
    for name in ("evolution.png", "replay.png"):
        (out / name).unlink()
    assert main(["plot", str(out), "--csv", str(tmp_path / "log.csv")]) == 0
    assert (out / "evolution.png").exists() and (out / "replay.png").exists()
    lines = (tmp_path / "log.csv").read_text().splitlines()
    assert lines[0] == "generation,fitness,accepted,best,rate,wall_s"
    log = RunRecord.open(out).read_log()
    assert len(lines) == len(log) + 1
    assert [int(v) for v in lines[-1].split(",")[:4]] == [
        log[-1]["generation"], log[-1]["fitness"], int(log[-1]["accepted"]), log[-1]["best"]]
    capsys.readouterr()
    assert main(["plot", str(tmp_path / "nothing")]) == 1
    assert "nothing" in capsys.readouterr().err


def test_a_two_valued_table_gets_a_two_colour_bar():
    from evohw.host.plots.lut import _discrete
    cmap, norm, levels = _discrete(np.array([-1.0, 1.0]))
    assert cmap.N == 2 and list(levels) == [-1.0, 1.0]
    assert norm(-1.0) != norm(1.0)


def test_the_python_api_runs_records_and_resumes_like_the_command_line(tmp_path):
    import evohw
    seen = []
    summary, run_dir = evohw.evolve(seed=3, engine="model", generations=400, replay=False,
                                    out=tmp_path / "run", on_generation=seen.append,
                                    should_stop=lambda: len(seen) > 100)
    assert summary["interrupted"] and run_dir == (tmp_path / "run").resolve()
    summary, _ = evohw.resume(run_dir)
    assert summary["generations"] == 400 and "interrupted" not in summary
    whole, _, _ = run_fast(CH9, 3, max_generations=400, replay=False)
    assert comparable(evohw.load_run(run_dir).read_log()) == comparable(whole.log)
    with pytest.raises(ValueError, match="unknown engine"):
        evohw.evolve(seed=1, engine="gpu", out=tmp_path / "x")


def test_vfpga_show_names_a_binary_file_and_a_chromosome_of_the_other_architecture(
        tmp_path, capsys):
    binary = tmp_path / "bin.chrom"
    binary.write_bytes(b"\x00\x01\xff")
    assert main(["vfpga", "show", str(binary)]) == 1
    assert f"{binary}: not a chromosome file (binary data" in capsys.readouterr().err
    fixed = tmp_path / "fixed.chrom"
    assert main(["vfpga", "random", "fixed", "-o", str(fixed), "--seed", "4"]) == 0
    wrong = tmp_path / "wrong.chrom"
    wrong.write_text(fixed.read_text().replace("arch fixed", "arch reducing"))
    capsys.readouterr()
    assert main(["vfpga", "show", str(wrong)]) == 1
    assert "the header says arch reducing, but part 1 is the size of a fixed part" \
        in capsys.readouterr().err


def test_vfpga_random_takes_the_same_seed_range():
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "vfpga", "random", "fixed", "-o",
                           "/dev/null", "--seed", "-1"], capture_output=True, text=True)
    assert proc.returncode != 0 and "seeds are integers 0..4294967294, got -1" in proc.stderr


def test_a_closed_pipe_does_not_abort_the_run_and_the_command_exits_0_quietly(tmp_path):
    """`evohw evolve ... | head -1`: the reader leaves after the first line; the run goes on
    to its end with every record written, says nothing of the pipe, and exits 0 (it used to
    exit 1 at the next line, with only config.json and part of log.bin)."""
    out = tmp_path / "run"
    proc = subprocess.run(
        ["bash", "-c", f'"{sys.executable}" -m evohw.host.cli evolve --engine fast --seed 7 '
                       f'--out "{out}" | head -1; echo "status ${{PIPESTATUS[0]}}" >&2'],
        capture_output=True, text=True, timeout=120)
    assert proc.stdout.startswith("run directory:"), proc.stdout
    assert proc.stderr.strip() == "status 0", proc.stderr
    record = RunRecord.open(out)
    _, whole, rows = run_fast(CH9, 7)
    assert record.summary()["generations"] == whole["generations"] \
        and "interrupted" not in record.summary()
    assert len(record.read_log()) == whole["generations"] + 1
    assert read_replay(record) == rows
    for name in ("best.chrom", "units.npy", "evolution.png", "replay.png"):
        assert record.path(name).exists(), name
