"""The discretised free roll from reset (thesis Table 9-3) on the model or the generated Verilog,
and its plot against the continuous model."""

import json
import tempfile
from pathlib import Path

from evohw.hdl.designs import DESIGNS
from evohw.host.plots.evolution import plot_free_roll
from evohw.sim.beam.continuous import free_roll
from evohw.sim.beam.model import BeamModel, freeroll_rows
from evohw.sim.toolchain.cocotb_runner import run_bench

__all__ = ["model_trace", "rtl_free_roll", "plot_against_continuous", "compare_rows"]


def model_trace(params):
    """Ball positions of the free roll (motor held at 1), from reset until done."""
    model = BeamModel(params)
    xs = [model.state.x]
    while not model.done:
        model.step(1)
        xs.append(model.state.x)
    return xs


def rtl_free_roll(params, simulator):
    """The free roll on the generated Verilog of the beam simulator under cocotb: a dict with
    ``rows`` (as :func:`evohw.sim.beam.model.freeroll_rows`), ``x``, ``b``, ``cycles``,
    ``wall_s``."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "freeroll.json"
        run_bench(DESIGNS["beam_simulator"], params, bench_module="evohw.sim.testbenches.freeroll",
                  simulator=simulator,
                  config=dict(out=str(out), max_cycles=10 * params.max_fitness))
        return json.loads(out.read_text())


def plot_against_continuous(path, params, integer_x, label="integer model"):
    """Plot an integer free roll beside the continuous model, with and without the small-angle
    approximation; returns the path."""
    stops = (params.stop_left, params.stop_right)
    curves = [(label, range(len(integer_x)), integer_x)]
    for name, linear in (("continuous, sin", False), ("continuous, small angle", True)):
        t, x, _ = free_roll(params.start_x, params.start_b, t_end=len(integer_x) / 1000 + 0.1,
                            stops=stops, linear=linear)
        curves.append((name, t, x))
    return plot_free_roll(path, curves, edges=params.ball_edges, stops=stops)


def compare_rows(rows, params):
    """Whether free-roll rows equal the model's."""
    return rows == freeroll_rows(params)
