"""Cocotb tier of the board: the board's logic driven on its UART pins (every command of thesis
Table 8-4, every report of Table 8-5, malformed input while an evolution runs, the UART at
several divisors), each result checked against the models."""

import asyncio
import json

import pytest

from evohw.hdl.designs import DESIGNS
from evohw.host.access.model import ModelAccess
from evohw.host.control.program import ControlProgram, comparable
from evohw.host.records.outcome import replay_rows
from evohw.params.board import BoardSpec
from evohw.params.ga import state_from_seed
from evohw.sim.beam.model import decode_sensor_word
from evohw.sim.toolchain.cocotb_runner import run_bench
from evohw.sim.vfpga.codec import int_to_bits

pytestmark = pytest.mark.cocotb
SPEC = BoardSpec().system_spec()
SEED = 3


def _model(max_generations, target_ms=None):
    program = ControlProgram(ModelAccess(SPEC), SPEC, seed=SEED, target_ms=target_ms,
                             max_generations=max_generations)
    asyncio.run(program.evolve())
    return program


def _bench(tmp_path, testcase, spec=None, **config):
    spec = BoardSpec() if spec is None else spec
    out = tmp_path / f"{testcase}.json"
    run_bench(DESIGNS["board_core"], spec, bench_module="tests.testbenches.board",
              testcase=testcase,
              config=dict(out=str(out), divisor=spec.divisor, timeout=spec.timeout,
                          seed_state=state_from_seed(SEED), **config))
    result = json.loads(out.read_text())
    result["reports"] = [tuple(r) for r in result["reports"]]      # (name, fields)
    return result


def _fitness_reports(result):
    return [f for name, f in result["reports"] if name == "fitness"]


def _as_entry(f):
    return dict(generation=f["generation"], fitness=f["fitness"], accepted=bool(f["accepted"]),
                best=f["best"], rate=f["rate"] or None)


def _check_log(reports, program):
    """Every fitness report is the model's entry of its generation, and every generation of
    the run was reported (report every generation)."""
    model = {e["generation"]: e for e in comparable(program.log)}
    got = [_as_entry(f) for f in reports]
    assert all(e == model[e["generation"]] for e in got)
    assert sorted({e["generation"] for e in got}) == sorted(model)


def test_every_command_and_report(tmp_path):
    # A target the model reaches after about 150 generations: the last offspring is then the
    # best, so the board can replay it.
    target = _model(150).best
    program = _model(None, target_ms=target)
    result = _bench(tmp_path, "every_command_and_report", target_ms=target)
    reports = result["reports"]
    names = [name for name, _ in reports]
    assert names[0] == "test" and reports[0][1] == dict(framing_errors=0, bad_packets=0,
                                                        features=1, echo=b"evohw".hex())
    assert names[1] == "io"
    assert ("test", dict(framing_errors=0, bad_packets=0, features=1,
                         echo=b"\xc4\xa4".hex())) in reports
    assert result["paused_leds"] >> 4 & 1 == 1                     # LED 4: paused

    first_run = reports[:names.index("finished") + 1]
    _check_log([f for name, f in first_run if name == "fitness"], program)
    finished = result["finished"]
    assert finished["generation"] == program.log[-1]["generation"]
    assert finished["best"] == program.best == target and finished["flags"] == 3
    assert finished["cycles"] > sum(e["fitness"] for e in program.log)

    chromosome = next(f for name, f in reports if name == "chromosome")
    bits = int_to_bits(chromosome["bits"], 384)[:SPEC.unit_length]
    assert bits.tolist() == program.shadow[0].parent.tolist()

    rows = replay_rows(SPEC, [bits])
    frames = [f for name, f in reports if name == "beam"]
    assert [f["ms"] for f in frames[:41]] == list(range(41))       # period 1 up to 40 ms
    later = [f["ms"] for f in frames[41:]]
    assert later and all(ms % 7 == 0 for ms in later[:-1])         # period 7 until "off"
    for f in frames:
        row = rows[f["ms"]]
        assert (f["x"], f["v"], f["b"], f["motor"], f["done"]) == \
            (row["x"], row["v"], row["b"], row["motor"], row["done"])
        assert decode_sensor_word(f["state"]) == (row["ball"], row["speed"], row["beam"])

    stopped = result["stopped"]
    assert stopped["flags"] & 1 == 0 and stopped["generation"] >= 1   # stopped, not reached
    assert result["leds"] >> 2 & 1 == 0                               # reset: not finished


def test_malformed_input_is_discarded_and_counted_while_the_evolution_runs(tmp_path):
    program = _model(300)
    result = _bench(tmp_path, "malformed_input_while_evolving", target_ms=300_000,
                    max_generations=300)
    counters = result["counters"]
    assert counters["bad_packets"] == 5 and counters["framing_errors"] == 2
    _check_log(_fitness_reports(result), program)
    assert result["finished"]["generation"] == 300
    assert result["finished"]["best"] == program.best
    # The split packet and the three sent back to back were all answered.
    assert len(_fitness_reports(result)) == 301 + 1
    tests = [f["echo"] for name, f in result["reports"] if name == "test"]
    assert tests == [b"split".hex(), b"x".hex(), b"end".hex()]
    assert [name for name, _ in result["reports"]].count("io") == 1


# Slow-marked: each divisor is a board build of its own, and amaranth.sim runs the UART at
# divisors 4, 5, 8 and 17 and its framing errors in the default suite
# (tests/test_board_amaranth.py); the default board's UART is driven by every test above.
@pytest.mark.slow
@pytest.mark.parametrize("divisor", [7])
def test_the_uart_at_other_divisors(tmp_path, divisor):
    spec = BoardSpec(divisor=divisor, timeout=64 * divisor)
    result = _bench(tmp_path, "uart_at_this_divisor", spec=spec)
    assert result["first"] == dict(framing_errors=0, bad_packets=0, features=1,
                                   echo=bytes(range(16)).hex())
    assert result["second"] == dict(framing_errors=1, bad_packets=0, features=1,
                                    echo=b"again".hex())
