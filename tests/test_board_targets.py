"""The boards of `evohw bitstream --board`: every board's top elaborates on its platform with the
pins the docs name, its clock is the core's (through the PLL where the oscillator is another),
and a wrong board, a size the board lacks or a design too big for its device is named before or
instead of a build. (The bitstreams themselves are built by the slow tests of
tests/test_bitstream.py.)"""

import re
import subprocess
import sys

import pytest

from evohw.hdl.board.core import LEDS
from evohw.hdl.board.targets import TARGETS, BoardTarget, BoardTop, Pll, get_target
from evohw.params.board import BAUD, BoardSpec
from evohw.params.systems import SystemSpec
from evohw.params.vfpga import VFPGA_VARIANTS, VfpgaVariant
from evohw.sim.toolchain import bitstream as flow
from evohw.sim.toolchain.bitstream import (BitstreamResult, DeviceTooSmall, TimingNotMet,
                                           bitstream_name, build_bitstream, critical_path,
                                           over_capacity, place_again, timing_failure)

#: board -> (clock pin, UART TX pin, UART RX pin, LED pins), from the boards' schematics as
#: amaranth-boards gives them; the header UARTs are where docs/board.md says.
PINS = {
    "ulx3s": ("G2", "L4", "M1", ("B2", "C2", "C1", "D2", "D1", "E2", "E1", "H3")),
    "ecpix5": ("K23", "R24", "R26", ("T23", "U21", "K21", "P21", "R21", "W21", "K24", "R23")),
    "orangecrab": ("A9", "M18", "N17", ("M3", "J3", "K4")),
    "colorlight-5a-75b": ("P6", "P11", "M13", ()),
}



def _patch(monkeypatch, name, value):
    """Set ``name`` in every module of the results package that has it (each module reads its
    own globals)."""
    from evohw.host.lab.results import catalogue, freshness, markdown
    for module in (catalogue, freshness, markdown):
        if hasattr(module, name):
            monkeypatch.setattr(module, name, value)

def _lpf(board, device=None):
    target = get_target(board)
    plan = target.platform(device).prepare(BoardTop(target), name=bitstream_name(board))
    return plan.files[f"{bitstream_name(board)}.lpf"], plan


def _site(lpf, port):
    found = re.search(rf'LOCATE COMP "{port}" SITE "(\w+)"', lpf)
    return found and found.group(1)


@pytest.mark.parametrize("board", TARGETS)
def test_every_board_elaborates_with_its_pins_and_its_core_clock(board):
    target = get_target(board)
    lpf, plan = _lpf(board)
    clock, tx, rx, leds = PINS[board]
    assert _site(lpf, f"{target.clock}_0__io") == clock
    uart = "header_uart" if target.header_uart else target.uart[0]
    assert (_site(lpf, f"{uart}_0__tx__io"), _site(lpf, f"{uart}_0__rx__io")) == (tx, rx)
    sites = [_site(lpf, f"{r}_{n}__{s}__io" if s else f"{r}_{n}__io")
             for r, n, s, _ in target.leds]
    assert tuple(sites) == leds
    assert {name for *_, name in target.leds} <= set(LEDS)
    # The oscillator is constrained at its pin; nextpnr derives the PLL's output from it.
    assert f'FREQUENCY PORT "{target.clock}_0__io" {float(target.clock_hz)} HZ' in lpf
    rtlil = plan.files[f"{bitstream_name(board)}.il"]
    assert ("EHXPLLL" in rtlil) == (target.pll is not None)
    if target.pll:
        for name in ("CLKI_DIV", "CLKFB_DIV", "CLKOP_DIV"):
            value = getattr(target.pll, name.lower())
            assert re.search(rf"parameter \\{name} {value}\b", rtlil), name
    # 1 Mbaud exactly from the core clock.
    spec = target.spec()
    assert target.core_hz / spec.divisor == BAUD and spec.timeout == target.core_hz // 100


@pytest.mark.parametrize("board,device", [(t.name, d) for t in TARGETS.values()
                                          for d in t.devices])
def test_every_size_of_every_board_is_its_platforms(board, device):
    assert get_target(board).platform(device).device.endswith("-" + device)


