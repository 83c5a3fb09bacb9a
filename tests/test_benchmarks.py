"""The benchmarks' own arithmetic (what they measure is in `make bench` and the records)."""

import pytest

from evohw.host.lab.benchmarks.board_time import median_seeds, rank, stable_middle

#: seed -> (generations, steps simulated)
RUNS = {1: (10, 100), 2: (40, 60), 3: (20, 500), 4: (5, 300)}


def test_the_seeds_are_ranked_by_the_two_stage_boards_cost():
    # 2 * steps + k * generations: seed 1 200 + 10k, seed 2 120 + 40k, 3 1000 + 20k, 4 600 + 5k
    assert rank(RUNS, 0) == [2, 1, 4, 3]
    assert rank(RUNS, 10) == [1, 2, 4, 3]
    assert rank(RUNS, 100) == [4, 1, 3, 2]


def test_the_median_is_made_of_the_middle_seed_or_the_middle_two():
    assert median_seeds([5, 1, 9]) == (1,)
    assert median_seeds([5, 1, 9, 2]) == (1, 9)


def test_the_median_seeds_must_not_depend_on_the_unmeasured_cost():
    assert stable_middle(RUNS, [0, 2]) == (1, 4)
    assert stable_middle(RUNS, [10, 20]) == (2, 4)
    with pytest.raises(ValueError, match=r"the median seeds depend on the clocks a generation "
                                         r"takes \(10 to 100\)"):
        stable_middle(RUNS, [10, 100])


def test_the_beam_benchmarks_amaranth_loop_drives_the_simulator_as_it_is():
    """`make bench`'s amaranth.sim figure drives the beam simulator by its ports: a renamed
    port fails here, not only in a fresh clone's `make bench` (as the beam state's once did)."""
    from evohw.host.lab.benchmarks.beam import _amaranth_cycles_per_s
    assert _amaranth_cycles_per_s(20) > 0
