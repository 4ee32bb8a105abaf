"""Progress of a campaign: a bar per running item on a terminal, lines in a CI log.

On a terminal (stdout and stderr both TTYs) each running item has a bar measured against its
expected simulated time: the simulated time it took the last time it ran into the same report
directory, else its ``timeout_s`` (an upper bound: the bar then says so with ``<=``). Elsewhere
a line per finished item (its verdict and wall time) and a heartbeat line every
``heartbeat_s`` say what is still running. Everything goes to stderr: stdout holds the same
verdict lines as ever, whatever the progress shows.
"""

from __future__ import annotations

import sys
import threading
import time
from collections.abc import Sequence
from typing import TextIO

from bench.campaign.items import Item

#: seconds between heartbeat lines where stdout is not a terminal
HEARTBEAT_S = 30.0
#: width of a bar, in characters
BAR = 24


class Progress:
    """Thread-safe: updates come from the workers' progress pump as well as the main thread."""

    def __init__(
        self,
        items: Sequence[Item],
        *,
        tty: bool,
        enabled: bool = True,
        stream: TextIO | None = None,
        heartbeat_s: float = HEARTBEAT_S,
    ) -> None:
        self.items = {i.index: i for i in items}
        self.tty, self.enabled = tty, enabled
        self.stream = stream if stream is not None else sys.stderr
        self.heartbeat_s = heartbeat_s
        self.start_t = time.monotonic()
        self.sim: dict[int, float] = {}  # running items: simulated seconds so far
        self.done = 0
        self._lock = threading.Lock()
        self._drawn = 0  # lines of bars on screen
        self._last_draw = 0.0
        self._stop = threading.Event()
        self._beat: threading.Thread | None = None

    # ------------------------------------------------------------------ events
    def update(self, index: int, sim_s: float) -> None:
        if not self.enabled:
            return
        with self._lock:
            self.sim[index] = sim_s
            if self.tty and time.monotonic() - self._last_draw >= 0.25:
                self._draw()

    def finished(self, index: int, verdict: str, wall_s: float, sim_s: float) -> None:
        if not self.enabled:
            return
        with self._lock:
            self.sim.pop(index, None)
            self.done += 1
            item = self.items.get(index)
            name = item.full_id if item is not None else str(index)
            if self.tty:
                self._clear()
                self._draw()
            else:
                self._line(
                    f"[{self.done}/{len(self.items)}] {verdict} {name}  "
                    f"({sim_s:.1f} s sim, {wall_s:.1f} s wall)"
                )

    def heartbeat(self) -> str:
        """The heartbeat line: what is finished, what runs, how long it has been."""
        with self._lock:
            running = ", ".join(
                f"{self._name(i)} {t:.0f}/{self._expected(i)[0]:.0f} s sim"
                for i, t in sorted(self.sim.items())
            )
            return (
                f"... {self.done}/{len(self.items)} finished, {time.monotonic() - self.start_t:.0f}"
                f" s wall" + (f"; running: {running}" if running else "")
            )

    # ------------------------------------------------------------------ the heartbeat thread
    def __enter__(self) -> Progress:
        if self.enabled and not self.tty:
            self._beat = threading.Thread(target=self._beats, daemon=True)
            self._beat.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        if self._beat is not None:
            self._beat.join(timeout=1.0)
        with self._lock:
            if self.tty and self.enabled:
                self._clear()

    def _beats(self) -> None:
        while not self._stop.wait(self.heartbeat_s):
            line = self.heartbeat()
            with self._lock:
                self._line(line)

    # ------------------------------------------------------------------ drawing
    def _name(self, index: int) -> str:
        item = self.items.get(index)
        return item.full_id if item is not None else str(index)

    def _expected(self, index: int) -> tuple[float, bool]:
        """(expected simulated seconds, whether it is only the timeout's upper bound)"""
        item = self.items.get(index)
        if item is None:
            return 0.0, True
        if item.expected_sim_s:
            return item.expected_sim_s, False
        return item.timeout_s, True

    def bar(self, index: int) -> str:
        t = self.sim.get(index, 0.0)
        exp, bound = self._expected(index)
        frac = min(t / exp, 1.0) if exp > 0 else 0.0
        fill = "#" * int(frac * BAR)
        of = f"<={exp:.0f}" if bound else f"{exp:.0f}"
        return f"{self._name(index)[:40]:40s} [{fill:{BAR}s}] {t:6.1f}/{of} s sim"

    def _draw(self) -> None:
        self._clear()
        lines = [self.bar(i) for i in sorted(self.sim)]
        for line in lines:
            self.stream.write(line + "\n")
        self._drawn = len(lines)
        self._last_draw = time.monotonic()
        self.stream.flush()

    def _clear(self) -> None:
        if self._drawn:
            self.stream.write("\x1b[F\x1b[2K" * self._drawn)
            self._drawn = 0
            self.stream.flush()

    def _line(self, text: str) -> None:
        self.stream.write(text + "\n")
        self.stream.flush()

    def above(self, text: str, stream: TextIO) -> None:
        """Print ``text`` (a verdict line) above the bars, which are drawn again after it."""
        with self._lock:
            if self.tty and self.enabled:
                self._clear()
            stream.write(text + "\n")
            stream.flush()
            if self.tty and self.enabled:
                self._draw()
