"""No typed measurement in the docs: every measured number in README.md and docs/*.md comes from
a record block (``<!-- results: NAME -->``, written by ``evohw results``), so it says when and
on what code it was measured and goes stale with that code.

The scanner looks for a number with a unit of time, rate, size, share or count (ms, s, MHz,
clocks/s, MB, %, ×, generations, ...) outside the blocks, fenced code and inline code. What
it may find there is the thesis' own figures and the design's constants: the first come from
``params/thesis.py`` and from the thesis' text below, the second from the parameters and the
list below, each with the reason it is not a measurement."""

import re


from evohw.params.paths import SOURCE_CHECKOUT

UNITS = (r"ms|s|min|h|MHz|kHz|GHz|clocks/s|cycles/s|MB|GB|KB|kB|%|generations|clocks|"
         r"cycles|evaluations|bits/s|baud|evaluations/s|generations/s|steps/s|µs|ns|cells|"
         r"LUT4|FF|logic elements|flip-flops")
#: A number (1,234 or 1.5), an optional multiplier, a unit. A ratio is "81×", "81 ×" or "15x";
#: "19 × 10", "10 × (570 + 50)" and "12 x + 2.8 b" are products and formulas, not ratios.
FIGURE = re.compile(r"(?<![\w.,/-])(\d{1,3}(?:,\d{3})+|\d+(?:\.\d+)?)"
                    r"(?:\s?×(?!\s?[\d(])|x(?!\w)|\s?(?:M |G |k )?(?:" + UNITS + r")(?![\w/]))")
BLOCK = re.compile(r"<!-- results: [\w.-]+ -->\n.*?<!-- /results -->", re.S)
FENCE = re.compile(r"```.*?```", re.S)
CODE = re.compile(r"`[^`\n]*`")
LINK_TARGET = re.compile(r"\]\([^)\s]*\)")


def _thesis_figures():
    """The thesis' published figures, as they are written in the docs."""
    from evohw.params import thesis
    ms = {row[-1] for row in thesis.TABLE_9_3} | {row[-1] for row in thesis.TABLE_9_4}
    figures = {f"{v:,} ms" for v in ms} | {f"{v} ms" for v in ms}
    for generations, fitness, seconds in thesis.TABLE_7_4.values():
        figures |= {f"{generations} generations", f"{fitness:,} ms", f"{seconds:,} s"}
    figures |= {f"{thesis.CH9_GENERATIONS:,} generations", f"{thesis.CH9_RUN_SECONDS} s",
                f"{thesis.CH9_CLOCK_HZ // 1_000_000} MHz"}
    return figures


#: Figures of the thesis' text that params/thesis.py does not hold (the code compares with none
#: of them): why each is written.
THESIS_TEXT = {
    "700×": "the thesis' speed-up of the simulation in hardware over its soft CPU",
    "70×": "the same speed-up with the clocked vFPGA",
    "600 ms": "ch.8: the unmoving beam loses the ball after about 600 ms",
    "5 MHz": "ch.9: the clocked vFPGA's rate",
    "18,000 generations": "ch.8, 1 ms pulse: generations to 500 s, fewest",
    "52,000 generations": "ch.8, 1 ms pulse: most",
    "32,000 generations": "ch.8, 1 ms pulse: average",
    "41,000 generations": "ch.8, 2 ms pulse: fewest",
    "330,000 generations": "ch.8, 2 ms pulse: most",
    "240,000 generations": "ch.8, 2 ms pulse: average",
    "200 s": "ch.7 pendulum: the best the thesis reached",
    "208 s": "ch.7 pendulum: the most the thesis states possible",
    "100 s": "ch.7 pendulum: reached within about 40 generations",
    "40 generations": "ch.7 pendulum: generations to 100 s",
    "2 %": "ch.7: the software GA's mutation rate",
    "1,900 logic elements": "ch.9: the hardware simulation unit on the Cyclone EP1C12",
}


def _design_constants():
    """Figures the design sets: goals, periods, clocks and thresholds, read from the
    parameters so that a changed constant is a changed allowance."""
    from evohw.params.beam import PULSE_STEP, BeamParams
    from evohw.params.board import BAUD, CLOCK_HZ
    from evohw.params.ga import RATE_THRESHOLDS_MS
    from evohw.params.systems import CH8_PULSE_MS
    goal_ms = BeamParams().max_fitness
    figures = {f"{goal_ms // 1000} s", f"{goal_ms:,} ms", f"{CLOCK_HZ // 1_000_000} MHz",
               "1 Mbaud", f"{BAUD:,} baud"}
    for pulse in (*PULSE_STEP, *CH8_PULSE_MS):
        figures |= {f"{pulse} ms", f"{pulse}ms"}
    for t in RATE_THRESHOLDS_MS:
        figures |= {f"{t:,} ms", f"{t // 1000} s"}
    return figures


