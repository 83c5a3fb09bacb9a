"""The hardware simulation unit: maths, registered sensor word, fitness, completion, clock
speed."""

from amaranth.hdl import Module, Mux, Signal
from amaranth.lib import wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.beam.clock_speed import ClockSpeedUnit
from evohw.hdl.beam.completion import CompletionUnit
from evohw.hdl.beam.fitness_counter import FitnessCounter
from evohw.hdl.beam.math_unit import BeamMath
from evohw.hdl.beam.sensor_encoder import SensorEncoder, one_hot_bins, sensor_word_constant
from evohw.hdl.layouts import BeamState, SensorWord, beam_load_signature
from evohw.params.beam import BeamParams

__all__ = ["BeamSimulator"]


class BeamSimulator(wiring.Component):
    """Thesis Fig. 9-6 in one block. Bit-exact with :class:`evohw.sim.beam.model.BeamModel`.

    A simulation step is taken on each clock-speed tick while not ``done``; the fitness counts the
    steps taken; once ``done`` the state freezes until ``reset``. The motor bit sampled on a tick
    is the controller's response to ``state`` (the state after the previous step).

    Parameters
    ----------
    params : BeamParams
    period : int
        System clocks per step in fast mode (see
        :class:`evohw.hdl.beam.clock_speed.ClockSpeedUnit`).
    loadable : bool
        Add the ``load`` port: the incremental evaluation
        (:class:`evohw.hdl.systems.incremental.IncrementalEvaluation`) resumes a run from a
        state it recorded.
    registered_next : bool
        The maths register the next state a clock after each change of the state
        (:class:`evohw.hdl.beam.math_unit.BeamMath`), so the next sensor word is formed from
        registers: the clock path ends at the maths' registers. Needs ``period`` >= 2; in
        single-step mode the strobe's rising edges must be at least 2 clocks apart.

    Members
    -------
    motor : In(1)
        Motor direction from the controller.
    reset : In(1)
        Simulation reset control line: start state, fitness 0 (the domain reset does the same).
    load : In(beam_load_signature())
        Only when ``loadable``: on a clock with ``load.valid``, state ``load.state`` after
        ``load.fitness`` steps, on the next clock; the clock-speed count restarts as on a reset,
        so the first step from the loaded state comes ``period`` clocks later (``reset`` wins).
    single : In(1)
        Single-step mode select.
    strobe : In(1)
        Single-step control line: one step per rising edge in single-step mode.
    state : Out(SensorWord)
        The 32-bit one-hot controller input word.
    fitness : Out(32)
        Steps (ms) since reset.
    done : Out(1)
        Simulation complete: end-stop reached or fitness at ``params.max_fitness``.
    finished : Out(1)
        The ball is beyond an end-stop.
    tick : Out(1)
        A step is taken on this clock (observation).
    plant : Out(BeamState)
        Observation: the state registers (ball position, ball speed, beam position).
    """

    def __init__(self, params=None, *, period=1, loadable=False, registered_next=False):
        params = BeamParams.ensure(params)
        self._params = params
        ClockSpeedUnit.check_period(period)
        if registered_next and period < 2:
            raise ValueError(f"registered_next needs a step at most every 2 clocks, not a "
                             f"period of {period}")
        self._period = period
        self._loadable = bool(loadable)
        self._registered_next = bool(registered_next)
        load = {"load": In(beam_load_signature())} if loadable else {}
        super().__init__({
            "motor":    In(1),
            "reset":    In(1),
            **load,
            "single":   In(1),
            "strobe":   In(1),
            "state":    Out(SensorWord),
            "fitness":  Out(32),
            "done":     Out(1),
            "finished": Out(1),
            "tick":     Out(1),
            "plant":    Out(BeamState),
        })

    @property
    def params(self):
        return self._params

    @property
    def period(self):
        return self._period

    #: Clocks from the tick that samples ``motor`` to the new ``state``/``fitness``/``done``
    #: (the sensor word is registered beside the state it encodes).
    latency = BeamMath.latency

    def elaborate(self, platform):
        m = Module()
        p = self._params
        m.submodules.clock = clock = ClockSpeedUnit(self._period)
        m.submodules.math = math = BeamMath(p, loadable=self._loadable,
                                            registered_next=self._registered_next)
        m.submodules.fitness_counter = fitness = FitnessCounter(loadable=self._loadable)
        m.submodules.completion = completion = CompletionUnit(p.max_fitness)

        step = Signal()                          # a step is taken: tick while not done

        # The sensor word is a register that follows the state registers: it takes the word of
        # the state they take, formed from the next state's candidates before the motor bit is
        # known (the beam field for both directions, one picked by the motor). The system's
        # loop (state word, controller, next state) then holds the controller and a
        # multiplexer, not the encoder's comparators after the state registers.
        word = Signal(SensorWord, name="word",
                      init=sensor_word_constant(p.start_x, p.start_v, p.start_b, p))
        next_word = Signal(SensorWord, name="next_word")
        m.d.comb += [
            next_word.ball.eq(one_hot_bins(math.x_next, p.ball_edges)),
            next_word.speed.eq(one_hot_bins(math.v_next, p.speed_edges)),
            next_word.beam.eq(Mux(self.motor, one_hot_bins(math.b_up, p.beam_edges),
                                  one_hot_bins(math.b_down, p.beam_edges))),
        ]
        if self._loadable:                       # the word of a loaded state
            m.submodules.load_encoder = load_encoder = SensorEncoder(p)
            m.d.comb += load_encoder.state.eq(self.load.state)
        with m.If(self.reset):
            m.d.sync += word.eq(SensorWord.const(
                sensor_word_constant(p.start_x, p.start_v, p.start_b, p)))
        if self._loadable:
            with m.Elif(self.load.valid):
                m.d.sync += word.eq(load_encoder.word)
        with m.Elif(step):
            m.d.sync += word.eq(next_word)
        m.d.comb += [
            step.eq(clock.tick & ~completion.done),
            clock.single.eq(self.single),
            clock.strobe.eq(self.strobe),
            # (a load restarts the period count as a reset does)
            clock.reset.eq(self.reset | self.load.valid if self._loadable else self.reset),

            math.en.eq(step),
            math.reset.eq(self.reset),
            math.motor.eq(self.motor),

            fitness.en.eq(step),
            fitness.reset.eq(self.reset),

            completion.finished.eq(math.finished),
            completion.fitness.eq(fitness.count),

            self.state.eq(word),
            self.fitness.eq(fitness.count),
            self.done.eq(completion.done),
            self.finished.eq(math.finished),
            self.tick.eq(step),
        ]
        if self._loadable:
            m.d.comb += [math.load.eq(self.load.valid), math.load_state.eq(self.load.state),
                         fitness.load.eq(self.load.valid),
                         fitness.load_count.eq(self.load.fitness)]
        m.d.comb += self.plant.eq(math.state)    # the state registers, out
        return m
