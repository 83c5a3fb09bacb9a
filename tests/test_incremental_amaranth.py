# amaranth: UnusedElaboratable=no
"""amaranth.sim tier: the incremental evaluation unit, with a loadable beam simulator and the
RAM-table controller, against the clear model (:mod:`evohw.sim.beam.run_record`): the record
it keeps, the divergence it finds, the state it resumes from, the result and its latency, over
random offspring and the edge cases."""

import numpy as np
import pytest
from amaranth.hdl import Module
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out
from amaranth.sim import Simulator

from evohw.hdl.beam.simulator import BeamSimulator
from evohw.hdl.systems.incremental import BANK_DEPTH, IncrementalEvaluation, connect_incremental
from evohw.hdl.vfpga.ram_table import RamTable
from evohw.params.beam import BeamParams
from evohw.params.sensors import TABLE_SIZE, flat_index
from evohw.sim.beam.model import sensor_fields
from evohw.sim.beam.run_record import evaluate_offspring, record_run


class Harness(wiring.Component):
    """The unit between a loadable beam simulator and a RAM table set from a port (and the
    walk's copy of it)."""

    def __init__(self, params):
        self.params = params
        self.unit = IncrementalEvaluation(params)
        super().__init__({
            "table": In(TABLE_SIZE), "start_reset": In(1), "start_resume": In(1),
            "identical": In(1), "accept": In(1),
            "done": Out(1), "fitness": Out(32), "x": Out(32), "v": Out(32), "b": Out(32),
        })

    def elaborate(self, platform):
        m = Module()
        m.submodules.beam = beam = BeamSimulator(self.params, loadable=True)
        m.submodules.table = table = RamTable()
        m.submodules.walker = walker = RamTable()
        m.submodules.unit = unit = self.unit
        connect_incremental(m, unit, beam, table, walker)
        m.d.comb += [
            table.config.eq(self.table), walker.config.eq(self.table),
            table.state.eq(beam.state), beam.motor.eq(table.motor),
            beam.reset.eq(self.start_reset),
            unit.start_reset.eq(self.start_reset), unit.start_resume.eq(self.start_resume),
            unit.identical.eq(self.identical), unit.accept.eq(self.accept),
            self.done.eq(beam.done & ~unit.busy), self.fitness.eq(beam.fitness),
            self.x.eq(beam.x), self.v.eq(beam.v), self.b.eq(beam.b),
        ]
        return m


def _bits(table):
    return int("".join(str(int(b)) for b in reversed(table)), 2)


def _signed(value):
    return value - (1 << 32) if value >= 1 << 31 else value


class Bench:
    """Drives the harness as the control unit does and reads back what the unit did."""

    def __init__(self, ctx, dut):
        self.ctx, self.dut = ctx, dut

    async def evaluate(self, table, *, resume, identical=False, limit=20_000):
        ctx, dut, unit = self.ctx, self.dut, self.dut.unit
        ctx.set(dut.table, _bits(table))
        ctx.set(dut.identical, int(identical))
        ctx.set(dut.start_resume if resume else dut.start_reset, 1)
        seen = dict(kind=None, load=None, walked=None, walk_clocks=None)
        # clock 0 is the start's; the pulses are read on the clock they happen
        for clocks in range(limit):
            if clocks == 1:
                ctx.set(dut.start_resume, 0)
                ctx.set(dut.start_reset, 0)
            if ctx.get(unit.neutral) or ctx.get(unit.resumed):
                seen["kind"] = "neutral" if ctx.get(unit.neutral) else "resumed"
                seen["walk_clocks"] = clocks
            if ctx.get(unit.resumed):
                seen["load"] = (_signed(ctx.get(unit.load_x)), _signed(ctx.get(unit.load_v)),
                                _signed(ctx.get(unit.load_b)), ctx.get(unit.load_fitness))
            if ctx.get(dut.done) and clocks > 0:
                seen["walked"] = ctx.get(unit.walked)
                seen["clocks"] = clocks
                seen["fitness"] = ctx.get(dut.fitness)
                seen["final"] = (_signed(ctx.get(dut.x)), _signed(ctx.get(dut.v)),
                                 _signed(ctx.get(dut.b)))
                return seen
            await ctx.tick()
        raise AssertionError(f"no done within {limit} clocks")

    async def accept(self):
        self.ctx.set(self.dut.accept, 1)
        await self.ctx.tick()
        self.ctx.set(self.dut.accept, 0)

    def parent_record(self):
        unit = self.dut.unit
        bank, n = self.ctx.get(unit.parent_bank), self.ctx.get(unit.parent_cells)
        rows = []
        for i in range(n):
            e = self.ctx.get(unit.record.data[bank * BANK_DEPTH + i])
            rows.append((e.word.as_bits(), e.step, e.x, e.v, e.b, e.motor))
        return rows


def _model_rows(run):
    return [(v.word, v.step, v.x, v.v, v.b, v.motor) for v in run.visits]


def _run(params, script):
    dut = Harness(params)
    sim = Simulator(dut)
    sim.add_clock(1e-6)

    async def bench(ctx):
        await script(Bench(ctx, dut))

    sim.add_testbench(bench)
    sim.run()


