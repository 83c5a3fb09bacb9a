"""`evohw clean` and the build cache: outdated and unused builds go, builds in use stay, and
the figures it prints are the bytes on disk."""

import os
import time

import pytest

from evohw.host.cli import main
from evohw.params.paths import BUILD_MARKER
from evohw.sim.toolchain.builds import cached_builds, stale_builds
from evohw.sim.toolchain.cocotb_runner import STAMP


def _make(root, cache, name, *, size, days_ago, stamp=False, obj=False):
    d = root / cache / name
    d.mkdir(parents=True)
    (d / "program").write_bytes(b"x" * size * 1000)
    (d / BUILD_MARKER).write_text("")
    if stamp:
        (d / STAMP).write_text("digest")
    if obj:
        (d / "obj").mkdir()
        (d / "obj" / "Vtop.o").write_bytes(b"o" * size * 1000)
    t = time.time() - days_ago * 86400
    for p in [d, *d.rglob("*")]:
        os.utime(p, (t, t))
    return d


@pytest.fixture
def build_root(tmp_path):
    root = tmp_path / "build"
    _make(root, "cocotb", "system_ch9-verilator-aaa", size=1000, days_ago=1, stamp=True)
    _make(root, "cocotb", "system_ch9-verilator-old", size=5000, days_ago=1)        # no stamp
    _make(root, "cocotb", "beam_simulator-icarus-bbb", size=300, days_ago=2)
    _make(root, "cocotb", "beam_simulator-icarus-ccc", size=200, days_ago=40)
    _make(root, "verilated", "system_ch9-harness-ddd", size=700, days_ago=3)
    _make(root, "verilated", "system_ch8-harness-eee", size=900, days_ago=3, obj=True)
    return root


def test_stale_builds_are_the_outdated_and_the_unused(build_root):
    builds = cached_builds(build_root)
    assert len(builds) == 6
    names = {b.path.name for b in stale_builds(builds, unused_days=14)}
    assert names == {"system_ch9-verilator-old", "beam_simulator-icarus-ccc",
                     "system_ch8-harness-eee"}
    assert len(stale_builds(builds, unused_days=0)) == 6
    with pytest.raises(ValueError, match="unused days"):
        stale_builds(builds, unused_days=-1)


def test_clean_removes_them_and_reports_the_bytes(build_root, capsys):
    assert main(["clean", "--build-dir", str(build_root), "--dry-run"]) == 0
    out = capsys.readouterr().out
    assert "3 of 6 builds" in out and (build_root / "cocotb" / "system_ch9-verilator-old").exists()
    assert main(["clean", "--build-dir", str(build_root)]) == 0
    out = capsys.readouterr().out
    left = sorted(p.name for c in ("cocotb", "verilated") for p in (build_root / c).iterdir())
    assert left == ["beam_simulator-icarus-bbb", "system_ch9-harness-ddd",
                    "system_ch9-verilator-aaa"]
    freed = (5000 + 200 + 900 * 2) * 1000          # 7.0 MB (and the empty markers)
    assert f"{freed / 1e6:,.1f} MB freed" in out


def test_clean_refuses_a_negative_age(build_root, capsys):
    with pytest.raises(SystemExit):
        main(["clean", "--build-dir", str(build_root), "--unused-days", "-3"])
    assert "--unused-days" in capsys.readouterr().err


def test_clean_leaves_what_it_did_not_make_and_names_it(build_root, tmp_path, capsys):
    """A user's folders in the caches, a file and symbolic links (to a folder outside and to
    a build) have no marker: with --unused-days 0 the builds go and all of these stay, each
    named, and nothing a link points to is touched (they used to be removed, or a link was
    reported as removed and left)."""
    thesis = build_root / "verilated" / "thesis"
    thesis.mkdir()
    (thesis / "ch1.tex").write_text("x")
    (build_root / "cocotb" / "notes").mkdir()
    (build_root / "cocotb" / "todo.txt").write_text("y")
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "data.csv").write_text("1,2")
    (build_root / "cocotb" / "link-out").symlink_to(outside)
    (build_root / "verilated" / "link-build").symlink_to(
        build_root / "verilated" / "system_ch9-harness-ddd")
    old = time.time() - 100 * 86400
    for p in (thesis, thesis / "ch1.tex", build_root / "cocotb" / "notes"):
        os.utime(p, (old, old))
    assert main(["clean", "--build-dir", str(build_root), "--unused-days", "0"]) == 0
    out = capsys.readouterr().out
    left = {p.name for c in ("cocotb", "verilated") for p in (build_root / c).iterdir()}
    assert left == {"thesis", "notes", "todo.txt", "link-out", "link-build"}
    assert (thesis / "ch1.tex").read_text() == "x" and (outside / "data.csv").exists()
    assert f"left {thesis}: no {BUILD_MARKER} marker" in out
    assert f"left {build_root / 'cocotb' / 'notes'}: no {BUILD_MARKER} marker" in out
    assert f"left {build_root / 'cocotb' / 'todo.txt'}: not a folder" in out
    for link in (build_root / "cocotb" / "link-out", build_root / "verilated" / "link-build"):
        assert f"left {link}: a symbolic link (not followed)" in out
        assert f"removing {link}" not in out
    assert "removed 6 of 6 builds" in out and "5 other entries left" in out
