"""The random streams of docs/montecarlo.md, written here from that page alone (not from the
code): the references the tests compare the core's draws with, bit for bit."""

from __future__ import annotations

import math

M64 = (1 << 64) - 1
GOLDEN = 0x9E3779B97F4A7C15


def splitmix64(x: int) -> int:
    x = (x + GOLDEN) & M64
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & M64
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & M64
    return x ^ (x >> 31)


def stream_key(seed: int, run: int, index: int) -> int:
    """The measurement noise's stream of UAV `index` in run `run`."""
    return splitmix64(splitmix64(splitmix64(seed) ^ run) ^ index)


def domain_key(domain: int, seed: int, run: int, index: int) -> int:
    """The stream of a real-world condition: the noise's key mixed with its domain constant."""
    return splitmix64(stream_key(seed, run, index) ^ domain)


class Xoshiro:
    """xoshiro256** seeded with four successive splitmix64 outputs of the key."""

    def __init__(self, key: int) -> None:
        self.s = [splitmix64((key + k * GOLDEN) & M64) for k in range(1, 5)]

    @staticmethod
    def _rotl(x: int, k: int) -> int:
        return ((x << k) | (x >> (64 - k))) & M64

    def next64(self) -> int:
        s = self.s
        out = (self._rotl((s[1] * 5) & M64, 7) * 9) & M64
        t = (s[1] << 17) & M64
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = self._rotl(s[3], 45)
        return out

    def uniform(self) -> float:
        """The top 53 bits, in [0, 1)."""
        return (self.next64() >> 11) * 2.0**-53


def normals(key: int, count: int) -> list[float]:
    """Marsaglia's polar method with both values used."""
    g = Xoshiro(key)
    drawn: list[float] = []
    while len(drawn) < count:
        u, v = 2.0 * g.uniform() - 1.0, 2.0 * g.uniform() - 1.0
        q = u * u + v * v
        if 0.0 < q < 1.0:
            f = math.sqrt(-2.0 * math.log(q) / q)
            drawn += [u * f, v * f]
    return drawn[:count]


def _gauss(x: float) -> float:
    return math.exp(-0.5 * x * x)


ZIGGURAT_R, ZIGGURAT_V = 3.442619855899, 9.91256303526217e-3


def _ziggurat_layers() -> list[float]:
    """x_0 = v / f(r), x_1 = r, x_{i+1} = √(−2 ln(v / x_i + f(x_i))), x_128 = 0."""
    x = [ZIGGURAT_V / _gauss(ZIGGURAT_R), ZIGGURAT_R]
    for i in range(1, 127):
        x.append(math.sqrt(-2.0 * math.log(ZIGGURAT_V / x[i] + _gauss(x[i]))))
    return x + [0.0]


def ziggurat_normals(key: int, count: int) -> list[float]:
    """The turbulence's normals: the ziggurat of 128 layers, layer = b mod 128, sign = bit 7,
    U = (b >> 11) 2^-53 of one 64-bit draw b; the tail beyond r by Marsaglia's method."""
    g, x = Xoshiro(key), _ziggurat_layers()
    drawn: list[float] = []
    while len(drawn) < count:
        b = g.next64()
        i, negative = b & 127, bool(b & 128)
        z = (b >> 11) * 2.0**-53 * x[i]
        if z >= x[i + 1]:
            if i == 0:
                while True:
                    a = -math.log(1.0 - g.uniform()) / ZIGGURAT_R
                    if -2.0 * math.log(1.0 - g.uniform()) > a * a:
                        z = ZIGGURAT_R + a
                        break
            elif not _gauss(x[i]) + g.uniform() * (_gauss(x[i + 1]) - _gauss(x[i])) < _gauss(z):
                continue
        drawn.append(-z if negative else z)
    return drawn
