"""Published figures of the thesis that the project calibrates against or compares with."""

__all__ = ["TABLE_9_3", "TABLE_9_4", "TABLE_7_4", "CH9_GENERATIONS", "CH9_RUN_SECONDS",
           "CH9_CLOCK_HZ"]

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

#: Thesis Table 9-4: the trace from reset with the motor driven, as events in this project's row
#: convention (the row at t ms is the state after t steps). Each event is (motor, ball bin, speed
#: bin, beam bin, ms): the time at which the discretised state changed to those bins with the
#: motor held at that direction, or, with the bins None, the time the ball passes the end-stop
#: and the run ends. Motor 0 (the beam falls 1250 per ms): beam bin 9->8 at 16 ms, the ball's
#: speed leaves the slow bin at 157 ms (moving left), beam bin 8->7 at 176 ms, the left end-stop
#: at 264 ms, the ball in bin 0 throughout. Motor 1 is the free roll of Table 9-3 (its last row,
#: ball bin 18 at 1085 ms) and ends at the right end-stop 11 ms later.
TABLE_9_4 = (
    # motor, ball, speed, beam, ms
    (0, 0, 1, 9, 0),
    (0, 0, 1, 8, 16),
    (0, 0, 0, 8, 157),
    (0, 0, 0, 7, 176),
    (0, None, None, None, 264),
    (1, 18, 2, 9, 1085),
    (1, None, None, None, 1096),
)

#: Thesis Table 7-4: the lookup-table beam (ch. 7 task: 7 starts over +-12 degrees, 60 s each),
#: means over the GA runs. The GA looped while the best summed fitness was below 300 s, so
#: "generations" is generations to 300 s. Keyed (pulse ms, motor speeds): (generations, mean
#: fitness in ms, time in s).
TABLE_7_4 = {
    (8, 2): (118, 347_726, 197),
    (8, 3): (268, 364_240, 592),
    (8, 5): (398, 357_240, 3_624),
    (8, 11): (861, 359_427, 25_794),
    (4, 2): (42, 268_456, 35),
    (4, 3): (56, 327_891, 76),
    (4, 5): (98, 351_811, 297),
    (4, 11): (103, 349_563, 467),
}

#: Thesis ch. 9: the hardware evolution (reducing-layer vFPGA, beam in hardware) took about
#: 100,000 generations on average to reach 300 s.
CH9_GENERATIONS = 100_000
#: ... and about 110 s a run on its FPGA, clocked at 50 MHz.
CH9_RUN_SECONDS = 110
CH9_CLOCK_HZ = 50_000_000
