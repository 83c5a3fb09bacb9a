"""The incremental evaluation unit's testbench, for any simulator: a driver that works the
``incremental_rig`` design (:class:`evohw.hdl.systems.incremental_rig.IncrementalRig`) as the
control unit does, the checks against the clear model (:mod:`evohw.sim.beam.visit_log`), and
the scenarios both tiers run: random offspring and the edge cases.

The driver talks to the rig through a small port adapter (``set``, ``get``, ``settle``,
``tick``): :class:`AmaranthPorts` for amaranth.sim (tests/test_incremental_amaranth.py) and
the cocotb one in tests/testbenches/incremental.py (tests/test_incremental_cocotb.py), so the
generated Verilog is held to exactly the checks the Amaranth description is.
"""

import numpy as np

from evohw.hdl.layouts import beam_state_of
from evohw.hdl.systems.incremental import BANK_DEPTH, RecordEntry
from evohw.params.beam import BeamParams
from evohw.params.sensors import TABLE_SIZE, flat_index
from evohw.sim.beam.model import sensor_fields
from evohw.sim.beam.visit_log import evaluate_offspring, record_run

__all__ = ["PARAMS", "SCENARIOS", "AmaranthPorts", "IncrementalDriver", "check_evaluation",
           "run_scenario"]

#: The scenarios' beam constants: a 1.5 s cap keeps runs short and lets random tables reach it.
PARAMS = BeamParams().with_(max_fitness=1_500)



def table_bits(table):
    """A 570-entry 0/1 table as the rig's ``table`` port value (bit i = cell i)."""
    return int("".join(str(int(b)) for b in reversed(table)), 2)


def unpack_state(value):
    """A :data:`~evohw.hdl.layouts.BeamState` bit vector as (x, v, b)."""
    return beam_state_of(value)


def unpack_entry(value):
    """A :data:`RecordEntry` bit vector as (word, step, x, v, b, motor)."""
    entry = RecordEntry.from_bits(value)
    return (entry.word.as_bits(), entry.step, *unpack_state(entry.state.as_bits()), entry.motor)


class AmaranthPorts:
    """The port adapter for an amaranth.sim testbench context. Ports are named as the
    generated Verilog names them: ``load__state`` is the member ``state`` of ``load``; values
    are unsigned (the driver reads a layout's fields from the bits)."""

    def __init__(self, ctx, dut):
        self.ctx, self.dut = ctx, dut

    def _port(self, name):
        port = self.dut
        for part in name.split("__"):
            port = getattr(port, part)
        return port

    def set(self, name, value):
        self.ctx.set(self._port(name), value)

    def get(self, name):
        value = self.ctx.get(self._port(name))
        return value if isinstance(value, int) else value.as_bits()

    async def settle(self):
        """(amaranth.sim settles on ``get``.)"""

    async def tick(self):
        await self.ctx.tick()


class IncrementalDriver:
    """Evaluates tables on the rig as the control unit would and reads back what it did.
    ``latency``: the rig's controllers' (the walk's timing depends on it)."""

    def __init__(self, ports, latency=0):
        self.ports = ports
        self.latency = latency

    async def evaluate(self, table, *, resume, identical=False, limit=20_000):
        """Start an evaluation of ``table`` (from reset, or ``resume`` against the parent) and
        wait for it to end; returns what was seen: ``kind`` ("neutral"/"resumed"), the clock
        of that pulse (``walk_clocks``), the state loaded at a resume (``load``), ``walked``,
        the clocks to ``done``, the fitness and the final state."""
        p = self.ports
        p.set("table", table_bits(table))
        p.set("identical", int(identical))
        p.set("start_resume" if resume else "start_reset", 1)
        seen = dict(kind=None, load=None, walked=None, walk_clocks=None)
        # clock 0 is the start's; the pulses are read on the clock they happen
        for clocks in range(limit):
            if clocks == 1:
                p.set("start_resume", 0)
                p.set("start_reset", 0)
            await p.settle()
            neutral, resumed = p.get("neutral"), p.get("resumed")
            if neutral or resumed:
                seen["kind"] = "neutral" if neutral else "resumed"
                seen["walk_clocks"] = clocks
            if resumed:
                seen["load"] = (*unpack_state(p.get("load__state")), p.get("load__fitness"))
            if p.get("done") and clocks > 0:
                seen.update(walked=p.get("walked"), clocks=clocks, fitness=p.get("fitness"),
                            final=unpack_state(p.get("plant")))
                await p.tick()
                return seen
            await p.tick()
        raise AssertionError(f"no done within {limit} clocks")

    async def accept(self):
        self.ports.set("accept", 1)
        await self.ports.tick()
        self.ports.set("accept", 0)

    async def parent_record(self):
        """The parent's record as (word, step, x, v, b, motor) rows (a clock per entry; the
        rig is idle meanwhile)."""
        p = self.ports
        await p.settle()
        bank, n = p.get("parent_bank"), p.get("parent_cells")
        rows = []
        for i in range(n):
            await p.tick()
            p.set("peek_addr", bank * BANK_DEPTH + i)
            await p.settle()
            rows.append(unpack_entry(p.get("peek_data")))
        await p.tick()
        return rows


