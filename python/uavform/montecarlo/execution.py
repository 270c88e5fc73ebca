"""How a Monte Carlo study runs: chunks of (variants × run range), the local C++ batch in a
helper thread, executors (concurrent.futures, dask.distributed) with retries of dead
workers, the progress bar and Ctrl-C (docs/montecarlo.md)."""

from __future__ import annotations

import contextlib
import queue
import signal
import sys
import threading
import warnings
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .. import _core
from ..scenario import Scenario
from ..spec import build_spec
from .checkpoint import Checkpoint
from .schema import METRICS, Chunk

MAX_ATTEMPTS = 4  # a chunk whose worker died is tried at most this often
_STOP_POLL = 0.1  # seconds: how soon a study on an executor notices Ctrl-C


def plan(
    missing: Sequence[NDArray[np.int64]], chunk_runs: int, split_variants: bool
) -> list[Chunk]:
    """Chunks covering the missing run indices of each variant; variants that miss the same
    runs share chunks (unless ``split_variants``)."""
    groups: dict[tuple[int, ...], list[int]] = {}
    for v, m in enumerate(missing):
        if m.size:
            groups.setdefault(tuple(int(r) for r in m), []).append(v)
    chunks: list[Chunk] = []
    for runs, vs in groups.items():
        r = np.asarray(runs, dtype=np.int64)
        breaks = np.flatnonzero(np.diff(r) != 1) + 1
        for seg in np.split(r, breaks):
            for start in range(0, seg.size, chunk_runs):
                part = seg[start : start + chunk_runs]
                sets = [(v,) for v in vs] if split_variants else [tuple(vs)]
                for s in sets:
                    chunks.append(Chunk(s, int(part[0]), int(part.size)))
    chunks.sort(key=lambda c: (c.first, c.variants))
    return chunks


def payload_of_batch(out: Mapping[str, Any], variants: Sequence[int]) -> dict[str, np.ndarray]:
    """The finished runs of a batch as flat arrays (one entry per run)."""
    st = np.asarray(out["status"])
    vv, kk = np.nonzero(st >= 0)
    p: dict[str, np.ndarray] = {
        "variant": np.asarray(variants, dtype=np.int32)[vv],
        "run": (int(out["first_run"]) + kk).astype(np.int64),
        "status": st[vv, kk].astype(np.int8),
        "diverged_uav": np.asarray(out["diverged_uav"])[vv, kk].astype(np.int32),
        "rms_slot_error": np.array(np.asarray(out["rms_slot_error"])[vv, kk], dtype=float),
    }
    for k in METRICS:
        if k != "diverged_uav":
            p[k] = np.array(np.asarray(out[k])[vv, kk], dtype=float)
    if "series_time" in out:
        p["series_time"] = np.array(out["series_time"], dtype=float)
        p["formation_error_series"] = np.array(np.asarray(out["formation_error_series"])[vv, kk])
        p["slot_error_series"] = np.array(np.asarray(out["slot_error_series"])[vv, kk])
    return p


def _run_chunk(task: Mapping[str, Any]) -> dict[str, np.ndarray]:
    """Run one chunk in a worker process: build the specs from the scenario dictionaries,
    call the C++ batch runner, return the finished runs. Picklable by reference."""
    specs = [build_spec(Scenario.from_dict(d)) for d in task["scenarios"]]
    out = _core.run_batch(
        specs,
        int(task["seed"]),
        int(task["first"]),
        int(task["count"]),
        int(task.get("threads", 1)),
        int(task["series_stride"]),
    )
    return payload_of_batch(out, task["variants"])


# --------------------------------------------------------------------------- execution
class Progress:
    def __init__(self, enabled: bool, total: int, initial: int) -> None:
        self._bar: Any = None
        if enabled and total > 0 and sys.stderr.isatty():
            try:
                from tqdm import tqdm
            except ImportError:  # the [progress] extra: without it, no bar
                return
            self._bar = tqdm(
                total=total, initial=initial, unit="run", desc="Monte Carlo", mininterval=0.5
            )

    def set(self, value: int) -> None:
        if self._bar is not None and value > self._bar.n:
            self._bar.update(value - self._bar.n)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


