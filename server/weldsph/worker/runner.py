"""Who runs the sessions' ticks: a small pool of threads shared by every session (default), or
one thread per session.

The solver's step releases the GIL, so either way the sessions use every core. With one thread
per session, 30 threads contend for the GIL between steps, and on a busy machine a thread that
holds it gets descheduled while the others wait; a pool as wide as the machine keeps that to a
few threads. The pool gives each tick a fair share of the machine, tick * threads / sessions, so
every session gets its frame each tick period even when the solver cannot keep real time.
"""

from __future__ import annotations

import heapq
import itertools
import os
import threading
import time

BUDGET_FRACTION = 0.85      # of a tick period, what the stepping may use (the rest: frames)


class SessionPool:
    """Ticks due sessions on `threads` threads, earliest due first."""

    def __init__(self, threads: int | None = None):
        self.threads = max(1, threads or os.cpu_count() or 1)
        self._heap: list = []
        self._seq = itertools.count()
        self._cv = threading.Condition()
        self._sessions = 0
        self._closed = False
        self._pool = [threading.Thread(target=self._run, name=f"session-pool-{i}", daemon=True)
                      for i in range(self.threads)]
        for t in self._pool:
            t.start()

    def add(self, session) -> None:
        with self._cv:
            self._sessions += 1
            heapq.heappush(self._heap, (time.monotonic(), next(self._seq), session))
            self._cv.notify()

    def close(self, timeout: float = 5.0) -> None:
        with self._cv:
            self._closed = True
            self._cv.notify_all()
        for t in self._pool:
            t.join(timeout)

    def _budget(self, tick_s: float) -> float:
        share = self.threads / max(self.threads, self._sessions)
        return BUDGET_FRACTION * tick_s * share

    def _run(self) -> None:
        while True:
            with self._cv:
                while True:
                    if self._closed:
                        return
                    if self._heap:
                        due = self._heap[0][0] - time.monotonic()
                        if due <= 0:
                            _, _, session = heapq.heappop(self._heap)
                            break
                        self._cv.wait(due)
                    else:
                        self._cv.wait()
                budget = self._budget(session.tick_s)
            nxt = session.tick(budget)
            with self._cv:
                if nxt is None:
                    self._sessions -= 1
                else:
                    # overran: due now, behind the others that are due (fair, no starvation)
                    heapq.heappush(self._heap, (max(nxt, time.monotonic()), next(self._seq),
                                                session))
                    self._cv.notify()


class ThreadPerSession:
    """Each session ticks on a thread of its own."""

    def add(self, session) -> None:
        threading.Thread(target=self._run, args=(session,), name=f"session-{session.id}",
                         daemon=True).start()

    @staticmethod
    def _run(session) -> None:
        while True:
            nxt = session.tick(BUDGET_FRACTION * session.tick_s)
            if nxt is None:
                return
            delay = nxt - time.monotonic()
            if delay > 0:
                session._halt.wait(delay)

    def close(self, timeout: float = 5.0) -> None:
        pass                  # each thread ends with its session (Session.join waits for it)
