"""The host program of a board (the thesis' PC program): start an evolution on the board, follow
its progress, fetch the chromosome, replay it, and record it all in a run directory.

The board runs the control program itself (:class:`evohw.hdl.board.control_unit.ControlUnit`); the
host only talks packets (:mod:`evohw.params.board`). It checks the board against the bit-exact
models: the chromosome read back must be the parent the fast engine reaches from the same seed
and generation, and every beam state of the replay must be the model's.
"""

import struct
import time
import zlib

import numpy as np

from evohw.host.board.link import BoardTimeout
from evohw.host.records.outcome import replay_rows, summarize, write_results
from evohw.params.board import (
    EVALUATIONS,
    FEATURE_INCREMENTAL,
    FINISHED_REPLAYABLE,
    FLAG_LOG,
    FLAG_PLAIN,
    REPLAY_STATE,
)
from evohw.params.sensors import word_of
from evohw.params.ga import ch9_rate, state_from_seed
from evohw.sim.beam.model import decode_sensor_word
from evohw.sim.engine.compiled import CompiledEvolution
from evohw.sim.vfpga.codec import int_to_bits

__all__ = ["run_on_board", "BoardError", "ReplayStopped", "board_entry", "LogDecoder",
           "replay_checksums"]

#: Seconds without any report before the host asks the board for its fitness, and then gives up.
_QUIET_S, _DEAD_S = 5.0, 30.0


class BoardError(RuntimeError):
    """The board answered something that does not fit (or stopped answering)."""


def board_entry(fields, t0):
    """A log entry (as the control program writes it) from a fitness report."""
    return dict(generation=fields["generation"], fitness=fields["fitness"],
                accepted=bool(fields["accepted"]), best=fields["best"],
                rate=fields["rate"] or None, wall_s=round(time.perf_counter() - t0, 6))


class LogDecoder:
    """The whole per-generation log from the board's "log" packets.

    A log packet lists generations by their low 24 bits, with their fitness; every generation
    it leaves out scored exactly the best fitness before it (the board omits those), so its
    entry is known: accepted, the best unchanged, the rate the ch.9 schedule gives that best.
    :meth:`entries` returns the entries up to and including each logged generation;
    :meth:`up_to` those left out before the end.
    """

    def __init__(self):
        self.generation = -1                 # the last generation with an entry
        self.best = None

    def _entry(self, generation, fitness):
        if generation == 0:
            accepted, best, rate = True, fitness, None
        else:
            accepted = fitness >= self.best
            best, rate = max(self.best, fitness), ch9_rate(self.best)
        self.generation, self.best = generation, best
        return dict(generation=generation, fitness=fitness, accepted=accepted, best=best,
                    rate=rate)

    def _fill(self, before):
        return [self._entry(g, self.best) for g in range(self.generation + 1, before)]

    def entries(self, fields):
        out = []
        k = 0
        while f"generation{k}" in fields:
            low, fitness = fields[f"generation{k}"], fields[f"fitness{k}"]
            g = (max(self.generation, 0) & ~0xFFFFFF) | low
            if g <= self.generation:         # the 24 bits wrapped since the last entry
                g += 1 << 24
            if self.generation < 0 and g != 0:
                raise BoardError(f"the board's log begins at generation {g}, not 0")
            out += self._fill(g) + [self._entry(g, fitness)]
            k += 1
        return out

    def up_to(self, generation):
        """The entries left out after the last logged one, to ``generation``."""
        return self._fill(generation + 1)


def _check_comms(link):
    probe = b"evohw"
    link.send("test", echo=probe)
    answer = link.wait_for("test", 5.0)
    if answer.fields["echo"] != probe:
        raise BoardError(f"{link.url}: the comms test echoed {answer.fields['echo']!r}, "
                         f"not {probe!r}")
    return answer.fields