def is_dask_client(obj: Any) -> bool:
    mod = type(obj).__module__
    if not mod.startswith("distributed"):
        return False
    try:
        from distributed import Client
    except ImportError:  # pragma: no cover
        return False
    return isinstance(obj, Client)


def executor_slots(executor: Any) -> int:
    """How many chunks ``executor`` runs at once: a Dask client's worker threads; a
    concurrent.futures pool's ``max_workers``. concurrent.futures has no public way to ask a
    pool its size, so the attribute its pools keep (``_max_workers``, set by both
    ThreadPoolExecutor and ProcessPoolExecutor) is read where it exists; any other executor
    counts as 4. The count only sizes the chunks and the submission window: the runs are the
    same whatever it is."""
    if is_dask_client(executor):
        with contextlib.suppress(Exception):
            return max(1, sum(int(t) for t in executor.nthreads().values()))
    slots = getattr(executor, "_max_workers", None)
    return int(slots) if isinstance(slots, int) and slots > 0 else 4


def _retryable(exc: BaseException) -> bool:
    """Failures of the machinery (a dead worker process, a lost connection), not of the
    study: input errors would fail again the same way."""
    return not isinstance(exc, (ValueError, TypeError, KeyboardInterrupt))


class Study:
    """One call of monte_carlo: the plan, the finished payloads and the checkpoint."""

    def __init__(
        self,
        names: list[str],
        dicts: list[dict[str, Any]],
        specs: list[Any],
        seed: int,
        stride: int,
        checkpoint: Checkpoint | None,
        progress: Progress,
        done: int,
    ) -> None:
        self.names, self.dicts, self.specs = names, dicts, specs
        self.seed, self.stride, self.ckpt = seed, stride, checkpoint
        self.progress = progress
        self.done = done
        self.payloads: list[dict[str, np.ndarray]] = []

    def finish(self, chunk: Chunk, payload: dict[str, np.ndarray]) -> None:
        if self.ckpt is not None:
            self.ckpt.write(chunk, payload)
        self.payloads.append(payload)
        self.done += int(payload["run"].size)
        self.progress.set(self.done)

    # Local: the C++ batch runs in a helper thread (GIL released) while this thread
    # updates the progress bar and waits for Ctrl-C.
    def run_local(self, chunks: Sequence[Chunk], workers: int, stop: Interrupt) -> bool:
        control = _core.BatchControl()
        stop.on_interrupt(control.cancel)
        for chunk in chunks:
            if stop.requested:
                return True
            box: dict[str, Any] = {}

            def target(c: Chunk = chunk, b: dict[str, Any] = box) -> None:
                try:
                    b["out"] = _core.run_batch(
                        [self.specs[v] for v in c.variants], self.seed, c.first, c.count,
                        workers, self.stride, control,
                    )  # fmt: skip
                except BaseException as exc:  # re-raised in the calling thread
                    b["error"] = exc

            base = self.done - int(control.completed)
            th = threading.Thread(target=target, name="uavform-monte-carlo", daemon=True)
            th.start()
            try:
                while th.is_alive():
                    th.join(0.1)
                    self.progress.set(base + int(control.completed))
            except KeyboardInterrupt:  # a second Ctrl-C: give up at once
                control.cancel()
                raise
            if "error" in box:
                raise box["error"]
            self.finish(chunk, payload_of_batch(box["out"], chunk.variants))
            if stop.requested or control.cancelled:
                return True
        return False

    def task(self, chunk: Chunk, threads: int) -> dict[str, Any]:
        return {
            "scenarios": [self.dicts[v] for v in chunk.variants],
            "variants": list(chunk.variants),
            "first": chunk.first,
            "count": chunk.count,
            "seed": self.seed,
            "series_stride": self.stride,
            "threads": threads,
        }

    def run_executor(
        self, executor: Any, chunks: Sequence[Chunk], threads: int, stop: Interrupt
    ) -> bool:
        dask = is_dask_client(executor)

        def submit(chunk: Chunk) -> Any:
            if dask:
                return executor.submit(_run_chunk, self.task(chunk, threads), pure=False)
            return executor.submit(_run_chunk, self.task(chunk, threads))

        window = max(2, 2 * executor_slots(executor))
        todo = list(chunks)
        pending: dict[Any, tuple[Chunk, int]] = {}
        attempts: dict[Chunk, list[str]] = {}
        finished = _Finished()

        def cancel() -> None:
            for fut in pending:
                with contextlib.suppress(Exception):
                    fut.cancel()

        def launch(chunk: Chunk) -> None:
            try:
                fut = submit(chunk)
            except Exception as exc:
                raise RuntimeError(
                    f"Monte Carlo: the executor refused {chunk.label(self.names)}: "
                    f"{type(exc).__name__}: {exc}. A concurrent.futures pool whose worker died "
                    "is broken for good; use a fresh one (finished chunks are in the "
                    "checkpoint, if any) or a dask.distributed Client, which replaces dead "
                    "workers"
                ) from exc
            pending[fut] = (chunk, len(attempts.setdefault(chunk, [])) + 1)
            finished.watch(fut)

        try:
            while todo or pending:
                if stop.requested:
                    cancel()
                    return True
                while todo and len(pending) < window:
                    launch(todo.pop(0))
                # A finished future, or none after _STOP_POLL seconds to look at Ctrl-C.
                ready = finished.wait(pending, _STOP_POLL)
                for fut in ready:
                    chunk, attempt = pending.pop(fut)
                    try:
                        payload = fut.result()
                    except Exception as exc:
                        if not _retryable(exc):
                            raise
                        attempts[chunk].append(f"{type(exc).__name__}: {exc}")
                        if attempt >= MAX_ATTEMPTS:
                            raise RuntimeError(
                                f"Monte Carlo: {chunk.label(self.names)} failed {attempt} "
                                f"times (the worker died or was lost each time); last error: "
                                f"{attempts[chunk][-1]}"
                            ) from exc
                        warnings.warn(
                            f"Monte Carlo: {chunk.label(self.names)} failed on attempt "
                            f"{attempt} ({attempts[chunk][-1]}); retrying",
                            RuntimeWarning,
                            stacklevel=4,
                        )
                        todo.insert(0, chunk)
                        continue
                    self.finish(chunk, payload)
        except BaseException:
            cancel()
            raise
        return False


