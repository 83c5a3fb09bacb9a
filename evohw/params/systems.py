"""The two complete evolution systems of the thesis, as parameter sets shared by HDL and host.

* ``ch9`` — hardware simulation (thesis ch. 9): one GA unit (383 bits, 9-bit positions, rate set
  by the control program) + reducing-layer vFPGA + the beam simulator in hardware; target 300 s,
  STEP 1250. ``vfpga`` picks how the vFPGA is clocked (:class:`evohw.params.vfpga.VfpgaVariant`):
  pipelined (the simulation steps every 10 clocks: the thesis' 5 MHz on 50 MHz), in two stages
  (a step every 2 clocks) or combinational (a step every clock).
* ``fixed-ch9`` — the fixed-layer vFPGA (one 704-bit GA unit, 10-bit positions) on the ch.9
  simulation, start state and rate schedule: the thesis' open question of fixed vs reducing
  layer; combinational, a step every clock.
* ``ram-ch9`` — the RAM-table controller (one motor bit per reachable sensor state, 570 bits:
  :mod:`evohw.params.controllers`) on the ch.9 simulation, evolved by one 570-bit GA unit with
  10-bit positions; combinational, a step every clock (the thesis' future work).
* ``ch8-1ms``, ``ch8-2ms`` — software simulation (thesis ch. 8): four GA units (176
  configuration bits + 2 rate bits each, 10-bit positions, the rate evolves) + fixed-layer
  vFPGA; the control program runs the beam simulation and writes the state word; target 500 s;
  a motor pulse every 1 ms (STEP 10,000 per ms) or every 2 ms (STEP 5,000 per ms).

docs/systems.md describes them; the ch.9 rate schedule is :func:`evohw.params.ga.ch9_rate`.
"""

from dataclasses import dataclass, field, fields, replace

import numpy as np

from evohw.params.beam import STEPS, BeamParams, step_for_pulse
from evohw.params.controllers import CONTROLLERS, get_controller
from evohw.params.vfpga import VFPGA_VARIANTS, VfpgaVariant

__all__ = ["SystemSpec", "SYSTEMS", "CH8_PULSE_MS", "CH9_CONTROLLERS",
           "SPEC_OPTIONS", "SpecOptionError", "ch8_system", "get_system", "system_spec",
           "with_target", "EVALUATIONS", "check_evaluation", "evaluation_for",
           "incremental_refusal"]

#: Motor pulse periods (ms) of the ch.8 experiments.
CH8_PULSE_MS = (1, 2)


