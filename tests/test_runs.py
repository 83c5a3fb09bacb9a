"""Run records: directories, logs, atomic JSON and clear errors for damaged files."""

import json
import subprocess
import sys

import numpy as np
import pytest

from evohw.host.cli import main
from evohw.host.records.columns import ColumnRows, entries_to_columns
from evohw.host.records.record import LOG, REPLAY, RunFileError, RunRecord, read_replay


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


def test_out_into_a_users_folder_is_refused_naming_its_files_and_nothing_is_touched(tmp_path):
    """`--out` into a non-empty folder that is not a run: the run used to overwrite the user's
    summary.json and append to their log.bin."""
    folder = tmp_path / "mine"
    folder.mkdir()
    files = {"summary.json": b'{"my": "notes"}', "log.bin": b"my own bytes", "a.txt": b"x"}
    for name, data in files.items():
        (folder / name).write_bytes(data)
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "evolve", "--engine", "fast",
                           "--seed", "2", "--generations", "20", "--out", str(folder)],
                          capture_output=True, text=True)
    assert proc.returncode == 1
    assert f"{folder}: a folder that is not a run and not empty (it holds a.txt, log.bin, " \
           f"summary.json)" in proc.stderr
    assert sorted(p.name for p in folder.iterdir()) == sorted(files)
    assert all((folder / name).read_bytes() == data for name, data in files.items())
    with pytest.raises(FileExistsError, match="is not a folder"):
        RunRecord.create("demo", {}, seed=1, out=folder / "a.txt")
    for command in (["sweep", "--seeds", "1", "--set", "target_ms=20000", "--variant", "base"],
                    ["experiment", "ch9", "--runs", "1"]):
        proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", *command, "--out",
                               str(folder)], capture_output=True, text=True)
        assert proc.returncode == 1 and "not empty (it holds a.txt, log.bin" in proc.stderr, \
            proc.stderr
    assert sorted(p.name for p in folder.iterdir()) == sorted(files)
    RunRecord.create("demo", {}, seed=1, out=tmp_path / "empty")      # new or empty: fine
    (tmp_path / "empty2").mkdir()
    RunRecord.create("demo", {}, seed=1, out=tmp_path / "empty2")