def test_the_plls_make_the_core_clocks_within_the_ecp5s_ranges():
    assert get_target("ecpix5").core_hz == 25_000_000
    assert get_target("orangecrab").core_hz == 24_000_000
    for target in TARGETS.values():
        if target.pll:
            target.pll.check(target.clock_hz)
    with pytest.raises(ValueError, match="phase detector 1 MHz"):
        Pll(clki_div=48, clkfb_div=25, clkop_div=24).check(48_000_000)
    with pytest.raises(ValueError, match="VCO 200 MHz"):
        Pll(clki_div=4, clkfb_div=1, clkop_div=8).check(100_000_000)


def test_an_unknown_board_and_a_size_a_board_lacks_are_named(tmp_path):
    with pytest.raises(ValueError, match="unknown board 'tinyfpga'; known: ulx3s, ecpix5"):
        build_bitstream(board="tinyfpga", build_dir=tmp_path)
    with pytest.raises(ValueError, match=r"the OrangeCrab r0.2 comes with 25F, 85F, not '45F'"):
        build_bitstream("45F", board="orangecrab", build_dir=tmp_path)
    assert not any(tmp_path.iterdir())
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "bitstream", "--board",
                           "colorlight-5a-75b", "--device", "85F"], capture_output=True,
                          text=True, cwd=tmp_path)
    assert proc.returncode == 1
    assert "the Colorlight 5A-75B r7.0 comes with 25F, not '85F'" in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "bitstream", "--board",
                           "nope"], capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 2 and "invalid choice: 'nope'" in proc.stderr


