"""The single-step replay of the best controller, a beam-state packet per chosen step."""

from amaranth.hdl import Module, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

__all__ = ["ReplayStepper"]


class ReplayStepper(wiring.Component):
    """Runs the simulation from reset in single-step mode and asks for a beam-state report
    every ``period``-th step and at the last one (docs/board.md, Replay): the end of the run,
    ``max_ms`` reached, or a stop, reset or "graphics off" waiting. Every step's state enters
    the replay's running checksum (``crc_start``, ``crc_valid``), whichever steps are sent.

    A report is handed to the :class:`~evohw.hdl.board.control_unit.ControlUnit` by ``send``
    (one clock, with ``last`` at the last one); it answers with ``proceed`` (the next step)
    or, after the last, ``end``.

    Parameters
    ----------
    settle : int
        Clocks the controller needs to answer a new state (its latency + 1): a strobe is high
        and low that long, and a state is read that long after it changes.

    Members
    -------
    begin, proceed, end, clear : In(1)
        Start a replay (from idle); the next step (after a report); the replay is over;
        single-step mode off (a reset).
    period : In(16); max_ms : In(32)
        Every ``period``-th step is sent; the replay ends at ``max_ms`` (0: at the end).
    stop_now : In(1)
        A stop, reset or "graphics off" waits: the state now is the last.
    done : In(1); fitness : In(32)
        The simulation's.
    single, sim_reset, strobe : Out(1)
        The system's single-step lines.
    crc_start, crc_valid : Out(1)
        Restart the checksum; this step's state enters it.
    send, last : Out(1)
        A report of this state; it is the last.
    """

    def __init__(self, *, settle):
        self._settle = settle
        super().__init__({
            "begin":     In(1),
            "proceed":   In(1),
            "end":       In(1),
            "clear":     In(1),
            "period":    In(16),
            "max_ms":    In(32),
            "stop_now":  In(1),
            "done":      In(1),
            "fitness":   In(32),
            "single":    Out(1),
            "sim_reset": Out(1),
            "strobe":    Out(1),
            "crc_start": Out(1),
            "crc_valid": Out(1),
            "send":      Out(1),
            "last":      Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        settle = self._settle
        wait = Signal(range(2 * settle + 1), name="wait")     # clocks left in a waiting state
        until_frame = Signal(16, name="until_frame")
        with m.If(wait != 0):
            m.d.sync += wait.eq(wait - 1)
        with m.If(self.clear):
            m.d.sync += self.single.eq(0)

        with m.FSM(name="replay"):
            with m.State("IDLE"):
                with m.If(self.begin):
                    m.next = "BEGIN"
            with m.State("BEGIN"):
                m.d.comb += self.crc_start.eq(1)
                m.d.sync += [self.single.eq(1), wait.eq(1), until_frame.eq(0)]
                m.next = "RESET"
            with m.State("RESET"):
                with m.If(wait == 0):
                    m.d.comb += self.sim_reset.eq(1)
                    m.d.sync += wait.eq(settle)
                    m.next = "LOOK"
            with m.State("LOOK"):
                with m.If(wait == 0):                   # this step's state, settled
                    m.d.comb += self.crc_valid.eq(1)
                    last = self.done | ((self.max_ms != 0) & (self.fitness >= self.max_ms)) \
                        | self.stop_now
                    with m.If(last | (until_frame == 0)):
                        m.d.sync += until_frame.eq(self.period - 1)
                        m.d.comb += [self.send.eq(1), self.last.eq(last)]
                        m.next = "HELD"
                    with m.Else():
                        m.d.sync += until_frame.eq(until_frame - 1)
                        m.next = "STEP"
            with m.State("STEP"):                       # one step, then let it settle
                m.d.comb += self.strobe.eq(1)
                m.d.sync += wait.eq(2 * settle - 1)
                m.next = "LOOK"
            with m.State("HELD"):                       # a report is on its way
                with m.If(self.proceed):
                    m.next = "STEP"
                with m.Elif(self.end):
                    m.d.sync += self.single.eq(0)
                    m.next = "IDLE"
        return m
