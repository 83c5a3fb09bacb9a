"""`evohw freeroll`: the discretised free roll from reset (thesis Table 9-3), model or RTL."""

import json
import tempfile
from pathlib import Path

from sim.beam_model import BeamModel, freeroll_rows
from sim.beam_params import BeamParams
from sim.thesis_data import TABLE_9_3

__all__ = ["add_arguments", "run"]


def add_arguments(parser):
    parser.add_argument("--json", action="store_true",
                        help="print a JSON array of {ms, ball, speed, beam}, one per change")
    parser.add_argument("--engine", choices=("model", "rtl"), default="model",
                        help="clear model, or the generated Verilog under cocotb (default: model)")
    parser.add_argument("--simulator", choices=("verilator", "icarus"), default="verilator",
                        help="simulator for --engine rtl (default: verilator)")
    parser.add_argument("--plot", metavar="PNG", type=Path,
                        help="also write a plot of the integer free roll against the "
                             "continuous model (with and without the small-angle approximation)")


def _model_trace(params):
    model = BeamModel(params)
    xs = [model.state.x]
    while not model.done:
        model.step(1)
        xs.append(model.state.x)
    return xs


def _rtl_free_roll(params, simulator):
    from hdl.beam_simulator import BeamSimulator
    from sim.runner import run_bench
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "freeroll.json"
        run_bench(BeamSimulator(params), name="beam_simulator", design_key=params.to_dict(),
                  bench_module="sim.benches.freeroll_bench", simulator=simulator,
                  config=dict(out=str(out), max_cycles=10 * params.max_fitness))
        return json.loads(out.read_text())


def _print_table(rows, console_rows):
    thesis = {(b, s, m): ms for b, s, m, ms in TABLE_9_3}
    print(f"{'ball':>4} {'speed':>5} {'beam':>4} {'ms':>6} {'thesis':>7} {'diff':>5}")
    for r in rows:
        t = thesis.get((r["ball"], r["speed"], r["beam"]))
        diff = "" if t is None else f"{r['ms'] - t:+d}"
        print(f"{r['ball']:>4} {r['speed']:>5} {r['beam']:>4} {r['ms']:>6} "
              f"{'' if t is None else t:>7} {diff:>5}")
    for line in console_rows:
        print(line)


def run(args):
    params = BeamParams()
    notes = []
    if args.engine == "rtl":
        result = _rtl_free_roll(params, args.simulator)
        rows, xs = result["rows"], result["x"]
        model_rows = freeroll_rows(params)
        same = rows == model_rows
        notes.append(f"# {args.simulator}: {result['cycles']} clocks in {result['wall_s']:.3f} s "
                     f"({result['cycles'] / max(result['wall_s'], 1e-9):,.0f} clocks/s, one "
                     f"Python wake per clock); RTL table "
                     f"{'equals' if same else 'DIFFERS FROM'} the model's")
        if not same:
            raise SystemExit("evohw freeroll: the RTL free roll differs from the model")
    else:
        rows, xs = freeroll_rows(params), None
    if args.plot:
        from host.plots import plot_free_roll
        from sim.continuous import free_roll
        integer_x = xs if xs is not None else _model_trace(params)
        stops = (params.stop_left, params.stop_right)
        curves = [("integer model" if xs is None else f"integer RTL ({args.simulator})",
                   range(len(integer_x)), integer_x)]
        for label, linear in (("continuous, sin", False), ("continuous, small angle", True)):
            t, x, _ = free_roll(params.start_x, params.start_b, t_end=len(integer_x) / 1000 + 0.1,
                                stops=stops, linear=linear)
            curves.append((label, t, x))
        path = plot_free_roll(args.plot, curves, edges=params.ball_edges, stops=stops)
        notes.append(f"# plot written to {path}")
    if args.json:
        print(json.dumps(rows))
    else:
        _print_table(rows, notes)
    return 0
