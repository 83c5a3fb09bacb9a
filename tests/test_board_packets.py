"""The board's packet codec and its parser (the receiver's model): round trips, the thesis'
tables, the link over pyserial's loop://, and a seeded fuzz of the parser."""

import numpy as np
import pytest

from evohw.host.board.link import BoardLink, BoardTimeout
from evohw.params.board import (
    COMMANDS,
    END,
    HEADER,
    MAX_DATA,
    REPORTS,
    board_divisor,
    command,
    report,
)
from evohw.sim.board.packets import (
    PacketParser,
    command_parser,
    decode_fields,
    encode,
    encode_raw,
    report_parser,
)

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

#: Example values for every field of every layout.
VALUES = dict(seed=0xDEADBEEF, target_ms=300_000, max_generations=7, report_every=1, flags=1,
              period=3, max_ms=1234, generation=20_370, fitness=299_999, best=300_000,
              accepted=1, rate=4, state=0x8010_0004, motor=1, done=0, bits=(1 << 383) - 5,
              ms=65_000, x=-191_520, v=44_800, b=-900_000, cycles=158_934_550,
              framing_errors=2, bad_packets=65_535, steps=30_112_345_678, neutral=33_112,
              resumed=14_326, features=1, checksum=0x1234_5678)


def _log_value(name):
    """Values of a log packet's numbered fields (generation<k>, fitness<k>): 24 bits each."""
    k = int(name.lstrip("generationfitness"))
    return 0xFFFF00 + k if name.startswith("generation") else 299_990 - k


def _examples():
    for table, parser in ((COMMANDS, command_parser), (REPORTS, report_parser)):
        for instruction in table:
            for layout in instruction.layouts:
                values = {f.name: VALUES[f.name] if f.name in VALUES else _log_value(f.name)
                          for f in layout}
                echo = b"\x00\xc4\xa4z" if instruction.echo else b""
                yield instruction, values, echo, parser


def test_the_tables_are_the_thesis_ones():
    assert [(c.code, c.name) for c in COMMANDS] == list(enumerate(
        ["start", "pause", "stop", "reset", "get_fitness", "get_chromosome", "get_io",
         "graphics_on", "graphics_off", "test"]))
    assert [(c.code, c.name) for c in REPORTS] == list(enumerate(
        ["fitness", "io", "chromosome", "beam", "finished", "test", "log"]))
    assert (HEADER, END) == (0xC4, 0xA4)
    assert report("chromosome").lengths == (48,) and MAX_DATA == 48


@pytest.mark.parametrize("instruction,values,echo,parser",
                         list(_examples()), ids=lambda v: getattr(v, "name", None))
def test_every_packet_round_trips(instruction, values, echo, parser):
    raw = encode(instruction, echo, **values)
    assert raw[0] == HEADER and raw[-1] == END and raw[1] == len(raw) - 4
    assert raw[2] == instruction.code
    (packet,) = parser().feed(raw)
    assert packet.instruction is instruction
    expected = dict(values, **({"echo": echo} if instruction.echo else {}))
    assert packet.fields == expected == decode_fields(instruction, packet.data)


def test_encoding_refuses_what_the_receiver_would_discard():
    with pytest.raises(ValueError, match="missing field|no layout"):
        encode(command("start"), seed=1)
    with pytest.raises(ValueError, match="not allowed"):
        encode(command("test"), echo=bytes(17))
    with pytest.raises(ValueError, match="carries 0 or 6 data bytes, not 3"):
        command("graphics_on").layout(3)
    with pytest.raises(ValueError, match="cannot be made"):
        board_divisor(3_000_000)


def test_split_back_to_back_garbage_and_broken_packets():
    good = [encode(command("test"), echo=bytes([k, 0xC4, 0xA4])) for k in range(3)]
    stream = (b"\x00\xffjunk" + good[0] + good[1]                  # garbage, back to back
              + bytes([HEADER, 0, 15, END])                           # unknown instruction
              + bytes([HEADER, 1, 1, 0, END])                         # wrong length for pause
              + bytes([HEADER, 200])                                  # longer than any packet
              + good[2]
              + bytes([HEADER, 0, 4, 0x55])                           # no end byte ...
              + good[0])                                              # ... at a header: kept
    for split in range(len(stream) + 1):                          # cut anywhere: same packets
        parser = command_parser()
        packets = parser.feed(stream[:split]) + parser.feed(stream[split:])
        assert [p.fields["echo"][0] for p in packets] == [0, 1, 2, 0], split
        assert parser.bad_packets == 4, split


