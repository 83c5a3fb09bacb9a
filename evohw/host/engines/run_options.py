"""The options of a run, declared once: each one's type, range, default and the words of its
error. The command line (:mod:`evohw.host.commands`), the Python API (:func:`evohw.evolve`) and
the sweep files (:mod:`evohw.host.lab.sweeps.runners`) all check a value here, so a seed, a
generation limit or a checkpoint period is refused with the same reason wherever it is given.
Which engine takes which engine option is the engines' own rule
(:func:`evohw.host.engines.registry.check_engine_options`); what a system takes is
:func:`evohw.params.systems.system_spec`'s."""

import argparse
from dataclasses import dataclass

from evohw.params.ga import PERIOD

__all__ = ["RunOption", "RUN_OPTIONS", "MAX_SEED", "MAX_RUNS", "CHECKPOINT_EVERY",
           "check_run_options", "check_seed_range"]

#: Seeds are 0..MAX_SEED: the LFSR has PERIOD non-zero states, one per seed, so no two seeds
#: in the range start the same run (and every command, the API and the sweeps take this range).
MAX_SEED = PERIOD - 1

#: The most runs one command makes (a sweep's variants x seeds, an experiment's, a run set's):
#: checked before the seeds are listed, so that a typo (``--seeds 1..100000000``) is refused at
#: once instead of filling the memory.
MAX_RUNS = 100_000

#: The fast engine's checkpoint period (generations), unless a run sets its own.
CHECKPOINT_EVERY = 100_000


@dataclass(frozen=True)
class RunOption:
    """One option of a run. ``kind`` is int, bool or str; an int lies in ``minimum`` ...
    ``maximum``, a str is one of ``choices``. ``refusal`` words an out-of-range int (``{value}``
    is the value given); ``default`` is what a run that is not given the option does."""
    name: str
    help: str
    kind: type = int
    minimum: int = None
    maximum: int = None
    choices: tuple = None
    default: object = None
    metavar: str = None
    refusal: str = None

    @property
    def flag(self):
        """The command-line flag (``checkpoint_every`` -> ``--checkpoint-every``)."""
        return "--" + self.name.replace("_", "-")

    def _reason(self, value):
        if self.kind is bool:
            return f"expected true or false, got {value!r}"
        if self.kind is int:
            if self.refusal:
                return self.refusal.format(value=value)
            if self.maximum is None and self.minimum == 1:
                return f"expected a positive integer, got {value!r}"
            return f"expected an integer in {self.minimum}..{self.maximum}, got {value!r}"
        return f"expected one of {', '.join(self.choices)}, got {value!r}"

    def check(self, value, where=None):
        """``value`` if it is one this option takes, else ValueError naming ``where`` (the
        option's name by default: a sweep says ``key 'generations'``, the CLI its flag)."""
        if self.kind is int:
            ok = (isinstance(value, int) and not isinstance(value, bool)
                  and (self.minimum is None or value >= self.minimum)
                  and (self.maximum is None or value <= self.maximum))
        elif self.kind is bool:
            ok = isinstance(value, bool)
        else:
            ok = value in self.choices
        if not ok:
            raise ValueError(f"{where or self.name}: {self._reason(value)}")
        return value

    def parse(self, text):
        """An argparse type: the option's value from its text, or argparse's error."""
        value = text
        if self.kind is int:
            try:
                value = int(text)
            except ValueError:
                raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        try:
            return self.check(value)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc).split(": ", 1)[1]) from None

    def add_to(self, parser, help=None, required=False, default=None):
        """Add ``--flag`` to an argparse parser, its help ending with its default once:
        ``default`` is the command's own (argparse fills it in), else the option's declared
        one is named and the value stays None when the flag is not given (the library then
        applies it)."""
        if self.kind is bool:
            raise TypeError(f"{self.name}: a bool option is a flag of its command's own wording")
        shown = default if default is not None else self.default
        note = "required" if required else (
            None if shown is None else f"default: {shown:,}" if self.kind is int
            else f"default: {shown}")
        text = (help or self.help) + (f" ({note})" if note else "")
        kwargs = dict(choices=self.choices) if self.choices else dict(type=self.parse)
        parser.add_argument(self.flag, metavar=self.metavar, help=text, default=default,
                            **kwargs)


RUN_OPTIONS = {o.name: o for o in (
    RunOption("seed", "seed of the GA's LFSR", minimum=0, maximum=MAX_SEED,
              refusal=f"seeds are integers 0..{MAX_SEED}, got {{value}}"),
    RunOption("generations", "stop after G mutate-and-evaluate generations after generation 0 "
                             "(G + 1 evaluations) even if the target is not reached",
              minimum=1, metavar="G"),
    RunOption("checkpoint_every", "fast engine: write checkpoint.json every N generations (and "
                                  "on Ctrl-C)", minimum=1, default=CHECKPOINT_EVERY,
              metavar="N"),
    RunOption("replay", "also replay and record the final controller", kind=bool,
              default=True),
    RunOption("runs", "runs (seeds) to make", minimum=1, maximum=MAX_RUNS,
              refusal=f"expected 1 to {MAX_RUNS:,} runs (MAX_RUNS), got {{value}}"),
    RunOption("jobs", "processes in parallel", minimum=1, default=1, metavar="N"),
)}


def check_run_options(**options):
    """Check every option given (None: not given) against its declaration; returns them."""
    for name, value in options.items():
        if value is not None:
            if name not in RUN_OPTIONS:
                raise ValueError(f"{name}: not an option of a run (they are: "
                                 f"{', '.join(RUN_OPTIONS)})")
            RUN_OPTIONS[name].check(value)
    return options


def check_seed_range(option, first, count):
    """Refuse ``count`` consecutive seeds from ``first`` that leave the range, or more than
    :data:`MAX_RUNS` runs; ``option`` names what gave them (``--seed-base``, ``seeds '1..9'``)."""
    if count > MAX_RUNS:
        raise ValueError(f"{option} {first} with {count:,} runs: at most {MAX_RUNS:,} runs "
                         f"(MAX_RUNS)")
    if first + count - 1 > MAX_SEED:
        raise ValueError(f"{option} {first} with {count} runs reaches seed {first + count - 1}; "
                         f"seeds are integers 0..{MAX_SEED}")
