"""The checkpoint store of a Monte Carlo study (docs/montecarlo.md)::

    study.ckpt/manifest.json       what the study is (scenario and variant hashes, seed, ...)
    study.ckpt/chunk-*.npz         the finished runs of one chunk (written to a temporary
                                   name, fsync'ed, then renamed: never partial)

Rerunning the same study with the same checkpoint loads the finished runs; a checkpoint of
another study is refused, and so is one whose runs this code does not reproduce (checked by
the caller, which can fly a run again).
"""

from __future__ import annotations

import contextlib
import json
import os
import uuid
import warnings
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from .schema import METRICS, Chunk

FORMAT = "uavform-montecarlo-checkpoint"


class Checkpoint:
    """A checkpoint directory: a manifest plus one ``.npz`` file per finished chunk."""

    def __init__(self, path: str | os.PathLike[str], manifest: dict[str, Any]) -> None:
        self.path = Path(path)
        self._lock_fh: Any = None
        #: The uavform version that wrote the checkpoint (None for a new one).
        self.written_by: str | None = None
        p = self.path
        if p.exists() and not p.is_dir():
            raise ValueError(f"checkpoint {p}: exists and is not a directory")
        p.mkdir(parents=True, exist_ok=True)
        self._lock()
        try:
            self._open(manifest)
        except BaseException:
            self.close()
            raise

    def _open(self, manifest: dict[str, Any]) -> None:
        p = self.path
        mpath = p / "manifest.json"
        if mpath.exists():
            try:
                old = json.loads(mpath.read_text())
            except (OSError, ValueError) as exc:
                raise ValueError(f"checkpoint {p}: unreadable manifest.json ({exc})") from None
            self._check(old, manifest)
            self.written_by = str(old.get("uavform_version", "unknown"))
            if old.get("runs", 0) < manifest["runs"]:
                self._write_json(mpath, {**old, "runs": manifest["runs"]})
        else:
            others = [
                q.name
                for q in p.iterdir()
                if not q.name.startswith(".") and q.name != "manifest.json"
            ]
            if others:
                raise ValueError(
                    f"checkpoint {p}: directory is not empty and has no manifest.json "
                    f"(not a uavform checkpoint: {others[0]!r})"
                )
            self._write_json(mpath, manifest)
        # Temporary files of a writer that was killed: never complete, safe to drop.
        for q in p.glob(".chunk-*.tmp"):
            with contextlib.suppress(OSError):
                q.unlink()

    def _lock(self) -> None:
        try:
            import fcntl
        except ImportError:  # pragma: no cover - no advisory locks on this platform
            return
        fh = open(self.path / ".lock", "a+")  # noqa: SIM115 - held until close()
        try:
            fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            fh.close()
            raise ValueError(f"checkpoint {self.path}: in use by another running study") from None
        self._lock_fh = fh

    def close(self) -> None:
        if self._lock_fh is not None:
            self._lock_fh.close()
            self._lock_fh = None

    @staticmethod
    def _check(old: Mapping[str, Any], new: Mapping[str, Any]) -> None:
        if old.get("format") != FORMAT:
            raise ValueError("checkpoint: manifest.json is not a uavform Monte Carlo manifest")
        if old.get("version") != new["version"]:
            raise ValueError(
                f"checkpoint: format version {old.get('version')} is not supported "
                f"(expected {new['version']})"
            )
        for key, what in (
            ("scenario_hash", "a different scenario"),
            ("variants", "different variants"),
            ("seed", "a different seed"),
            ("series_stride", "a different keep_series setting"),
            ("uavs", "a different number of UAVs"),
        ):
            if old.get(key) != new[key]:
                was, now = old.get(key), new[key]
                if key == "variants":  # names with short content hashes
                    was, now = (
                        [f"{v.get('name')} ({str(v.get('hash'))[:12]})" for v in x or []]
                        for x in (was, now)
                    )
                elif key == "scenario_hash":
                    was, now = str(was)[:16], str(now)[:16]
                raise ValueError(
                    f"checkpoint was written by {what}: {key} {was!r} != {now!r}; use "
                    "another checkpoint path, or delete it to start over"
                )

    def _fsync_dir(self) -> None:
        try:
            fd = os.open(self.path, os.O_RDONLY)
        except OSError:  # pragma: no cover
            return
        try:
            os.fsync(fd)
        except OSError:  # pragma: no cover - e.g. directories on some filesystems
            pass
        finally:
            os.close(fd)

    def _atomic(self, final: Path, write: Callable[[Any], None]) -> None:
        # A fresh name opened exclusively (permissions from the umask, unlike mkstemp).
        tmp = self.path / f".chunk-{uuid.uuid4().hex}.tmp"
        try:
            with open(tmp, "xb") as fh:
                write(fh)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, final)
        except BaseException:
            with contextlib.suppress(OSError):
                os.unlink(tmp)
            raise
        self._fsync_dir()

    def _write_json(self, final: Path, data: Mapping[str, Any]) -> None:
        blob = json.dumps(data, indent=2, sort_keys=True).encode()
        self._atomic(final, lambda fh: fh.write(blob))

    def write(self, chunk: Chunk, payload: Mapping[str, np.ndarray]) -> None:
        if payload["run"].size == 0:
            return
        vs = "_".join(str(v) for v in chunk.variants)
        name = f"chunk-{chunk.first:010d}-{chunk.count:07d}-v{vs}-{uuid.uuid4().hex[:8]}.npz"
        arrays: dict[str, Any] = dict(payload)
        self._atomic(self.path / name, lambda fh: np.savez(fh, **arrays))

    def load(self, n: int, n_variants: int, series_len: int) -> list[dict[str, np.ndarray]]:
        out = []
        for q in sorted(self.path.glob("chunk-*.npz")):
            try:
                with np.load(q, allow_pickle=False) as z:
                    p = {k: np.array(z[k]) for k in z.files}
                k = p["run"].size
                ok = (
                    p["rms_slot_error"].shape == (k, n)
                    and p["variant"].shape == (k,)
                    and bool(np.all((p["variant"] >= 0) & (p["variant"] < n_variants)))
                    and all(p[m].shape == (k,) for m in METRICS)
                )
                if series_len:
                    ok = ok and p["formation_error_series"].shape == (k, series_len)
                if not ok:
                    raise ValueError("unexpected array shapes")
            except Exception as exc:  # a damaged file: its runs are simply computed again
                aside = q.with_name(f".damaged-{q.name}")
                with contextlib.suppress(OSError):
                    os.replace(q, aside)
                warnings.warn(
                    f"checkpoint {self.path}: ignoring unreadable {q.name} ({exc}); "
                    f"moved aside to {aside.name}, its runs are computed again",
                    RuntimeWarning,
                    stacklevel=3,
                )
                continue
            out.append(p)
        return out
