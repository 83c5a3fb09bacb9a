"""Parameters of the integer ball-beam simulation: equation constants and calibrated values.

Everything a beam simulation needs that is not state lives here, once: the fixed constants of the
thesis' integer equations (docs/beam.md, Integer model), the sensor discretisation (Sensors), the
motor's pulse periods (Pulse periods) and the named calibrations of the unpublished constants,
fitted to the thesis' Tables 9-3 (free roll) and 9-4 (motor driven; Calibration). The calibrated
numbers are produced by ``python -m evohw.sim.beam.calibrate`` and committed below;
``tests/test_calibration.py`` checks that the script still reproduces each of them.
"""

from dataclasses import asdict, dataclass, field, replace

from evohw.params.sensors import BALL_BINS, BEAM_BINS, SPEED_BINS

__all__ = [
    "EQ", "PULSE_STEP", "STEPS", "step_for_pulse", "BeamParams", "Calibration", "CALIBRATIONS",
    "DEFAULT_CALIBRATION", "get_calibration", "calibration_of", "reachable_bounds",
]


@dataclass(frozen=True)
class _Equations:
    """Constants of the integer equations (all state is scaled by 10,000, one step = 1 ms)::

        x_next = x + (c_xv*v >> s_xv) + ((c_xx*x + c_xb*b) >> s_xa)
        v_next = v + ((c_vx*x + c_vb*b) >> s_va)

    Every ``>>`` is an arithmetic shift (floor division by a power of two), applied to each
    bracketed term separately, exactly as the hardware does it.
    """
    c_xv: int = 1049   # ~ 2^20 / 1000: x += v * dt
    s_xv: int = 20
    c_xx: int = 101    # ~ 2^24 * 12 / 2 / 10^6: x += a * dt^2 / 2, a = 12 x + 2.8 b
    c_xb: int = 24     # ~ 2^24 * 2.8 / 2 / 10^6
    s_xa: int = 24
    c_vx: int = 786    # ~ 2^16 * 12 / 1000: v += a * dt
    c_vb: int = 184    # ~ 2^16 * 2.8 / 1000
    s_va: int = 16


EQ = _Equations()

#: Beam movement per millisecond at full motor speed (STEP), by the motor's pulse period in ms:
#: one 10,000-unit pulse every 8, 4, 2 or 1 ms.
PULSE_STEP = {8: 1250, 4: 2500, 2: 5000, 1: 10_000}
#: The STEP values, slowest first.
STEPS = tuple(PULSE_STEP.values())


def step_for_pulse(pulse_ms, choices=tuple(PULSE_STEP)):
    """STEP of a motor pulse period; ValueError naming the period when it is not one of
    ``choices``."""
    if pulse_ms not in choices:
        raise ValueError(f"pulse_ms must be one of {', '.join(map(str, choices))} (ms), "
                         f"got {pulse_ms!r}")
    return PULSE_STEP[pulse_ms]


@dataclass(frozen=True)
class Calibration:
    """One named set of the beam's unpublished constants (start x, sensor edges, end-stops),
    fitted to the thesis' published tables by ``python -m evohw.sim.beam.calibrate --calibration
    NAME`` (``make calibrate``; docs/beam.md, Calibration).

    No one set reproduces both of the thesis' facts about its ch.9 plant (docs/thesis-
    figures.md): fitted to Table 9-3 alone the evolution is as hard as the thesis reports, fitted
    to Tables 9-3 and 9-4 together every Table 9-4 event is exact but the task gets much easier.
    So both are kept, by name, and every command that chooses a system takes ``--calibration``.
    """
    name: str
    fitted_to: str
    why: str
    start_x: int
    ball_edges: tuple
    speed_edges: tuple
    beam_edges: tuple
    stop_left: int
    stop_right: int

    #: The BeamParams fields a calibration sets.
    FIELDS = ("start_x", "ball_edges", "speed_edges", "beam_edges", "stop_left", "stop_right")

    def constants(self):
        """``{field: value}`` of the BeamParams fields it sets."""
        return {name: getattr(self, name) for name in self.FIELDS}

    def to_dict(self):
        """What a run record keeps of it: the name, what it is fitted to, the constants."""
        return dict(name=self.name, fitted_to=self.fitted_to,
                    **{k: list(v) if isinstance(v, tuple) else v
                       for k, v in self.constants().items()})


_BALL_EDGES = (
    -185_000, -165_000, -140_000, -118_000, -97_500, -72_000, -51_500, -31_000, -11_000,
    20_000, 40_000, 61_000, 81_000, 107_000, 127_000, 148_000, 173_000, 194_000,
)

