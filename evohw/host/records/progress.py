"""Progress of a long evolution on the terminal (rich): generation, best fitness, clocks per
second of a clocked engine, and an estimate of the time left; and of a set of runs (runs done of
the total, the last one's result, an estimate of the time left)."""

import time

from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

__all__ = ["EvolutionProgress", "CountProgress"]


class EvolutionProgress:
    """A progress bar of the best fitness towards the target; when the output is not a
    terminal (a log file, CI), a plain line every ``plain_every`` seconds instead.

    Parameters
    ----------
    console : rich.console.Console
    spec : evohw.params.systems.SystemSpec
    engine : evohw.host.engines.registry.Engine
        Its ``cycles`` (when not None) give the clocks-per-second figure.
    total_generations : int or None
        The generation limit, if any: the ETA then follows the generations. Without one the
        time to the target cannot be foreseen (fitness jumps), and the ETA says so.
    """

    plain_every = 10.0

    def __init__(self, console, spec, engine, total_generations):
        self.console = console
        self.spec = spec
        self.engine = engine
        self.total = total_generations
        self.plain = not console.is_terminal
        self.progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(),
            TextColumn("gen {task.fields[gen]:>7}  best {task.fields[best]:>9} ms  "
                       "{task.fields[rate]}"),
            TimeElapsedColumn(), TextColumn("ETA {task.fields[eta]}"),
            console=console, transient=False, disable=self.plain)
        self.task = self.progress.add_task(f"{spec.name} on {engine.name}", total=spec.target_ms,
                                           gen=0, best=0, rate="", eta="unknown")
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.last_plain = None

    def __enter__(self):
        self.progress.__enter__()
        return self

    def __exit__(self, *exc):
        return self.progress.__exit__(*exc)

    def stop(self):
        self.progress.stop()

    def eta(self, generation, best, elapsed):
        """The time left as text: from the generation limit when there is one."""
        if best >= self.spec.target_ms:
            return "0s"
        if self.total and generation > 0:
            return f"{elapsed * (self.total - generation) / generation:.0f}s (generation limit)"
        return "unknown"

    def update(self, entry, force=False):
        """Show a log entry (at most five times a second unless ``force``)."""
        now = time.perf_counter()
        if not force and now - self.last < 0.2:
            return
        self.last = now
        elapsed = now - self.t0
        cycles = self.engine.cycles
        rate = f"{cycles / elapsed / 1e6:.2f} M cycles/s" if cycles else ""
        eta = self.eta(entry["generation"], entry["best"], elapsed)
        if self.plain:
            if force or self.last_plain is None or now - self.last_plain >= self.plain_every:
                self.last_plain = now
                self.console.print(
                    f"{self.spec.name} on {self.engine.name}: gen {entry['generation']:,}, best "
                    f"{entry['best']:,} ms, {elapsed:.0f} s" + (f", {rate}" if rate else "")
                    + f", ETA {eta}", soft_wrap=True)
            return
        self.progress.update(self.task, completed=entry["best"], gen=entry["generation"],
                             best=f"{entry['best']:,}", rate=rate, eta=eta)


class CountProgress:
    """Progress of ``total`` jobs of which ``done`` are finished before the start (kept from an
    earlier session): a bar with runs done / total, elapsed time and ETA; when the output is not
    a terminal, one plain line per finished job instead.

    The ETA follows the jobs finished in this session (the kept ones took no time)."""

    def __init__(self, console, description, total, done=0):
        self.console = console
        self.description = description
        self.total, self.done, self.kept = total, done, done
        self.plain = not console.is_terminal
        self.t0 = time.perf_counter()
        self.progress = Progress(
            TextColumn(f"[bold]{description}"), BarColumn(), MofNCompleteColumn(),
            TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
            TextColumn("{task.fields[last]}"), console=console, disable=self.plain)
        self.task = self.progress.add_task(description, total=total, completed=done, last="")

    def __enter__(self):
        self.progress.__enter__()
        return self

    def __exit__(self, *exc):
        return self.progress.__exit__(*exc)

    def eta(self):
        """Seconds left at the pace of this session's jobs (None before the first)."""
        new = self.done - self.kept
        if not new:
            return None
        return (time.perf_counter() - self.t0) / new * (self.total - self.done)

    def advance(self, text="", count=True):
        """One job finished (``count=False``: a job ended without finishing, e.g. stopped);
        ``text`` says how it went."""
        if count:
            self.done += 1
        if self.plain:
            eta = self.eta()
            self.console.print(
                f"{self.description}: {self.done}/{self.total} runs"
                + (f" - {text}" if text else "")
                + (f", ETA {eta:.0f} s" if eta is not None and self.done < self.total else ""),
                soft_wrap=True, highlight=False)
            return
        self.progress.update(self.task, advance=1 if count else 0, last=text)
