"""How a cocotb bench receives its configuration: JSON in one environment variable, set by
:func:`evohw.sim.toolchain.cocotb_runner.run_bench` and read inside the simulator process."""

import json
import os
import sys

__all__ = ["CONFIG_ENV", "bench_config"]

CONFIG_ENV = "EVOHW_BENCH"


def bench_config():
    """Inside a cocotb bench: the configuration dict passed to ``run_bench``."""
    raw = os.environ.get(CONFIG_ENV)
    if raw is None:
        print(f"{CONFIG_ENV} is not set: run this bench through "
              f"evohw.sim.toolchain.cocotb_runner.run_bench", file=sys.stderr)
        return {}
    return json.loads(raw)
