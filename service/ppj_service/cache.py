"""The in-process sample cache.

What it holds: *segments*, each a run of rows [start, end) of one sequence (seed, dtype) as a numpy array.
- The *prefix* segment of a sequence starts at 0 and is the longest prefix made so far. A request whose window
  [offset, offset + count) lies inside it is a slice of it: no generation, no copy.
- A request that reaches past the prefix extends it when the gap between the prefix's end and the window's start is
  no longer than the window (so at most half of the new rows lie outside what was asked for): the old rows are copied
  into a new array and only the missing rows [old end, new end) are generated (`ppj.generate(offset=...)` makes any
  window).
- A window further out (e.g. offset 2^32 - 10) is generated alone and kept as its own *window* segment; a later request
  inside it is a slice. Window segments are never extended: a request beyond one makes a new window.
- One entry per (seed, dtype): a hit is a slice sent as it is, with no conversion per request; a sequence asked for in
  several dtypes takes its bytes once per dtype, all under the same byte bound.

Bounds: the arrays held add up to at most `capacity` bytes; least recently used segments go first. A segment larger
than the whole capacity is served but not kept. Responses still being sent hold their own references, so memory in use
can briefly exceed the bound by what is in flight.

Concurrency: every method runs on the event loop thread, so the bookkeeping needs no lock. Generation runs in a small
thread pool (the core releases the GIL). A miss registers its job before awaiting it; an identical or covered request
that arrives meanwhile waits for the same job instead of starting another. A failed job stores nothing: each waiter
sees the exception, and the next request tries again.
"""

from __future__ import annotations

import asyncio
import dataclasses
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

#: generate(count, seed, offset, dtype, out) -> array of shape (count, 2); `out`, when given, is filled and returned.
Generator = Callable[[int, int, int, str, "np.ndarray | None"], np.ndarray]

Stream = tuple[int, str]  # (seed, dtype)


@dataclasses.dataclass
class Segment:
    seed: int
    dtype: str
    start: int
    array: np.ndarray

    @property
    def end(self) -> int:
        return self.start + len(self.array)

    @property
    def nbytes(self) -> int:
        return int(self.array.nbytes)

    def covers(self, start: int, end: int) -> bool:
        return self.start <= start and end <= self.end

    def rows(self, start: int, end: int) -> np.ndarray:
        return self.array[start - self.start : end - self.start]


@dataclasses.dataclass
class _Job:
    start: int
    end: int
    task: asyncio.Task[Segment]


@dataclasses.dataclass
class CacheStats:
    hits: int = 0  # served from a held segment
    misses: int = 0  # started a generation
    coalesced: int = 0  # waited for a generation another request had started
    generations: int = 0  # generation jobs that succeeded
    generation_failures: int = 0
    generated_samples: int = 0
    evictions: int = 0  # segments dropped to make room (not those replaced by a longer one)
    uncached: int = 0  # segments made but too large to keep


