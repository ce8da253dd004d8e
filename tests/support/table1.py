"""The PUMA 560's joint limits, Table 1 of the paper (REFERENCE.md §1): position, velocity and
acceleration per joint."""

QMAX = [5.585, 4.363, 4.712, 5.236, 3.491, 9.285]  # Table 1 (REFERENCE.md §1)
VMAX = [2.6, 2.6, 2.6, 2.6, 4.33, 5.58]
AMAX = [10.402, 10.402, 10.402, 10.402, 17.314, 22.340]
