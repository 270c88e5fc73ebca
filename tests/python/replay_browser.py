"""A replay page in a real browser, Debian's headless Chromium (docs/replay.md, "The
browser test"): a copy of the page with two scripts added, one before plotly.js that
records every error and rejected promise, one at the end that waits for the plot and its
frames, reads what the browser built (traces, frames, the slider), animates to a later
frame and writes all of it as JSON into a ``<pre>`` that ``--dump-dom`` prints (a
``--screenshot`` in the same run shows that frame). Shared by
tests/python/test_replay.py and bench/bench_replay.py."""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
import time
from pathlib import Path
from typing import Any

#: The browser binaries tried, in order (package chromium-headless-shell, or chromium).
BROWSERS = ("chromium-headless-shell", "chromium", "chromium-browser")

_ERRORS = """<script>
window.__replayErrors = [];
window.addEventListener('error', function (e) {
  window.__replayErrors.push(String(e.message || e));
});
window.addEventListener('unhandledrejection', function (e) {
  window.__replayErrors.push('unhandled rejection: ' + String(e.reason));
});
</script>"""

_CHECK = """<script>
(function () {
  function report(obj) {
    obj.errors = window.__replayErrors;
    var pre = document.createElement('pre');
    pre.id = 'replay-check';
    pre.textContent = JSON.stringify(obj);
    document.body.appendChild(pre);
  }
  function ready(gd) {
    return gd && gd._fullLayout && gd._fullData && gd._transitionData &&
      gd._transitionData._frames && gd._transitionData._frames.length > 0;
  }
  function xs(gd, i) { return Array.from(gd._fullData[i].x); }
  function wait(tries) {
    var gd = document.getElementById('DIV_ID');
    if (!ready(gd)) {
      if (tries > 3000) { return report({error: 'the plot never became ready'}); }
      return setTimeout(function () { wait(tries + 1); }, 10);
    }
    var readyMs = performance.now();
    var frames = gd._transitionData._frames;
    var markers = gd.data.findIndex(function (d) { return d.name === 'UAVs'; });
    var before = xs(gd, markers);
    var beforeRange = gd._fullLayout.scene.xaxis.range.slice();
    var target = Math.floor((frames.length * 2) / 3);
    Plotly.animate(gd, [frames[target].name], {
      mode: 'immediate', frame: {duration: 0, redraw: true}, transition: {duration: 0}
    }).then(function () {
      report({
        ready_ms: readyMs,
        traces: gd.data.length,
        names: gd.data.map(function (d) { return d.name || ''; }),
        frames: frames.length,
        frame_traces: frames.map(function (f) { return f.data.length; }),
        slider_steps: gd._fullLayout.sliders[0].steps.length,
        slider_active: gd._fullLayout.sliders[0].active,
        target: target,
        before: before,
        after: xs(gd, markers),
        range_before: beforeRange,
        range_after: gd._fullLayout.scene.xaxis.range.slice()
      });
    }, function (err) { report({error: 'Plotly.animate failed: ' + String(err)}); });
  }
  wait(0);
})();
</script>"""

_TO_FRAME = """<script>
(function () {
  function go() {
    var gd = document.getElementById('DIV_ID');
    if (!gd || !gd._transitionData || !gd._transitionData._frames.length) {
      return setTimeout(go, 10);
    }
    var f = gd._transitionData._frames;
    Plotly.animate(gd, [f[Math.round((f.length - 1) * FRACTION)].name], {
      mode: 'immediate', frame: {duration: 0, redraw: true}, transition: {duration: 0}
    });
  }
  go();
})();
</script>"""


def find_browser() -> str | None:
    """The first headless Chromium on the PATH, None without one."""
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


def _inject(page: Path, out: Path, head: str, tail: str) -> Path:
    from uavform.replay import DIV_ID

    text = page.read_text(encoding="utf-8")
    assert text.count("<head>") == 1 and text.count("</body>") == 1
    text = text.replace("<head>", "<head>\n" + head, 1)
    text = text.replace("</body>", tail.replace("DIV_ID", DIV_ID) + "\n</body>", 1)
    out.write_text(text, encoding="utf-8")
    return out


def _chromium(browser: str, *args: str, budget_ms: int) -> tuple[str, float]:
    """Run the browser headless; its stdout and the wall time [s]."""
    start = time.perf_counter()
    proc = subprocess.run(
        [browser, "--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars",
         f"--virtual-time-budget={budget_ms}", *args],
        capture_output=True, text=True, timeout=180,
    )  # fmt: skip
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        raise RuntimeError(f"{browser} exited {proc.returncode}: {proc.stderr[-2000:]}")
    return proc.stdout, wall


def check_page(
    browser: str, page: Path, png: Path | None = None, *, size: str = "1400,900",
    budget_ms: int = 30_000,
) -> dict[str, Any]:  # fmt: skip
    """What the browser built from ``page`` (the JSON of the check script) and ``wall``,
    the browser's wall time [s] from start to the dumped page; with ``png``, a screenshot
    of the window (``size``) in the same run, taken after the check's animation."""
    checked = _inject(page, page.with_name(f"checked_{page.name}"), _ERRORS, _CHECK)
    shot = [f"--screenshot={png}", f"--window-size={size}"] if png is not None else []
    out, wall = _chromium(browser, *shot, "--dump-dom", checked.as_uri(), budget_ms=budget_ms)
    m = re.search(r'<pre id="replay-check">(.*?)</pre>', out, re.S)
    if m is None:
        raise AssertionError(f"the check script wrote nothing; the page's end: {out[-1500:]}")
    result: dict[str, Any] = json.loads(html.unescape(m.group(1)))
    result["wall"] = wall
    return result


def screenshot(
    browser: str, page: Path, png: Path, *, fraction: float = 0.0, size: str = "1400,900",
    budget_ms: int = 30_000,
) -> float:  # fmt: skip
    """A screenshot of ``page`` at the frame ``fraction`` of the way through the run
    (0: the first); the browser's wall time [s]."""
    shown = page
    if fraction:
        script = _TO_FRAME.replace("FRACTION", repr(float(fraction)))
        shown = _inject(page, page.with_name(f"at_{page.name}"), "", script)
    _, wall = _chromium(browser, f"--screenshot={png}", f"--window-size={size}",
                        shown.as_uri(), budget_ms=budget_ms)  # fmt: skip
    return wall
