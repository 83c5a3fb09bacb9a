"""One recorded evolution: on a control-program backend (model, RTL) or on the fast engine.

Either way the run directory receives the log (one entry per generation, as it goes),
``best.chrom`` (the best chromosome in the codec's file format, ch.8 rate bits as comments),
``units.npy``, the replay (the final run state by state) and ``summary.json``; the fast
engine also keeps ``checkpoint.json`` so a run can be resumed exactly
(:mod:`evohw.host.records.record`).
"""

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from evohw.host.access.base import Access
from evohw.host.control.program import ControlProgram
from evohw.host.records.outcome import replay_rows, summarize, write_results
from evohw.host.records.record import LOG, CheckpointError, read_checkpoint, write_checkpoint
from evohw.sim.engine.compiled import CompiledEvolution

__all__ = ["run_evolution", "WavesWindow", "run_fast"]


async def run_evolution(access, spec, *, seed, record=None, target_ms=None,
                        max_generations=None, replay=True, on_generation=None, should_stop=None,
                        resume=False, checkpoint_every=None, waves=None):
    """Evolve with the control program on a backend (:mod:`evohw.host.access`), read the chromosome
    back (checked against the model's parent), replay, and with a
    :class:`evohw.host.records.record.RunRecord` record it all. Returns
    ``(program, summary, replay rows or None)``.

    When ``should_stop()`` turns true the evolution ends after the generation under way: the
    best chromosome so far is read back and written, the summary is marked ``interrupted`` and
    (on a backend that can load a GA state, the model) a checkpoint is written; ``resume=True``
    goes on from it. ``checkpoint_every`` generations a checkpoint is also written (the model),
    so that a killed run loses little. ``waves`` (a :class:`WavesWindow`) dumps the signals of
    the generations in its window to a waveform file."""
    t0 = time.perf_counter()
    can_checkpoint = record is not None and _can_load_state(access)
    if waves is not None and waves.first == 0 and not resume:
        waves.start(access)

    def on_entry(entry):
        if waves is not None:
            waves.after_generation(access, entry["generation"])
        if record is not None:
            record.log(entry)
            if can_checkpoint and checkpoint_every and entry["generation"] % checkpoint_every == 0 \
                    and entry["generation"]:
                write_checkpoint(record, program.state_dict())
        if on_generation is not None:
            on_generation(entry)

    program = ControlProgram(access, spec, seed=seed, target_ms=target_ms,
                             max_generations=max_generations, on_generation=on_entry,
                             should_stop=should_stop)
    resume_from = None
    if resume:
        resume_from = checkpoint_and_log(record)
        record.truncate_log(len(resume_from[1]))
    await program.evolve(resume_from)
    if waves is not None:
        await access.finish_waves()
    units = await program.read_back()           # raises if the hardware disagrees with the model
    interrupted = program.interrupted
    rows = (await program.replay() if replay and not interrupted and program.log[-1]["accepted"]
            else None)
    log = program.log
    summary = summarize(spec, seed, generations=log[-1]["generation"], evaluations=len(log),
                        best=program.best, target_ms=program.target_ms,
                        wall_s=log[-1]["wall_s"] if interrupted else
                        program._wall_before + time.perf_counter() - t0,
                        simulated_ms=sum(e["fitness"] for e in log), cycles=access.cycles)
    summary["readback_ok"] = True
    summary["evaluation"] = "incremental" if program.incremental else "plain"
    if program.counters is not None:        # the steps simulated, neutral and resumed offspring
        summary.update(program.counters)
    if interrupted:
        summary["interrupted"] = True
        summary["resumable"] = can_checkpoint
    if record is not None:
        if can_checkpoint and (interrupted or checkpoint_every):
            write_checkpoint(record, program.state_dict())
        write_results(record, spec, seed, units, program.best, rows, summary)
    return program, summary, rows


@dataclass(frozen=True)
class WavesWindow:
    """The generations ``first`` .. ``last`` (inclusive) of a run dumped to the waveform file
    ``path``, at most ``max_clocks`` clocks in all (a long evaluation does not fill the disk)."""

    path: Path
    first: int = 0
    last: int = 0
    max_clocks: int = 1_000_000

    def __post_init__(self):
        if not 0 <= self.first <= self.last:
            raise ValueError(f"waves window {self.first}:{self.last}: needs 0 <= first <= last")
        if self.max_clocks <= 0:
            raise ValueError(f"waves max clocks must be positive, got {self.max_clocks}")

    def to_dict(self):
        return dict(path=str(self.path), first=self.first, last=self.last,
                    max_clocks=self.max_clocks)

    @classmethod
    def from_dict(cls, d):
        return cls(Path(d["path"]), d["first"], d["last"], d["max_clocks"])

    def start(self, access):
        access.start_waves(self.path, self.max_clocks)

    def after_generation(self, access, generation):
        """Open the dump before generation ``first`` and close it after ``last``."""
        if generation == self.first - 1:
            self.start(access)
        elif generation == self.last:
            access.stop_waves()