@dataclass(frozen=True)
class SystemSpec:
    """One evolution system.

    Members
    -------
    name : str
    controller : str
        What the GA evolves: a virtual-FPGA architecture ("reducing" or "fixed",
        :mod:`evohw.params.vfpga`) or the RAM table ("ram-table", :mod:`evohw.params.controllers`).
    units : int
        GA units; unit k holds the configuration bits of part k of the architecture.
    unit_length : int
        Bits per GA unit (configuration part + 2 rate bits when the rate evolves).
    pos_width : int
        Bits per mutation position (positions 0 .. 2^pos_width - 1).
    rate_from_chromosome : bool
        The rate is encoded in each unit's last two bits (ch.8) instead of set by the program.
    hardware_simulation : bool
        The beam simulator is in hardware (ch.9) or run by the control program (ch.8).
    beam : BeamParams
    vfpga : VfpgaVariant
        ch.9, reducing layer: how the vFPGA is clocked (pipelined: 5 clocks' latency, a step
        every 10 clocks; two-stage: a register after layer 3, a step every 2 clocks, the
        board's loop through the vFPGA cut in two; combinational: a step every clock). The
        other controllers are combinational. A word (``"two-stage"``) is taken too.
    """

    name: str
    controller: str
    units: int
    unit_length: int
    pos_width: int
    rate_from_chromosome: bool
    hardware_simulation: bool
    beam: BeamParams = field(default_factory=BeamParams)
    vfpga: VfpgaVariant = VfpgaVariant.COMBINATIONAL

    def __post_init__(self):
        controller = get_controller(self.controller)
        object.__setattr__(self, "vfpga", VfpgaVariant.of(self.vfpga))
        if self.vfpga is not VfpgaVariant.COMBINATIONAL and controller.name != "reducing":
            raise ValueError(f"vfpga {self.vfpga.value}: only the reducing-layer vFPGA has a "
                             f"clocked variant, not the {controller.name} controller")
        part = controller.length // self.units
        if part * self.units != controller.length:
            raise ValueError(f"{controller.name}: {controller.length} bits do not split into "
                             f"{self.units}")
        extra = 2 if self.rate_from_chromosome else 0
        if self.unit_length != part + extra:
            raise ValueError(f"unit_length must be {part + extra} for {self.units} unit(s) of "
                             f"{controller.name}, not {self.unit_length}")

    @property
    def config_bits(self):
        """Configuration bits per unit (what the unit contributes to the vFPGA)."""
        return self.unit_length - (2 if self.rate_from_chromosome else 0)

    @property
    def target_ms(self):
        return self.beam.max_fitness

    @property
    def controller_latency(self):
        """Clocks from a new state word to the controller's motor bit (the variant's;
        ``evohw.hdl.systems.hardware_simulation`` checks this against the HDL)."""
        return self.vfpga.latency

    @property
    def step_period(self):
        """System clocks per simulation step (ch.9 hardware simulation), the variant's."""
        return self.vfpga.step_period

    @property
    def can_evaluate_incrementally(self):
        """The system can have the incremental evaluation unit (:func:`incremental_refusal`
        says why not when it cannot)."""
        return incremental_refusal(self) is None

    def vfpga_config(self, unit_bits):
        """The vFPGA configuration (chromosome bits) made of the units' chromosomes."""
        if len(unit_bits) != self.units:
            raise ValueError(f"{self.name} has {self.units} GA unit(s), got {len(unit_bits)}")
        return np.concatenate([np.asarray(u, np.uint8)[:self.config_bits] for u in unit_bits])

    def with_(self, **changes):
        return replace(self, **changes)

    def to_dict(self):
        """JSON-ready description (the beam parameters in full)."""
        d = {f.name: getattr(self, f.name) for f in fields(self)}
        d["vfpga"] = self.vfpga.value
        d["beam"] = self.beam.to_dict()
        return d

    @classmethod
    def from_dict(cls, d):
        d = dict(d)
        if "arch" in d and "controller" not in d:      # records written before 2026-12-18
            d["controller"] = d.pop("arch")
        d["beam"] = BeamParams.from_dict(d["beam"])
        # records written before 2026-12-25 name the variant by two booleans
        pipelined, two_stage = d.pop("pipelined", False), d.pop("two_stage", False)
        if "vfpga" not in d:
            d["vfpga"] = (VfpgaVariant.PIPELINED if pipelined else
                          VfpgaVariant.TWO_STAGE if two_stage else VfpgaVariant.COMBINATIONAL)
        return cls(**d)


def ch8_system(pulse_ms):
    """The ch.8 software-simulation system for a motor pulse period of 1 or 2 ms."""
    return SystemSpec(f"ch8-{pulse_ms}ms", "fixed", units=4, unit_length=178, pos_width=10,
                      rate_from_chromosome=True, hardware_simulation=False,
                      beam=BeamParams(step=step_for_pulse(pulse_ms, CH8_PULSE_MS),
                                      max_fitness=500_000))


SYSTEMS = {spec.name: spec for spec in (
    SystemSpec("ch9", "reducing", units=1, unit_length=383, pos_width=9,
               rate_from_chromosome=False, hardware_simulation=True,
               beam=BeamParams(step=1250, max_fitness=300_000), vfpga=VfpgaVariant.PIPELINED),
    SystemSpec("fixed-ch9", "fixed", units=1, unit_length=704, pos_width=10,
               rate_from_chromosome=False, hardware_simulation=True,
               beam=BeamParams(step=1250, max_fitness=300_000)),
    SystemSpec("ram-ch9", "ram-table", units=1, unit_length=570, pos_width=10,
               rate_from_chromosome=False, hardware_simulation=True,
               beam=BeamParams(step=1250, max_fitness=300_000)),
    *(ch8_system(pulse_ms) for pulse_ms in CH8_PULSE_MS),
)}


