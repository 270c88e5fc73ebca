"""The ``[turbulence]`` table: Dryden turbulence and its correlation across the formation
(docs/wind.md). Off by default (``model = "none"``)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._parse import FloatArray, as_table, check_keys, choice, fail, vector
from ._strict import Strict
from .names import (
    SPEC_DEFAULTS,
    TURBULENCE_CORRELATION,
    TURBULENCE_CORRELATIONS,
    TURBULENCE_INTENSITIES,
    TURBULENCE_INTENSITY,
    TURBULENCE_MODEL,
    TURBULENCE_MODELS,
    name_of,
)

_KEYS = {"model", "intensity", "sigma", "length", "correlation"}
_DEFAULTS = SPEC_DEFAULTS.turbulence


def _sigma_default() -> FloatArray:
    return np.array(_DEFAULTS.sigma, dtype=np.float64)


def _length_default() -> FloatArray:
    return np.array(_DEFAULTS.length, dtype=np.float64)


@dataclass
class Turbulence(Strict):
    """Dryden turbulence. ``intensity`` ``"light"`` / ``"moderate"`` reads σ and L from the
    intensity tables at the trim altitude; ``"explicit"`` uses ``sigma`` (σ_u, σ_v, σ_w in
    m/s) and ``length`` (L_u, L_v, L_w in m). ``correlation``: ``independent``, ``common``
    or ``frozen`` (docs/wind.md)."""

    model: str = name_of(_DEFAULTS.model)
    intensity: str = name_of(_DEFAULTS.intensity)
    sigma: FloatArray = field(default_factory=_sigma_default)
    length: FloatArray = field(default_factory=_length_default)
    correlation: str = name_of(_DEFAULTS.correlation)

    def __post_init__(self) -> None:
        self.sigma = np.asarray(self.sigma, dtype=np.float64)
        self.length = np.asarray(self.length, dtype=np.float64)

    @classmethod
    def from_dict(cls, table: Mapping[str, Any], where: str) -> Turbulence:
        t = as_table(table, where)
        check_keys(t, _KEYS, set(), where)
        explicit = "sigma" in t or "length" in t
        default = name_of(_DEFAULTS.intensity) if explicit or "intensity" not in t else None
        intensity = choice(
            t.get("intensity", default), f"{where}.intensity", TURBULENCE_INTENSITIES
        )
        if explicit and intensity != "explicit":
            key = "sigma" if "sigma" in t else "length"
            fail(f"{where}.{key}", f"give intensity = {intensity!r} or sigma and length, not both")
        return cls(
            model=choice(t.get("model", cls.model), f"{where}.model", TURBULENCE_MODELS),
            intensity=intensity,
            sigma=vector(t["sigma"], f"{where}.sigma") if "sigma" in t else _sigma_default(),
            length=vector(t["length"], f"{where}.length") if "length" in t else _length_default(),
            correlation=choice(
                t.get("correlation", cls.correlation),
                f"{where}.correlation",
                TURBULENCE_CORRELATIONS,
            ),  # fmt: skip
        )

    def _fields(self) -> dict[str, Any]:
        return {
            "model": self.model,
            "intensity": self.intensity,
            "correlation": self.correlation,
            "sigma": np.asarray(self.sigma, dtype=float).tolist(),
            "length": np.asarray(self.length, dtype=float).tolist(),
        }

    def is_default(self) -> bool:
        """Every field has its default: the scenario file leaves the table out (and keeps
        its hash)."""
        try:
            return self._fields() == Turbulence()._fields()
        except (TypeError, ValueError):
            return False  # not numbers: to_dict and to_spec name the field

    def read_tables(self, intensity: str) -> None:
        """Read σ and L from the tables of ``intensity`` (``"light"`` or ``"moderate"``),
        dropping explicit ``sigma`` and ``length``."""
        self.intensity = intensity
        self.sigma, self.length = _sigma_default(), _length_default()

    def check_one_source(self, where: str = "turbulence") -> None:
        """A table intensity reads σ and L from the tables: ``sigma`` or ``length`` given
        with it would be dropped without a word, so it is refused, as in a scenario file."""
        if choice(self.intensity, f"{where}.intensity", TURBULENCE_INTENSITIES) == "explicit":
            return
        for key, default in (("sigma", _sigma_default()), ("length", _length_default())):
            value = vector(getattr(self, key), f"{where}.{key}")
            if not np.array_equal(value, default):
                fail(
                    f"{where}.{key}",
                    f"{value.tolist()} is given with intensity = {self.intensity!r}, which "
                    "reads sigma and length from the tables: set intensity = 'explicit' to "
                    f"use them, or leave sigma and length at {default.tolist()}",
                )

    def to_dict(self) -> dict[str, Any]:
        """``sigma`` and ``length`` only with the explicit intensity (``validate`` and
        ``to_spec`` refuse them with a table intensity: :meth:`check_one_source`)."""
        d = self._fields()
        if self.intensity != "explicit":
            del d["sigma"], d["length"]
        return d

    def to_spec(
        self, spec: Any, altitude: float, airspeed: float, where: str = "turbulence"
    ) -> None:
        """Fill ``spec.turbulence``; ``altitude`` is where the intensity tables are read and
        ``airspeed`` the speed the forming filters are made for (the scenario's trim altitude
        and trim airspeed, which the point mass, without a trim, needs too)."""
        self.check_one_source(where)
        tu = spec.turbulence
        tu.model = TURBULENCE_MODEL[choice(self.model, f"{where}.model", TURBULENCE_MODELS)]
        tu.intensity = TURBULENCE_INTENSITY[
            choice(self.intensity, f"{where}.intensity", TURBULENCE_INTENSITIES)
        ]
        tu.sigma = vector(self.sigma, f"{where}.sigma")
        tu.length = vector(self.length, f"{where}.length")
        tu.correlation = TURBULENCE_CORRELATION[
            choice(self.correlation, f"{where}.correlation", TURBULENCE_CORRELATIONS)
        ]
        tu.altitude = float(altitude)
        tu.airspeed = float(airspeed)
        if self.model == "dryden" and self.intensity != "explicit" and not tu.altitude >= 0.0:
            # The C++ check would name turbulence.altitude, a field no scenario file has.
            fail(
                "trim_altitude",
                f"{tu.altitude:g} m must be >= 0 to read the turbulence intensity tables "
                f"(turbulence.intensity = {self.intensity!r})",
            )
