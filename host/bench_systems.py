"""Benchmarks of the whole systems: RTL speed, model speed, the hardware-vs-software-simulation
ratio (the analogue of the thesis' 70x / 700x), and long lockstep runs."""

import asyncio
import tempfile
import time
from pathlib import Path

from sim.runner import run_bench
from sim.systems import get_system

from .backend_model import ModelSystem
from .backend_verilator import VerilatedSystem, system_component
from .bench import Figure, register
from .control import comparable
from .evolve import run_evolution
from .runs import RunRecord

CH9 = get_system("ch9").with_(pipelined=False)
CH8 = get_system("ch8-1ms")


def _evolve(hw, spec, seed, generations):
    t0 = time.perf_counter()
    program, summary, _ = asyncio.run(run_evolution(hw, spec, seed=seed,
                                                    max_generations=generations, replay=False))
    return program, summary, time.perf_counter() - t0


def _cocotb(spec, seed, generations):
    component, name = system_component(spec)
    with tempfile.TemporaryDirectory() as tmp:
        record = RunRecord.create("bench", spec.to_dict(), seed=seed, out=Path(tmp) / "run")
        run_bench(component, name=name, design_key=spec.to_dict(),
                  bench_module="sim.benches.system_bench",
                  config=dict(spec=spec.to_dict(), seed=seed, run_dir=str(record.dir),
                              max_generations=generations, replay=False))
        return record.summary(), record.read_log()


@register("systems")
def systems(quick):
    seed = 1
    n9 = 600 if quick else 5000
    n8 = 100 if quick else 400
    figures = []

    model9, m9, wall_m9 = _evolve(ModelSystem(CH9), CH9, seed, n9)
    figures.append(Figure("model ch9", n9 / wall_m9, "generations/s",
                          f"control program + bit-exact models, seed {seed}, {n9} generations"))
    hw9 = VerilatedSystem(CH9)
    rtl9, v9, wall_v9 = _evolve(hw9, CH9, seed, n9)
    figures.append(Figure("Verilated RTL ch9", v9["cycles"] / wall_v9, "cycles/s",
                          "combinational vFPGA, C++ clock, one Python call per command"))
    c9, log_c9 = _cocotb(CH9, seed, n9 // 5)
    figures.append(Figure("cocotb RTL ch9", c9["cycles"] / c9["wall_s"], "cycles/s",
                          f"GPI clock, Python wakes on done, {n9 // 5} generations"))
    same9 = comparable(rtl9.log) == comparable(model9.log) \
        and comparable(log_c9) == comparable(model9.log[:len(log_c9)])
    figures.append(Figure("lockstep ch9 (Verilated, cocotb = model)", float(same9), "1 = yes",
                          f"{n9} generations Verilated, {n9 // 5} under cocotb"))

    hw8 = VerilatedSystem(CH8)
    rtl8, v8, wall_v8 = _evolve(hw8, CH8, seed, n8)
    model8, _, _ = _evolve(ModelSystem(CH8), CH8, seed, n8)
    figures.append(Figure("lockstep ch8 (Verilated = model)", float(
        comparable(rtl8.log) == comparable(model8.log)), "1 = yes", f"{n8} generations"))

    hw_rate = v9["simulated_ms"] / wall_v9
    sw_rate = v8["simulated_ms"] / wall_v8
    figures += [
        Figure("hardware simulation (ch9)", hw_rate, "simulated ms/s",
               "beam simulator in the RTL, Verilated"),
        Figure("software simulation (ch8)", sw_rate, "simulated ms/s",
               "control program steps the beam in Python, vFPGA in the Verilated RTL"),
        Figure("hardware / software simulation", hw_rate / sw_rate, "x",
               "thesis: ~70x (clocked vFPGA) / ~700x (combinational) on its soft CPU"),
    ]
    return figures