def run_on_board(link, spec, seed, record=None, *, target_ms=None, max_generations=None,
                 report_every=None, report_improvements=True, replay=True, graphics_period=1000,
                 on_generation=None, on_beam=None, should_stop=None, clock_hz=None,
                 evaluation="incremental"):
    """Run one evolution on the board behind ``link`` (a :class:`evohw.host.board.link.BoardLink`).

    Parameters
    ----------
    spec : evohw.params.systems.SystemSpec
        The system the board evolves (the checks use its models).
    seed : int
        User seed (the board's LFSR starts at ``state_from_seed(seed)``, as everywhere).
    target_ms, max_generations
        Stop at this best fitness (default: the cap) or after this many generations after
        generation 0.
    report_every : int or None
        None: the whole log, in compact "log" packets (the default). N: a fitness report every
        N generations instead (1: every one; 0: none).
    report_improvements : bool
        With ``report_every``: also a report at every improvement of the best.
    replay : bool
        Replay the final controller on the board ("graphics on") and check every state.
    graphics_period : int
        During the replay, a beam-state report every N steps.
    on_generation(entry), on_beam(row)
        Called with each log entry and each beam state as they arrive.
    should_stop : callable or None
        Polled; when it turns true the host sends "stop" and the board finishes at the next
        generation (the run is then recorded as not reaching the target).
    clock_hz : float or None
        The board's clock, for the time the run takes on the board itself.
    evaluation : str
        ``"incremental"`` (the parent's visit log, simulate from the divergence; refused by
        a board built without it) or ``"plain"`` (every offspring from reset): the same log.

    Returns ``(summary, replay rows or None)``; with a record, the log, the chromosome, the
    replay and the summary are written to it.
    """
    target = spec.target_ms if target_ms is None else target_ms
    if not 1 <= graphics_period <= 0xFFFF:
        raise ValueError(f"the graphics period must be 1..65535 steps, not {graphics_period}")
    if evaluation not in EVALUATIONS:
        raise ValueError(f"unknown evaluation {evaluation!r}; expected one of "
                         f"{', '.join(EVALUATIONS)}")
    comms = _check_comms(link)
    if evaluation == "incremental" and not comms["features"] & FEATURE_INCREMENTAL:
        raise BoardError(f"{link.url}: the board's gateware was built without the "
                         f"incremental evaluation (evaluation 'plain'); rebuild it with "
                         f"evaluation 'incremental' or run with evaluation 'plain'")
    t0 = time.perf_counter()
    compact = report_every is None
    flags = (FLAG_LOG if compact else int(bool(report_improvements))) \
        | (FLAG_PLAIN if evaluation == "plain" else 0)
    link.send("start", seed=state_from_seed(seed), target_ms=target,
              max_generations=max_generations or 0, report_every=report_every or 0,
              flags=flags)
    log, stop_sent, last_report = [], False, time.monotonic()
    decoder = LogDecoder()

    def add(entry):
        if log and entry["generation"] <= log[-1]["generation"]:
            return                           # an answer to "get fitness" already logged
        log.append(entry)
        if record is not None:
            record.log(entry)
        if on_generation is not None:
            on_generation(entry)

    def take(packet):
        nonlocal last_report
        last_report = time.monotonic()
        if packet.name == "log" and compact:
            wall = round(time.perf_counter() - t0, 6)
            for entry in decoder.entries(packet.fields):
                add(dict(entry, wall_s=wall))
        elif packet.name == "fitness":       # (compact: an answer to "get fitness", a sign
            if not compact:                  # of life; the log packets carry the log)
                add(board_entry(packet.fields, t0))
        else:
            raise BoardError(f"{link.url}: unexpected {packet.name!r} report during the run")

    while True:
        try:
            finished = link.wait_for("finished", 0.25, on_other=take)
            break
        except BoardTimeout:
            pass
        if should_stop is not None and should_stop() and not stop_sent:
            link.send("stop")
            stop_sent = True
        quiet = time.monotonic() - last_report
        if quiet > _DEAD_S:
            raise BoardError(f"{link.url}: no report for {_DEAD_S:g} s; the board stopped "
                             f"answering")
        if quiet > _QUIET_S:
            link.send("get_fitness")
    wall = time.perf_counter() - t0
    result = finished.fields
    generations, best = result["generation"], result["best"]
    if compact:                              # the last generations, if the board left them out
        for entry in decoder.up_to(generations):
            add(dict(entry, wall_s=round(wall, 6)))

    # The chromosome, read back serially by the board, against the fast engine's parent.
    link.send("get_chromosome")
    raw = link.wait_for("chromosome", 10.0).fields["bits"]
    bits = int_to_bits(raw, 8 * 48)[:spec.unit_length]
    engine = CompiledEvolution(spec, seed, target_ms=target)
    engine.run(generations)
    readback_ok = bool(engine.generation == generations and engine.best == best
                       and np.array_equal(engine.parent[0], bits))

    summary = summarize(spec, seed, generations=generations, evaluations=generations + 1,
                        best=best, target_ms=target, wall_s=wall,
                        simulated_ms=sum(e["fitness"] for e in log), cycles=result["cycles"])
    summary.update(readback_ok=readback_ok, board_bad_packets=comms["bad_packets"],
                   board_framing_errors=comms["framing_errors"], stopped=stop_sent,
                   interrupted=stop_sent, resumable=False,
                   report_every=report_every, evaluation=evaluation,
                   steps_simulated=result["steps"], neutral_offspring=result["neutral"],
                   resumed_offspring=result["resumed"])
    summary["board"] = link.url
    if clock_hz:
        summary["board_seconds"] = round(result["cycles"] / clock_hz, 3)
    replaying = replay and bool(result["flags"] & FINISHED_REPLAYABLE)
    summary["replay"] = "started" if replaying else "skipped"
    # The evolution has ended and its chromosome is read back and checked: its records are
    # written now, so that a replay that fails or is stopped (it takes minutes on the
    # simulated board) loses none of it; the summary then says how the replay ended.
    if record is not None:
        write_results(record, spec, seed, [bits], best, None, summary)
    rows = None
    if replaying:
        rows = _recorded_replay(link, spec, [bits], graphics_period, on_beam, should_stop,
                                record, summary)
    return summary, rows


