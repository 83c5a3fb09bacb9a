"""Benchmarks of the whole systems: RTL speed, model speed, the hardware-vs-software-simulation
ratio (the analogue of the thesis' 70x / 700x), and long lockstep runs."""

import tempfile
from pathlib import Path

from evohw.host.lab.benchmarks.figure import Figure
from evohw.host.control.program import comparable
from evohw.host.engines.registry import make_engine
from evohw.host.records.record import RunRecord
from evohw.params.systems import get_system
from evohw.params.vfpga import VfpgaVariant

CH9 = get_system("ch9").with_(vfpga=VfpgaVariant.COMBINATIONAL)
CH8 = get_system("ch8-1ms")


def _evolve(engine, spec, seed, generations):
    """``(summary, log)`` of a run on an engine, without replay, in a scratch run directory.
    Its ``wall_s`` is the evolution's (simulator builds excluded)."""
    with tempfile.TemporaryDirectory() as tmp:
        record = RunRecord.create("bench", spec.to_dict(), seed=seed, out=Path(tmp) / "run")
        summary, _ = make_engine(engine).run(spec, seed, record, max_generations=generations,
                                             replay=False)
        return summary, record.read_log()


def run(quick):
    seed = 1
    n9 = 600 if quick else 5000
    n8 = 100 if quick else 400
    figures = []

    m9, model9 = _evolve("model", CH9, seed, n9)
    figures.append(Figure("model ch9", n9 / m9["wall_s"], "generations/s",
                          f"control program + bit-exact models, seed {seed}, {n9} generations"))
    v9, rtl9 = _evolve("verilator", CH9, seed, n9)
    figures.append(Figure("Verilated RTL ch9", v9["cycles"] / v9["wall_s"], "cycles/s",
                          "combinational vFPGA, C++ clock, one Python call per command"))
    c9, log_c9 = _evolve("rtl", CH9, seed, n9 // 5)
    figures.append(Figure("cocotb RTL ch9", c9["cycles"] / c9["wall_s"], "cycles/s",
                          f"GPI clock, Python wakes on done, {n9 // 5} generations"))
    same9 = comparable(rtl9) == comparable(model9) \
        and comparable(log_c9) == comparable(model9[:len(log_c9)])
    figures.append(Figure("lockstep ch9 (Verilated, cocotb = model)", float(same9), "1 = yes",
                          f"{n9} generations Verilated, {n9 // 5} under cocotb"))

    v8, rtl8 = _evolve("verilator", CH8, seed, n8)
    _, model8 = _evolve("model", CH8, seed, n8)
    figures.append(Figure("lockstep ch8 (Verilated = model)", float(
        comparable(rtl8) == comparable(model8)), "1 = yes", f"{n8} generations"))

    hw_rate = v9["simulated_ms"] / v9["wall_s"]
    sw_rate = v8["simulated_ms"] / v8["wall_s"]
    figures += [
        Figure("hardware simulation (ch9)", hw_rate, "simulated ms/s",
               "beam simulator in the RTL, Verilated"),
        Figure("software simulation (ch8)", sw_rate, "simulated ms/s",
               "control program steps the beam in Python, vFPGA in the Verilated RTL"),
        Figure("hardware / software simulation", hw_rate / sw_rate, "x",
               "thesis: ~70x (clocked vFPGA) / ~700x (combinational) on its soft CPU"),
    ]
    return figures
