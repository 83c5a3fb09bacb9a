"""amaranth.sim tier of the control unit's parts that the board's lockstep tests reach only
through whole evolutions: the controls' flags (an arrival on the clock of its clear is kept)
and the run's counters (against a count kept here, over random clocks)."""

import numpy as np
import pytest
from amaranth.sim import Simulator

from evohw.hdl.board.pending_controls import CONTROLS, PendingControls
from evohw.hdl.board.run_counters import RunCounters
from evohw.params.board import command

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

SEED = 11


def _simulate(dut, bench):
    sim = Simulator(dut)
    sim.add_clock(1e-6)
    sim.add_testbench(bench)
    sim.run()


def test_a_control_is_a_flag_until_cleared_and_an_arrival_beats_a_clear():
    dut = PendingControls()
    rng = np.random.default_rng(SEED)
    codes = [command(name).code for name in CONTROLS] + [command("get_fitness").code]
    seen = {"kept": 0, "cleared": 0}

    async def bench(ctx):
        model = dict.fromkeys(CONTROLS, 0)
        start_data = 0
        for _ in range(2000):
            valid, code = int(rng.random() < 0.3), int(rng.choice(codes))
            length = int(rng.choice([0, 17]))
            clear = {name: int(rng.random() < 0.3) for name in CONTROLS}
            ctx.set(dut.commands.valid, valid)
            ctx.set(dut.commands.payload.code, code)
            ctx.set(dut.commands.payload.length, length)
            for name in CONTROLS:
                ctx.set(dut.clear[name], clear[name])
            await ctx.tick()
            for name in CONTROLS:
                arrived = valid and code == command(name).code
                if arrived and clear[name]:
                    seen["kept"] += 1
                elif clear[name] and model[name]:
                    seen["cleared"] += 1
                model[name] = 1 if arrived else 0 if clear[name] else model[name]
                assert ctx.get(dut.pending[name]) == model[name], name
            if valid and code == command("start").code:
                start_data = int(length != 0)
            assert ctx.get(dut.start_data) == start_data

    _simulate(dut, bench)
    assert seen["kept"] > 20 and seen["cleared"] > 100       # both cases were reached


@pytest.mark.parametrize("incremental", [True, False])
def test_the_run_counters_count_what_the_finished_report_says(incremental):
    dut = RunCounters(incremental=incremental)
    rng = np.random.default_rng(SEED + incremental)

    async def bench(ctx):
        cycles = steps = neutral = resumed = 0
        late = (0, 0, 0)                 # the incremental pulses, counted a clock late
        for t in range(3000):
            clear = int(rng.random() < 0.01)
            counting, evaluating = int(rng.random() < 0.8), int(rng.random() < 0.7)
            ctx.set(dut.clear, clear)
            ctx.set(dut.counting, counting)
            ctx.set(dut.evaluating, evaluating)
            if incremental:
                pulses = tuple(int(rng.random() < 0.4) for _ in range(3))
                for port, value in zip(("pulse_stepped", "pulse_neutral", "pulse_resumed"),
                                       pulses):
                    ctx.set(getattr(dut, port), value)
                if counting:
                    steps, neutral, resumed = (steps + late[0], neutral + late[1],
                                               resumed + late[2])
                late = tuple(p & evaluating for p in pulses)
            else:
                add, amount = int(rng.random() < 0.1), int(rng.integers(0, 300_000))
                ctx.set(dut.add, add)
                ctx.set(dut.amount, amount)
                steps += amount if add else 0
            cycles += counting
            if clear:
                cycles = steps = neutral = resumed = 0
            await ctx.tick()
            assert (ctx.get(dut.cycles), ctx.get(dut.steps), ctx.get(dut.neutral),
                    ctx.get(dut.resumed)) == (cycles, steps, neutral, resumed), t

    _simulate(dut, bench)
