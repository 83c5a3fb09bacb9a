"""Mathematical simulation unit: the ball-beam state registers and their 1-ms update."""

from amaranth.hdl import Module, Mux, signed
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.layouts import BeamState
from evohw.params.beam import EQ, BeamParams

__all__ = ["BeamMath"]


class BeamMath(wiring.Component):
    """The integer ball-beam equations in hardware: five multipliers by constants, shifts, no
    dividers. Bit-exact with :func:`evohw.sim.beam.model.next_state`.

    All three registers update together from the current state on a clock where ``en`` is high.
    Products are formed at their full width (Amaranth widens arithmetic), so no intermediate can
    wrap; only the 32-bit registers truncate, which the reachable range never exercises
    (:func:`evohw.params.beam.reachable_bounds`).

    Parameters
    ----------
    params : BeamParams
    loadable : bool
        Add the ``load`` port (the incremental evaluation resumes a run from a recorded state).
    registered_next : bool
        Register the next state (``x_next``, ``v_next``, ``b_up``, ``b_down``) every clock, for a
        system that steps at most every 2 clocks: a step then takes the registers' values,
        formed in the clock after the state changed, so the multipliers and the 32-bit sums
        end at a register instead of running on into the end-stop test, the sensor encoder and
        the next sensor word in the same clock (those are made from the registers). Steps must
        be at least 2 clocks apart, and from a reset or a load too; the results are the same.

    Members
    -------
    en : In(1)
        Take one simulation step on this clock.
    reset : In(1)
        Load the start state on this clock (wins over ``en``).
    load : In(1)
        Only when ``loadable``: load ``load_state`` on this clock (wins over ``en``; ``reset``
        wins over it).
    load_state : In(BeamState)
        Only when ``loadable``: the state to load.
    motor : In(1)
        Motor direction for the step: 1 moves the beam towards +limit, 0 towards -limit.
    state : Out(BeamState)
        The ball position, ball speed and beam position registers.
    finished : Out(1)
        The ball is beyond an end-stop: a register that follows ``state.x`` (it is loaded with
        the end-stop test of the value ``x`` is loaded with), so that the completion unit's path
        to the step enable starts at a flip-flop rather than after two 32-bit comparisons.
    x_next, v_next : Out(signed(32))
        The state the next step gives (combinational, or with ``registered_next`` registers
        that follow the state a clock late; the motor does not enter them).
    b_up, b_down : Out(signed(32))
        The beam position the next step gives with the motor at 1 and at 0 (as ``x_next``):
        the sensor word of the next state is formed from both before the motor bit is known
        (:class:`evohw.hdl.beam.simulator.BeamSimulator`).
    """

    def __init__(self, params=None, *, loadable=False, registered_next=False):
        params = BeamParams.ensure(params)
        self._params = params
        self._loadable = bool(loadable)
        self._registered_next = bool(registered_next)
        load = {"load": In(1), "load_state": In(BeamState)} if loadable else {}
        super().__init__({
            "en":       In(1),
            "reset":    In(1),
            **load,
            "motor":    In(1),
            "state":    Out(BeamState, init=dict(x=params.start_x, v=params.start_v,
                                                 b=params.start_b)),
            "finished": Out(1, init=self.beyond_end_stop(params.start_x, params)),
            "x_next":   Out(signed(32)),
            "v_next":   Out(signed(32)),
            "b_up":     Out(signed(32)),
            "b_down":   Out(signed(32)),
        })

    @property
    def params(self):
        return self._params

    @property
    def registered_next(self):
        return self._registered_next

    #: Clocks from ``en`` (motor sampled) to the new ``state``.
    latency = 1

    @staticmethod
    def beyond_end_stop(x, params):
        """The ball at ``x`` (a value or an int) is beyond an end-stop."""
        if isinstance(x, int):
            return not params.stop_left <= x <= params.stop_right
        return (x < params.stop_left) | (x > params.stop_right)

    def elaborate(self, platform):
        m = Module()
        p = self._params
        x, v, b = self.state.x, self.state.v, self.state.b

        # x_next = x + 1049 v / 2^20 + (101 x + 24 b) / 2^24   (floor: arithmetic shifts)
        x_next = x + ((v * EQ.c_xv) >> EQ.s_xv) + ((x * EQ.c_xx + b * EQ.c_xb) >> EQ.s_xa)
        # v_next = v + (786 x + 184 b) / 2^16
        v_next = v + ((x * EQ.c_vx + b * EQ.c_vb) >> EQ.s_va)
        # b_next = min(b + STEP, +limit) if motor else max(b - STEP, -limit)
        b_up, b_down = b + p.step, b - p.step
        beyond = self.beyond_end_stop
        # the next state, at 32 bits as the state registers take it
        nexts = [(self.x_next, x_next), (self.v_next, v_next),
                 (self.b_up, Mux(b_up > p.limit, p.limit, b_up)),
                 (self.b_down, Mux(b_down < -p.limit, -p.limit, b_down))]
        domain = m.d.sync if self._registered_next else m.d.comb
        domain += [port.eq(value) for port, value in nexts]
        # (registered: the end-stop test is made in the step's clock, after the register)
        next_beyond = beyond(self.x_next, p)
        b_next = Mux(self.motor, self.b_up, self.b_down)

        with m.If(self.reset):
            m.d.sync += [x.eq(p.start_x), v.eq(p.start_v), b.eq(p.start_b),
                         self.finished.eq(beyond(p.start_x, p))]
        if self._loadable:
            with m.Elif(self.load):
                m.d.sync += [self.state.eq(self.load_state),
                             self.finished.eq(beyond(self.load_state.x, p))]
        with m.Elif(self.en):
            # (the end-stop test of the 32-bit value the register takes, as if made after it)
            m.d.sync += [x.eq(self.x_next), v.eq(self.v_next), b.eq(b_next),
                         self.finished.eq(next_beyond)]
        return m
