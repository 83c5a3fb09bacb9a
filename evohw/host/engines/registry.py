"""The engines of ``evohw evolve``: one interface, one class each.

Every engine runs the same evolution of a system from a seed into a run record and, for the
same seed, writes the same per-generation log:

* ``model`` — the control program on the bit-exact models
  (:class:`evohw.host.access.model.ModelAccess`);
* ``rtl`` — the control program inside cocotb, on the generated Verilog (Verilator or Icarus);
* ``verilator`` — the control program on the Verilated model, clocked from C++;
* ``fast`` — the compiled engine (:mod:`evohw.sim.engine.compiled`), which can also resume a run;
* ``board`` — a board running the control unit in gateware, real (a serial port) or simulated
  (Verilated, behind a TCP socket); the host only talks packets.

A new engine is one more class in :data:`ENGINES`.
"""

import abc
import asyncio
import threading
import time

from evohw.hdl.designs import system_design
from evohw.host.access.model import ModelAccess
from evohw.host.access.verilator import VerilatedAccess
from evohw.host.board.link import BoardLink
from evohw.host.board.program import run_on_board
from evohw.host.records.columns import columns_to_entries, read_columns
from evohw.host.engines.program_run import run_evolution, run_fast
from evohw.host.engines.run_options import CHECKPOINT_EVERY
from evohw.host.records.record import LOG, STOP_FILE, read_replay
from evohw.params.beam import DEFAULT_CALIBRATION
from evohw.params.board import BAUD, CLOCK_HZ, DEFAULT_VFPGA, BoardSpec
from evohw.params.systems import EVALUATIONS, check_evaluation, evaluation_for
from evohw.params.vfpga import VfpgaVariant
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.toolchain.cocotb_runner import run_bench
from evohw.sim.toolchain.simulators import SIMULATORS, have_simulator
from evohw.sim.toolchain.uart_bridge import build_bridge, start_bridge

__all__ = ["Engine", "ENGINES", "make_engine", "check_engine_options", "engine_options_of",
           "OptionNotTaken"]


class Engine(abc.ABC):
    """One way of running an evolution.

    Members
    -------
    name : str
    description : str
    options : tuple of str
        The keyword options the engine takes (others given to :func:`make_engine` are refused).
    resumable : bool
        The engine can continue an interrupted run from its checkpoint.
    cycles : int or None
        Clocks simulated so far by a clocked engine (for progress), else None.
    """

    name = description = None
    options = ()
    resumable = False
    #: Seconds spent compiling before the run (Verilator, numba), kept out of its wall time.
    compile_s = 0.0
    #: Called with a line of text worth showing the user (a first-use compile starting or
    #: done); set by the command.
    on_note = None

    def note(self, text):
        if self.on_note is not None:
            self.on_note(text)

    @property
    def cycles(self):
        return None

    @abc.abstractmethod
    def run(self, spec, seed, record, *, max_generations=None, replay=True, on_generation=None,
            should_stop=None, resume=False):
        """Evolve ``spec`` from ``seed`` into ``record``
        (a :class:`evohw.host.records.record.RunRecord`);
        ``max_generations`` counts mutate-and-evaluate generations after generation 0.
        ``on_generation(entry)`` sees log entries as they come (all of them, or the last of
        each batch). Returns ``(summary, replay rows or None)``; the summary is None when the
        run stopped early at ``should_stop()`` (engines that can stop early)."""


class _EvaluationChoice:
    """The ``evaluation`` option of an engine that runs a system's gateware (or its model):
    ``"incremental"``, ``"plain"`` or None, incremental wherever the system allows it
    (:func:`evohw.params.systems.evaluation_for`)."""

    evaluation = None

    def _check_evaluation(self, evaluation):
        self.evaluation = check_evaluation(evaluation)

    def evaluation_of(self, spec):
        """How this engine evaluates ``spec``'s offspring; SpecOptionError (a ValueError) when
        it was asked for incremental where the system cannot have it."""
        return evaluation_for(spec, self.evaluation)