#: Constants the parameters do not name as one value: why each is not a measurement.
CONSTANTS = {
    "500 s": "the ch.8 task's goal",
    "500,000 ms": "the ch.8 task's goal",
    "60 s": "the ch.7 beam task: each start for 60 s",
    "420 s": "the ch.7 beam task: 7 starts of 60 s",
    "1 ms": "one simulated step",
    "5 ms": "the pendulum's RK4 step",
    "10 ms": "the pendulum's control period",
    "0.1 ms": "the continuous model's RK4 step",
    "2 clocks": "the two-stage board steps every 2 clocks",
    "10 clocks": "the pipelined board steps every 10 clocks",
    "5 clocks": "the pipelined vFPGA's latency",
    "4 clocks": "the simulated board's serial line: clocks a bit",
    "25 clocks": "the real board's serial line: clocks a bit at 1 Mbaud from 25 MHz",
    "1 clocks": "L + 1 clocks: a formula",
    "1 evaluations": "G + 1 evaluations: a formula",
    "10 %": "the required timing margin",
    "3 MHz": "the FT231X's base rate",
    "0.1 s": "the fast engine's log chunk",
    "0.3 s": "how often the viewer looks at a live run",
    "10 s": "a plain progress line every 10 s; a GIF at most 10 s",
    "30 s": "the sweep lock's stale limit; the LQR reference's horizon",
    "1×": "the viewer's speed range",
    "1000×": "the viewer's speed range",
    "3 s": "the viewer tests' target",
    "20 s": "the task tests' target",
    "1,000 generations": "the model engine's checkpoint period",
    "100 KB": "the size of a bad line in the example",
    "40 MB": "the verilator engine's waves cap",
    "25 MHz": "the board's clock",
    "570 cells": "the table's reachable sensor states",
    "12 flip-flops": "the two-stage vFPGA's layer 3: four groups of three",
    "9 clocks": "the clocked vFPGA's time to answer before the next step",
    "1.8 s": "make test-gates' target: seed 7 to 1.8 s",
    "5 s": "the comms test's timeout; the gate-level run's target",
    "1.3 s": "the heartbeat LED's period",
    "100 MHz": "the ECPIX-5's oscillator",
    "48 MHz": "the OrangeCrab's oscillator",
    "24 MHz": "the OrangeCrab's core clock",
    "600 MHz": "the PLLs' VCO",
    "24 clocks": "the OrangeCrab's serial line: clocks a bit at 1 Mbaud from 24 MHz",
    "2,000 generations": "the lockstep tests' window",
    "500 generations": "the plain board's lockstep window; the lut GA's budget",
    "300 generations": "the netlist-against-RTL test's window",
    "120 generations": "the pipelined board's lockstep window",
    "2,000 clocks": "a cocotb vector set's length",
    "4,000 clocks": "the memory models' bench length",
    "200,100 evaluations": "the study's budget",
    "30,000 evaluations": "the peers' tuning budget",
    "4,000 generations": "the software GA's generation cap in the study",
    "5,000,000 generations": "the viewer bench's synthetic log",
    "273 ms": "the viewer bench's synthetic log starts at 273 ms",
    "177 ms": "arithmetic: the beam falls 1250 a ms from 900,000 to an edge at 680,000",
    "300 ms": "the fit's rule: the end-stop crossed between 250 and 300 ms",
    "11 ms": "thesis Table 9-4: the right end-stop 1096 ms, 11 ms after ball bin 18 at 1085",
    "20 ns": "a 50 MHz clock's period",
    "10 µs": "the continuous model's reference step",
    "0.5 s": "how often a run's log is flushed",
    "71 %": "the thesis' 300 s of its 420 s",
    "21 %": "arithmetic: 0.22° a pulse against the thesis' 0.18°",
    "3 ×": "3 × runs: a formula",
    "3 x": "3 x runs: a formula",
}


def scan(text):
    """``(line, figure)`` of every figure outside blocks and code in ``text``."""
    def blank(m):
        return re.sub(r"[^\n]", " ", m.group(0))
    for pattern in (BLOCK, FENCE, CODE, LINK_TARGET):
        text = pattern.sub(blank, text)
    return [(text.count("\n", 0, m.start()) + 1, " ".join(m.group(0).split()))
            for m in FIGURE.finditer(text)]


def typed_figures(root):
    """``[(path, line, figure)]`` of the figures in the docs under ``root`` that are neither
    the thesis' nor the design's."""
    allowed = _thesis_figures() | set(THESIS_TEXT) | _design_constants() | set(CONSTANTS)
    found = []
    for path in [root / "README.md", *sorted((root / "docs").rglob("*.md"))]:
        for line, figure in scan(path.read_text()):
            if figure not in allowed:
                found.append((path.relative_to(root), line, figure))
    return found


def test_the_scanner_finds_figures_outside_blocks_and_code():
    text = ("It took 12.5 s and 1,234 generations, 81× faster; 19 × 10 bins, 12 x + 2.8 b, 15x.\n"
            "`evohw evolve --target-ms 300` ran 300 s.\n"
            "<!-- results: bench -->\n| 7 MB |\n<!-- /results -->\n"
            "```sh\nsleep 9 s\n```\nat 37.6 MHz, 45 %.\n")
    assert scan(text) == [(1, "12.5 s"), (1, "1,234 generations"), (1, "81×"), (1, "15x"), (2, "300 s"),
                          (9, "37.6 MHz"), (9, "45 %")]


def test_the_allowances_are_the_thesis_and_the_design():
    allowed = _thesis_figures() | _design_constants()
    assert {"1,085 ms", "1085 ms", "118 generations", "25,794 s", "110 s", "50 MHz",
            "300 s", "300,000 ms", "2,000 ms", "150 s", "4 ms", "25 MHz"} <= allowed
    assert "301 s" not in allowed and "37.64 MHz" not in allowed


def test_no_typed_measurement_in_the_docs():
    """README.md and docs/*.md: a measured figure is in a record block, or it is not there."""
    found = typed_figures(SOURCE_CHECKOUT)
    listing = "\n".join(f"  {p}:{line}: {figure}" for p, line, figure in found)
    assert not found, (f"{len(found)} figures outside the record blocks (a measurement goes in "
                       f"a block of `evohw results`, or goes; a thesis figure or a design "
                       f"constant goes in this test's lists, with its reason):\n{listing}")
