"""The cocotb test module of the ``rtl`` engine: an evolution on the generated Verilog of a whole
system, driven by the control program through the cocotb backend, recorded in a run directory.

It lives in the host (not among the benches of :mod:`evohw.sim.testbenches`) because it runs
the host's control program inside the simulator. Configuration: ``spec`` (SystemSpec dict),
``seed``, ``run_dir`` (an existing run directory, as an absolute path: the simulator runs in
its build directory), ``max_generations``, ``target_ms``, ``replay``, ``evaluation`` (how the
toplevel was built: ``incremental`` or ``plain``).
"""

import os
import signal

import cocotb

from evohw.host.access.cocotb import CocotbAccess
from evohw.host.engines.program_run import WavesWindow, run_evolution
from evohw.host.records.record import STOP_FILE, RunRecord
from evohw.params.systems import SystemSpec
from evohw.sim.testbenches.config import bench_config


@cocotb.test()
async def evolve(dut):
    cfg = bench_config()
    spec = SystemSpec.from_dict(cfg["spec"])
    access = CocotbAccess(dut, spec, cfg.get("evaluation", "plain"))
    await access.start()
    record = RunRecord.open(cfg["run_dir"])
    # Ctrl-C at the terminal reaches this process too: the parent asks for the stop instead
    # (a stop file), so that the run ends at a generation boundary with its records written.
    # If the parent goes away altogether, the run stops as well.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    parent = os.getppid()
    stop_file = record.path(STOP_FILE)

    def should_stop():
        return stop_file.exists() or os.getppid() != parent

    _, summary, _ = await run_evolution(access, spec, seed=cfg["seed"], record=record,
                                        target_ms=cfg.get("target_ms"),
                                        max_generations=cfg.get("max_generations"),
                                        replay=cfg.get("replay", True), should_stop=should_stop,
                                        waves=WavesWindow.from_dict(cfg["waves"])
                                        if cfg.get("waves") else None)
    dut._log.info("%s", summary)