class ReplayStopped(Exception):
    """A stop was asked for during the replay."""


def _recorded_replay(link, spec, units, period, on_beam, should_stop, record, summary):
    """The replay, its end recorded in ``summary`` (and the record): ``replay`` "done" (with
    ``replay_ok``; the rows written), "stopped" (a stop request: the rows are None) or "failed"
    (``replay_error`` says why; the error is raised again)."""
    try:
        rows = _replay(link, spec, units, period, on_beam, should_stop)
    except ReplayStopped:
        summary.update(replay="stopped", interrupted=True)
        rows = None
    except BaseException as exc:              # the link died, a wrong state, a second Ctrl-C
        summary.update(replay="stopped" if isinstance(exc, KeyboardInterrupt) else "failed",
                       interrupted=isinstance(exc, KeyboardInterrupt),
                       replay_error=f"{type(exc).__name__}: {exc}")
        if record is not None:
            record.finish(summary)
        raise
    else:
        summary.update(replay="done", replay_ok=True)   # every state received = the model's
    if record is not None:
        if rows is not None:
            record.write_replay(rows)
        record.finish(summary)
    return rows


def replay_checksums(rows):
    """The board's running replay checksum after each row of a replay
    (:data:`evohw.params.board.REPLAY_STATE`)."""
    crc, out = 0, []
    for r in rows:
        crc = zlib.crc32(struct.pack(REPLAY_STATE, r["x"], r["v"], r["b"],
                                     word_of(r["ball"], r["beam"], r["speed"]), r["motor"],
                                     r["done"]), crc)
        out.append(crc)
    return out


def _next_beam(link, should_stop, timeout=30.0):
    """The next beam-state report, waited for in short slices so that a stop request is seen
    within about a quarter of a second (ReplayStopped: "graphics off" is sent); BoardTimeout
    after ``timeout`` s without one."""
    deadline = time.monotonic() + timeout
    while True:
        if should_stop is not None and should_stop():
            try:
                link.send("graphics_off")
            except OSError:
                pass                          # (the link is going anyway)
            raise ReplayStopped
        try:
            return link.wait_for("beam", min(0.25, max(0.0, deadline - time.monotonic())))
        except BoardTimeout:
            if time.monotonic() >= deadline:
                raise BoardTimeout(f"{link.url}: no beam state of the replay within "
                                   f"{timeout:g} s; the board stopped answering") from None


def _replay(link, spec, units, period, on_beam, should_stop=None):
    """The board's single-step replay, every received state checked against the model's
    replay, and every step in between by the board's running checksum; returns the model's
    rows (all of them, whatever the period). ReplayStopped when ``should_stop()`` turns
    true."""
    expected = replay_rows(spec, units)
    checksums = replay_checksums(expected)
    link.send("graphics_on", period=period, max_ms=0)
    while True:
        packet = _next_beam(link, should_stop)
        f = packet.fields
        row = expected[f["ms"]] if f["ms"] < len(expected) else None
        ball, speed, beam = decode_sensor_word(f["state"])
        got = dict(ms=f["ms"], x=f["x"], v=f["v"], b=f["b"], ball=ball, speed=speed, beam=beam,
                   motor=f["motor"], done=f["done"])
        if row is None or any(row[k] != got[k] for k in got):
            raise BoardError(f"{link.url}: the replay differs from the model at "
                             f"{f['ms']} ms: board {got}, model {row}")
        if f["checksum"] != checksums[f["ms"]]:
            raise BoardError(f"{link.url}: the replay's checksum at {f['ms']} ms is "
                             f"{f['checksum']:#010x}, the model's {checksums[f['ms']]:#010x}: "
                             f"a state before it differs")
        if on_beam is not None:
            on_beam(row)
        if f["done"]:
            return expected
