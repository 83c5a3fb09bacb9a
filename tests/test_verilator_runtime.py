"""The shared cache of Verilator's run-time objects: a build with the same settings takes them
instead of compiling them, a build with other settings does not, and make then links a
working program."""

import subprocess

import pytest

from evohw.sim.toolchain import verilator_runtime as runtime
from evohw.sim.toolchain.simulators import setup_verilator

#: The edit loop's tier (make check): no Verilator build.
pytestmark = pytest.mark.check

CLASSES = """\
VM_TRACE = {trace}
VM_PARALLEL_BUILDS = {parallel}
VM_CLASSES_FAST += \\
  Vtop \\
  Vtop___024root__0 \\

VM_GLOBAL_FAST += \\
  verilated \\
  verilated_threads \\

VM_GLOBAL_SLOW += \\

"""


def _obj_dir(path, trace=0, cflags="", program="prog", parallel=0):
    path.mkdir(parents=True)
    root = path.parent / "verilator"        # one Verilator for every build, as in a real tree
    (path / "Vtop.mk").write_text(f"default: {program}\nVERILATOR_ROOT = {root}\n"
                                  f"VM_USER_CFLAGS = {cflags}\n{program}: $(VK_OBJS)\n")
    (path / "Vtop_classes.mk").write_text(CLASSES.format(trace=trace, parallel=parallel))
    for name in ("verilated.o", "verilated_threads.o"):
        (path / name).write_bytes(name.encode() + bytes([trace]))
    return path


def test_the_runtime_objects_are_read_from_the_class_list(tmp_path):
    assert runtime.runtime_objects(_obj_dir(tmp_path / "a")) == ["verilated.o",
                                                                "verilated_threads.o"]


def test_a_build_with_the_same_settings_gets_the_stored_objects(tmp_path):
    cache = tmp_path / "cache"
    first = _obj_dir(tmp_path / "first")
    assert not runtime.restore(first, cache=cache)          # empty cache: make compiles
    assert runtime.store(first, cache=cache)
    assert not runtime.store(first, cache=cache)            # stored once
    # another design, large enough for Verilator to split its C++ (compiled file by file; the
    # run-time is compiled the same either way)
    second = _obj_dir(tmp_path / "second", program="another_design", parallel=1)
    for name in ("verilated.o", "verilated_threads.o"):
        (second / name).unlink()
    assert runtime.restore(second, cache=cache)
    assert (second / "verilated.o").read_bytes() == b"verilated.o\x00"
    # newer than the makefile, which make checks the run-time objects against
    assert (second / "verilated.o").stat().st_mtime >= (second / "Vtop.mk").stat().st_mtime


@pytest.mark.parametrize("change", [dict(trace=1), dict(cflags="-O0 -fPIC")])
def test_other_settings_are_another_entry(tmp_path, change):
    cache = tmp_path / "cache"
    assert runtime.store(_obj_dir(tmp_path / "a"), cache=cache)
    other = _obj_dir(tmp_path / "b", **change)
    (other / "verilated.o").unlink()
    assert not runtime.restore(other, cache=cache)
    assert not (other / "verilated.o").exists()


def test_other_make_variables_are_another_entry(tmp_path):
    # the optimisation levels are given to make, not written in the makefile
    cache = tmp_path / "cache"
    assert runtime.store(_obj_dir(tmp_path / "a"), cache=cache, make_vars=["OPT_GLOBAL=-O1"])
    other = _obj_dir(tmp_path / "b")
    (other / "verilated.o").unlink()
    assert not runtime.restore(other, cache=cache, make_vars=["OPT_GLOBAL=-O3"])
    assert not runtime.restore(other, cache=cache)
    assert runtime.restore(other, cache=cache, make_vars=["OPT_GLOBAL=-O1"])


def test_the_command_takes_make_variables_and_refuses_anything_else(tmp_path, capsys,
                                                                   monkeypatch):
    monkeypatch.setattr(runtime, "CACHE", tmp_path / "cache")
    assert runtime.main(["store", str(_obj_dir(tmp_path / "a")), "OPT_GLOBAL=-O1"]) == 0
    other = _obj_dir(tmp_path / "b")
    (other / "verilated.o").unlink()
    assert runtime.main(["restore", str(other), "OPT_GLOBAL=-O1"]) == 0
    assert (other / "verilated.o").exists()
    assert runtime.main(["store", str(other), "-O1"]) == 2
    assert "MAKE_VAR=VALUE" in capsys.readouterr().err


def test_a_build_missing_an_object_is_not_stored(tmp_path):
    build = _obj_dir(tmp_path / "a")
    (build / "verilated_threads.o").unlink()
    assert not runtime.store(build, cache=tmp_path / "cache")
    assert not (tmp_path / "cache").exists()


@pytest.mark.cocotb
def test_make_links_the_restored_objects_without_compiling_them(tmp_path):
    root = setup_verilator()
    (tmp_path / "top.v").write_text(
        "module top(input clk, input [7:0] a, output reg [7:0] q);\n"
        "always @(posedge clk) q <= a + 8'd1;\nendmodule\n")
    (tmp_path / "main.cpp").write_text(
        '#include "Vtop.h"\n#include "verilated.h"\n#include <cstdio>\n'
        "int main() { Vtop t; t.a = 41; t.clk = 0; t.eval(); t.clk = 1; t.eval();\n"
        '  std::printf("%d\\n", t.q); t.final(); return 0; }\n')
    cache = tmp_path / "cache"
    logs = []
    for build in ("one", "two"):            # two programs (two designs' names), one run-time
        obj = tmp_path / build
        subprocess.run([str(root / "bin" / "verilator"), "--cc", "--exe", "--prefix", "Vtop",
                        "--Mdir", str(obj), "-o", f"prog_{build}", str(tmp_path / "top.v"),
                        str(tmp_path / "main.cpp")], check=True, capture_output=True)
        restored = runtime.restore(obj, cache=cache)
        make = subprocess.run(["make", "-C", str(obj), "-f", "Vtop.mk"], check=True,
                              capture_output=True, text=True)
        runtime.store(obj, cache=cache)
        logs.append((restored, make.stdout))
        run = subprocess.run([str(obj / f"prog_{build}")], check=True, capture_output=True, text=True)
        assert run.stdout.strip() == "42"
    (first_restored, first_log), (second_restored, second_log) = logs
    assert not first_restored and "verilated.cpp" in first_log
    assert second_restored and "verilated.cpp" not in second_log
