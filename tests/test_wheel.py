"""The wheel as a user installs it: one import name, nothing of the user's can shadow it.

The wheel is built from this checkout and installed (not editable) into a folder of its own; a
run then starts from a working directory that holds a ``params.py`` and a ``sim/`` package of
the user's, which must not be what evohw imports."""

import json
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps",
                    "-q", "-w", str(out), str(ROOT)], check=True, capture_output=True)
    (path,) = out.glob("evohw-*.whl")
    return path


def test_the_wheel_installs_one_top_level_name(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names if not n.split("/")[0].endswith(".dist-info")}
    assert tops == {"evohw"}
    for module in ("evohw/params/beam.py", "evohw/hdl/designs.py", "evohw/sim/engine/compiled.py",
                   "evohw/host/cli.py", "evohw/host/view/static/page.html"):
        assert module in names
    assert not any(n.startswith("evohw/tests/") or "/testbenches/beam" in n for n in names)


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory):
    """The wheel installed into a folder of its own."""
    site = tmp_path_factory.mktemp("site")
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target",
                    str(site), str(wheel)], check=True, capture_output=True)
    return site


#: The model engine for a few generations (the default suite: nothing to compile); the fast
#: engine to the target (slow: numba compiles its kernels afresh for the installed copy).
@pytest.mark.parametrize("engine,options", [
    ("model", ["--generations", "20"]),
    pytest.param("fast", [], marks=pytest.mark.slow),
])
def test_the_installed_wheel_runs_beside_a_users_params_and_sim(installed, tmp_path, engine,
                                                                options):
    site = installed
    work = tmp_path / "work"
    (work / "sim").mkdir(parents=True)
    (work / "params.py").write_text("raise ImportError('the user params.py was imported')\n")
    (work / "sim" / "__init__.py").write_text("raise ImportError('the user sim/ was imported')\n")
    env = {**os.environ, "PYTHONPATH": str(site), "EVOHW_BUILD_DIR": str(tmp_path / "build")}
    proc = subprocess.run([sys.executable, "-m", "evohw", "evolve", "--seed", "7",
                           "--engine", engine, *options, "--no-replay", "--out", "run",
                           "--json"],
                          cwd=work, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout.strip().splitlines()[-1])
    assert summary["engine"] == engine
    assert summary["success"] if engine == "fast" else summary["generations"] == 20
    imported = subprocess.run([sys.executable, "-c", "import evohw.params.beam as b; "
                               "print(b.__file__)"], cwd=work, env=env, capture_output=True,
                              text=True, check=True).stdout.strip()
    assert imported.startswith(str(site))
    assert (work / "run" / "summary.json").exists()
