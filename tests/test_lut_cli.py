"""`evohw lut`: run records, JSON summary, plots and clear errors."""

import json

import numpy as np
import pytest

from evohw.host.cli import main
from evohw.host.records.record import RunRecord

PNG = b"\x89PNG\r\n\x1a\n"


def test_beam_runs_write_records_plots_and_a_json_summary(tmp_path, capsys):
    out = tmp_path / "set"
    argv = ["lut", "--plant", "beam", "--speeds", "3", "--pulse-ms", "8", "--seed", "4",
            "--runs", "2", "--generations", "3", "--population", "8", "--out", str(out), "--json"]
    assert main(argv) == 0
    final = json.loads(capsys.readouterr().out)
    assert {"generations", "best_fitness_s", "success", "wall_s"} <= set(final)
    assert final["speeds"] == 3 and final["pulse_ms"] == 8 and final["spread"] == 12
    assert [r["seed"] for r in final["runs"]] == [4, 5]
    assert final["best_fitness_s"] == max(r["best_fitness_s"] for r in final["runs"])
    assert final["max_fitness_s"] == 420 and final["best_possible_s"] < 420
    assert RunRecord.open(out).summary() == final
    for seed in (4, 5):
        run = RunRecord.open(out / f"s{seed}")
        assert run.config["seed"] == seed and run.config["config"]["task"]["speeds"] == 3
        log = run.read_log()
        assert [e["generation"] for e in log] == list(range(run.summary()["generations"] + 1))
        table = np.load(run.path("best_table.npy"))
        assert table.shape == (19, 10, 3) and table.tolist() == run.summary()["best_table"]
        for name in ("table.png", "motion.png"):
            assert run.path(name).read_bytes()[:8] == PNG
    assert (out / "fitness.png").read_bytes()[:8] == PNG


def test_pendulum_run_with_text_output(tmp_path, capsys):
    out = tmp_path / "p"
    assert main(["lut", "--plant", "pendulum", "--angles", "12", "--seed", "1",
                 "--generations", "2", "--population", "12", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "seed 1: not solved after 2 generations" in text
    summary = RunRecord.open(out).summary()
    assert summary["angles"] == 12 and len(summary["runs"][0]["best_per_start_s"]) == 8
    assert (out / "s1" / "table.png").read_bytes()[:8] == PNG


def test_the_same_seed_gives_the_same_run(tmp_path, capsys):
    argv = ["lut", "--plant", "beam", "--seed", "9", "--generations", "4", "--population", "8",
            "--no-plots", "--json"]
    main(argv + ["--out", str(tmp_path / "a")])
    a = json.loads(capsys.readouterr().out)
    main(argv + ["--out", str(tmp_path / "b")])
    b = json.loads(capsys.readouterr().out)
    assert a["runs"][0]["best_per_start_s"] == b["runs"][0]["best_per_start_s"]
    assert not list((tmp_path / "a" / "s9").glob("*.png"))


def test_the_hardware_start_evolves_on_the_ch9_fitness(tmp_path, capsys):
    assert main(["lut", "--plant", "beam", "--start", "hardware", "--pulse-ms", "8", "--seed",
                 "1", "--generations", "2", "--population", "8", "--no-plots", "--json",
                 "--out", str(tmp_path / "hw")]) == 0
    final = json.loads(capsys.readouterr().out)
    assert final["start"] == "hardware" and final["max_fitness_s"] == 300.0
    assert "spread" not in final
    assert len(final["runs"][0]["best_per_start_s"]) == 1
    assert main(["lut", "--plant", "beam", "--start", "hardware", "--spread", "6", "--seed", "1",
                 "--out", str(tmp_path / "x")]) == 1
    assert "--spread does not apply to --start hardware" in capsys.readouterr().err


def test_options_of_the_other_plant_are_refused(tmp_path, capsys):
    assert main(["lut", "--plant", "pendulum", "--speeds", "3", "--seed", "1",
                 "--out", str(tmp_path / "x")]) == 1
    assert "--speeds does not apply to --plant pendulum" in capsys.readouterr().err
    assert main(["lut", "--plant", "beam", "--angles", "12", "--seed", "1",
                 "--out", str(tmp_path / "y")]) == 1
    assert "--angles does not apply to --plant beam" in capsys.readouterr().err


@pytest.mark.parametrize("argv,needle", [
    (["lut", "--plant", "beam", "--speeds", "4", "--seed", "1"], "invalid choice: 4"),
    (["lut", "--plant", "beam"], "the following arguments are required: --seed"),
    (["lut", "--plant", "robot", "--seed", "1"], "invalid choice: 'robot'"),
    (["lut", "--plant", "beam", "--pulse-ms", "2", "--seed", "1"], "invalid choice: 2"),
])
def test_bad_command_lines_exit_2_with_a_clear_message(argv, needle, capsys):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert needle in capsys.readouterr().err


def test_a_population_too_small_for_the_mutants_is_refused(tmp_path, capsys):
    assert main(["lut", "--plant", "pendulum", "--seed", "1", "--population", "8",
                 "--out", str(tmp_path / "z")]) == 1
    assert "mutants must be in 0 ... population/2 (4), got 5" in capsys.readouterr().err
