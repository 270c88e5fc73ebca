"""The base install (numpy, scipy, tomli-w) imports uavform and runs simulations; every
optional feature without its extra raises an ImportError that names the extra; the library
never changes the user's matplotlib backend. Each case runs in a fresh interpreter whose
import system refuses the optional packages (a sys.meta_path finder)."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import pytest

BLOCKED = ("matplotlib", "pandas", "xarray", "netCDF4", "networkx", "tqdm", "dask",
           "distributed", "control", "plotly", "gymnasium", "pettingzoo")  # fmt: skip

_BLOCKER = f"""
import importlib.abc, sys

class _Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in {BLOCKED!r}:
            raise ModuleNotFoundError(f"No module named {{name!r}} (blocked)", name=name)
        return None

sys.meta_path.insert(0, _Block())
"""


def _run(code: str) -> str:
    proc = subprocess.run(
        [sys.executable, "-c", _BLOCKER + textwrap.dedent(code)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def test_base_install_simulates_and_names_the_missing_extras() -> None:
    out = _run(
        """
        import numpy as np
        import uavform, uavform.plots, uavform.cli

        def extra(call, name):
            try:
                call()
            except ImportError as exc:
                assert f"pip install 'uavform[{name}]'" in str(exc), str(exc)
                return
            raise AssertionError(f"{call} did not raise ImportError")

        sc = uavform.Scenario.paper()
        sc.duration = 5.0
        r = uavform.simulate(sc, seed=1)
        assert r.status == "ok" and np.all(np.isfinite(r.position))
        mc = uavform.monte_carlo(sc, runs=2, workers=1)  # progress bar: tqdm is missing
        assert mc.complete
        rep = uavform.analyze_stability(uavform.Scenario.paper())
        af = uavform.Airframe.paper_uav()
        lin = uavform.linearize(af, uavform.trim(af, 38.0, 500.0))

        extra(r.to_xarray, "io")
        extra(lambda: r.to_netcdf("x.nc"), "io")
        extra(lambda: mc.summary, "io")
        extra(lambda: uavform.plots.plot_simulation(r), "plot")
        if hasattr(r, "plot"):
            extra(r.plot, "plot")
        extra(mc.plot, "plot")
        extra(rep.plot, "plot")
        extra(lin.to_control, "control")
        extra(lambda: uavform.stability.formation_model(sc).to_control(), "control")
        extra(sc.topology.to_networkx, "graph")
        extra(lambda: r.to_html("x.html"), "replay")
        import importlib
        extra(lambda: importlib.import_module("uavform.envs"), "rl")
        import os
        assert not os.path.exists("x.html")
        print("ok")
        """
    )
    assert out.strip().endswith("ok")


def test_cli_without_an_extra_exits_2_naming_it(tmp_path) -> None:
    out = _run(
        f"""
        import contextlib, io
        from uavform.cli import main

        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            code = main(["airframe", "--plots", {str(tmp_path)!r}])
        assert code == 2, code
        assert "uavform[plot]" in err.getvalue(), err.getvalue()
        print("ok")
        """
    )
    assert out.strip().endswith("ok")


def test_plots_leave_the_matplotlib_backend_alone() -> None:
    pytest.importorskip("matplotlib")
    code = """
        import matplotlib
        matplotlib.use("svg")
        import sys
        import uavform, uavform.plots
        assert "matplotlib.pyplot" not in sys.modules  # imported on first use only
        sc = uavform.Scenario.paper()
        sc.duration = 3.0
        r = uavform.simulate(sc)
        for kind in uavform.plots.SIMULATION_KINDS:
            uavform.plots.plot_simulation(r, kind)
        uavform.analyze_stability(uavform.Scenario.paper()).plot()
        assert matplotlib.get_backend() == "svg", matplotlib.get_backend()
        print("ok")
        """
    proc = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip().endswith("ok")


def test_plot_functions_validate_and_return_figures() -> None:
    pytest.importorskip("matplotlib")
    import matplotlib.pyplot as plt
    import uavform
    from uavform.plots import plot_simulation

    sc = uavform.Scenario.paper()
    sc.duration = 3.0
    r = uavform.simulate(sc)
    fig, ax = plt.subplots()
    assert plot_simulation(r, "slot_error", ax=ax) is fig
    assert ax.get_yscale() == "log" and len(ax.lines) == sc.n
    with pytest.raises(ValueError, match="kind"):
        plot_simulation(r, "speed")
    with pytest.raises(TypeError, match="result"):
        plot_simulation(object())
    rep = uavform.analyze_stability(uavform.Scenario.paper())
    fig2, ax2 = plt.subplots()
    assert rep.plot(ax=ax2) is fig2 and "stable" in ax2.get_title()
    mc = uavform.monte_carlo(sc, runs=3, workers=1, progress=False)
    assert mc.plot().axes
    with pytest.raises(ValueError, match="kind"):
        mc.plot(kind="violin")
    plt.close("all")
