"""How a campaign chooses its runs: the boundary search of one cell, and the Monte Carlo design.

Envelope search of one cell, over the lattice lo, lo + r, …, hi of the searched axis
(resolution r; the last point is hi itself):

1. a coarse probe at `probe` + 1 evenly spaced lattice points, both ends included;
2. between each pair of neighbouring probe points whose verdicts differ, bisection on the
   lattice until the two points are neighbours;
3. the outcome: the smallest value that breaks the criterion (`critical`), the largest
   tolerated one below it, and the tolerated intervals. The bisection assumes one switch
   between probe points; a cell whose probe shows more than one switch (a band of tolerated
   values, say) is reported as non-monotone with its intervals, never as a single number.

Because the search runs on the lattice, a monotone cell's critical value is exactly the first
failing point of the brute-force grid at the same resolution, found with
probe + 1 + ⌈log2(N / probe)⌉ runs instead of N + 1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import pairwise


@dataclass(frozen=True)
class Lattice:
    """lo, lo + r, …: n + 1 points, the last one hi."""

    lo: float
    hi: float
    resolution: float

    @property
    def n(self) -> int:
        """The number of steps of the lattice (it has n + 1 points)."""
        return max(1, math.ceil((self.hi - self.lo) / self.resolution - 1e-9))

    def value(self, i: int) -> float:
        """The value of lattice point i."""
        return self.hi if i >= self.n else self.lo + i * self.resolution

    def probe(self, intervals: int) -> list[int]:
        """The lattice indices of a probe with `intervals` intervals, both ends included."""
        k = min(intervals, self.n)
        return sorted({round(j * self.n / k) for j in range(k + 1)})


@dataclass
class Search:
    """The search of one cell: ask `wanted()` which lattice points to run, tell `add()` the
    verdicts, until `done`."""

    lattice: Lattice
    probe: int = 8
    known: dict = field(default_factory=dict)  # lattice index -> tolerated

    def wanted(self) -> list[int]:
        """The lattice points to run next: the probe's, then a bisection point of every open switch."""
        probe = [i for i in self.lattice.probe(self.probe) if i not in self.known]
        if probe:
            return probe
        out = []
        for a, b in self._open_transitions():
            out.append((a + b) // 2)
        return out

    def _open_transitions(self) -> list[tuple]:
        """Neighbouring known points with different verdicts and lattice points between."""
        idx = sorted(self.known)
        return [(a, b) for a, b in pairwise(idx) if self.known[a] != self.known[b] and b - a > 1]

    def add(self, i: int, tolerated: bool) -> None:
        """Records the verdict of lattice point i."""
        self.known[i] = bool(tolerated)

    @property
    def done(self) -> bool:
        """Nothing more to run."""
        return not self.wanted()

    def outcome(self) -> dict:
        """status: "boundary" (monotone: tolerated below `critical`), "whole_range" (nothing
        breaks it), "fails_at_start" (even the range's start breaks it), "non_monotone";
        critical: the smallest failing value; tolerated: the tolerated intervals."""
        idx = sorted(self.known)
        v = self.lattice.value
        pattern = [self.known[i] for i in idx]
        switches = sum(1 for a, b in pairwise(pattern) if a != b)
        intervals, start, prev = [], None, None
        for i, ok in zip(idx, pattern, strict=True):
            if ok and start is None:
                start = i
            if not ok and start is not None:
                intervals.append((v(start), v(prev)))
                start = None
            prev = i
        if start is not None:
            intervals.append((v(start), v(idx[-1])))
        failing = [i for i in idx if not self.known[i]]
        critical = v(failing[0]) if failing else None
        last_ok = max((i for i in idx if self.known[i] and (not failing or i < failing[0])), default=None)
        if not failing:
            status = "whole_range"
        elif switches > 1 or (switches == 1 and pattern[0] is False):
            status = "non_monotone" if any(pattern) else "fails_at_start"
        elif failing[0] == idx[0]:
            status = "fails_at_start"
        else:
            status = "boundary"
        return {
            "status": status,
            "critical": critical,
            "critical_index": failing[0] if failing else None,
            "last_tolerated": None if last_ok is None else v(last_ok),
            "tolerated": intervals,
            "runs": len(self.known),
            "grid_runs": self.lattice.n + 1,
        }


def wilson(successes: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """The Wilson score interval of a proportion (95 % by default)."""
    if n == 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


def quasi_random(dims: int, n: int, seed: int):
    """n points of a scrambled Sobol' sequence in [0, 1)^dims, the same for a seed."""
    from scipy.stats import qmc

    sampler = qmc.Sobol(d=max(1, dims), scramble=True, seed=seed)
    m = math.ceil(math.log2(max(1, n)))
    return sampler.random_base2(m)[:n]
