"""evohw.host.lab.studies.thesis_figures: the thesis' stop rule read from a run's log, and the same figures from
the library and from `evohw lut` run directories."""

from evohw.host.cli import main
from evohw.host.lab.studies.thesis_figures import (
    ch9_generations,
    lut_cell,
    lut_cell_from_runs,
    read_history,
    table_7_4_markdown,
)
from evohw.params.thesis import TABLE_7_4


def _entry(generation, best_s, mean_s=1.0, wall_s=0.0):
    return dict(generation=generation, best_s=best_s, mean_s=mean_s, wall_s=wall_s)


def test_the_thesis_rule_is_the_first_generation_whose_best_reaches_300_s():
    history = [_entry(0, 10.0), _entry(1, 299.999, wall_s=1.0), _entry(2, 300.0, 250.0, 2.0),
               _entry(3, 301.0, wall_s=3.0)]
    got = read_history(history)
    assert got["reached"] and got["generation"] == 2 and got["mean_s"] == 250.0
    assert got["wall_s"] == 2.0 and got["final_generation"] == 3
    never = read_history(history[:2])
    assert not never["reached"] and never["generation"] == 1 and never["best_s"] == 299.999


def test_table_7_4_has_its_eight_cells():
    assert sorted(TABLE_7_4) == [(4, 2), (4, 3), (4, 5), (4, 11), (8, 2), (8, 3), (8, 5), (8, 11)]
    assert TABLE_7_4[(8, 11)] == (861, 359_427, 25_794)


def _without_times(cell):
    def timed(key):
        return "wall" in key or "cpu" in key
    return dict({k: v for k, v in cell.items() if not timed(k) and k != "per_run"},
                per_run=[{k: v for k, v in r.items() if not timed(k)} for r in cell["per_run"]])


def test_the_library_and_evohw_lut_give_the_same_runs(tmp_path, capsys):
    out = tmp_path / "set"
    assert main(["lut", "--plant", "beam", "--speeds", "2", "--pulse-ms", "8", "--seed", "1",
                 "--runs", "2", "--calibration", "trace", "--out", str(out), "--no-plots",
                 "--json"]) == 0
    capsys.readouterr()
    from_runs, direct = lut_cell_from_runs(out), lut_cell(2, 8, 2, seed=1, calibration="trace")
    assert _without_times(from_runs) == _without_times(direct)
    # 300 s cannot be reached at 8 ms on this plant (the best possible is about 182 s).
    assert direct["reached"] == 0 and direct["evohw_solved"] == 2
    assert "| 8 ms | 2 | 118 / 347,726 / 197 | 0/2 |" in table_7_4_markdown([direct])


def test_ch9_generations_counts_the_fast_engine_runs():
    # seed 3 under trace (docs/thesis-figures.md); seed 18, the fastest of 1-30 under the
    # default evolution calibration (make sim's seed)
    stats = ch9_generations([3], max_generations=10_000, calibration="trace")
    assert stats["generations"] == {3: 5_852} and stats["median"] == 5_852
    stats = ch9_generations([18, 1], max_generations=10_000)
    assert stats["generations"] == {18: 5_567, 1: None} and stats["successes"] == 1
