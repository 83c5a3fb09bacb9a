# amaranth: UnusedElaboratable=no
"""amaranth.sim tier: the incremental evaluation unit on its rig (a loadable beam simulator and
the RAM-table controller), against the clear model (:mod:`evohw.sim.beam.visit_log`): the
record it keeps, the divergence it finds, the state it resumes from, the result and its
latency, over random offspring and the edge cases. The scenarios are shared with the cocotb
tier (:mod:`evohw.sim.testbenches.incremental`)."""

import dataclasses

import pytest
from amaranth.sim import Simulator

from evohw.hdl.systems.incremental import IncrementalEvaluation
from evohw.hdl.systems.incremental_rig import IncrementalRig
from evohw.sim.beam.visit_log import evaluate_offspring, record_run
from evohw.sim.testbenches.incremental import (
    PARAMS,
    AmaranthPorts,
    IncrementalDriver,
    check_evaluation,
    edge_cases,
    run_scenario,
)

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check


def _run(script, params=PARAMS, latency=0):
    dut = IncrementalRig(params, latency=latency)
    sim = Simulator(dut)
    sim.add_clock(1e-6)
    result = {}

    async def bench(ctx):
        result["value"] = await script(IncrementalDriver(AmaranthPorts(ctx, dut), latency))

    sim.add_testbench(bench)
    sim.run()
    return result["value"]


@pytest.mark.parametrize("seed, latency", [(1, 0), pytest.param(2, 0, marks=pytest.mark.long),
                                           pytest.param(3, 1, marks=pytest.mark.long)])
def test_random_offspring_match_the_model(seed, latency):
    """Latency 1: the controllers answer a clock late (the two-stage vFPGA's), the beam steps
    every 2 clocks and the walk is a stage longer."""
    described = _run(lambda driver: run_scenario(driver, f"random:{seed}"), latency=latency)
    assert "24 offspring" in described


@pytest.mark.long
def test_the_edge_cases_match_the_model_with_a_controller_a_clock_late():
    assert _run(lambda driver: run_scenario(driver, "edges"), latency=1).startswith("edges")


def test_a_controller_a_clock_late_without_the_longer_walk_is_caught():
    # The rig's walk allows for its controllers' latency: a unit built for latency 0 beside
    # controllers a clock late compares each entry with the answer to the one before.
    dut = IncrementalRig(PARAMS, latency=1, unit_latency=0)
    sim = Simulator(dut)
    sim.add_clock(1e-6)

    async def bench(ctx):
        await run_scenario(IncrementalDriver(AmaranthPorts(ctx, dut), 1), "random:3")

    sim.add_testbench(bench)
    with pytest.raises(AssertionError):
        sim.run()


def test_the_unit_refuses_a_latency_it_cannot_walk():
    with pytest.raises(ValueError, match="latency must be an integer in 0..8 clocks, not -1"):
        IncrementalEvaluation(PARAMS, latency=-1)


EDGES = edge_cases()


@pytest.mark.parametrize("case", list(EDGES))
def test_an_edge_case_matches_the_model(case):
    parent, child, holds = EDGES[case]
    run = record_run(parent, PARAMS)
    ev = evaluate_offspring(run, parent, child, PARAMS)
    assert holds(ev, run), f"{case}: the model no longer gives the case it names"

    async def script(driver):
        await driver.evaluate(parent, resume=False)
        await driver.accept()
        got = await driver.evaluate(child, resume=True, identical=ev.kind == "identical")
        check_evaluation(got, ev, run)
        return got

    got = _run(script)
    assert got["fitness"] == ev.run.fitness


def test_resume_before_any_parent_runs_from_reset():
    assert _run(lambda driver: run_scenario(driver, "no parent")).startswith("no parent")


def test_the_checks_catch_a_wrong_divergence():
    # The shared checks must be able to fail: what the rig did for the step-0 divergence, held
    # against the same evaluation with the divergence one entry later, is refused.
    parent, child, _ = EDGES["divergence at step 0"]
    run = record_run(parent, PARAMS)
    ev = evaluate_offspring(run, parent, child, PARAMS)

    async def script(driver):
        await driver.evaluate(parent, resume=False)
        await driver.accept()
        return await driver.evaluate(child, resume=True)

    got = _run(script)
    check_evaluation(got, ev, run)
    with pytest.raises(AssertionError):
        check_evaluation(got, dataclasses.replace(ev, divergence=1), run)


def test_an_unknown_scenario_is_named():
    with pytest.raises(ValueError, match="unknown scenario 'sideways'"):
        _run(lambda driver: run_scenario(driver, "sideways"))
