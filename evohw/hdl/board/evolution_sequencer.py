"""One evolution of the ch.9 control program, a generation at a time, in gateware."""

from amaranth.hdl import Module, Signal
from amaranth.lib import stream, wiring
from amaranth.lib.wiring import In, Out

from evohw.hdl.board.generation_log import LogEntry
from evohw.hdl.board.pending_controls import ControlFlags, StartArgs
from evohw.params.board import LOG_FORCE_EVERY
from evohw.params.ga import MAX_POINTS, RATE_THRESHOLDS_MS

__all__ = ["EvolutionSequencer"]


class EvolutionSequencer(wiring.Component):
    """The generations of one evolution: mutate (the rate from the best fitness,
    :func:`evohw.params.ga.ch9_rate`), evaluate, replace if the offspring is at least as fit as
    the best, log or report, check for the end; generation 0 evaluates the random parent of
    the GA reset (docs/systems.md, Control program).

    It drives the system's GA and simulation lines while it runs. Where the host is concerned
    (a report to send, a query to answer, a pause, the end) it hands over to the
    :class:`~evohw.hdl.board.control_unit.ControlUnit` by a one-clock request and waits until
    ``proceed`` brings it back to the end-of-generation check. A hand-over takes no clock: the
    control unit acts on the request in its clock.

    Parameters
    ----------
    settle : int
        Clocks a controller needs to answer a new configuration or state (its latency + 1).
    incremental : bool
        The system has the incremental evaluation's lines: every offspring after generation 0
        is evaluated with ``sim_resume`` unless the run's flags ask for ``plain``, and each
        accepted run becomes the parent's (``accept``).

    Members
    -------
    begin : In(1)
        Start a new evolution with ``run_args`` (from idle).
    clear : In(1)
        The generation, fitnesses, rate and success to 0 (a reset or a new evolution).
    proceed : In(1)
        Back to the end-of-generation check (after a hand-over).
    run_args : In(StartArgs)
        The "start" fields, taken at ``begin``.
    pending : In(ControlFlags)
        The controls waiting (reset, stop and pause end or hold the evolution).
    queued, answer : In(1)
        A query waits; the control unit answers it by a report (the check then hands over).
    ga_busy, done : In(1); sim_fitness : In(32)
        The system's status: the GA works, the evaluation is over and its fitness.
    seed : Out(32); rate : Out(2)
    seed_load, ga_reset, mutate, replace, sim_reset : Out(1)
    sim_resume, accept : Out(1)
        Only with ``incremental``.
        The system's control lines.
    log : Out(stream.Signature(LogEntry))
        The compact log's entries (the run's ``log`` flag).
    report, serve, pause, finish, abort : Out(1)
        Hand-overs, one clock each: send the fitness report; a query is served from the check
        (``answer``: by a report); pause; the end (target, generation limit or stop); a reset.
    generation, fitness, best : Out(32); accepted, improved, success : Out(1)
    rate_points : Out(range(MAX_POINTS + 1))
        The evolution's state, for the reports (the rate: of the last mutation; 0: none).
    evaluating : Out(1)
        An offspring is being evaluated.
    add_steps : Out(1)
        Only without ``incremental``: a run from reset ended with ``sim_fitness`` steps.
    """

    def __init__(self, *, settle, incremental):
        self._settle = settle
        self._incremental = bool(incremental)
        lines = ({"sim_resume": Out(1), "accept": Out(1)} if incremental
                 else {"add_steps": Out(1)})
        super().__init__({
            "begin":       In(1),
            "clear":       In(1),
            "proceed":     In(1),
            "run_args":    In(StartArgs),
            "pending":     In(ControlFlags),
            "queued":      In(1),
            "answer":      In(1),
            "ga_busy":     In(1),
            "done":        In(1),
            "sim_fitness": In(32),
            "seed":        Out(32),
            "rate":        Out(2),
            "seed_load":   Out(1),
            "ga_reset":    Out(1),
            "mutate":      Out(1),
            "replace":     Out(1),
            "sim_reset":   Out(1),
            **lines,
            "log":         Out(stream.Signature(LogEntry)),
            "report":      Out(1),
            "serve":       Out(1),
            "pause":       Out(1),
            "finish":      Out(1),
            "abort":       Out(1),
            "generation":  Out(32),
            "fitness":     Out(32),
            "best":        Out(32),
            "accepted":    Out(1),
            "improved":    Out(1),
            "success":     Out(1),
            "rate_points": Out(range(MAX_POINTS + 1)),
            "evaluating":  Out(1),
        })

    def elaborate(self, platform):
        m = Module()
        run = Signal(StartArgs, name="run")              # this evolution's "start" fields
        generation, fitness, best = self.generation, self.fitness, self.best
        since_report = Signal(32, name="since_report")
        wait = Signal(range(self._settle + 1), name="wait")   # clocks left in a waiting state
        with m.If(wait != 0):
            m.d.sync += wait.eq(wait - 1)
        # ch.9 rate schedule: one point fewer at each threshold of the best fitness.
        next_rate = Signal(range(MAX_POINTS + 1), name="next_rate")
        m.d.comb += [next_rate.eq(MAX_POINTS - sum((best >= t) for t in RATE_THRESHOLDS_MS)),
                     self.rate.eq(next_rate - 1), self.seed.eq(run.seed)]
        with m.If(self.clear):
            m.d.sync += [r.eq(0) for r in (generation, fitness, best, self.accepted,
                                           self.rate_points, self.success)]

        with m.FSM(name="evolution") as fsm:
            with m.State("IDLE"):                        # not evolving, or handed over
                with m.If(self.begin):
                    m.d.sync += [run.eq(self.run_args), since_report.eq(0)]
                    m.next = "SEED"
                with m.Elif(self.proceed):
                    m.next = "CHECK"
            with m.State("SEED"):                        # load the LFSR, then the GA reset
                with m.If(~self.ga_busy):
                    m.d.comb += self.seed_load.eq(1)
                    m.next = "GA_RESET"
            with m.State("GA_RESET"):
                m.d.comb += self.ga_reset.eq(1)
                m.d.sync += wait.eq(1)
                m.next = "GA_WAIT"
            with m.State("GA_WAIT"):                     # the command line is low again
                with m.If((wait == 0) & ~self.ga_busy):
                    m.next = "EVALUATE"
            with m.State("EVALUATE"):
                # generation 0 from reset; later offspring against the parent's visit log
                if self._incremental:
                    with m.If(~run.flags.plain & (generation != 0)):
                        m.d.comb += self.sim_resume.eq(1)
                    with m.Else():
                        m.d.comb += self.sim_reset.eq(1)
                else:
                    m.d.comb += self.sim_reset.eq(1)
                m.d.sync += wait.eq(self._settle)
                m.next = "EVAL_WAIT"
            with m.State("EVAL_WAIT"):
                with m.If((wait == 0) & self.done):
                    # equal fitness is accepted too; generation 0 always is
                    better = (generation == 0) | (self.sim_fitness >= best)
                    m.d.sync += [fitness.eq(self.sim_fitness), self.accepted.eq(better),
                                 self.improved.eq((generation != 0) & (self.sim_fitness > best))]
                    with m.If(better):
                        m.d.sync += best.eq(self.sim_fitness)
                        if self._incremental:            # its run is the parent's now
                            m.d.comb += self.accept.eq(1)
                    if not self._incremental:            # every run from reset
                        m.d.comb += self.add_steps.eq(1)
                    with m.If(better & (generation != 0)):
                        m.next = "REPLACE"
                    with m.Else():
                        m.next = "REPORT"
            with m.State("REPLACE"):
                m.d.comb += self.replace.eq(1)
                m.next = "REPORT"
            with m.State("REPORT"):
                self._report(m, run, since_report)
            with m.State("CHECK"):
                self._check(m, run)
            with m.State("MUTATE"):
                with m.If(~self.ga_busy):
                    m.d.comb += self.mutate.eq(1)
                    m.d.sync += [generation.eq(generation + 1), self.rate_points.eq(next_rate),
                                 wait.eq(1)]
                    m.next = "MUTATE_WAIT"
            with m.State("MUTATE_WAIT"):
                with m.If((wait == 0) & ~self.ga_busy):
                    m.next = "EVALUATE"
            m.d.comb += self.evaluating.eq(fsm.ongoing("EVALUATE") | fsm.ongoing("EVAL_WAIT"))
        return m

    def _report(self, m, run, since_report):
        """The REPORT state. The log: each generation whose offspring scored otherwise than the
        best before it, and one at least every LOG_FORCE_EVERY generations; or a fitness report
        every ``report_every``-th generation (0 counts) and at each improvement if asked."""
        generation = self.generation
        equal = (generation != 0) & self.accepted & ~self.improved
        forced = generation[:LOG_FORCE_EVERY.bit_length() - 1] == 0
        periodic = (run.report_every != 0) & (since_report + 1 >= run.report_every)
        with m.If(run.flags.log):
            with m.If(equal & ~forced):
                m.next = "CHECK"
            with m.Else():
                m.d.comb += [self.log.valid.eq(1), self.log.payload.generation.eq(generation),
                             self.log.payload.fitness.eq(self.fitness)]
                with m.If(self.log.ready):               # (full: wait for the line)
                    m.next = "CHECK"
        with m.Else():
            with m.If(periodic | (generation == 0)):
                m.d.sync += since_report.eq(0)
            with m.Else():
                m.d.sync += since_report.eq(since_report + 1)
            with m.If((generation == 0) | periodic
                      | (run.flags.report_improvements & self.improved)):
                m.d.comb += self.report.eq(1)
                m.next = "IDLE"
            with m.Else():
                m.next = "CHECK"

    def _check(self, m, run):
        """The CHECK state: the end of a generation. A reset, the target, the generation limit
        or a stop end the evolution; a pause holds it; a query waiting is served; otherwise
        the next generation."""
        pending = self.pending
        with m.If(pending.reset):
            m.d.comb += self.abort.eq(1)
            m.next = "IDLE"
        with m.Elif(self.best >= run.target_ms):
            m.d.sync += self.success.eq(1)
            m.d.comb += self.finish.eq(1)
            m.next = "IDLE"
        with m.Elif(((run.max_generations != 0) & (self.generation >= run.max_generations))
                    | pending.stop):
            m.d.comb += self.finish.eq(1)
            m.next = "IDLE"
        with m.Elif(pending.pause):
            m.d.comb += self.pause.eq(1)
            m.next = "IDLE"
        with m.Elif(self.queued):                        # (a replay waits for the end)
            m.d.comb += self.serve.eq(1)
            with m.If(self.answer):
                m.next = "IDLE"
        with m.Else():
            m.next = "MUTATE"
