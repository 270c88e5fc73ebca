"""The options of ``run`` and ``montecarlo`` that set the air and the position error:
``--wind VX,VY,VZ``, ``--turbulence light|moderate``, ``--gps-correlation-time T``
(docs/wind.md, docs/sensors.md)."""

from __future__ import annotations

import argparse
import math

import numpy as np

from ..scenario import Scenario

TURBULENCE_INTENSITIES = ("light", "moderate")


def wind_vector(text: str) -> list[float]:
    """``"VX,VY,VZ"`` → three finite numbers (m/s, G frame: north, east, up)."""
    parts = [p.strip() for p in text.split(",")]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"expected VX,VY,VZ (three numbers), got {text!r}"
        ) from None
    if len(values) != 3 or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f"expected VX,VY,VZ (three finite numbers), got {text!r}")
    return values


def add_air_options(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--wind", type=wind_vector, metavar="VX,VY,VZ",
        help="steady wind in m/s, G frame (north, east, up)",
    )  # fmt: skip
    p.add_argument(
        "--turbulence", choices=list(TURBULENCE_INTENSITIES),
        help="Dryden turbulence of this intensity (correlation as in the scenario, default frozen)",
    )  # fmt: skip
    p.add_argument(
        "--gps-correlation-time", type=float, metavar="T",
        help="Gauss-Markov position error with correlation time T [s]",
    )  # fmt: skip


def apply_air_options(args: argparse.Namespace, sc: Scenario) -> None:
    """Set the scenario's fields from the options of :func:`add_air_options` (those given)."""
    if getattr(args, "wind", None) is not None:
        sc.wind.steady = np.array(args.wind, dtype=np.float64)
    if getattr(args, "turbulence", None) is not None:
        sc.turbulence.model = "dryden"
        sc.turbulence.read_tables(args.turbulence)  # replaces a file's explicit sigma, length
    if getattr(args, "gps_correlation_time", None) is not None:
        sc.noise.model = "gauss_markov"
        sc.noise.correlation_time = args.gps_correlation_time


def describe_air(sc: Scenario) -> str | None:
    """One line naming the conditions that are on (None in still air with white noise)."""
    parts = []
    if not sc.wind.still:
        w = np.asarray(sc.wind.steady, dtype=float)
        parts.append(f"wind ({w[0]:g}, {w[1]:g}, {w[2]:g}) m/s")
        if sc.wind.gusts:
            parts.append(f"{len(sc.wind.gusts)} gust(s)")
    t = sc.turbulence
    if t.model != "none":
        size = t.intensity if t.intensity != "explicit" else "explicit sigma"
        parts.append(f"{t.model} turbulence ({size}, {t.correlation})")
    if sc.noise.model != "white" or sc.noise.common_fraction:
        tau = f", tau {sc.noise.correlation_time:g} s" if sc.noise.model != "white" else ""
        parts.append(
            f"{sc.noise.model} position error{tau}, common fraction {sc.noise.common_fraction:g}"
        )
    return "Conditions: " + "; ".join(parts) if parts else None
