"""The in-process sample cache.

What it holds: *segments*, each a run of rows [start, end) of one sequence (seed, dtype), stored as *blocks* of
BLOCK_ROWS rows (the last may be shorter), each its own numpy array.
- The *prefix* segment of a sequence starts at 0 and is the longest prefix made so far. A request whose window
  [offset, offset + count) lies inside it needs no generation: rows within one block are a view of it.
- A request that reaches past the prefix extends it when the gap between the prefix's end and the window's start is
  no longer than the window (so at most half of the new rows lie outside what was asked for): the old blocks are
  kept as they are (a short last block is completed) and only the missing rows [old end, new end) are generated
  (`ppj.generate(offset=...)` makes any window).
- A window further out (e.g. offset 2^32 - 10) is generated alone and kept as its own *window* segment; a later request
  inside it needs no generation. Window segments are never extended: a request beyond one makes a new window.
- One entry per (seed, dtype): a hit is sent as it is, with no conversion per request.

Bounds: the blocks held plus the bytes reserved by generations under way add up to at most `capacity`; least recently
used segments go first. A window whose segment would not fit is never made whole: `windows()` makes it a block at a
time, uncached. A response holds one block at a time, so a block evicted under a slow reader keeps at most that
block alive, never its segment.

Concurrency: every method runs on the event loop thread, so the bookkeeping needs no lock. Generation runs in a small
thread pool (the core releases the GIL). A miss registers its job before awaiting it; an identical or covered request
that arrives meanwhile waits for the same job instead of starting another. A failed job stores nothing: each waiter
sees the exception, and the next request tries again.
"""

from __future__ import annotations

import asyncio
import dataclasses
from collections import OrderedDict
from collections.abc import AsyncIterator, Callable
from concurrent.futures import ThreadPoolExecutor

import numpy as np

#: generate(count, seed, offset, dtype, out) -> array of shape (count, 2); `out`, when given, is filled and returned.
Generator = Callable[[int, int, int, str, "np.ndarray | None"], np.ndarray]

Stream = tuple[int, str]  # (seed, dtype)

#: Rows per block of a segment, and per window a response holds: 1 MiB of float32 or uint32, 2 MiB of float64.
BLOCK_ROWS = 1 << 17


def row_bytes(dtype: str) -> int:
    """Bytes of one output row (an (x, y) pair)."""
    return 2 * np.dtype(dtype).itemsize


