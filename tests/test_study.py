"""The study's report (evohw.host.lab.studies.open_questions): its table and plots are made from the
sweep's results."""

import json
import statistics

from evohw.host.lab.studies.open_questions import study_rows, write_report
from evohw.host.lab.sweeps.sweep import make_sweep, run_sweep


def test_report_of_a_small_study(tmp_path):
    sweep = make_sweep({"hw": dict(controller="ram-table", target_ms=20_000, plots=False),
                        "sw": dict(runner="software-ga", controller="ram-table",
                                   target_ms=20_000, generations=30),
                        "hw-2500": dict(controller="ram-table", step=2500, target_ms=20_000,
                                        plots=False),
                        "rs": dict(runner="random-search", controller="ram-table",
                                   target_ms=20_000, budget=2000)}, [1, 2, 3])
    run_sweep(sweep, tmp_path / "sweep", jobs=1)
    rows = {r["name"]: r for r in study_rows(tmp_path / "sweep")}
    for name in ("hw", "sw", "hw-2500", "rs"):
        files = sorted((tmp_path / "sweep" / "results" / name).glob("seed-*.json"))
        results = [json.loads(f.read_text()) for f in files]
        done = sorted(r["evaluations"] for r in results if r["success"])
        assert rows[name]["evaluations"] == done and rows[name]["runs"] == 3
    assert rows["hw-2500"]["step"] == 2500 and rows["sw"]["label"] == "ram-table, software GA"
    rs = rows["rs"]
    assert rs["label"] == "ram-table, random search" and rows["hw"]["share"] is None
    files = sorted((tmp_path / "sweep" / "results" / "rs").glob("seed-*.json"))
    draws = sum(json.loads(f.read_text())["evaluations"] for f in files)
    assert rs["share"] == rs["successes"] / draws
    assert all(e == g + 1 for e, g in zip(rows["hw"]["evaluations"], rows["hw"]["generations"]))
    paths = write_report(tmp_path / "sweep", tmp_path / "docs")
    names = sorted(p.name for p in paths)
    assert names == ["ecdf-evaluations-step1250.png", "ecdf-evaluations-step2500.png",
                     "ecdf-wall-step1250.png", "ecdf-wall-step2500.png", "study.md"]
    table = (tmp_path / "docs" / "study.md").read_text()
    hw = rows["hw"]["evaluations"]
    if hw:
        assert f"{statistics.median(hw):,.0f} / " in table