def checkpoint_and_log(record):
    """``(state, log entries up to it)`` of a run's checkpoint, checked against its log (which
    may run past the checkpoint: those entries are redone); CheckpointError otherwise."""
    state = read_checkpoint(record)
    log = record.read_log()
    n = state.get("log_entries")
    if not isinstance(n, int) or n > len(log):
        raise CheckpointError(f"{record.checkpoint_path}: expects {n} log entries, "
                              f"{record.path(LOG)} has {len(log)}; nothing was changed")
    return state, log[:n]


def _can_load_state(access):
    """Whether the backend takes a GA state (and so a run on it can be resumed)."""
    return type(access).load_ga_state is not Access.load_ga_state


def _chunk_columns(chunk):
    """A compiled chunk of the fast engine (:class:`evohw.sim.engine.compiled.LogChunk`) as log
    columns: ``(columns, none0)``."""
    n = len(chunk)
    rate = chunk.rate if chunk.rate_per_unit else chunk.rate[:, 0]
    return dict(generation=chunk.first + np.arange(n), fitness=chunk.fitness,
                accepted=chunk.accepted, best=chunk.best, rate=rate,
                wall_s=np.full(n, float(chunk.wall_s))), ()


# --- the fast engine, with checkpoints ------------------------------------------------------------

def run_fast(spec, seed, *, record=None, max_generations=None, replay=True, on_generation=None,
             checkpoint_every=None, should_stop=None, resume=False):
    """Evolve on the fast engine. ``on_generation`` sees the last entry of each compiled chunk
    (for progress). With ``record`` everything is recorded and, every
    ``checkpoint_every`` generations and when ``should_stop()`` turns true, a checkpoint is
    written. ``resume=True`` continues the run in ``record`` from its checkpoint: the log is cut
    back to the checkpoint's generation and the run goes on exactly as if never stopped.

    ``max_generations`` counts mutate-and-evaluate generations after generation 0, as in the
    control program. Returns ``(engine, summary, replay rows or None)``; the summary is marked
    ``interrupted`` when the run was stopped by ``should_stop`` before finishing (its evolution
    or its replay): the best chromosome so far is written and ``resume=True`` goes on.
    """
    if resume:
        state, log = checkpoint_and_log(record)
        n = len(log)
        try:
            engine = CompiledEvolution.from_state_dict(state, log)
        except (KeyError, TypeError, ValueError) as exc:
            raise CheckpointError(f"{record.checkpoint_path}: does not fit this run: "
                                  f"{exc}; nothing was changed") from None
        record.truncate_log(n)
    else:
        engine = CompiledEvolution(spec, seed)

    def on_chunk(chunk):
        if isinstance(chunk, list):                 # generation 0, a dict
            if record is not None:
                record.log_many(chunk)
            entry = chunk[-1]
        else:
            if record is not None:
                record.log_columns(*_chunk_columns(chunk))
            entry = dict(generation=engine.generation, best=engine.best)
        if on_generation is not None:
            on_generation(entry)

    def unfinished():
        return engine.generation is None or not engine.success and (
            max_generations is None or engine.generation < max_generations)

    stopped = False
    while unfinished():
        limit = max_generations
        if checkpoint_every and record is not None:
            done = engine.generation or 0
            step = done + checkpoint_every - done % checkpoint_every
            limit = step if limit is None else min(limit, step)
        engine.run(limit, on_chunk=on_chunk, should_stop=should_stop)
        if record is not None and checkpoint_every:
            write_checkpoint(record, engine.state_dict())
        if should_stop is not None and should_stop():
            stopped = True
            break
    if record is not None and (checkpoint_every or stopped):
        write_checkpoint(record, engine.state_dict())
    units = [u.copy() for u in engine.parent]
    rows = replay_rows(spec, units, should_stop) if replay and not stopped else None
    stopped = stopped or replay and rows is None
    # wall time of the whole run, earlier sessions of a resumed run included
    summary = summarize(engine.spec, engine.seed, generations=engine.generation,
                        evaluations=engine.n_entries, best=engine.best,
                        target_ms=engine.target_ms, wall_s=engine.wall_s,
                        simulated_ms=engine.simulated_ms)
    # (its shortcuts are the incremental evaluation's: the same steps and neutral offspring)
    summary.update(steps_simulated=engine.stats.steps_simulated,
                   neutral_offspring=engine.stats.neutral,
                   resumed_offspring=engine.generation - engine.stats.neutral)
    if stopped:
        summary.update(interrupted=True, resumable=record is not None)
    if record is not None:
        write_results(record, engine.spec, engine.seed, units, engine.best, rows, summary)
    return engine, summary, rows