# --- Fitted by `python -m evohw.sim.beam.calibrate` (do not edit by hand; `make calibrate`
# prints these entries and `--check` compares them with a new fit) -------------------------------
CALIBRATIONS = {c.name: c for c in (
    Calibration(
        "evolution", "Table 9-3",
        "the thesis' evolution difficulty (its ~100,000 generations on ch.9); Table 9-4's speed "
        "row misses by 83 ms",
        start_x=-191_520,
        ball_edges=_BALL_EDGES,
        speed_edges=(-44_799, 44_800),
        beam_edges=(-720_000, -520_000, -320_000, -120_000, 80_000, 280_000, 480_000, 680_000,
                    880_000),
        stop_left=-195_000,
        stop_right=195_000,
    ),
    Calibration(
        "trace", "Tables 9-3 and 9-4",
        "every Table 9-4 event exact; evolution on ch.9 is about 15x easier than the thesis "
        "reports",
        start_x=-191_520,
        ball_edges=_BALL_EDGES,
        speed_edges=(-6_200, 44_800),
        beam_edges=(-719_000, -519_000, -319_000, -119_000, 81_000, 281_000, 481_000, 681_000,
                    881_000),
        stop_left=-194_400,
        stop_right=209_000,
    ),
)}
# -------------------------------------------------------------------------------------------------

#: The calibration of every system unless another is named: evolution is what the system is for.
DEFAULT_CALIBRATION = "evolution"


def get_calibration(name):
    """The :class:`Calibration` called ``name``; ValueError naming the known ones."""
    try:
        return CALIBRATIONS[name]
    except KeyError:
        raise ValueError(f"unknown calibration {name!r}; expected one of "
                         f"{', '.join(CALIBRATIONS)}") from None


def calibration_of(params):
    """The name of the calibration whose constants ``params`` has, or None (constants of its
    own)."""
    for name, cal in CALIBRATIONS.items():
        if all(getattr(params, k) == v for k, v in cal.constants().items()):
            return name
    return None


_DEFAULT = CALIBRATIONS[DEFAULT_CALIBRATION]


def _check_edges(name, edges, count):
    if len(edges) != count:
        raise ValueError(f"{name} must have {count} edges, got {len(edges)}")
    if any(not isinstance(e, int) for e in edges):
        raise TypeError(f"{name} must be integers, got {edges!r}")
    if any(a >= b for a, b in zip(edges, edges[1:])):
        raise ValueError(f"{name} must be strictly increasing, got {edges!r}")