def model_rows(run):
    return [(v.word, v.step, v.x, v.v, v.b, v.motor) for v in run.visits]


def cell_of(visit, params):
    ball, speed, beam = sensor_fields(visit.state, params)
    return flat_index(ball, beam, speed)


def check_evaluation(got, model_eval, parent_run, latency=0):
    """The rig's evaluation (``got``, from :meth:`IncrementalDriver.evaluate`) against the
    model's: result, final state, kind, the entries walked, the latency (the walk's pipeline
    is ``latency`` stages longer with a controller of that latency) and the state loaded."""
    run = model_eval.run
    assert got["fitness"] == run.fitness, (got, model_eval.kind)
    assert got["final"] == (run.final.x, run.final.v, run.final.b), got
    if model_eval.kind == "identical":
        assert got["kind"] == "neutral" and got["walk_clocks"] == 0 and got["clocks"] == 1, got
    elif model_eval.kind == "neutral":
        assert got["kind"] == "neutral", got
        assert got["walked"] == len(parent_run.visits), got
        assert got["walk_clocks"] == len(parent_run.visits) + 4 + latency, got
    else:
        n = model_eval.divergence
        visit = parent_run.visits[n]
        assert got["kind"] == "resumed", (got, n)
        assert got["walked"] == n + 1, (got, n)
        assert got["walk_clocks"] == n + 5 + latency, (got, n)
        assert got["load"] == (visit.x, visit.v, visit.b, visit.step), (got, visit)


def random_table(seed):
    return np.random.default_rng(seed).integers(0, 2, TABLE_SIZE)


async def random_offspring(driver, seed, params=PARAMS, n=24):
    """A random parent, then ``n`` offspring with 0-2 flipped cells (visited ones half the
    time), each checked against the model, the better or equal accepted and its record read
    back. Returns the kinds of evaluation seen."""
    rng = np.random.default_rng(seed)
    parent = rng.integers(0, 2, TABLE_SIZE)
    got = await driver.evaluate(parent, resume=False)
    run = record_run(parent, params)
    assert got["fitness"] == run.fitness, got
    await driver.accept()
    assert await driver.parent_record() == model_rows(run)
    kinds = []
    for _ in range(n):
        child = parent.copy()
        visited = [cell_of(v, params) for v in run.visits]
        for _ in range(int(rng.integers(0, 3))):
            cell = int(rng.choice(visited)) if rng.random() < 0.5 \
                else int(rng.integers(TABLE_SIZE))
            child[cell] ^= 1
        ev = evaluate_offspring(run, parent, child, params)
        got = await driver.evaluate(child, resume=True, identical=ev.kind == "identical")
        check_evaluation(got, ev, run, driver.latency)
        kinds.append(ev.kind)
        # the model's resumed run equals a run from reset
        assert ev.run.fitness == record_run(child, params).fitness
        if got["fitness"] >= run.fitness:
            await driver.accept()
            parent, run = child, ev.run
            assert await driver.parent_record() == model_rows(run)
    return kinds


async def parent_then_child(driver, parent, child, params=PARAMS):
    """Evaluate ``parent`` from reset, accept it, evaluate ``child`` against it; checked
    against the model. Returns the model's evaluation of the child."""
    run = record_run(parent, params)
    ev = evaluate_offspring(run, parent, child, params)
    await driver.evaluate(parent, resume=False)
    await driver.accept()
    got = await driver.evaluate(child, resume=True, identical=ev.kind == "identical")
    check_evaluation(got, ev, run, driver.latency)
    return ev


