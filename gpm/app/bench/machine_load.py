"""How busy the machine is, for benchmarks on a shared machine: the whole machine's busy CPU time
(/proc/stat), this process tree's (/proc/PID/stat), and waiting for an idle second. Linux only;
elsewhere the figures are nan and nothing waits."""

from __future__ import annotations

import os
import threading
import time
from pathlib import Path


def machine_busy() -> float:
    """CPU seconds the whole machine has been busy (all cores); nan off Linux."""
    try:
        ticks = [int(x) for x in Path("/proc/stat").read_text().split("\n", 1)[0].split()[1:9]]
    except OSError:
        return float("nan")
    return (sum(ticks) - ticks[3] - ticks[4]) / os.sysconf("SC_CLK_TCK")


def wait_idle(limit: float, quiet: float = 0.2) -> None:
    """Wait up to ``limit`` [s] for a second in which the machine uses less than ``quiet`` cores."""
    deadline = time.monotonic() + limit
    while time.monotonic() < deadline:
        busy0, t0 = machine_busy(), time.perf_counter()
        time.sleep(1.0)
        if not (machine_busy() - busy0) / (time.perf_counter() - t0) >= quiet:  # nan: no /proc
            return


class TreeCPU:
    """CPU seconds of this process and its descendants (Linux /proc), sampled every 0.2 s in a
    thread, so that a process that ends meanwhile counts up to its last sample."""

    def __enter__(self) -> TreeCPU:
        self.seen: dict[int, float] = {}
        self.start = self._sample()
        self.done = threading.Event()
        self.thread = threading.Thread(target=self._loop, daemon=True)
        self.thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.done.set()
        self.thread.join()
        self._sample()

    @property
    def used(self) -> float:
        """CPU seconds used since the start [s] (nan off Linux)."""
        if self.start is None:
            return float("nan")
        return sum(self.seen.values()) - sum(self.start.values())

    def _loop(self) -> None:
        while not self.done.wait(0.2):
            self._sample()

    def _sample(self) -> dict[int, float] | None:
        try:
            names = [d for d in os.listdir("/proc") if d.isdigit()]
        except OSError:
            return None
        parent, cpu, tick = {}, {}, os.sysconf("SC_CLK_TCK")
        for d in names:
            try:
                fields = Path("/proc", d, "stat").read_text().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            parent[int(d)] = int(fields[1])
            cpu[int(d)] = (int(fields[11]) + int(fields[12])) / tick
        tree, grew = {os.getpid()}, True
        while grew:
            more = {pid for pid, pp in parent.items() if pp in tree} - tree
            tree |= more
            grew = bool(more)
        now = {pid: cpu[pid] for pid in tree if pid in cpu}
        for pid, c in now.items():
            self.seen[pid] = max(self.seen.get(pid, 0.0), c)
        return now