def test_an_export_does_not_overwrite_the_runs_own_files(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["evolve", "--engine", "fast", "--seed", "2", "--generations", "20",
                 "--no-replay", "--out", str(out)]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    (tmp_path / "link.csv").symlink_to(out / "summary.json")
    for target in (out / "config.json", out / LOG, tmp_path / "link.csv"):
        capsys.readouterr()
        assert main(["plot", str(out), "--csv", str(target)]) == 1
        assert f"--csv {target}: that is a file of the run directory" in capsys.readouterr().err
    assert main(["view", str(out), "--html", str(out / "summary.json")]) == 1
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert main(["plot", str(out), "--csv", str(out / "log.csv")]) == 0    # a new file: fine
    assert (out / "log.csv").read_text().startswith("generation,")


def test_truncated_and_corrupt_logs_are_named(tmp_path):
    run = RunRecord.create("demo", {}, seed=1, out=tmp_path / "r")
    run.log({"generation": 0, "fitness": 5})
    run.flush_log()
    whole = run.path(LOG).read_bytes()
    run.log({"generation": 1, "fitness": 7})
    run.flush_log()
    data = run.path(LOG).read_bytes()
    run.path(LOG).write_bytes(data[:-3])                   # the second chunk cut short
    with pytest.raises(RunFileError, match=f"cut short at byte {len(whole)}.*half-written"):
        run.read_log()
    assert run.read_log(strict=False) == [{"generation": 0, "fitness": 5}]
    damaged = bytearray(data)
    damaged[-2] ^= 0x40                                    # a bit flipped in the second chunk
    run.path(LOG).write_bytes(bytes(damaged))
    with pytest.raises(RunFileError, match=f"chunk at byte {len(whole)} fails its checksum"):
        run.read_log()
    run.path(LOG).write_bytes(b"{}\n")
    with pytest.raises(RunFileError, match="not an evohw column file"):
        run.read_log()


def test_the_log_keeps_types_and_the_old_json_lines_are_read(tmp_path):
    run = RunRecord.create("demo", {}, seed=1, out=tmp_path / "r")
    entries = [dict(generation=0, fitness=3, accepted=True, best=3, rate=None, wall_s=0.5),
               dict(generation=1, fitness=2, accepted=False, best=3, rate=4, wall_s=0.75)]
    run.log_many(entries)
    assert run.read_log() == entries
    columns = run.read_log_columns()
    assert columns["rate"].tolist() == [0, 4] and columns["accepted"].dtype == bool
    four = [dict(generation=0, rate=None), dict(generation=1, rate=[1, 2, 3, 4])]
    other = RunRecord.create("demo", {}, seed=1, out=tmp_path / "ch8")
    other.log_many(four)
    assert other.read_log() == four and other.read_log_columns()["rate"].shape == (2, 4)
    old = RunRecord.create("demo", {}, seed=1, out=tmp_path / "old")
    old.path("log.jsonl").write_text('{"generation": 0}\n{"generation": 1}\n')
    assert old.read_log() == [{"generation": 0}, {"generation": 1}]
    old.path("log.jsonl").write_text('{"generation": 0}\n{oops}\n')
    with pytest.raises(RunFileError, match="line 2 is corrupt"):
        old.read_log()


def test_a_replay_is_compact_and_read_back_exactly(tmp_path):
    run = RunRecord.create("demo", {}, seed=1, out=tmp_path / "r")
    rows = [dict(ms=t, x=-191_520 + 7 * t * t, v=14 * t, b=900_000 - 1250 * (t % 50),
                 ball=t // 30_000, speed=1, beam=9, motor=t % 2, done=int(t == 299_999))
            for t in range(300_000)]
    run.write_replay(rows)
    assert read_replay(run) == rows
    assert run.path(REPLAY).stat().st_size < 2_000_000
    assert read_replay(RunRecord.create("demo", {}, seed=1, out=tmp_path / "none")) is None


def test_rows_made_from_columns_write_the_same_replay(tmp_path):
    """A replay from the compiled model's trace (ColumnRows) is written from its columns, byte
    for byte the file its rows give, whatever the trace's dtypes."""
    rng = np.random.default_rng(11)
    n = 5_000
    trace = dict(ms=np.arange(n, dtype=np.int32), x=rng.integers(-2**31, 2**31, n),
                 v=rng.integers(-500, 500, n).astype(np.int16), motor=rng.random(n) < 0.5,
                 done=np.zeros(n, np.uint8))
    rows = ColumnRows(trace)
    plain = [dict(r) for r in rows]
    assert plain == [dict(ms=int(trace["ms"][k]), x=int(trace["x"][k]), v=int(trace["v"][k]),
                          motor=bool(trace["motor"][k]), done=0) for k in range(n)]
    columns, none0 = entries_to_columns(plain)
    assert none0 == [] and list(columns) == list(rows.columns)
    for name, column in columns.items():
        assert column.dtype == rows.columns[name].dtype and (column == rows.columns[name]).all()
    one = RunRecord.create("demo", {}, seed=1, out=tmp_path / "columns")
    two = RunRecord.create("demo", {}, seed=1, out=tmp_path / "rows")
    one.write_replay(rows)
    two.write_replay(plain)
    assert one.path(REPLAY).read_bytes() == two.path(REPLAY).read_bytes()
    assert read_replay(one) == plain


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


def test_column_chunks_round_trip_every_kind_in_the_narrowest_type():
    from evohw.host.records.columns import _decode, encode_chunk
    rng = np.random.default_rng(7)
    n = 5000
    columns = dict(generation=np.arange(n), fitness=rng.integers(0, 300_000, n),
                   accepted=rng.random(n) < 0.5, big=rng.integers(-2**40, 2**40, n),
                   wall_s=np.round(np.cumsum(rng.random(n)) * 1e-3, 6),
                   ratio=rng.random(n), rate=rng.integers(1, 5, (n, 4)))
    data = encode_chunk(columns)
    header_len = int.from_bytes(data[4:8], "little")
    header = json.loads(data[16:16 + header_len])
    kinds = {name: (kind, code) for name, kind, _, code in header["columns"]}
    assert kinds["generation"] == ("i", "<i1") and kinds["fitness"] == ("r", "<i4")
    assert kinds["wall_s"][0] == "u" and kinds["big"] == ("r", "<i8")
    assert kinds["rate"][1] == "<i1"
    out = _decode(header, data[16 + header_len:])
    assert kinds["ratio"][0] == "f"              # not whole microseconds: kept as float64
    for name, values in columns.items():
        assert np.array_equal(out[name], np.asarray(values, out[name].dtype)), name