def get_system(name):
    try:
        return SYSTEMS[name]
    except KeyError:
        raise ValueError(f"unknown system {name!r}; expected one of {', '.join(SYSTEMS)}") \
            from None


#: ch.9 controller name -> the system that evolves it on the ch.9 simulation.
CH9_CONTROLLERS = {"reducing": "ch9", "fixed": "fixed-ch9", "ram-table": "ram-ch9"}
assert set(CH9_CONTROLLERS) == set(CONTROLLERS)


class SpecOptionError(ValueError):
    """One option of :func:`system_spec` is wrong. ``option`` names it as the Python keyword
    (``"target_ms"``); each front end words it its own way (``--target-ms`` on the command
    line, ``key 'target_ms'`` in a sweep file) with :meth:`worded`."""

    def __init__(self, option, message):
        super().__init__(f"{option}: {message}")
        self.option = option
        self.message = message

    def worded(self, name):
        """The message with the option called ``name`` (``"--target-ms"``)."""
        return f"{name}: {self.message}"


#: The options of :func:`system_spec`, in the order the messages and the help list them.
SPEC_OPTIONS = ("system", "controller", "vfpga", "pulse_ms", "step", "target_ms", "calibration")


def _positive_int(option, value):
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise SpecOptionError(option, f"expected a positive integer, got {value!r}")
    return value


def system_spec(system="ch9", *, controller=None, vfpga=None, pulse_ms=None, step=None,
                target_ms=None, calibration=None):
    """The spec of a thesis system from every option a user can give, each checked: the one way
    in for ``evohw evolve``, ``evohw board``, the sweep runners, ``evohw swga`` and
    :func:`evohw.evolve`.

    ``system``: ``"ch9"`` (hardware simulation) or ``"ch8"`` (software simulation).
    ``controller`` (ch.9): ``"reducing"`` (default), ``"fixed"`` (:data:`SYSTEMS` ``fixed-ch9``)
    or ``"ram-table"`` (``ram-ch9``). ``vfpga`` (ch.9, reducing layer): a
    :class:`~evohw.params.vfpga.VfpgaVariant` or its word, ``"pipelined"`` (the default, the
    thesis' ch.9 system: a step every 10 clocks), ``"two-stage"`` (a step every 2 clocks) or
    ``"combinational"`` (a step every clock); the other controllers are combinational. ``pulse_ms`` (ch.8): the motor pulse period, 1 (default) or
    2 ms, which sets STEP. ``step``: the beam movement per ms at full motor speed (one of
    :data:`params.beam.STEPS`), instead of the system's. ``target_ms``: a lower target (and
    fitness cap), 1 .. the system's. ``calibration``: the named beam constants
    (:data:`evohw.params.beam.CALIBRATIONS`; default
    :data:`~evohw.params.beam.DEFAULT_CALIBRATION`).

    Raises :class:`SpecOptionError` (a ValueError) naming the option that is wrong or does not
    apply."""
    if system not in ("ch9", "ch8"):
        raise SpecOptionError("system", f"expected ch9 or ch8, got {system!r}")
    not_here = {"ch9": ("pulse_ms",), "ch8": ("controller", "vfpga")}[system]
    given = dict(controller=controller, vfpga=vfpga, pulse_ms=pulse_ms)
    for option in not_here:
        if given[option] is not None:
            why = " (ch8 evolves the fixed-layer vFPGA)" if system == "ch8" else ""
            other = "ch8" if system == "ch9" else "ch9"
            raise SpecOptionError(option, f"applies to system {other}, not to {system}{why}")
    if system == "ch9":
        controller = "reducing" if controller is None else controller
        if controller not in CH9_CONTROLLERS:
            raise SpecOptionError("controller", f"expected one of {', '.join(CH9_CONTROLLERS)}, "
                                                f"got {controller!r}")
        if vfpga is not None:
            try:
                vfpga = VfpgaVariant.of(vfpga)
            except ValueError:
                raise SpecOptionError("vfpga", f"expected one of {', '.join(VFPGA_VARIANTS)}, "
                                               f"got {vfpga!r}") from None
        if vfpga is not None and controller != "reducing":
            raise SpecOptionError("vfpga", f"chooses the reducing-layer vFPGA's variant; the "
                                           f"{controller} controller is combinational (a step "
                                           f"every clock)")
        spec = SYSTEMS[CH9_CONTROLLERS[controller]]
        if controller == "reducing":
            spec = spec.with_(vfpga=vfpga or VfpgaVariant.PIPELINED)
    else:
        pulse_ms = 1 if pulse_ms is None else pulse_ms
        if pulse_ms not in CH8_PULSE_MS:
            raise SpecOptionError("pulse_ms", f"expected one of "
                                              f"{', '.join(map(str, CH8_PULSE_MS))} ms, got "
                                              f"{pulse_ms!r}")
        spec = ch8_system(pulse_ms)
    if calibration is not None:
        try:
            spec = spec.with_(beam=spec.beam.calibrated(calibration))
        except ValueError as exc:                  # get_calibration names the known ones
            raise SpecOptionError("calibration", str(exc)) from None
    if step is not None:
        if given["pulse_ms"] is not None:
            raise SpecOptionError("step", "give step or pulse_ms, not both (pulse_ms sets the "
                                          "step of ch8)")
        if step not in STEPS:
            raise SpecOptionError("step", f"expected one of {', '.join(map(str, STEPS))}, got "
                                          f"{step!r}")
        spec = spec.with_(beam=spec.beam.with_(step=step))
    return with_target(spec, target_ms)


