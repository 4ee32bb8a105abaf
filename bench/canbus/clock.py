"""Bench time: a clock the caller steps, so runs are deterministic and faster than real time.

Time is kept in integer nanoseconds, so a million 1 ms steps land exactly on 1000 s and periodic
deadlines compare exactly. Nothing in the CAN layer or the emulated nodes reads the wall clock.
"""

from __future__ import annotations

NS_PER_S = 1_000_000_000


def to_ns(seconds: float) -> int:
    return round(seconds * NS_PER_S)


class BenchClock:
    """Virtual time; ``step(dt_s)`` advances it, ``now_s`` reads it."""

    def __init__(self, start_s: float = 0.0) -> None:
        self._ns = to_ns(start_s)

    @property
    def now_ns(self) -> int:
        return self._ns

    @property
    def now_s(self) -> float:
        return self._ns / NS_PER_S

    def step(self, dt_s: float) -> float:
        """Advance by ``dt_s`` (>= 0) and return the new time."""
        ns = to_ns(dt_s)
        if ns < 0:
            raise ValueError(f"bench time cannot go back (dt_s={dt_s})")
        self._ns += ns
        return self.now_s

    def advance_to(self, t_s: float) -> None:
        ns = to_ns(t_s)
        if ns < self._ns:
            raise ValueError(f"bench time cannot go back ({t_s} < {self.now_s})")
        self._ns = ns

    def __repr__(self) -> str:
        return f"BenchClock(now_s={self.now_s:.9f})"
