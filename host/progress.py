"""Progress of a long evolution on the terminal (rich): generation, best fitness, clocks per
second of a clocked engine, and an estimate of the time left."""

import math
import time

from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

__all__ = ["EvolutionProgress"]


class EvolutionProgress:
    """A progress bar of the best fitness towards the target.

    Parameters
    ----------
    console : rich.console.Console
    spec : params.systems.SystemSpec
    engine : host.engines.Engine
        Its ``cycles`` (when not None) give the clocks-per-second figure.
    total_generations : int or None
        The generation limit, if any (the ETA then follows the generations).
    """

    def __init__(self, console, spec, engine, total_generations):
        self.spec = spec
        self.engine = engine
        self.total = total_generations
        self.progress = Progress(
            TextColumn("[bold]{task.description}"), BarColumn(),
            TextColumn("gen {task.fields[gen]:>7}  best {task.fields[best]:>9} ms  "
                       "{task.fields[rate]}"),
            TimeElapsedColumn(), TextColumn("ETA {task.fields[eta]}"),
            console=console, transient=False)
        self.task = self.progress.add_task(f"{spec.name} on {engine.name}", total=spec.target_ms,
                                           gen=0, best=0, rate="", eta="?")
        self.t0 = time.perf_counter()
        self.last = 0.0

    def __enter__(self):
        self.progress.__enter__()
        return self

    def __exit__(self, *exc):
        return self.progress.__exit__(*exc)

    def stop(self):
        self.progress.stop()

    def update(self, entry, force=False):
        """Show a log entry (at most five times a second unless ``force``)."""
        now = time.perf_counter()
        if not force and now - self.last < 0.2:
            return
        self.last = now
        elapsed = now - self.t0
        cycles = self.engine.cycles
        rate = f"{cycles / elapsed / 1e6:.2f} M cycles/s" if cycles else ""
        if self.total:
            eta = elapsed * (self.total - entry["generation"]) / max(entry["generation"], 1)
            eta_text = f"{eta:.0f}s (generation limit)"
        else:
            # Fitness grows roughly exponentially in wall time; a linear guess on its log is
            # the honest best we can do.
            eta_text = "?"
            if 0 < entry["best"] < self.spec.target_ms and elapsed > 2:
                frac = math.log(entry["best"]) / math.log(self.spec.target_ms)
                eta_text = f"~{elapsed * (1 - frac) / max(frac, 1e-3):.0f}s"
            elif entry["best"] >= self.spec.target_ms:
                eta_text = "0s"
        self.progress.update(self.task, completed=entry["best"], gen=entry["generation"],
                             best=f"{entry['best']:,}", rate=rate, eta=eta_text)
