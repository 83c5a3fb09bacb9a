"""Run records: directories, logs, atomic JSON and clear errors for damaged files."""

import json

import pytest

from host.runs import RunFileError, RunRecord


def test_a_run_records_config_seed_versions_and_log(tmp_path):
    run = RunRecord.create("demo", {"generations": 3}, seed=7, out=tmp_path / "r")
    for g in range(3):
        run.log({"generation": g, "fitness": g * 10})
    run.finish({"best": 20})
    again = RunRecord.open(tmp_path / "r")
    assert again.config["seed"] == 7 and again.config["config"] == {"generations": 3}
    assert again.config["versions"]["numpy"]
    assert [e["fitness"] for e in again.read_log()] == [0, 10, 20]
    assert again.summary() == {"best": 20}


def test_an_existing_run_is_not_overwritten(tmp_path):
    RunRecord.create("demo", {}, seed=1, out=tmp_path / "r")
    with pytest.raises(FileExistsError, match="already holds a run"):
        RunRecord.create("demo", {}, seed=1, out=tmp_path / "r")


def test_truncated_and_corrupt_logs_are_named(tmp_path):
    run = RunRecord.create("demo", {}, seed=1, out=tmp_path / "r")
    run.log({"generation": 0})
    with open(run.path("log.jsonl"), "a") as f:
        f.write('{"generation": 1')
    with pytest.raises(RunFileError, match="line 2 is truncated"):
        run.read_log()
    run.path("log.jsonl").write_text('{"generation": 0}\n{oops}\n')
    with pytest.raises(RunFileError, match="line 2 is corrupt"):
        run.read_log()


def test_corrupt_config_is_refused(tmp_path):
    (tmp_path / "r").mkdir()
    (tmp_path / "r" / "config.json").write_text('{"kind": ')
    with pytest.raises(RunFileError, match="corrupt JSON"):
        RunRecord.open(tmp_path / "r")
    (tmp_path / "r" / "config.json").write_text(json.dumps([1, 2]))
    with pytest.raises(RunFileError, match="not a run configuration"):
        RunRecord.open(tmp_path / "r")


def test_truncate_log_keeps_a_prefix(tmp_path):
    run = RunRecord.create("demo", {}, seed=1, out=tmp_path / "r")
    for g in range(5):
        run.log({"g": g})
    run.truncate_log(2)
    assert run.read_log() == [{"g": 0}, {"g": 1}]
    with pytest.raises(RunFileError, match="cannot keep 9"):
        run.truncate_log(9)