@dataclass(frozen=True)
class BeamParams:
    """One configuration of the integer ball-beam simulation.

    Discretisation rule, the same for all three sensor fields: a value's bin is the number of
    edges it is greater than or equal to. So ball bin 0 is ``x < ball_edges[0]`` (= -185,000),
    and a value equal to an edge belongs to the bin above it.

    Parameters
    ----------
    step : int
        Beam movement per 1 ms step at full motor speed (:data:`PULSE_STEP`: 1250, 2500, 5000 or
        10,000).
    limit : int
        The beam saturates at +-limit.
    max_fitness : int
        Completion cap in ms (300,000 for the ch.9 hardware-simulation setup, 500,000 for ch.8).
    start_x, start_v, start_b : int
        Reset state: ball near the left end, at rest, beam at +limit (left side up).
    ball_edges : tuple of 18 ints
    speed_edges : tuple of 2 ints
    beam_edges : tuple of 9 ints
    stop_left, stop_right : int
        End-stops: the evaluation is finished once ``x < stop_left`` or ``x > stop_right``.

    Raises
    ------
    ValueError, TypeError
        Naming the parameter and the bad value.
    """
    step: int = 1250
    limit: int = 900_000
    max_fitness: int = 300_000
    start_x: int = _DEFAULT.start_x
    start_v: int = 0
    start_b: int = 900_000
    ball_edges: tuple = field(default=_DEFAULT.ball_edges)
    speed_edges: tuple = field(default=_DEFAULT.speed_edges)
    beam_edges: tuple = field(default=_DEFAULT.beam_edges)
    stop_left: int = _DEFAULT.stop_left
    stop_right: int = _DEFAULT.stop_right

    def __post_init__(self):
        for name in ("step", "limit", "max_fitness", "start_x", "start_v", "start_b",
                     "stop_left", "stop_right"):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool):
                raise TypeError(f"{name} must be an integer, got {value!r}")
        for name in ("ball_edges", "speed_edges", "beam_edges"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        if not 0 < self.limit < 2**31:
            raise ValueError(f"limit must be in 1..2^31-1, got {self.limit}")
        if not 0 < self.step <= self.limit:
            raise ValueError(f"step must be in 1..limit ({self.limit}), got {self.step}")
        if not 0 < self.max_fitness < 2**32:
            raise ValueError(f"max_fitness must be in 1..2^32-1, got {self.max_fitness}")
        if abs(self.start_b) > self.limit:
            raise ValueError(f"start_b must be within +-limit ({self.limit}), got {self.start_b}")
        if not self.stop_left < self.start_x < self.stop_right:
            raise ValueError(f"start_x ({self.start_x}) must lie between the end-stops "
                             f"({self.stop_left}, {self.stop_right})")
        _check_edges("ball_edges", self.ball_edges, BALL_BINS - 1)
        _check_edges("speed_edges", self.speed_edges, SPEED_BINS - 1)
        _check_edges("beam_edges", self.beam_edges, BEAM_BINS - 1)
        # No register may wrap in any reachable state (the models rely on it; see the tests).
        bounds = reachable_bounds(self)
        for name in ("x", "v", "b"):
            if bounds[name] >= 2**31:
                raise ValueError(f"these parameters let |{name}| reach {bounds[name]}, beyond the "
                                 f"32-bit state registers (limit={self.limit}, end-stops "
                                 f"{self.stop_left}..{self.stop_right})")

    @classmethod
    def ensure(cls, params, name="params"):
        """``params`` itself if it is a BeamParams, the defaults for None; TypeError otherwise
        (for constructors that take optional parameters)."""
        if params is None:
            return cls()
        if not isinstance(params, cls):
            raise TypeError(f"{name} must be a BeamParams, not {params!r}")
        return params

    def with_(self, **changes):
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)

    def calibrated(self, name):
        """A copy with the constants of calibration ``name`` (:data:`CALIBRATIONS`)."""
        return replace(self, **get_calibration(name).constants())

    @property
    def calibration(self):
        """The name of the calibration these constants are, or None."""
        return calibration_of(self)

    def to_dict(self):
        """Plain dict (JSON-ready) of every field."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d):
        unknown = set(d) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"unknown beam parameter(s): {', '.join(sorted(unknown))}")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


def reachable_bounds(p):
    """Upper bounds on |x|, |v|, |b| and on the equations' intermediate sums, over every state
    reachable from reset under any motor sequence.

    The simulation freezes once done, so every state that is stepped *from* has
    ``stop_left <= x <= stop_right``. Argument for the speed bound: per step |dv| <= A. If
    ``v_n = V > 0`` then ``v_(n-j) >= V - j*A``, so over the last ``k = V // (2A)`` steps
    ``v >= V/2`` and each step moved the ball right by at least ``c_xv*V/2 / 2^s_xv - 1 - C``
    (C bounds the acceleration term, the 1 the floor). The ball cannot travel more than the
    distance between the end-stops, which caps V; V < 0 is the mirror image.

    Returns a dict: ``x``, ``v``, ``b`` (any reachable state, including the final one past an
    end-stop) and ``dx_v`` = |c_xv*v|, ``dx_a`` = |c_xx*x + c_xb*b|, ``dv`` = |c_vx*x + c_vb*b|
    (the sums formed when stepping from a non-final state).
    """
    xs = max(-p.stop_left, p.stop_right)       # |x| of any state that is stepped from
    bs = p.limit                               # the beam saturates at +-limit
    dv_sum = EQ.c_vx * xs + EQ.c_vb * bs
    dx_a = EQ.c_xx * xs + EQ.c_xb * bs
    a = -(-dv_sum >> EQ.s_va)                  # ceil: per-step |dv| <= A
    c = -(-dx_a >> EQ.s_xa)                    # ceil: |acceleration term of dx| <= C
    span = p.stop_right - p.stop_left

    def travel_lower_bound(speed):             # monotone non-decreasing in speed
        k = speed // (2 * a)
        return k * (EQ.c_xv * speed / 2**(EQ.s_xv + 1) - 1 - c)

    lo, hi = 0, 2**40                          # largest speed whose lower bound fits in the span
    while lo < hi:
        mid = (lo + hi + 1) // 2
        lo, hi = (mid, hi) if travel_lower_bound(mid) <= span else (lo, mid - 1)
    v_stepped = lo
    dx_max = (EQ.c_xv * v_stepped >> EQ.s_xv) + c + 1
    return dict(x=xs + dx_max, v=v_stepped + a, b=bs,
                dx_v=EQ.c_xv * v_stepped, dx_a=dx_a, dv=dv_sum)