class _ControlProgramEngine(_EvaluationChoice, Engine):
    """The control program in this process, on one backend."""

    access_class = None
    options = ("evaluation",)
    #: a :class:`evohw.host.engines.program_run.WavesWindow`, for engines that take the
    #: ``waves`` option
    waves = None

    def __init__(self, evaluation=None):
        self._access = None
        self._check_evaluation(evaluation)

    @property
    def cycles(self):
        return None if self._access is None else self._access.cycles

    #: generations between the model's checkpoints (a killed run loses at most these)
    checkpoint_every = 1000

    def make_access(self, spec):
        return self.access_class(spec, self.evaluation_of(spec))

    def run(self, spec, seed, record, *, max_generations=None, replay=True, on_generation=None,
            should_stop=None, resume=False):
        t0 = time.perf_counter()
        self._access = self.make_access(spec)
        self.compile_s = time.perf_counter() - t0
        _, summary, rows = asyncio.run(run_evolution(
            self._access, spec, seed=seed, record=record, max_generations=max_generations,
            replay=replay, on_generation=on_generation, should_stop=should_stop,
            resume=resume, checkpoint_every=self.checkpoint_every if self.resumable else None,
            waves=self.waves))
        summary["compile_s"] = round(self.compile_s, 3)
        return summary, rows


class ModelEngine(_ControlProgramEngine):
    name = "model"
    description = "bit-exact Python/numba models of every block"
    access_class = ModelAccess
    resumable = True


class VerilatorEngine(_ControlProgramEngine):
    name = "verilator"
    description = "the generated Verilog, Verilated and clocked from C++ (fastest cycle-accurate)"
    access_class = VerilatedAccess
    options = ("waves", "evaluation")

    def __init__(self, waves=None, evaluation=None):
        super().__init__(evaluation)
        self.waves = waves

    def make_access(self, spec):
        def on_build(seconds):
            if seconds is None:
                self.note(f"building the Verilated model of {spec.name} (first use; it is "
                          f"cached under build/verilated/)...")
            else:
                self.note(f"Verilator built the model in {seconds:.1f} s")
        return VerilatedAccess(spec, self.evaluation_of(spec), on_build=on_build,
                               waves=self.waves is not None)


class RtlEngine(_EvaluationChoice, Engine):
    """The control program inside the cocotb simulator process; its progress is read from the
    log that process writes."""

    name = "rtl"
    description = "cocotb on the generated Verilog (Verilator, or --simulator icarus)"
    options = ("simulator", "waves", "evaluation")

    def __init__(self, simulator="verilator", waves=None, evaluation=None):
        self._check_evaluation(evaluation)
        if simulator not in SIMULATORS:
            raise ValueError(f"unknown simulator {simulator!r}; expected one of "
                             f"{', '.join(SIMULATORS)}")
        if not have_simulator(simulator):
            raise ValueError(f"simulator {simulator}: not installed here"
                             + (" (apt-get install iverilog)" if simulator == "icarus" else
                                " (make setup installs Verilator)"))
        self.simulator = simulator
        self.waves = waves

    def run(self, spec, seed, record, *, max_generations=None, replay=True, on_generation=None,
            should_stop=None, resume=False):
        stop = threading.Event()
        stop_file = record.path(STOP_FILE)
        stop_file.unlink(missing_ok=True)
        tail = threading.Thread(target=_tail_log, daemon=True,
                                args=(record.path(LOG), on_generation, stop, should_stop,
                                      stop_file))
        tail.start()
        evaluation = self.evaluation_of(spec)
        try:
            run_bench(system_design(spec, evaluation == "incremental"), spec,
                      bench_module="evohw.host.engines.rtl_testbench",
                      simulator=self.simulator,
                      config=dict(spec=spec.to_dict(), evaluation=evaluation,
                                  seed=seed, run_dir=str(record.dir),
                                  max_generations=max_generations, replay=replay,
                                  waves=None if self.waves is None else self.waves.to_dict()))
        finally:
            stop.set()
            tail.join()
        return record.summary(), read_replay(record)


def _tail_log(path, on_generation, stop, should_stop, stop_file):
    """Follow a log written by another process, handing its last entry to ``on_generation``
    about three times a second; when ``should_stop()`` turns true, create ``stop_file`` (the
    simulator process, which ignores Ctrl-C, looks for it after every generation)."""
    offset, last = 0, None
    while not stop.is_set():
        if should_stop is not None and should_stop() and not stop_file.exists():
            stop_file.touch()
        try:
            chunks, offset, _ = read_columns(path, offset)     # complete chunks only
            if chunks:
                columns, none0 = chunks[-1]
                last = columns_to_entries({k: v[-1:] for k, v in columns.items()}, none0)[0]
        except (OSError, ValueError):
            pass
        if last is not None and on_generation is not None:
            on_generation(last)
        stop.wait(0.3)