def _check(got, model_eval, parent_run):
    run = model_eval.run
    assert got["fitness"] == run.fitness
    assert got["final"] == (run.final.x, run.final.v, run.final.b)
    if model_eval.kind == "identical":
        assert got["kind"] == "neutral" and got["walk_clocks"] == 0 and got["clocks"] == 1
    elif model_eval.kind == "neutral":
        assert got["kind"] == "neutral"
        assert got["walked"] == len(parent_run.visits)
        assert got["walk_clocks"] == len(parent_run.visits) + 4
    else:
        n = model_eval.divergence
        visit = parent_run.visits[n]
        assert got["kind"] == "resumed", (got, n)
        assert got["walked"] == n + 1
        assert got["walk_clocks"] == n + 5
        assert got["load"] == (visit.x, visit.v, visit.b, visit.step)


PARAMS = BeamParams().with_(max_fitness=1_500)


@pytest.mark.parametrize("seed", [1, 2])
def test_random_offspring_match_the_model(seed):
    rng = np.random.default_rng(seed)
    parent = rng.integers(0, 2, TABLE_SIZE)
    kinds = []

    async def script(b):
        nonlocal parent
        got = await b.evaluate(parent, resume=False)
        run = record_run(parent, PARAMS)
        assert got["fitness"] == run.fitness
        await b.accept()
        assert b.parent_record() == _model_rows(run)
        for _ in range(24):
            child = parent.copy()
            visited = [_cell_of(v, PARAMS) for v in run.visits]
            n_flips = int(rng.integers(0, 3))
            for _ in range(n_flips):               # cells the parent visited, or any cell
                cell = int(rng.choice(visited)) if rng.random() < 0.5 \
                    else int(rng.integers(TABLE_SIZE))
                child[cell] ^= 1
            ev = evaluate_offspring(run, parent, child, PARAMS)
            got = await b.evaluate(child, resume=True, identical=ev.kind == "identical")
            _check(got, ev, run)
            kinds.append(ev.kind)
            # the resumed run equals a run from reset
            assert ev.run.fitness == record_run(child, PARAMS).fitness
            if got["fitness"] >= run.fitness:
                await b.accept()
                parent, run = child, ev.run
                assert b.parent_record() == _model_rows(run)

    _run(PARAMS, script)
    assert {"identical", "neutral", "resumed"} <= set(kinds), kinds


def _parent_and_run(seed, params):
    parent = np.random.default_rng(seed).integers(0, 2, TABLE_SIZE)
    return parent, record_run(parent, params)


def _cell_of(visit, params):
    ball, speed, beam = sensor_fields(visit.state, params)
    return flat_index(ball, beam, speed)


def _edge(params, parent, child):
    run = record_run(parent, params)
    ev = evaluate_offspring(run, parent, child, params)

    async def script(b):
        await b.evaluate(parent, resume=False)
        await b.accept()
        got = await b.evaluate(child, resume=True, identical=ev.kind == "identical")
        _check(got, ev, run)

    _run(params, script)
    return run, ev


def test_a_divergence_at_step_0():
    parent, run = _parent_and_run(3, PARAMS)
    child = parent.copy()
    child[_cell_of(run.visits[0], PARAMS)] ^= 1
    _, ev = _edge(PARAMS, parent, child)
    assert ev.kind == "resumed" and ev.divergence == 0 and ev.run.visits[0].step == 0


def test_a_change_in_cells_the_parent_never_visited_is_neutral():
    parent, run = _parent_and_run(4, PARAMS)
    visited = {_cell_of(v, PARAMS) for v in run.visits}
    child = parent.copy()
    for cell in [c for c in range(TABLE_SIZE) if c not in visited][:40]:
        child[cell] ^= 1
    _, ev = _edge(PARAMS, parent, child)
    assert ev.kind == "neutral"


def test_the_last_cell_entered_before_an_end_stop():
    parent, run = _parent_and_run(5, PARAMS)
    assert run.fitness < PARAMS.max_fitness                   # it ends at an end-stop
    child = parent.copy()
    child[_cell_of(run.visits[-1], PARAMS)] ^= 1
    _, ev = _edge(PARAMS, parent, child)
    assert ev.kind == "resumed" and ev.divergence == len(run.visits) - 1


def test_the_fitness_cap_reached_by_the_parent():
    params = BeamParams().with_(max_fitness=300)
    seed = next(s for s in range(100) if _parent_and_run(s, params)[1].fitness == 300)
    parent, run = _parent_and_run(seed, params)
    child = parent.copy()
    child[_cell_of(run.visits[-1], params)] ^= 1               # the last cell it entered
    _, ev = _edge(params, parent, child)
    assert ev.kind == "resumed"
    _, ev = _edge(params, parent, parent.copy())               # the same table: capped too
    assert ev.kind == "identical" and ev.run.fitness == 300


def test_an_end_stop_at_the_resumed_step():
    # an offspring whose first step from the divergence ends the run
    for seed in range(60):
        parent, run = _parent_and_run(seed, PARAMS)
        for visit in run.visits:
            child = parent.copy()
            child[_cell_of(visit, PARAMS)] ^= 1
            ev = evaluate_offspring(run, parent, child, PARAMS)
            if ev.kind == "resumed" and ev.simulated == 1 \
                    and not PARAMS.stop_left <= ev.run.final.x <= PARAMS.stop_right:
                _edge(PARAMS, parent, child)
                return
    pytest.fail("no offspring among 60 parents ends at the step it resumes at")


def test_resume_before_any_parent_runs_from_reset():
    parent, run = _parent_and_run(6, PARAMS)

    async def script(b):
        got = await b.evaluate(parent, resume=True)
        assert got["fitness"] == run.fitness
        await b.accept()
        assert b.parent_record() == _model_rows(run)

    _run(PARAMS, script)
