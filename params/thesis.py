"""Published figures of the thesis that the project calibrates against or compares with."""

__all__ = ["TABLE_9_3"]

#: Thesis Table 9-3: free roll from reset with the beam held still. Each row is the time (ms) at
#: which the discretised state changed to (ball bin, speed bin, beam bin).
TABLE_9_3 = (
    # ball, speed, beam, ms
    (0, 1, 9, 0),
    (0, 2, 9, 184),
    (1, 2, 9, 229),
    (2, 2, 9, 445),
    (3, 2, 9, 581),
    (4, 2, 9, 656),
    (5, 2, 9, 715),
    (6, 2, 9, 775),
    (7, 2, 9, 815),
    (8, 2, 9, 850),
    (9, 2, 9, 881),
    (10, 2, 9, 923),
    (11, 2, 9, 947),
    (12, 2, 9, 970),
    (13, 2, 9, 991),
    (14, 2, 9, 1015),
    (15, 2, 9, 1033),
    (16, 2, 9, 1050),
    (17, 2, 9, 1070),
    (18, 2, 9, 1085),
)
