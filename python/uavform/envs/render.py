"""A top view of the formation as an RGB image (docs/envs.md, "Rendering"), drawn with numpy
alone: north up, east to the right, centred on the slots' centre. Each UAV is a filled disc
in its own colour, its slot (where it would be in the commanded shape about that centre) a
ring of the same colour joined to it by a line; a lost UAV is a grey cross, the virtual
leader's reference point a black square. The light grid's spacing is the 1-2-5 step nearest
a quarter of the half-width (:func:`grid_step`); :func:`top_view_scale` gives the view's
centre and its metres per pixel.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
Image = NDArray[np.uint8]

#: UAV colours (cycled), RGB.
PALETTE = np.array(
    [[31, 119, 180], [255, 127, 14], [44, 160, 44], [214, 39, 40], [148, 103, 189],
     [140, 86, 75], [227, 119, 194], [23, 190, 207], [188, 189, 34], [127, 127, 127]],
    dtype=np.uint8,
)  # fmt: skip
_GRID = np.array([232, 232, 232], dtype=np.uint8)
_LOST = np.array([150, 150, 150], dtype=np.uint8)
_LEADER = np.array([0, 0, 0], dtype=np.uint8)


def top_view_scale(
    position: FloatArray,
    slots: FloatArray,
    alive: NDArray[np.bool_],
    size: tuple[int, int],
    leader: FloatArray | None = None,
) -> tuple[FloatArray, float]:
    """The view's centre (north, east) [m] and its scale [m per pixel]: every UAV in the
    formation, every slot and the leader's point inside, with a margin, at least 10 m
    across."""
    extra = [] if leader is None else [np.asarray(leader, dtype=np.float64)[None, :2]]
    pts = np.concatenate([position[alive, :2], slots[alive, :2], *extra])
    pts = pts[np.isfinite(pts).all(axis=1)]
    centre = slots[alive, :2].mean(axis=0) if alive.any() else np.zeros(2)
    if not np.isfinite(centre).all():
        centre = np.zeros(2)
    half = float(np.max(np.abs(pts - centre))) if pts.size else 0.0
    half = max(5.0, 1.15 * half)
    return centre, 2.0 * half / min(size)


def render_top_view(
    position: FloatArray,
    slots: FloatArray,
    alive: NDArray[np.bool_],
    leader: FloatArray | None = None,
    size: tuple[int, int] = (480, 480),
) -> Image:
    """The (H, W, 3) uint8 image of UAVs at ``position`` and their ``slots`` ((n, 3) [m] in
    G), ``alive`` marking those in the formation; ``leader`` the virtual leader's point."""
    h, w = size
    img = np.full((h, w, 3), 255, dtype=np.uint8)
    centre, scale = top_view_scale(position, slots, alive, size, leader)

    def pixel(p: FloatArray) -> tuple[float, float]:
        """(row, column) of the point p = (north, east, ...): north up, east right."""
        return (h / 2 - (p[0] - centre[0]) / scale, w / 2 + (p[1] - centre[1]) / scale)

    _grid(img, centre, scale)
    r = max(2.0, min(h, w) / 80)
    for i in range(position.shape[0]):
        if not (np.isfinite(position[i]).all() and np.isfinite(slots[i]).all()):
            continue
        colour = PALETTE[i % len(PALETTE)]
        pu, ps = pixel(position[i]), pixel(slots[i])
        if not alive[i]:
            _cross(img, pu, r, _LOST)
            continue
        _line(img, ps, pu, (colour.astype(np.int64) + 2 * 255) // 3)
        _ring(img, ps, r + 1.5, colour)
        _disc(img, pu, r, colour)
    if leader is not None and np.isfinite(leader).all():
        rr, cc = pixel(leader)
        k = int(round(r))
        _fill(img, int(round(rr)) - k, int(round(rr)) + k + 1,
              int(round(cc)) - k, int(round(cc)) + k + 1, _LEADER)  # fmt: skip
    return img


def grid_step(half_width: float) -> float:
    """The 1-2-5 step nearest a quarter of ``half_width`` [m]."""
    target = half_width / 4
    e = math.floor(math.log10(target))
    steps = [m * 10.0**k for k in (e - 1, e, e + 1) for m in (1.0, 2.0, 5.0)]
    return min(steps, key=lambda s: abs(math.log(s / target)))


def _grid(img: Image, centre: FloatArray, scale: float) -> None:
    h, w = img.shape[:2]
    step = grid_step(scale * min(h, w) / 2)
    for axis, length, c0, sign in ((0, h, centre[0], -1.0), (1, w, centre[1], 1.0)):
        lo = c0 - length / 2 * scale
        k = math.ceil(lo / step)
        while k * step <= c0 + length / 2 * scale:
            px = int(round(length / 2 + sign * (k * step - c0) / scale))
            if 0 <= px < length:
                if axis == 0:
                    img[px, :] = _GRID
                else:
                    img[:, px] = _GRID
            k += 1


def _fill(img: Image, r0: int, r1: int, c0: int, c1: int, colour: NDArray[np.uint8]) -> None:
    h, w = img.shape[:2]
    img[max(r0, 0) : min(r1, h), max(c0, 0) : min(c1, w)] = colour


def _mask(img: Image, centre: tuple[float, float], radius: float) -> tuple[
    slice, slice, FloatArray
]:  # fmt: skip
    """The window around ``centre`` and the pixels' distances from it."""
    h, w = img.shape[:2]
    rc, cc = centre
    k = int(math.ceil(radius)) + 1
    r0, r1 = max(int(rc) - k, 0), min(int(rc) + k + 1, h)
    c0, c1 = max(int(cc) - k, 0), min(int(cc) + k + 1, w)
    rows = np.arange(r0, r1)[:, None] + 0.5
    cols = np.arange(c0, c1)[None, :] + 0.5
    return slice(r0, r1), slice(c0, c1), np.hypot(rows - rc, cols - cc)


def _disc(
    img: Image, centre: tuple[float, float], radius: float, colour: NDArray[np.uint8]
) -> None:
    rs, cs, d = _mask(img, centre, radius)
    img[rs, cs][d <= radius] = colour


def _ring(
    img: Image, centre: tuple[float, float], radius: float, colour: NDArray[np.uint8]
) -> None:
    rs, cs, d = _mask(img, centre, radius)
    img[rs, cs][(d <= radius) & (d >= radius - 1.2)] = colour


def _cross(
    img: Image, centre: tuple[float, float], radius: float, colour: NDArray[np.uint8]
) -> None:
    rc, cc = centre
    _line(img, (rc - radius, cc - radius), (rc + radius, cc + radius), colour)
    _line(img, (rc - radius, cc + radius), (rc + radius, cc - radius), colour)


def _line(
    img: Image, a: tuple[float, float], b: tuple[float, float], colour: NDArray[np.integer]
) -> None:
    h, w = img.shape[:2]
    steps = int(min(max(abs(b[0] - a[0]), abs(b[1] - a[1])), 4 * (h + w))) + 1
    t = np.linspace(0.0, 1.0, steps + 1)
    rows = np.floor(a[0] + t * (b[0] - a[0])).astype(np.int64)
    cols = np.floor(a[1] + t * (b[1] - a[1])).astype(np.int64)
    keep = (rows >= 0) & (rows < h) & (cols >= 0) & (cols < w)
    img[rows[keep], cols[keep]] = colour.astype(np.uint8)
