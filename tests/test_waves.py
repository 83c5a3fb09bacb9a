"""``evohw evolve --waves``: the rtl and verilator engines write the signals of a window of
generations to ``waves.vcd``, and the file holds what the run did.

The check is differential: every fitness the log records for a generation in the window is the
``fitness`` value the waveform shows when ``done`` rises in that generation's evaluation."""

import pytest

from evohw.host.cli import main
from evohw.host.records.record import WAVES, RunRecord
from evohw.sim.toolchain.simulators import have_simulator

pytestmark = pytest.mark.skipif(not have_simulator("verilator"), reason="Verilator not installed")


def _read_vcd(path, names):
    """{name: [(time, value), ...]} of the signals ``names`` (their first declaration), and the
    last time stamp. A small reader of the VCD subset both writers emit (Verilator's names such
    as ``$1`` are more than a general VCD reader accepts)."""
    ids, changes, now = {}, {n: [] for n in names}, 0
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                now = int(line[1:])
                continue
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "$var":
                code, name = parts[3], parts[4]
                if name in names and name not in ids.values():
                    ids[code] = name
            elif parts[0][0] in "bB" and len(parts) == 2:
                if parts[1] in ids and set(parts[0][1:]) <= {"0", "1"}:
                    changes[ids[parts[1]]].append((now, int(parts[0][1:], 2)))
            elif parts[0][0] in "01" and len(parts) == 1:
                if parts[0][1:] in ids:
                    changes[ids[parts[0][1:]]].append((now, int(parts[0][0])))
    return changes, now


def _fitness_at_done(changes):
    """The fitness shown at each rising edge of ``done``."""
    fitness, out = changes["fitness"], []
    for i, (t, value) in enumerate(changes["done"]):
        if value == 1 and i > 0 and changes["done"][i - 1][1] != 1:    # the first value is
            # the state the dump opened in, not an edge
            shown = [v for tf, v in fitness if tf <= t]
            out.append(shown[-1] if shown else 0)
    return out


@pytest.mark.parametrize("engine", ["verilator", "rtl"])
def test_waves_hold_the_window_generations(tmp_path, engine):
    out = tmp_path / "run"
    # seed 4: the window's generations do not all score the same
    assert main(["evolve", "--engine", engine, "--seed", "4", "--generations", "6",
                 "--no-replay", "--waves", "--waves-window", "1:4", "--out", str(out)]) == 0
    log = RunRecord.open(out).read_log()
    window = [e["fitness"] for e in log if 1 <= e["generation"] <= 4]
    assert len(set(window)) > 1
    changes, _ = _read_vcd(out / WAVES, {"done", "fitness"})
    assert _fitness_at_done(changes) == window


def test_waves_stop_at_the_clock_limit(tmp_path):
    out = tmp_path / "run"
    assert main(["evolve", "--engine", "verilator", "--seed", "3", "--generations", "3",
                 "--no-replay", "--waves", "--waves-window", "0:3", "--waves-max-clocks", "300",
                 "--out", str(out)]) == 0
    changes, last = _read_vcd(out / WAVES, {"clk"})
    rising = [t for t, v in changes["clk"] if v == 1]
    assert len(rising) == 300 and last - changes["clk"][0][0] <= 2 * 300


@pytest.mark.parametrize("argv, message", [
    (["--engine", "fast", "--waves"], "--waves: applies to --engine rtl and verilator, not to "
                                      "--engine fast"),
    (["--engine", "verilator", "--waves-window", "1:2"], "give --waves too"),
])
def test_waves_options_checked(tmp_path, capsys, argv, message):
    assert main(["evolve", "--seed", "1", "--out", str(tmp_path / "run"), *argv]) == 1
    assert message in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("window", ["3:1", "a", "-1:2"])
def test_waves_window_must_be_generations(tmp_path, capsys, window):
    with pytest.raises(SystemExit):
        main(["evolve", "--seed", "1", "--engine", "verilator", "--waves", "--waves-window",
              window, "--out", str(tmp_path / "run")])
    assert "--waves-window" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()