def test_the_pipelined_vfpga_goes_with_the_plain_evaluation_and_is_refused_otherwise(tmp_path):
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "bitstream", "--vfpga",
                           "pipelined"], capture_output=True, text=True, cwd=tmp_path)
    assert proc.returncode == 1
    assert "the incremental evaluation needs a vFPGA that answers within a step" in proc.stderr
    assert "evaluation 'plain'" in proc.stderr and not any(tmp_path.iterdir())
    proc = subprocess.run([sys.executable, "-m", "evohw.host.cli", "board", "--sim", "--seed",
                           "1", "--vfpga", "pipelined", "--out", str(tmp_path / "run")],
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "give --evaluation plain with --vfpga pipelined" \
        in proc.stderr and not (tmp_path / "run").exists()
    with pytest.raises(ValueError, match="unknown vFPGA variant 'clocked'; expected one of "
                                         "combinational, two-stage, pipelined"):
        BoardSpec(evaluation="plain", vfpga="clocked")
    assert VFPGA_VARIANTS == BoardSpec.VFPGAS       # one vocabulary: the system's is the board's
    # the board that meets the margin: ch.9 with the clocked layer, its own build directory
    spec = get_target("ulx3s").spec(evaluation="plain", vfpga="pipelined")
    assert spec.system_spec().vfpga is VfpgaVariant.PIPELINED
    assert spec.system_spec().step_period == 10
    assert BoardSpec.from_dict({k: v for k, v in spec.to_dict().items() if k != "vfpga"}) \
        == spec.with_(vfpga="combinational")          # a record written before the option
    # the two-stage board: the incremental evaluation, a step every 2 clocks, its own directory
    two = get_target("ulx3s").spec(vfpga="two-stage")
    assert two.incremental and two.system_spec().vfpga is VfpgaVariant.TWO_STAGE
    assert (two.system_spec().step_period, two.system_spec().controller_latency) == (2, 1)
    assert two.system_spec().to_dict()["vfpga"] == "two-stage"
    assert SystemSpec.from_dict(two.system_spec().to_dict()) == two.system_spec()
    # a record written before the variant was one value names it by two booleans
    old = {k: v for k, v in two.system_spec().to_dict().items() if k != "vfpga"}
    assert SystemSpec.from_dict({**old, "pipelined": False, "two_stage": True}) \
        == two.system_spec()
    assert SystemSpec.from_dict({**old, "pipelined": True}).vfpga is VfpgaVariant.PIPELINED


#: nextpnr's critical path report, as a ULX3S build's log has it (names shortened).
PATH_LOG = """\
Info: Critical path report for clock '$glbnet$clk25.buf.i' (posedge -> posedge):
Info:       type curr  total name
Info:   clk-to-q  0.52  0.52 Source core.system.beam.math.x_FF_Q_21.Q
Info:    routing  3.07  3.59 Net core.x[0] (19,31) -> (17,10)
Info:                          Sink core.system.beam.math.mul_MULT18X18D_P19.A8
Info:                          Defined in:
Info:                               hdl/beam/math_unit.py:65
Info:      logic  3.93  7.52 Source core.system.beam.math.mul_MULT18X18D_P19.P15
Info:    routing  4.54 12.06 Net core.p15 (17,10) -> (17,36)
Info:                          Sink core.control.crc_LUT4_Z.A
Info:      logic  0.24 12.30 Source core.control.crc_LUT4_Z.F
Info:    routing  0.13 12.43 Net core.crc_DI (20,27) -> (20,27)
Info:                          Sink core.control.crc_FF_Q_26.DI
Info:      setup  0.00 12.43 Source core.control.crc_FF_Q_26.DI
Info: 4.69 ns logic, 7.74 ns routing

Info: Critical path report for cross-domain path '<async>' -> 'posedge $glbnet$clk25.buf.i':
Info:       type curr  total name
Info:     source  0.00  0.00 Source button.buf.buf0.O
Info: 0.00 ns logic, 2.69 ns routing

Info: Max frequency for clock '$glbnet$clk25.buf.i': 80.45 MHz (PASS at 25.00 MHz)
"""


def test_the_report_names_the_critical_path_of_the_core_clock():
    assert critical_path(PATH_LOG) == {
        "from": "core.system.beam.math.x_FF_Q_21", "to": "core.control.crc_FF_Q_26",
        "ns": 12.43, "logic_ns": 4.69, "routing_ns": 7.74, "logic_levels": 2}
    assert critical_path(PATH_LOG.split("Info: Critical path report for cross")[0][:-1]) \
        == critical_path(PATH_LOG)                 # the section ends the log
    assert critical_path("Info: Max frequency for clock 'clk': 80.45 MHz\n") is None


#: nextpnr's utilisation table after packing (from a ULX3S-85F build's log), as it reads when
#: the design needs more logic cells than a device has.
TOO_BIG_LOG = """\
Info: Device utilisation:
Info: 	          TRELLIS_IO:    12/  197     6%
Info: 	                DCCA:     1/   56     1%
Info: 	              DP16KD:    20/   56    35%
Info: 	          MULT18X18D:    11/   28    39%
Info: 	        TRELLIS_COMB: 27400/ 24288   112%
Info: 	          TRELLIS_FF:  3847/ 24288    15%
"""


def test_a_design_too_big_for_its_device_names_the_cells_needed_and_available(tmp_path,
                                                                                monkeypatch):
    assert over_capacity(TOO_BIG_LOG) == {"TRELLIS_COMB": (27400, 24288)}
    assert over_capacity(TOO_BIG_LOG.replace("27400", "17400")) == {}

    class Platform:                            # the flow as nextpnr ends it: after packing
        device = "LFE5U-25F"

        def build(self, top, name, build_dir, **_):
            top._MustUse__silence = True         # (not elaborated: the flow stops first)
            (tmp_path / f"{name}.tim").write_text(TOO_BIG_LOG)
            raise subprocess.CalledProcessError(1, "nextpnr-ecp5")

    monkeypatch.setattr(BoardTarget, "platform", lambda self, device=None: Platform())
    with pytest.raises(DeviceTooSmall) as caught:
        build_bitstream("25F", board="orangecrab", build_dir=tmp_path)
    message = str(caught.value)
    assert "does not fit the OrangeCrab r0.2 25F: it needs 27,400 TRELLIS_COMB of its 24,288" \
        in message and "try --device 85F" in message


#: The same log as nextpnr ends it when the clock is missed (its last line an ERROR).
MISSED_LOG = PATH_LOG.replace(
    "Info: Max frequency for clock '$glbnet$clk25.buf.i': 80.45 MHz (PASS at 25.00 MHz)",
    "ERROR: Max frequency for clock '$glbnet$clk25.buf.i': 24.47 MHz (FAIL at 25.00 MHz)")


class _MissingItsClock:
    """The flow as nextpnr ends it on a missed clock: its log written, then a failure."""
    device = "LFE5U-85F"

    def __init__(self, build_dir):
        self.build_dir = build_dir

    def build(self, top, name, build_dir, **_):
        top._MustUse__silence = True
        (self.build_dir / f"{name}.tim").write_text(MISSED_LOG)
        raise subprocess.CalledProcessError(1, "nextpnr-ecp5")


@pytest.mark.parametrize("vfpga", ["combinational", "two-stage"])
def test_a_build_that_misses_its_clock_names_the_clocks_the_path_and_what_to_try(
        vfpga, tmp_path, monkeypatch):
    assert timing_failure(MISSED_LOG) == (24.47, 25.0) and timing_failure(PATH_LOG) is None
    monkeypatch.setattr(BoardTarget, "platform",
                        lambda self, device=None: _MissingItsClock(tmp_path))
    with pytest.raises(TimingNotMet) as caught:
        build_bitstream("85F", spec=get_target("ulx3s").spec(vfpga=vfpga), build_dir=tmp_path,
                        seed=4)
    missed = caught.value
    assert (missed.fmax_mhz, missed.target_mhz) == (24.47, 25.0)
    assert missed.critical_path == critical_path(MISSED_LOG)
    message = str(missed)
    assert "the Radiona ULX3S 85F build missed its clock: 24.47 MHz achieved, 25 MHz required " \
           "(placer seed 4)" in message
    assert "runs from core.system.beam.math.x_FF_Q_21 to core.control.crc_FF_Q_26" in message
    assert "another placer seed (--seed)" in message
    assert "docs/board.md, Timing margin lists the options" in message
    assert message.endswith(str(tmp_path / "evohw_ulx3s.tim"))
    # the board with the margin is named to whoever built another
    assert ("--vfpga two-stage, the default" in message) == (vfpga != "two-stage")
    # (each line whole on the command line, which cuts a longer one)
    from evohw.host.cli import MESSAGE_LINE
    assert max(map(len, message.splitlines())) <= MESSAGE_LINE


def _fake_tool(tmp_path, log_text, exit_code=0):
    """A stand-in for nextpnr and ecppack: it notes its arguments and writes ``log_text`` to
    the ``--log`` it is given."""
    fake = tmp_path / "fake-tool"
    fake.write_text(f"""#!{sys.executable}
import json, sys
args = sys.argv[1:]
with open({str(tmp_path / "calls.jsonl")!r}, "a") as f:
    f.write(json.dumps(args) + "\\n")
if "--log" in args:
    open(args[args.index("--log") + 1], "w").write({log_text!r})
sys.exit({exit_code})
""")
    fake.chmod(0o755)
    return str(fake)


#: The lines of a ULX3S build's script that place, route and pack (Amaranth writes them).
_SCRIPT = """\
#!/bin/sh
set -e
"$YOSYS" -q -l evohw_ulx3s.rpt evohw_ulx3s.ys
"$NEXTPNR_ECP5" --quiet --seed 1 --router router2 --log evohw_ulx3s.tim --85k --package CABGA381 --speed 6 --json evohw_ulx3s.json --lpf evohw_ulx3s.lpf --textcfg evohw_ulx3s.config
"$ECPPACK" --compress --input evohw_ulx3s.config --bit evohw_ulx3s.bit
"""


def _first_build(tmp_path):
    first = tmp_path / "seed1"
    first.mkdir()
    (first / "build_evohw_ulx3s.sh").write_text(_SCRIPT)
    (first / "evohw_ulx3s.json").write_text('{"modules": {}}')
    (first / "evohw_ulx3s.lpf").write_text("LOCATE COMP x SITE y;")
    return BitstreamResult(first / "evohw_ulx3s.bit", "85F", 80.45, 25.0, {}, first, 1, "ulx3s")


def test_placing_again_runs_the_builds_own_nextpnr_and_ecppack_with_only_the_seed_changed(
        tmp_path, monkeypatch):
    import json
    monkeypatch.setattr(flow, "tool", lambda name: _fake_tool(tmp_path, PATH_LOG))
    again = place_again(_first_build(tmp_path), 3, tmp_path / "seed3")
    nextpnr, ecppack = (json.loads(line)
                        for line in (tmp_path / "calls.jsonl").read_text().splitlines())
    assert nextpnr == ["--quiet", "--seed", "3", "--router", "router2", "--log", "evohw_ulx3s.tim",
                       "--85k", "--package", "CABGA381", "--speed", "6", "--json",
                       "evohw_ulx3s.json", "--lpf", "evohw_ulx3s.lpf", "--textcfg",
                       "evohw_ulx3s.config"]
    assert ecppack == ["--compress", "--input", "evohw_ulx3s.config", "--bit", "evohw_ulx3s.bit"]
    # the same netlist and pins, in a directory of its own; the result read from its log
    assert (tmp_path / "seed3" / "evohw_ulx3s.json").read_text() == '{"modules": {}}'
    assert (tmp_path / "seed3" / "evohw_ulx3s.lpf").exists()
    assert (again.seed, again.fmax_mhz, again.board, again.device) == (3, 80.45, "ulx3s", "85F")
    assert again.build_dir == tmp_path / "seed3"
    assert again.critical_path == critical_path(PATH_LOG)


def test_placing_again_names_a_missed_clock_and_a_bad_seed(tmp_path, monkeypatch):
    monkeypatch.setattr(flow, "tool", lambda name: _fake_tool(tmp_path, MISSED_LOG, 1))
    first = _first_build(tmp_path)
    with pytest.raises(TimingNotMet, match="missed its clock: 24.47 MHz achieved, 25 MHz "
                                           r"required \(placer seed 2\)"):
        place_again(first, 2, tmp_path / "seed2", vfpga="combinational")
    with pytest.raises(ValueError, match="the placer seed must be an integer"):
        place_again(first, 0, tmp_path / "seed0")
    (first.build_dir / "build_evohw_ulx3s.sh").write_text("#!/bin/sh\n")
    with pytest.raises(OSError, match="has no nextpnr-ecp5 line"):
        place_again(first, 2, tmp_path / "seed2")


def test_the_default_board_builds_in_the_devices_own_directory_and_a_variant_beside_it():
    ulx3s = get_target("ulx3s")
    assert BoardSpec().vfpga == ulx3s.spec().vfpga == "two-stage"
    assert flow.default_build_dir("ulx3s", "85F", ulx3s.spec()).name == "85F"
    assert flow.default_build_dir("ulx3s", "85F", ulx3s.spec(vfpga="combinational")).name \
        == "85F-combinational"
    assert flow.default_build_dir("ecpix5", "45F", ulx3s.spec(
        evaluation="plain", vfpga="pipelined")).name == "ecpix5-45F-plain-pipelined"


def test_every_offered_board_and_device_meets_its_clock_with_margin_in_the_record():
    """The bitstreams record (docs/board.md, Timing margin) has every board and device of
    `evohw bitstream` over placer seeds 1-5, built as the default board, and the worst seed of
    each is at least 10 % over the core's clock: a board or device added without its builds,
    or a build that lost the margin, fails here."""
    from evohw.host.lab.results import MARGIN_SEEDS, REQUIRED_MARGIN, read_record
    record = read_record("bitstreams")
    assert record is not None, "no docs/results/bitstreams.json: `evohw results bitstreams`"
    builds = {}
    for f in record["figures"]:
        builds.setdefault((f["board"], f["device"]), {})[f["seed"]] = f
    offered = {(t.name, d) for t in TARGETS.values() for d in t.devices}
    assert set(builds) == offered
    for (board, device), seeds in builds.items():
        assert sorted(seeds) == list(MARGIN_SEEDS), (board, device)
        target = get_target(board).core_hz / 1e6
        worst = min(seeds.values(), key=lambda f: f["fmax_mhz"])
        assert all(f["met"] and f["target_mhz"] == target for f in seeds.values())
        assert worst["fmax_mhz"] >= (1 + REQUIRED_MARGIN) * target, (board, device, worst)


def test_two_sizes_of_one_die_are_placed_alike_only_when_their_designs_match(tmp_path,
                                                                               monkeypatch):
    from evohw.host.lab.results import catalogue
    _patch(monkeypatch, "SOURCE_CHECKOUT", tmp_path)
    assert get_target("ulx3s").same_die == {"12F": "25F"}
    builds = {}
    for device, tile in (("25F", "0101"), ("12F", "0101"), ("45F", "0110")):
        (tmp_path / device).mkdir()
        (tmp_path / device / "evohw_ulx3s.config").write_text(
            f".device LFE5U-{device}\n.comment Part: LFE5U-{device}-6CABGA381\n"
            f".tile R2C2:PLC2\narc: A0 {tile}\n")
        builds[device] = dict(board="ulx3s", device=device, build_dir=device, met=True)
    assert catalogue._placed_alike(builds["12F"], builds["25F"])
    assert not catalogue._placed_alike(builds["45F"], builds["25F"])      # another design
    assert not catalogue._placed_alike(dict(builds["12F"], met=False), builds["25F"])


def _fake_timing_build(board, device, seed, spec, build_dir, placed_from=None):
    """A stand-in for one build of a timing record: a clock made of its board, device and
    seed, the design of its die written as its .config, a mark of the call left beside it."""
    from pathlib import Path

    from evohw.host.lab.results import catalogue
    build_dir = Path(build_dir)
    build_dir.mkdir(parents=True, exist_ok=True)
    die = get_target(board).same_die.get(device, device)
    (build_dir / f"{bitstream_name(board)}.config").write_text(
        f".device LFE5U-{device}\n.comment Part: LFE5U-{device}\n.tile {board} {die} {seed}\n")
    (build_dir.parent.parent / f"called-{board}-{device}-{seed}").write_text("")
    clock = {"25F": 30.0, "12F": 30.0, "85F": 40.0}[device] + seed / 10
    return dict(board=board, device=device, seed=seed, fmax_mhz=clock, target_mhz=25.0,
                met=True, build_dir=catalogue._in_checkout(build_dir), seconds=1.0,
                utilisation={"TRELLIS_COMB": [17_000, 24_288]}, critical_path=None,
                placed_from=None if placed_from is None else placed_from["build_dir"])


def test_the_timing_record_builds_each_seed_once_places_a_same_die_size_alike_and_resumes(
        tmp_path, monkeypatch):
    from evohw.host.lab import results
    from evohw.host.lab.results import catalogue
    from evohw.sim.toolchain import bitstream as flow
    _patch(monkeypatch, "SOURCE_CHECKOUT", tmp_path)
    _patch(monkeypatch, "_timing_build", _fake_timing_build)
    monkeypatch.setattr(flow, "default_build_dir",
                        lambda board, device, spec: tmp_path / "build" / f"{board}-{device}")
    boards = (("ulx3s", "25F"), ("ulx3s", "12F"), ("ecpix5", "85F"))
    produce = catalogue._timing_over_seeds("fake-timing", lambda: boards)
    context = results.Context(tmp_path / "work", jobs=2)
    produced = produce(context)
    called = sorted(p.name for p in (tmp_path / "build").glob("called-*"))
    # every seed of the 25F and the ECPIX-5, the 12F's first only: its others are the 25F's
    assert called == sorted([*(f"called-ulx3s-25F-{s}" for s in range(1, 6)),
                             "called-ulx3s-12F-1",
                             *(f"called-ecpix5-85F-{s}" for s in range(1, 6))])
    twelve = [f for f in produced["figures"] if f["device"] == "12F"]
    assert [f["fmax_mhz"] for f in twelve] == [30.1, 30.2, 30.3, 30.4, 30.5]
    assert [f.get("placed_as") for f in twelve] == [None, "25F", "25F", "25F", "25F"]
    # the table: every seed's clock, the worst and its margin
    rows = {(r[0], r[1]): r for r in produced["tables"][0]["rows"]}
    assert rows["LambdaConcept ECPIX-5", "85F"][4:] == [
        "40.10, 40.20, 40.30, 40.40, 40.50", "40.10", "25", "60 %"]
    assert rows["Radiona ULX3S", "12F"][5:] == ["30.10", "25", "20 %"]
    # the seeds 2-5 of a board place its first seed's netlist again
    ecpix = [f for f in produced["figures"] if f["board"] == "ecpix5"]
    assert [f["placed_from"] for f in ecpix] == [None] + ["build/ecpix5-85F/seed1"] * 4
    # a rerun keeps what it measured and builds nothing
    for mark in (tmp_path / "build").glob("called-*"):
        mark.unlink()
    assert produce(context) == produced
    assert not list((tmp_path / "build").glob("called-*"))
