"""The board's bitstream from the pip-installed toolchain: the default board's build with its
clock's margin (the bitstream tier, `make test-bitstream`, which CI runs; about 7 minutes) and
every board's (slow: half an hour; make test PYTEST_ARGS='-m slow')."""

import json
import subprocess
import sys

import pytest


@pytest.mark.slow
@pytest.mark.parametrize("board,device", [("ulx3s", "85F"), ("ecpix5", "85F"),
                                          ("orangecrab", "25F"), ("colorlight-5a-75b", "25F")])
def test_evohw_bitstream_builds_each_board_with_timing_met(board, device):
    from evohw.hdl.board.targets import get_target
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "bitstream", "--board", board,
                           "--device", device, "--json"], capture_output=True, text=True,
                          timeout=3600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result["board"] == board and result["device"] == device
    assert result["fmax_mhz"] >= result["target_mhz"] == get_target(board).core_hz / 1e6
    path = result["critical_path"]                  # the path that sets the clock
    assert abs(path["ns"] - 1000 / result["fmax_mhz"]) < 0.1 and path["logic_levels"] > 0
    used, total = result["utilisation"]["TRELLIS_COMB"]
    assert 5_000 < used < total
    with open(result["path"], "rb") as f:
        assert len(f.read()) > 100_000


@pytest.mark.bitstream
def test_make_bitstream_builds_the_default_board_with_its_clocks_margin(tmp_path):
    """What `make bitstream` builds on a fresh clone (the ULX3S 85F, the two-stage incremental
    board, placer seed 1) meets its 25 MHz with the margin the records promise for the worst
    of five seeds: a change that eats into the margin fails here before a user's build does."""
    from evohw.host.lab.results import REQUIRED_MARGIN
    from evohw.params.board import CLOCK_HZ
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "bitstream", "--json"],
                          capture_output=True, text=True, timeout=3600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert (result["board"], result["device"], result["seed"]) == ("ulx3s", "85F", 1)
    assert result["target_mhz"] == CLOCK_HZ / 1e6
    path = result["critical_path"]
    assert result["fmax_mhz"] >= (1 + REQUIRED_MARGIN) * result["target_mhz"], (
        f"{result['fmax_mhz']:.2f} MHz is less than {100 * REQUIRED_MARGIN:.0f} % over "
        f"{result['target_mhz']:g} MHz; critical path {path}")
    with open(result["path"], "rb") as f:
        assert len(f.read()) > 100_000


@pytest.mark.parametrize("seed", [0, -1, 2**31, True, "3"])
def test_a_bad_placer_seed_is_refused_before_anything_is_built(seed, tmp_path):
    from evohw.sim.toolchain.bitstream import build_bitstream
    with pytest.raises(ValueError, match="the placer seed must be an integer in 1..2"):
        build_bitstream("85F", build_dir=tmp_path, seed=seed)
    assert not any(tmp_path.iterdir())
