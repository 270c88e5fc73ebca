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