@dataclasses.dataclass
class Segment:
    seed: int
    dtype: str
    start: int
    blocks: list[np.ndarray]

    def __post_init__(self) -> None:
        self.end = self.start + sum(len(b) for b in self.blocks)
        self.nbytes = sum(int(b.nbytes) for b in self.blocks)

    def covers(self, start: int, end: int) -> bool:
        return self.start <= start and end <= self.end

    def window(self, start: int, end: int) -> np.ndarray:
        """A view of rows [start, min(end, the end of start's block)): never more than one block."""
        i, within = divmod(start - self.start, BLOCK_ROWS)
        block = self.blocks[i]
        return block[within : min(len(block), within + end - start)]

    def rows(self, start: int, end: int) -> np.ndarray:
        """Rows [start, end): a view within one block, else a new array."""
        first = self.window(start, end)
        if len(first) == end - start:
            return first
        parts = [first]
        pos = start + len(first)
        while pos < end:
            parts.append(self.window(pos, end))
            pos += len(parts[-1])
        return np.concatenate(parts)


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
    uncached: int = 0  # requests too large to keep, made a block at a time as they are sent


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
        self.reserved = 0  # bytes the jobs under way will add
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

    def keeps(self, seed: int, offset: int, count: int, dtype: str) -> bool:
        """Whether a miss for this window would be kept: its segment fits in the whole capacity."""
        start, _ = self._extent((seed, dtype), offset, offset + count)
        return (offset + count - start) * row_bytes(dtype) <= self.capacity

    async def get(self, seed: int, offset: int, count: int, dtype: str) -> np.ndarray:
        """Rows [offset, offset + count) of sequence (seed, dtype), held whole: for responses of a few blocks."""
        end = offset + count
        if count == 0:
            return np.empty((0, 2), dtype=dtype)
        if not self.keeps(seed, offset, count, dtype):
            self.count_uncached()
            return await self.make(seed, dtype, offset, end)
        seg = await self.ensure(seed, offset, count, dtype)
        return seg.rows(offset, end)

    async def ensure(self, seed: int, offset: int, count: int, dtype: str) -> Segment:
        """The segment holding rows [offset, offset + count): held, being made, or made now (a miss)."""
        stream = (seed, dtype)
        end = offset + count
        seg = self._held(stream, offset, end)
        if seg is not None:
            self.stats.hits += 1
            return seg
        job = self._pending(stream, offset, end)
        if job is not None:
            self.stats.coalesced += 1
        else:
            self.stats.misses += 1
            job = self._start(stream, offset, end)
        return await asyncio.shield(job.task)

    def peek(self, seed: int, dtype: str, start: int, end: int) -> np.ndarray | None:
        """A view of held rows from `start` on, at most one block and not past `end`; None if not held."""
        for seg in self._streams.get((seed, dtype), {}).values():
            if seg.start <= start < seg.end:
                self._lru.move_to_end((seg.seed, seg.dtype, seg.start))
                return seg.window(start, end)
        return None

    def count_uncached(self) -> None:
        """A request too large to keep: it makes its rows itself (a miss), and keeps none (uncached)."""
        self.stats.misses += 1
        self.stats.uncached += 1

    async def make(self, seed: int, dtype: str, start: int, end: int) -> np.ndarray:
        """Rows [start, end) made in the worker pool and not kept."""
        loop = asyncio.get_running_loop()
        array = await loop.run_in_executor(self._pool(), self._generate, end - start, seed, start, dtype, None)
        self.stats.generated_samples += end - start
        return array

    async def windows(self, seed: int, dtype: str, start: int, end: int) -> AsyncIterator[np.ndarray]:
        """Rows [start, end) in order, a block at a time: views of held blocks, made where none is held (never
        held or evicted meanwhile)."""
        pos = start
        while pos < end:
            rows = self.peek(seed, dtype, pos, end)
            if rows is None:
                rows = await self.make(seed, dtype, pos, min(end, pos + BLOCK_ROWS))
            yield rows
            pos += len(rows)

    # ---- generation --------------------------------------------------------------------------------------------

    def _extent(self, stream: Stream, offset: int, end: int) -> tuple[int, Segment | None]:
        """Where a miss for [offset, end) starts, and the prefix it extends (if it does)."""
        prefix = self._streams.get(stream, {}).get(0)
        prefix_end = prefix.end if prefix is not None else 0
        if end - prefix_end <= 2 * (end - offset):  # the gap before the window is no longer than the window
            return 0, prefix
        return offset, None

    def _start(self, stream: Stream, offset: int, end: int) -> _Job:
        seed, dtype = stream
        start, base = self._extent(stream, offset, end)
        base_end = base.end if base is not None else start
        extra = (end - start) * row_bytes(dtype) - (base.nbytes if base is not None else 0)
        self._make_room(extra, keep=base)
        self.reserved += extra
        blocks = list(base.blocks) if base is not None else []
        loop = asyncio.get_running_loop()
        fut = loop.run_in_executor(self._pool(), self._make, seed, dtype, start, end, blocks)
        task = asyncio.ensure_future(self._finish(stream, start, end - base_end, extra, fut))
        job = _Job(start, end, task)
        self._jobs.setdefault(stream, []).append(job)
        task.add_done_callback(lambda t: self._forget(stream, job, t))
        return job

    def _make(self, seed: int, dtype: str, start: int, end: int, blocks: list[np.ndarray]) -> list[np.ndarray]:
        """In a worker thread: blocks of rows [start, end), reusing `blocks` (rows from `start` on)."""
        # A short last block is completed below, its rows copied.
        partial = blocks.pop() if blocks and len(blocks[-1]) < BLOCK_ROWS else None
        pos = start + len(blocks) * BLOCK_ROWS
        while pos < end:
            n = min(BLOCK_ROWS, end - pos)
            out = np.empty((n, 2), dtype=dtype)
            done = 0
            if partial is not None:
                done = len(partial)
                out[:done] = partial
                partial = None
            self._generate(n - done, seed, pos + done, dtype, out[done:])
            blocks.append(out)
            pos += n
        return blocks

    async def _finish(
        self, stream: Stream, start: int, fresh: int, extra: int, fut: asyncio.Future[list[np.ndarray]]
    ) -> Segment:
        try:
            blocks = await fut
        except BaseException:
            self.stats.generation_failures += 1
            raise
        finally:
            self.reserved -= extra
        seg = Segment(stream[0], stream[1], start, blocks)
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

    def _make_room(self, nbytes: int, keep: Segment | None = None) -> None:
        """Evicts least recently used segments (not `keep`) until `nbytes` more fit beside the reservations."""
        while self.bytes + self.reserved + nbytes > self.capacity:
            victim = next((s for s in self._lru.values() if s is not keep), None)
            if victim is None:
                return
            self._remove(victim)
            self.stats.evictions += 1

    def _store(self, seg: Segment) -> None:
        stream = (seg.seed, seg.dtype)
        held = self._streams.get(stream, {})
        # A held segment that already covers this one (a longer job finished first) makes it redundant.
        if any(s.covers(seg.start, seg.end) for s in held.values()):
            return
        for s in [s for s in held.values() if seg.covers(s.start, s.end)]:
            self._remove(s)  # replaced by a longer one: not an eviction
        self._make_room(seg.nbytes)
        if self.bytes + self.reserved + seg.nbytes > self.capacity:
            self.stats.uncached += 1  # no room beside the other jobs' reservations: served, not kept
            return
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
