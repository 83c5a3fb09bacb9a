"""The ports of the two kinds of system, as ``wiring.Signature``: what the control program sees.

The system components are built on these signatures, and the host's control-line protocol
(:mod:`evohw.host.control.lines`) reads its lines from them, so the list of lines exists once. A
system spec without a gateware top level (the fixed layer on the ch.9 task) still has a signature:
the one its kind of system would have, which the bit-exact model backend presents.
"""

from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.ga.unit import system_ga_lines
from evohw.hdl.layouts import BeamState, SensorWord
from evohw.params.systems import SystemSpec

__all__ = ["hardware_simulation_signature", "software_simulation_signature",
           "system_signature"]


def hardware_simulation_signature(incremental=False):
    """ch.9 (thesis Fig. 9-3): the GA lines, the rate, the simulation's control and status lines
    and the observation ports. With ``incremental``, also the lines of the incremental
    evaluation unit (:class:`evohw.hdl.systems.incremental.IncrementalEvaluation`):
    ``sim_resume`` evaluates the offspring against the parent's visit log, ``accept`` makes
    the run just evaluated the parent's, and ``stepped``, ``neutral``, ``resumed`` pulse for
    each step simulated and each offspring whose run was the parent's or resumed;
    ``start_step`` shows the step the last evaluation's simulation began at, so that a control
    program that reads it with the fitness knows the steps simulated (fitness - start_step)
    without counting pulses. The beam's state is one line, ``plant`` (a
    :data:`~evohw.hdl.layouts.BeamState`)."""
    extra = {"sim_resume": In(1), "accept": In(1), "stepped": Out(1), "neutral": Out(1),
             "resumed": Out(1), "start_step": Out(32)} if incremental else {}
    return wiring.Signature({
        **extra,
        **system_ga_lines(),
        "rate":      In(2),
        "sim_reset": In(1),
        "single":    In(1),
        "strobe":    In(1),
        "done":      Out(1),
        "fitness":   Out(32),
        "state":     Out(SensorWord),
        "motor":     Out(1),
        "plant":     Out(BeamState),
    })


def software_simulation_signature(units):
    """ch.8: the GA lines, the read-back unit select, the state word written by the control
    program and the vFPGA's motor bit."""
    return wiring.Signature({
        **system_ga_lines(),
        "ser_unit":  In(range(units)),
        "state":     In(SensorWord),
        "motor":     Out(1),
    })


def system_signature(spec, incremental=False):
    """The signature of the system a spec describes (``incremental``: built with the
    incremental evaluation unit, a ch.9 system that can have it)."""
    if not isinstance(spec, SystemSpec):
        raise TypeError(f"spec must be a SystemSpec, not {spec!r}")
    if incremental and not spec.can_evaluate_incrementally:
        raise ValueError(f"{spec.name} has no incremental evaluation unit")
    if spec.hardware_simulation:
        return hardware_simulation_signature(incremental)
    return software_simulation_signature(spec.units)
