"""Inputs that could exhaust the machine are bounded, and wrong ones are named, briefly: seed
ranges against a maximum number of runs before anything is allocated, summaries of the wrong
shape like corrupt ones, a board's network port, a huge bad line of a chromosome file. (The
viewer's refusals are in test_view.py.)"""

import json
import resource
import subprocess
import sys

import pytest

from evohw.host.cli import main
from evohw.host.commands.options import MAX_RUNS
from evohw.host.lab.sweeps.sweep import make_sweep, parse_seeds


def _evohw(*argv, memory_mb=None):
    """The command line in a child process (with an address-space limit: a command that
    allocates its seeds first fails with MemoryError instead of swapping)."""
    def limit():
        size = memory_mb * 2**20
        resource.setrlimit(resource.RLIMIT_AS, (size, size))
    return subprocess.run([sys.executable, "-m", "evohw.host.cli", *argv], capture_output=True,
                          text=True, timeout=120, preexec_fn=limit if memory_mb else None)


@pytest.mark.parametrize("argv,needle", [
    (["sweep", "--seeds", "1..100000000", "--variant", "base"],
     "seeds '1..100000000': 100,000,000 seeds; a sweep has at most 100,000 runs (MAX_RUNS)"),
    (["sweep", "--seeds", "0..4294967294", "--variant", "base"], "4,294,967,295 seeds"),
    (["experiment", "ch9", "--runs", "100000000"],
     "argument --runs: expected 1 to 100,000 runs (MAX_RUNS), got 100000000"),
    (["lut", "--plant", "beam", "--seed", "1", "--runs", "100000000"],
     "--seed 1 with 100,000,000 runs: at most 100,000 runs"),
])
def test_seed_ranges_are_bounded_before_anything_is_allocated(tmp_path, argv, needle):
    """`--seeds 1..100000000` used to list every seed first (6.8 GB)."""
    proc = _evohw(*argv, "--out", str(tmp_path / "out"), memory_mb=2048)
    assert proc.returncode in (1, 2) and needle in proc.stderr, proc.stderr[-2000:]
    assert not (tmp_path / "out").exists()


def test_the_run_bound_counts_distinct_seeds_and_variants():
    assert len(parse_seeds(f"1..{MAX_RUNS},1..{MAX_RUNS}")) == MAX_RUNS      # overlaps once
    with pytest.raises(ValueError, match="100,001 seeds"):
        parse_seeds(f"0..{MAX_RUNS}")
    with pytest.raises(ValueError, match=r"2 variants x 60,000 seeds are 120,000 runs"):
        make_sweep({"a": {}, "b": {}}, "1..60000")


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "run"
    assert main(["evolve", "--engine", "fast", "--seed", "2", "--generations", "50",
                 "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize("summary,problem", [
    ([1, 2], "a JSON object expected, found a list"),
    ("text", "a JSON object expected, found a string"),
    (None, "a JSON object expected, found null"),
    ({}, "no 'generations'"),
    ({"interrupted": True}, "no 'generations'"),
    ({"generations": 50, "best_fitness_ms": "x" * 1000, "success": True},
     "'best_fitness_ms' is \"xxxx"),
    ({"generations": 50, "best_fitness_ms": 3, "success": 1}, "'success' is 1, not true or "
                                                              "false"),
])
def test_a_summary_of_the_wrong_shape_is_named_like_a_corrupt_one(finished_run, capsys,
                                                                   summary, problem):
    """It used to be a traceback: AttributeError in evohw plot, KeyError in --resume."""
    path = finished_run / "summary.json"
    good = path.read_bytes()
    try:
        path.write_text(json.dumps(summary))
        for argv in (["plot", str(finished_run)], ["evolve", "--resume", str(finished_run)]):
            capsys.readouterr()
            assert main(argv) == 1
            err = capsys.readouterr().err
            assert f"error: {path}: not a run summary ({problem}" in err, err
            assert len(err) < 400
        assert path.read_text() == json.dumps(summary)            # nothing was changed
        path.write_text('{"generations": ')                       # and a corrupt one: the same
        assert main(["plot", str(finished_run)]) == 1
        assert f"error: {path}: corrupt JSON" in capsys.readouterr().err
    finally:
        path.write_bytes(good)


@pytest.mark.parametrize("url,needle", [
    ("socket://127.0.0.1:99999", "--port socket://127.0.0.1:99999: the port number must be "
                                 "1..65535, got 99999"),
    ("socket://127.0.0.1:0", "the port number must be 1..65535, got 0"),
    ("socket://127.0.0.1", "--port socket://127.0.0.1: no port number (socket://HOST:PORT)"),
    ("socket://:4000", "no host name"),
])
def test_a_bad_network_port_is_named_before_a_run_directory_is_made(tmp_path, url, needle):
    """pyserial's message for it was "'debug|info|warning|error'"."""
    proc = _evohw("board", "--port", url, "--seed", "1", "--out", str(tmp_path / "run"))
    assert proc.returncode == 1 and needle in proc.stderr, proc.stderr
    assert "debug|info" not in proc.stderr and not (tmp_path / "run").exists()


@pytest.mark.parametrize("seed", ["-1", "4294967295", "99999999999"])
def test_the_board_takes_the_seeds_its_lfsr_holds(tmp_path, seed):
    proc = _evohw("board", "--sim", "--seed", seed, "--out", str(tmp_path / "run"))
    assert proc.returncode == 2
    assert f"argument --seed: seeds are integers 0..4294967294, got {seed}" in proc.stderr
    assert not (tmp_path / "run").exists()


def test_a_huge_bad_line_of_a_chromosome_file_is_cut_in_the_message(tmp_path, capsys):
    good = tmp_path / "good.chrom"
    assert main(["vfpga", "random", "fixed", "-o", str(good), "--seed", "4"]) == 0
    lines = good.read_text().splitlines()
    bad = tmp_path / "bad.chrom"
    bad.write_text("\n".join(lines[:3] + ["z" * 100_000] + lines[3:]) + "\n")
    capsys.readouterr()
    assert main(["vfpga", "show", str(bad)]) == 1
    err = capsys.readouterr().err
    assert f"{bad} line 4: expected 'part K HEX', got 'zzz" in err
    assert len(err) < 500 and "(cut to 300 of its 100,1" in err
