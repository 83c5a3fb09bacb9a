"""`evohw vfpga faults` and `evohw vfpga study`: the files they write and what they say."""

import json

import numpy as np
import pytest

from evohw.host.artefacts.faults import fault_analysis, system_for
from evohw.host.lab.studies.robustness import run_study
from evohw.host.cli import main
from evohw.sim.vfpga.codec import write_chromosome
from evohw.sim.vfpga.faults import analyse_faults
from tests.support import evolved_chromosome


@pytest.mark.parametrize("arch", ["reducing", "fixed"])
def test_evohw_vfpga_faults_writes_the_distribution(arch, tmp_path, capsys):
    spec, bits = evolved_chromosome(arch)
    chrom = write_chromosome(tmp_path / "best.chrom", spec.controller, bits)
    assert main(["vfpga", "faults", str(chrom), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    data = json.loads((tmp_path / "best.faults.json").read_text())
    assert (tmp_path / "best.faults.png").stat().st_size > 10_000
    assert data["system"] == spec.name and data["baseline_ms"] == 300_000
    assert printed["summary"] == data["summary"]
    expected = analyse_faults(arch, bits, spec.beam)
    assert [f["fitness_ms"] for f in data["faults"]] == expected.fitness.tolist()
    assert data["summary"]["all"]["faults"] == len(expected.faults)
    share = np.mean(expected.fitness >= 300_000)
    assert data["summary"]["all"]["keep_target"] == pytest.approx(share)


def test_faults_options_and_errors(tmp_path, capsys):
    spec, bits = evolved_chromosome("reducing")
    chrom = write_chromosome(tmp_path / "c.chrom", spec.controller, bits)
    out = tmp_path / "out"
    assert main(["vfpga", "faults", str(chrom), "--classes", "flip", "--no-plot", "--out",
                 str(out)]) == 0
    text = capsys.readouterr().out
    assert "flip" in text and "stuck0" not in text
    data = json.loads((out / "c.faults.json").read_text())
    assert {f["kind"] for f in data["faults"]} == {"flip"} and not (out / "c.faults.png").exists()
    assert main(["vfpga", "faults", str(chrom), "--system", "fixed-ch9"]) == 1
    assert "has a fixed-layer vFPGA, the chromosome is reducing-layer" in capsys.readouterr().err
    with pytest.raises(ValueError, match="use one of ch9"):
        system_for("reducing", "ch8-1ms")


def test_a_small_study(tmp_path):
    out, summary = run_study(tmp_path / "study", runs=2, variants=("reducing", "reducing+faults"),
                             sizes=False, max_generations=300_000)
    v = summary["variants"]
    assert set(v) == {"reducing", "reducing+faults"}
    for name, s in v.items():
        assert len(s["controllers"]) == 2
        for c in s["controllers"]:
            assert c["fault_free_ms"] == 300_000 and 0 <= c["keep_target"] <= 1
            assert (out / name / f"seed-{c['seed']}.chrom").exists()
            report = json.loads((out / name / f"seed-{c['seed']}.faults.json").read_text())
            assert report["summary"]["all"]["keep_target"] == c["keep_target"]
    assert [c["measure"] for c in summary["comparisons"]] == ["keep_target", "retained_mean",
                                                              "retained_median"]
    assert (out / "robustness.png").exists() and "| reducing |" in (out / "summary.md").read_text()
    with pytest.raises(FileExistsError, match="already holds a study"):
        run_study(out, runs=1, variants=("reducing",), sizes=False)


def test_the_study_is_the_same_with_parallel_jobs(tmp_path):
    kw = dict(runs=2, variants=("fixed",), sizes=False, max_generations=300_000)
    _, one = run_study(tmp_path / "one", **kw)
    _, two = run_study(tmp_path / "two", jobs=2, **kw)
    strip = [{k: v for k, v in c.items() if k != "wall_s"}
             for c in one["variants"]["fixed"]["controllers"]]
    assert strip == [{k: v for k, v in c.items() if k != "wall_s"}
                     for c in two["variants"]["fixed"]["controllers"]]
    assert one["variants"]["fixed"]["tried"] == two["variants"]["fixed"]["tried"]


def test_fault_analysis_returns_its_paths(tmp_path):
    spec, bits = evolved_chromosome("fixed")
    chrom = write_chromosome(tmp_path / "f.chrom", spec.controller, bits)
    report, paths = fault_analysis(chrom, out_dir=tmp_path / "x")
    assert set(paths) == {"json", "png"} and report.extra["system"] == "fixed-ch9"