class FastEngine(Engine):
    name = "fast"
    description = "the compiled bit-exact engine: same log, thousands of times faster"
    options = ("checkpoint_every",)
    resumable = True

    def __init__(self, checkpoint_every=CHECKPOINT_EVERY):
        self.checkpoint_every = checkpoint_every

    def run(self, spec, seed, record, *, max_generations=None, replay=True, on_generation=None,
            should_stop=None, resume=False):
        self.compile_s = _warm_fast_engine(spec, self.note)
        _, summary, rows = run_fast(spec, seed, record=record, max_generations=max_generations,
                                    replay=replay, on_generation=on_generation,
                                    checkpoint_every=self.checkpoint_every,
                                    should_stop=should_stop, resume=resume)
        summary["compile_s"] = round(self.compile_s, 3)
        return summary, rows


def _warm_fast_engine(spec, note):
    """Load (or, on first use, compile) the fast engine's kernels for ``spec`` before the run
    starts, so that its wall time is the evolution's; the seconds it took."""
    t0 = time.perf_counter()
    CompiledEvolution(spec, 0).run(2)
    seconds = time.perf_counter() - t0
    if seconds > 1.0:
        note(f"numba compiled the fast engine's kernels in {seconds:.1f} s (first use; cached "
             f"for next time; make setup does this ahead)")
    return seconds


class BoardEngine(Engine):
    """The evolution on a board: the host program (:mod:`evohw.host.board.program`) over a serial
    link. With ``sim`` the board is the Verilated one (:mod:`evohw.sim.toolchain.uart_bridge`),
    started here and reached through ``socket://127.0.0.1:PORT``.

    The board's fitness cap is its hardware's (300 s); a lower target only stops the evolution
    sooner, as the control program's ``target_ms`` does."""

    name = "board"
    description = "a board running the control unit in gateware (--port URL, or the simulated " \
                  "one)"
    options = ("port", "sim", "baud", "report_every", "report_improvements", "graphics_period",
               "live_beam", "calibration", "evaluation", "vfpga", "netlist")

    def __init__(self, port=None, sim=False, baud=BAUD, report_every=None,
                 report_improvements=True, graphics_period=1000, live_beam=False,
                 calibration=DEFAULT_CALIBRATION, evaluation=None,
                 vfpga=DEFAULT_VFPGA, netlist=False):
        if (port is None) == (not sim):
            raise ValueError("give the board's serial port (--port) or use the simulated board "
                             "(--sim), not both")
        if netlist and not sim:
            raise ValueError("--netlist simulates the board's gate-level netlist: it goes with "
                             "--sim, not a serial port")
        # the simulated board's gate-level netlist (synth_ecp5) instead of its RTL
        self.netlist = bool(netlist)
        self.port, self.sim, self.baud = port, sim, baud
        self.report_every, self.report_improvements = report_every, report_improvements
        self.graphics_period = graphics_period
        self.live_beam = live_beam           # the replay's states also to live_beam.jsonl
        self.calibration = calibration       # the bitstream's (a real board: as it was built)
        vfpga = VfpgaVariant.of(vfpga)                   # a ValueError naming the variants
        # how the board evaluates offspring (the simulated board is built with the unit, but
        # for the pipelined vFPGA, which the unit cannot take): by default incremental
        # wherever the vFPGA allows it, as the control program's engines
        if evaluation is None:
            evaluation = "incremental" if vfpga.steps_as_it_answers else "plain"
        self.evaluation = evaluation
        if evaluation not in EVALUATIONS:
            raise ValueError(f"unknown evaluation {evaluation!r}; expected one of "
                             f"{', '.join(EVALUATIONS)}")
        if vfpga is VfpgaVariant.PIPELINED and evaluation != "plain":
            raise ValueError("the pipelined vFPGA's board evaluates every offspring from reset: "
                             "give --evaluation plain with --vfpga pipelined")
        # the board's gateware: its vFPGA (a real board: as its bitstream was built)
        self.vfpga = vfpga
        self.board = BoardSpec(calibration=calibration, vfpga=vfpga,
                               evaluation="plain" if vfpga is VfpgaVariant.PIPELINED
                               else "incremental")
        self.bridge_log = None

    def run(self, spec, seed, record, *, max_generations=None, replay=True, on_generation=None,
            should_stop=None, resume=False):
        calibration = spec.beam.calibration
        if self.sim and calibration is not None and calibration != self.board.calibration:
            self.board = self.board.with_(calibration=calibration)    # a bridge built for it
        board_spec = self.board.system_spec()
        if spec.with_(beam=spec.beam.with_(max_fitness=board_spec.beam.max_fitness)) \
                != board_spec:
            raise ValueError(f"the board evolves {board_spec.name} with the {self.board.vfpga} "
                             f"vFPGA (--vfpga {self.board.vfpga}) and the "
                             f"{self.board.calibration} calibration, not this {spec.name}"
                             + (f" ({calibration or 'own'} calibration)"
                                if calibration != self.board.calibration else ""))
        on_beam = None
        if self.live_beam:
            def on_beam(row):
                record.append_jsonl("live_beam.jsonl", [row])
        process, url = None, self.port
        if self.sim:
            process, tcp_port = start_bridge(build_bridge(self.board, netlist=self.netlist),
                                             max_seconds=24 * 3600)
            url = f"socket://127.0.0.1:{tcp_port}"
        try:
            with BoardLink(url, self.baud) as link:
                summary, rows = run_on_board(
                    link, board_spec, seed, record, target_ms=spec.target_ms,
                    max_generations=max_generations, report_every=self.report_every,
                    report_improvements=self.report_improvements, replay=replay,
                    graphics_period=self.graphics_period, on_generation=on_generation,
                    on_beam=on_beam, should_stop=should_stop, clock_hz=CLOCK_HZ,
                    evaluation=self.evaluation)
        finally:
            if process is not None:
                try:
                    _, self.bridge_log = process.communicate(timeout=30)
                except Exception:
                    process.kill()
                    raise
        return summary, rows