def test_a_packet_cut_short_swallows_the_next_unless_the_line_falls_silent():
    cut = bytes([HEADER, 3, 9, 1, 2])                  # three data bytes promised, two sent
    good = encode(command("test"), echo=b"ok")
    parser = command_parser()
    packets = parser.feed(cut + good + good)
    assert len(packets) == 1                          # the first good packet is lost: its
    assert parser.bad_packets == 1                    # header fills the cut one, then it breaks
    parser = command_parser()
    parser.feed(cut)
    parser.timeout()                                   # the receiver's silence timeout
    assert [p.fields["echo"] for p in parser.feed(good)] == [b"ok"]
    assert parser.bad_packets == 1


def test_a_timeout_abandons_a_packet_begun():
    parser = command_parser()
    assert parser.feed(bytes([HEADER, 2, 9, 7])) == []
    parser.timeout()
    assert parser.bad_packets == 1 and not parser.in_packet
    assert parser.feed(encode(command("pause")))[0].name == "pause"


@pytest.mark.parametrize("seed", range(8))
def test_every_packet_is_found_among_noise_truncations_and_bad_lengths(seed):
    # Segments of a noisy line; after each damaged segment the line falls silent (the
    # receiver's timeout), as it does on a real link between bursts.
    rng = np.random.default_rng(seed)
    parser = command_parser()
    sent, found = [], []

    def feed(data):                                  # in random pieces
        at = 0
        while at < len(data):
            n = int(rng.integers(1, 24))
            found.extend(parser.feed(data[at:at + n]))
            at += n

    damaged = 0
    for _ in range(300):
        kind = rng.integers(4)
        if kind == 0:                                              # a good packet
            echo = rng.integers(0, 256, rng.integers(0, 17), dtype=np.uint8).tobytes()
            sent.append(echo)
            feed(encode(command("test"), echo=echo))
            continue
        if kind == 1:                                              # a truncated packet
            raw = encode(command("test"), echo=bytes(rng.integers(1, 17)))
            feed(raw[:rng.integers(1, len(raw) - 1)])
        elif kind == 2:                                            # a wrong length
            feed(bytes([HEADER, int(rng.integers(1, 17)), 1])
                 + rng.integers(0, 256, 20, dtype=np.uint8).tobytes())
        else:                                                      # noise
            feed(rng.integers(0, 256, rng.integers(1, 40), dtype=np.uint8).tobytes())
        parser.timeout()
        damaged += 1
    echoes = [p.fields["echo"] for p in found if p.name == "test"]
    it = iter(echoes)                     # every packet sent, in order (noise may frame more)
    assert all(any(e == s for e in it) for s in sent), f"seed {seed}"
    assert 0 < parser.bad_packets <= 3 * damaged


def test_random_bytes_only():
    rng = np.random.default_rng(99)
    for table in (COMMANDS, REPORTS):
        parser = PacketParser(table)
        for _ in range(200):
            for packet in parser.feed(rng.integers(0, 256, 50, dtype=np.uint8).tobytes()):
                assert len(packet.data) in packet.instruction.lengths


def test_the_link_over_loop_url():
    # loop:// echoes what is written: a board's report written by the "host" comes back.
    with BoardLink("loop://") as link:
        link.write(encode_raw(0x33, b"\x01") + encode(report("fitness"), generation=5,
                                                      fitness=9, best=10, accepted=0, rate=2))
        link.write(b"\x00" + encode(report("test"), echo=b"ok", framing_errors=0,
                                    bad_packets=0, features=0)[:6])
        packet = link.wait_for("fitness", 1.0)
        assert packet.fields["generation"] == 5 and packet.fields["rate"] == 2
        with pytest.raises(BoardTimeout, match="no 'test' report"):
            link.wait_for("test", 0.2)                     # only half of it was sent
        assert link.bad_packets == 1                       # the unknown instruction 0x33