class SampleCache:
    def __init__(self, capacity: int, generate: Generator, *, workers: int = 2) -> None:
        self.capacity = capacity
        self._generate = generate
        self._workers = workers
        self._executor: ThreadPoolExecutor | None = None  # made on first use, again after close()
        self._lru: OrderedDict[tuple[int, str, int], Segment] = OrderedDict()
        self._streams: dict[Stream, dict[int, Segment]] = {}
        self._jobs: dict[Stream, list[_Job]] = {}
        self.bytes = 0
        self.stats = CacheStats()

    # ---- figures -----------------------------------------------------------------------------------------------

    @property
    def entries(self) -> int:
        return len(self._lru)

    def figures(self) -> dict[str, int]:
        d = dataclasses.asdict(self.stats)
        d.update(
            bytes=self.bytes,
            capacity_bytes=self.capacity,
            entries=self.entries,
            in_flight=sum(len(j) for j in self._jobs.values()),
        )
        return d

    def segments(self) -> list[tuple[int, str, int, int]]:
        """(seed, dtype, start, end) of each held segment, least recently used first."""
        return [(s.seed, s.dtype, s.start, s.end) for s in self._lru.values()]

    def close(self) -> None:
        """Stop the worker threads (at the app's shutdown); the held segments stay, a later miss starts new ones."""
        if self._executor is not None:
            self._executor.shutdown(wait=False, cancel_futures=True)
            self._executor = None

    def _pool(self) -> ThreadPoolExecutor:
        if self._executor is None:
            self._executor = ThreadPoolExecutor(max_workers=self._workers, thread_name_prefix="ppj-generate")
        return self._executor

    # ---- lookup ------------------------------------------------------------------------------------------------

    def _held(self, stream: Stream, start: int, end: int) -> Segment | None:
        for seg in self._streams.get(stream, {}).values():
            if seg.covers(start, end):
                self._lru.move_to_end((seg.seed, seg.dtype, seg.start))
                return seg
        return None

    def _pending(self, stream: Stream, start: int, end: int) -> _Job | None:
        for job in self._jobs.get(stream, ()):
            if job.start <= start and end <= job.end:
                return job
        return None

    async def get(self, seed: int, offset: int, count: int, dtype: str) -> np.ndarray:
        """Rows [offset, offset + count) of sequence (seed, dtype): a view of a cached or new array."""
        end = offset + count
        if count == 0:
            return np.empty((0, 2), dtype=dtype)
        stream = (seed, dtype)
        seg = self._held(stream, offset, end)
        if seg is not None:
            self.stats.hits += 1
            return seg.rows(offset, end)
        job = self._pending(stream, offset, end)
        if job is not None:
            self.stats.coalesced += 1
        else:
            self.stats.misses += 1
            job = self._start(stream, offset, end)
        seg = await asyncio.shield(job.task)
        return seg.rows(offset, end)

    # ---- generation --------------------------------------------------------------------------------------------

    def _start(self, stream: Stream, offset: int, end: int) -> _Job:
        seed, dtype = stream
        prefix = self._streams.get(stream, {}).get(0)
        prefix_end = prefix.end if prefix is not None else 0
        if end - prefix_end <= 2 * (end - offset):  # the gap before the window is no longer than the window
            start, base = 0, prefix.array if prefix is not None else None
        else:
            start, base = offset, None
        loop = asyncio.get_running_loop()
        fut = loop.run_in_executor(self._pool(), self._make, seed, dtype, start, end, base)
        fresh = end - start - (len(base) if base is not None else 0)
        task = asyncio.ensure_future(self._finish(stream, start, fresh, fut))
        job = _Job(start, end, task)
        self._jobs.setdefault(stream, []).append(job)
        task.add_done_callback(lambda t: self._forget(stream, job, t))
        return job

    def _make(self, seed: int, dtype: str, start: int, end: int, base: np.ndarray | None) -> np.ndarray:
        """In a worker thread: rows [start, end), reusing `base` (rows [start, start + len(base)))."""
        if base is None or len(base) == 0:
            return self._generate(end - start, seed, start, dtype, None)
        out = np.empty((end - start, 2), dtype=dtype)
        done = len(base)
        out[:done] = base
        self._generate(end - start - done, seed, start + done, dtype, out[done:])
        return out

    async def _finish(self, stream: Stream, start: int, fresh: int, fut: asyncio.Future[np.ndarray]) -> Segment:
        try:
            array = await fut
        except BaseException:
            self.stats.generation_failures += 1
            raise
        seg = Segment(stream[0], stream[1], start, array)
        self.stats.generations += 1
        self.stats.generated_samples += fresh
        self._store(seg)
        return seg

    def _forget(self, stream: Stream, job: _Job, task: asyncio.Task[Segment]) -> None:
        if not task.cancelled():
            task.exception()  # retrieved here, so a failure nobody waited for is not logged as lost
        jobs = self._jobs.get(stream)
        if jobs is not None:
            jobs.remove(job)
            if not jobs:
                del self._jobs[stream]

    # ---- storage -----------------------------------------------------------------------------------------------

    def _remove(self, seg: Segment) -> None:
        del self._lru[(seg.seed, seg.dtype, seg.start)]
        stream = (seg.seed, seg.dtype)
        del self._streams[stream][seg.start]
        if not self._streams[stream]:
            del self._streams[stream]
        self.bytes -= seg.nbytes

    def _store(self, seg: Segment) -> None:
        stream = (seg.seed, seg.dtype)
        held = self._streams.get(stream, {})
        # A held segment that already covers this one (a longer job finished first) makes it redundant.
        if any(s.covers(seg.start, seg.end) for s in held.values()):
            return
        if seg.nbytes > self.capacity:  # served, not kept; what is held stays
            self.stats.uncached += 1
            return
        for s in [s for s in held.values() if seg.covers(s.start, s.end)]:
            self._remove(s)  # replaced by a longer one: not an eviction
        while self.bytes + seg.nbytes > self.capacity:
            _, oldest = next(iter(self._lru.items()))
            self._remove(oldest)
            self.stats.evictions += 1
        self._lru[(seg.seed, seg.dtype, seg.start)] = seg
        self._streams.setdefault(stream, {})[seg.start] = seg
        self.bytes += seg.nbytes


class BodyCache:
    """Encoded bodies of small text responses (json, csv) by ETag, least recently used out first.

    Encoding is most of the cost of a small cached json request; a repeat of the same URL is sent from here without
    encoding again (and without touching the sample cache). Bodies over `max_body` bytes are not kept.
    """

    def __init__(self, capacity: int, max_body: int = 1 << 20) -> None:
        self.capacity = capacity
        self.max_body = min(max_body, capacity)
        self._bodies: OrderedDict[str, bytes] = OrderedDict()
        self.bytes = 0
        self.hits = 0
        self.evictions = 0

    def get(self, key: str) -> bytes | None:
        body = self._bodies.get(key)
        if body is not None:
            self._bodies.move_to_end(key)
            self.hits += 1
        return body

    def put(self, key: str, body: bytes) -> None:
        if len(body) > self.max_body or key in self._bodies:
            return
        while self.bytes + len(body) > self.capacity:
            _, old = self._bodies.popitem(last=False)
            self.bytes -= len(old)
            self.evictions += 1
        self._bodies[key] = body
        self.bytes += len(body)

    def figures(self) -> dict[str, int]:
        return {
            "body_hits": self.hits,
            "body_bytes": self.bytes,
            "body_entries": len(self._bodies),
            "body_evictions": self.evictions,
            "body_capacity_bytes": self.capacity,
        }