def with_target(spec, target_ms):
    """``spec`` with a lower target (and cap); :class:`SpecOptionError` when it is above the
    spec's own (the board's system, which comes from its bitstream, uses this)."""
    if target_ms is None:
        return spec
    _positive_int("target_ms", target_ms)
    if target_ms > spec.beam.max_fitness:
        raise SpecOptionError("target_ms", f"at most {spec.beam.max_fitness} ms for {spec.name},"
                                           f" got {target_ms}")
    return spec.with_(beam=spec.beam.with_(max_fitness=target_ms))


#: How a system evaluates an offspring: ``incremental`` (the incremental evaluation unit walks
#: the parent's visit log and simulates from the divergence; docs/incremental.md) or ``plain``
#: (every offspring from reset, as in the thesis). The same log either way.
EVALUATIONS = ("incremental", "plain")


def incremental_refusal(spec):
    """Why ``spec`` cannot evaluate incrementally (None: it can). The unit resumes the beam
    simulator in hardware, one step a clock after the controller's answer, with one GA unit's
    offspring against its parent."""
    if not spec.hardware_simulation:
        return (f"{spec.name} simulates the beam in the control program, so there is no beam "
                f"simulator in hardware for the incremental evaluation unit to resume")
    if not spec.vfpga.steps_as_it_answers:
        return (f"the {spec.vfpga} vFPGA answers {spec.controller_latency} clocks after a "
                f"state and the simulation steps every {spec.step_period} clocks; the "
                f"incremental evaluation needs a controller that answers within its step "
                f"(vfpga {VfpgaVariant.TWO_STAGE} or {VfpgaVariant.COMBINATIONAL})")
    if spec.units != 1:
        return f"{spec.name} has {spec.units} GA units; the incremental evaluation takes one"
    return None


def check_evaluation(evaluation):
    """``evaluation`` if it is one of :data:`EVALUATIONS` or None; SpecOptionError naming the
    words otherwise."""
    if evaluation is not None and evaluation not in EVALUATIONS:
        raise SpecOptionError("evaluation", f"expected one of {', '.join(EVALUATIONS)}, got "
                                            f"{evaluation!r}")
    return evaluation


def evaluation_for(spec, evaluation=None):
    """How ``spec`` evaluates its offspring: ``evaluation`` (one of :data:`EVALUATIONS`) if the
    system allows it, or by default (None) incremental wherever it can and plain elsewhere.
    :class:`SpecOptionError` (option ``evaluation``) for an unknown word, or for incremental
    where the system cannot have it (saying why)."""
    check_evaluation(evaluation)
    refusal = incremental_refusal(spec)
    if evaluation is None:
        return "plain" if refusal else "incremental"
    if evaluation == "incremental" and refusal:
        raise SpecOptionError("evaluation", f"incremental is not possible here: {refusal}; "
                                            f"evaluate with plain")
    return evaluation