def test_a_missing_port_is_named():
    with pytest.raises(OSError, match="cannot open the board at '/dev/nonexistent-evohw'"):
        BoardLink("/dev/nonexistent-evohw")


def test_a_board_built_without_the_incremental_evaluation_refuses_it_by_name():
    from evohw.host.board.program import BoardError, run_on_board
    from evohw.params.board import BoardSpec
    with BoardLink("loop://") as link:
        # loop:// echoes: the comms test's answer, as a board built plain sends it, is queued
        # before the host's own "test" packet (which the link counts as a bad report).
        link.write(encode(report("test"), echo=b"evohw", framing_errors=0, bad_packets=0,
                          features=0))
        with pytest.raises(BoardError, match="built without the incremental evaluation"):
            run_on_board(link, BoardSpec().system_spec(), 1, evaluation="incremental")
    with pytest.raises(ValueError, match="unknown evaluation 'fast'; expected one of "
                                         "incremental, plain"):
        BoardSpec(evaluation="fast")


def test_the_log_decoder_fills_in_the_generations_the_board_left_out():
    from evohw.host.board.program import LogDecoder
    from evohw.params.ga import ch9_rate
    decoder = LogDecoder()
    got = decoder.entries({"generation0": 0, "fitness0": 500, "generation1": 3, "fitness1": 400})
    assert got == [
        dict(generation=0, fitness=500, accepted=True, best=500, rate=None),
        dict(generation=1, fitness=500, accepted=True, best=500, rate=ch9_rate(500)),
        dict(generation=2, fitness=500, accepted=True, best=500, rate=ch9_rate(500)),
        dict(generation=3, fitness=400, accepted=False, best=500, rate=ch9_rate(500))]
    # the 24 bits wrap: generation 2^24 + 1 arrives as 1, after 2^24 - 1
    decoder.generation = (1 << 24) - 1
    got = decoder.entries({"generation0": 1, "fitness0": 2_500})
    assert [e["generation"] for e in got] == [1 << 24, (1 << 24) + 1]
    assert got[-1] == dict(generation=(1 << 24) + 1, fitness=2_500, accepted=True, best=2_500,
                           rate=ch9_rate(500))
    assert [e["generation"] for e in decoder.up_to((1 << 24) + 3)] == [(1 << 24) + 2,
                                                                       (1 << 24) + 3]


def test_the_replay_checksum_is_the_gateware_crc_of_each_state():
    # the host's zlib CRC-32 over the states' bytes = the board's amaranth.lib.crc processor
    # (CRC32_ETHERNET over 144-bit words, reflected: the words' bytes in order)
    import struct

    from amaranth.lib.crc import catalog

    from evohw.host.board.program import replay_checksums
    from evohw.params.board import REPLAY_STATE
    from evohw.params.sensors import word_of
    rng = np.random.default_rng(3)
    rows = [dict(x=int(rng.integers(-2**31, 2**31)), v=int(rng.integers(-2**31, 2**31)),
                 b=int(rng.integers(-2**31, 2**31)), ball=int(rng.integers(19)),
                 speed=int(rng.integers(3)), beam=int(rng.integers(10)),
                 motor=int(rng.integers(2)), done=int(k == 9)) for k in range(10)]
    words = [int.from_bytes(struct.pack(REPLAY_STATE, r["x"], r["v"], r["b"],
                                        word_of(r["ball"], r["beam"], r["speed"]), r["motor"],
                                        r["done"]), "little") for r in rows]
    crc = catalog.CRC32_ETHERNET(data_width=144)
    assert replay_checksums(rows) == [crc.compute(words[:n + 1]) for n in range(len(rows))]
    with pytest.raises(ValueError, match="the graphics period must be 1..65535 steps"):
        from evohw.host.board.program import run_on_board
        from evohw.params.board import BoardSpec
        run_on_board(None, BoardSpec().system_spec(), 1, graphics_period=70_000)
