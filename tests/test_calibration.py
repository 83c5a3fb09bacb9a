"""Calibration: the committed constants are what the fit produces, and they fit Table 9-3."""

import pytest

from params.beam import BeamParams
from sim.beam.calibrate import calibrate, residual_table, roundest_in


def test_the_fit_reproduces_the_committed_constants():
    assert calibrate().params() == BeamParams()


def test_every_row_is_within_15_ms_and_the_free_edges_are_exact():
    rows = residual_table()
    assert all(got is not None for *_, got, _ in rows)
    assert max(abs(res) for *_, res in rows) <= 15
    # Only the three rows crossing the published edges can miss (the start x is shared by them).
    assert [ball for ball, _, _, _, _, res in rows if res] == [1, 2, 3]


def test_speed_bins_are_symmetric():
    lo, hi = BeamParams().speed_edges
    assert lo == 1 - hi            # slow means |v| < hi in both directions


@pytest.mark.parametrize("lo,hi,expected", [
    (-118_259, -117_946, -118_000), (44_679, 44_955, 44_800), (0, 1, 1), (-3, -1, -2),
    (10, 11, 11), (1_400, 2_600, 2_000),
])
def test_roundest_in_picks_the_roundest_number(lo, hi, expected):
    assert roundest_in(lo, hi) == expected


def test_roundest_in_refuses_an_empty_interval():
    with pytest.raises(ValueError, match="empty interval"):
        roundest_in(5, 5)