#: name -> engine class, in the order ``evohw evolve --help`` lists them.
ENGINES = {cls.name: cls for cls in (ModelEngine, RtlEngine, VerilatorEngine, FastEngine,
                                     BoardEngine)}


class OptionNotTaken(ValueError):
    """An option given to an engine that does not take it: ``option``, ``engine`` and
    ``takers`` (the engines that do take it, in :data:`ENGINES` order)."""

    def __init__(self, option, engine, takers):
        self.option, self.engine, self.takers = option, engine, takers
        where = (f"an option of the {_and(takers)} engine{'s' if len(takers) > 1 else ''}"
                 if takers else "no engine takes it")
        super().__init__(f"{option}: {where}, not of the {engine} engine")


def _and(names):
    names = list(names)
    return names[0] if len(names) == 1 else f"{', '.join(names[:-1])} and {names[-1]}"


def _engine_class(name):
    try:
        return ENGINES[name]
    except KeyError:
        raise ValueError(f"unknown engine {name!r}; expected one of {', '.join(ENGINES)}") \
            from None


def check_engine_options(name, **options):
    """The options of ``options`` that engine ``name`` takes; :class:`OptionNotTaken` for the
    first given one (not None) it does not take. The one place that rule is kept: the CLI,
    :func:`evohw.evolve` and the sweeps reach it through :func:`make_engine`."""
    cls = _engine_class(name)
    for key, value in options.items():
        if value is not None and key not in cls.options:
            raise OptionNotTaken(key, name, [e for e, c in ENGINES.items() if key in c.options])
    return {k: v for k, v in options.items() if v is not None}


def engine_options_of(name, values):
    """The options engine ``name`` takes, picked from ``values`` (a run's recorded
    configuration, which holds the run's other settings too)."""
    cls = _engine_class(name)
    return {k: v for k, v in values.items() if k in cls.options and v is not None}


def make_engine(name, **options):
    """An engine by name, given its options; an option given (not None) that the engine does
    not take is refused by name (:class:`OptionNotTaken`), the engines that take it named."""
    return _engine_class(name)(**check_engine_options(name, **options))
