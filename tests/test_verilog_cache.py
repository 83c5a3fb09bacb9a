"""A design's Verilog is converted once for what it is made from: a file written from the same
source digest is kept, and anything it depends on (the parameters, a gateware source, the tools,
the file itself) makes it convert again."""

import pytest
from amaranth.back import verilog

from evohw.hdl.designs import DESIGNS, sources_digest
from evohw.hdl.export import write_verilog
from evohw.params.beam import BeamParams

DESIGN = DESIGNS["vfpga_reducing"]


@pytest.fixture
def conversions(monkeypatch):
    """The conversions Amaranth is asked for, by module name."""
    made = []
    convert = verilog.convert

    def counted(component, name, **options):
        made.append(name)
        return convert(component, name=name, **options)

    monkeypatch.setattr(verilog, "convert", counted)
    return made


def test_a_file_made_from_the_same_digest_is_kept(tmp_path, conversions):
    path = tmp_path / "v.v"
    digest = DESIGN.source_digest()
    write_verilog(DESIGN.build(), DESIGN.name, path, made_from=digest)
    text = path.read_text()
    assert write_verilog(DESIGN.build(), DESIGN.name, path, made_from=digest) == path
    assert conversions == [DESIGN.name] and path.read_text() == text


def test_another_digest_a_changed_file_or_no_digest_converts_again(tmp_path, conversions):
    path = tmp_path / "v.v"
    digest = DESIGN.source_digest()
    write_verilog(DESIGN.build(), DESIGN.name, path, made_from=digest)
    text = path.read_text()
    write_verilog(DESIGN.build(), DESIGN.name, path, made_from="0" * 64)
    assert len(conversions) == 2
    path.write_text(text.replace("module", "module ", 1))         # edited by hand
    write_verilog(DESIGN.build(), DESIGN.name, path, made_from="0" * 64)
    assert len(conversions) == 3 and path.read_text() == text
    write_verilog(DESIGN.build(), DESIGN.name, path)               # no digest: no stamp kept
    write_verilog(DESIGN.build(), DESIGN.name, path, made_from=digest)
    assert len(conversions) == 5


def test_the_digest_follows_the_parameters():
    beam = DESIGNS["beam_simulator"]
    assert beam.source_digest() == beam.source_digest(BeamParams())
    assert beam.source_digest() != beam.source_digest(BeamParams().calibrated("trace"))
    assert DESIGN.source_digest() != DESIGNS["vfpga_fixed"].source_digest()


def test_the_sources_digest_follows_every_source_and_tool(tmp_path):
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "a.py").write_text("A = 1\n")
    (package / "sub" / "b.py").write_text("B = 2\n")
    (package / "notes.txt").write_text("not a source\n")
    first = sources_digest([package])
    (package / "notes.txt").write_text("still not a source\n")
    assert sources_digest([package]) == first
    (package / "sub" / "b.py").write_text("B = 3\n")
    assert sources_digest([package]) != first
    (package / "sub" / "b.py").write_text("B = 2\n")
    assert sources_digest([package]) == first
    (package / "sub" / "b.py").rename(package / "b.py")           # same text, other place
    assert sources_digest([package]) != first
    assert sources_digest([package], tools=("amaranth",)) != sources_digest([package])