class _Finished:
    """The futures of a study as they finish. Each future reports itself through
    ``add_done_callback``, which both concurrent.futures and dask.distributed futures have
    (a Dask future calls it from another thread): ``concurrent.futures.wait`` accepts only
    concurrent.futures futures, and an Executor may hand out Dask futures
    (``Client.get_executor``); ``distributed.wait`` waits through the default client,
    which need not be the one given."""

    def __init__(self) -> None:
        self._queue: queue.SimpleQueue[Any] = queue.SimpleQueue()

    def watch(self, fut: Any) -> None:
        fut.add_done_callback(self._queue.put)

    def wait(self, pending: Mapping[Any, Any], timeout: float) -> list[Any]:
        """The pending futures that finished, in submission order; waits at most
        ``timeout`` seconds for the first one."""
        try:
            done = {id(self._queue.get(timeout=timeout))}
        except queue.Empty:
            return []
        with contextlib.suppress(queue.Empty):
            while True:
                done.add(id(self._queue.get_nowait()))
        return [f for f in pending if id(f) in done]


class Interrupt:
    """Ctrl-C during a study: the first SIGINT asks the study to stop between runs (the
    finished runs are returned and checkpointed); a second one raises KeyboardInterrupt.
    Only the main thread can catch signals; elsewhere this does nothing."""

    def __init__(self) -> None:
        self.requested = False
        self._callbacks: list[Callable[[], None]] = []
        self._previous: Any = None
        self._installed = False

    def on_interrupt(self, fn: Callable[[], None]) -> None:
        self._callbacks.append(fn)

    def _handler(self, signum: int, frame: Any) -> None:
        self.requested = True
        for fn in self._callbacks:
            fn()
        signal.signal(signal.SIGINT, self._previous)

    def __enter__(self) -> Interrupt:
        # Only in place of Python's own handler: an ignored SIGINT or the caller's own
        # handler stay as they are.
        if (
            threading.current_thread() is threading.main_thread()
            and signal.getsignal(signal.SIGINT) is signal.default_int_handler
        ):
            self._previous = signal.signal(signal.SIGINT, self._handler)
            self._installed = True
        return self

    def __exit__(self, *exc: object) -> None:
        if self._installed:
            signal.signal(signal.SIGINT, self._previous)
