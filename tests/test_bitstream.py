"""The board's bitstream from the pip-installed toolchain (slow: several minutes; run with
make test PYTEST_ARGS='-m slow')."""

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


@pytest.mark.parametrize("seed", [0, -1, 2**31, True, "3"])
def test_a_bad_placer_seed_is_refused_before_anything_is_built(seed, tmp_path):
    from evohw.sim.toolchain.bitstream import build_bitstream
    with pytest.raises(ValueError, match="the placer seed must be an integer in 1..2"):
        build_bitstream("85F", build_dir=tmp_path, seed=seed)
    assert not any(tmp_path.iterdir())