def _flip(table, cells):
    child = table.copy()
    for cell in cells:
        child[cell] ^= 1
    return child


def edge_cases(params=PARAMS):
    """The edge cases: name -> (parent, child, what the model must say of the child). Each
    predicate makes sure the case is the one named (the constants could move it)."""
    cases = {}
    parent = random_table(3)
    run = record_run(parent, params)
    cases["divergence at step 0"] = (
        parent, _flip(parent, [cell_of(run.visits[0], params)]),
        lambda ev, run: ev.kind == "resumed" and ev.divergence == 0
        and ev.run.visits[0].step == 0)
    parent = random_table(4)
    run = record_run(parent, params)
    visited = {cell_of(v, params) for v in run.visits}
    cases["change only in cells never visited"] = (
        parent, _flip(parent, [c for c in range(TABLE_SIZE) if c not in visited][:40]),
        lambda ev, run: ev.kind == "neutral")
    parent = random_table(5)
    run = record_run(parent, params)
    cases["last cell entered before an end-stop"] = (
        parent, _flip(parent, [cell_of(run.visits[-1], params)]),
        lambda ev, run: run.fitness < params.max_fitness and ev.kind == "resumed"
        and ev.divergence == len(run.visits) - 1)
    seed = next(s for s in range(1000) if record_run(random_table(s), params).fitness
                == params.max_fitness)
    parent = random_table(seed)
    run = record_run(parent, params)
    cases["fitness cap reached by the parent, last cell changed"] = (
        parent, _flip(parent, [cell_of(run.visits[-1], params)]),
        lambda ev, run: run.fitness == params.max_fitness and ev.kind == "resumed")
    cases["fitness cap reached by the parent, identical offspring"] = (
        parent, parent.copy(),
        lambda ev, run: ev.kind == "identical" and ev.run.fitness == params.max_fitness)
    cases["end-stop at the resumed step"] = _end_stop_at_resume(params)
    return cases


def _end_stop_at_resume(params):
    # an offspring whose first step from the divergence ends the run
    for seed in range(60):
        parent = random_table(seed)
        run = record_run(parent, params)
        for visit in run.visits:
            child = _flip(parent, [cell_of(visit, params)])
            ev = evaluate_offspring(run, parent, child, params)
            if ev.kind == "resumed" and ev.simulated == 1 \
                    and not params.stop_left <= ev.run.final.x <= params.stop_right:
                return parent, child, lambda ev, run: ev.simulated == 1
    raise AssertionError("no offspring among 60 parents ends at the step it resumes at")


async def resume_without_parent(driver, params=PARAMS):
    """``start_resume`` before any parent runs from reset and records."""
    parent = random_table(6)
    run = record_run(parent, params)
    got = await driver.evaluate(parent, resume=True)
    assert got["fitness"] == run.fitness, got
    await driver.accept()
    assert await driver.parent_record() == model_rows(run)


#: Scenario names a bench configuration can list (``random:<seed>`` for random offspring).
SCENARIOS = ("edges", "no parent")


async def run_scenario(driver, name, params=PARAMS):
    """Run one scenario by name: ``random:<seed>``, ``edges`` (every edge case in turn, on one
    rig: each begins with a run from reset) or ``no parent`` (the first, on a fresh rig).
    Returns a short description of what was checked."""
    if name.startswith("random:"):
        kinds = await random_offspring(driver, int(name.split(":", 1)[1]), params)
        assert {"identical", "neutral", "resumed"} <= set(kinds), kinds
        return f"{name}: {len(kinds)} offspring ({', '.join(sorted(set(kinds)))})"
    if name == "edges":
        cases = edge_cases(params)
        for case, (parent, child, holds) in cases.items():
            ev = await parent_then_child(driver, parent, child, params)
            assert holds(ev, record_run(parent, params)), f"{case}: not the case it names"
        return f"edges: {len(cases)} cases"
    if name == "no parent":
        await resume_without_parent(driver, params)
        return "no parent: a resume from reset"
    raise ValueError(f"unknown scenario {name!r}; expected random:<seed> or one of "
                     f"{', '.join(SCENARIOS)}")
