"""The HTML run viewer: page size and frame time in headless Chromium, and the README screenshot.

Writes ``docs/viewer.png`` (subgoal-12x12 at step 60, a candidate clicked) and times a frame
(one ``setStep``: clear, map, every candidate, trace, footprint, panel) on a 2,000-step run with
all candidates recorded, the size the issue asks to stay smooth. A frame under 16.7 ms keeps
60 frames/s. Needs the dev extra (Playwright) and Debian's ``chromium``.

    python benchmarks/bench_viewer.py [--out docs/viewer.png]
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

import groundnav as gn
from groundnav.viz.html import write_html

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]
FRAME_JS = """() => {
  const v = window.groundnavViewer, n = v.steps, times = [];
  for (let i = 0; i < 200; i++) {
    const t0 = performance.now();
    v.setStep((i * 37) % n);
    times.push(performance.now() - t0);
  }
  times.sort((a, b) => a - b);
  return [times[100], times[190]];
}"""


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path(__file__).parent.parent / "docs" /
                    "viewer.png")
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        raise SystemExit("no chromium on PATH (Debian: apt-get install chromium)")
    nav = gn.run(gn.get_scenario("subgoal-12x12"), record_samples=True)
    long_sc = gn.get_scenario("dwa-field").with_overrides(
        {"robot.max_speed": 0.05, "navigation.max_time": 200.0,
         "navigation.stuck_distance": 0.2})
    t0 = time.perf_counter()
    long_run = gn.run(long_sc, record_samples=True)
    sim_s = time.perf_counter() - t0
    with tempfile.TemporaryDirectory() as d:
        nav_page = write_html(nav, Path(d) / "nav.html")
        long_page = write_html(long_run, Path(d) / "long.html")
        size_mb = os.path.getsize(long_page) / 1e6
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=exe, args=ARGS)
            page = browser.new_page(viewport={"width": 1280, "height": 820})
            page.goto(nav_page.as_uri())
            page.wait_for_selector("body[data-ready='1']")
            page.evaluate("window.groundnavViewer.setStep(60)")
            x, y = page.evaluate("window.groundnavViewer.candidatePoint(2)")
            box = page.locator("#map").bounding_box()
            page.mouse.click(box["x"] + x, box["y"] + y)
            args.out.parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=str(args.out), full_page=True)
            t0 = time.perf_counter()
            page.goto(long_page.as_uri())
            page.wait_for_selector("body[data-ready='1']")
            load_s = time.perf_counter() - t0
            median, p95 = page.evaluate(FRAME_JS)
            browser.close()
    load = open("/proc/loadavg").read().split()[0] if os.path.exists("/proc/loadavg") else "?"
    print(f"machine: {os.cpu_count()} cores, load {load}; chromium {exe}")
    print(f"2,000-step run ({long_run.steps} steps, simulated in {sim_s:.1f} s): page "
          f"{size_mb:.1f} MB, loads in {load_s:.2f} s, frame median {median:.2f} ms, "
          f"95th percentile {p95:.2f} ms ({1000 / max(p95, 1e-3):.0f} frames/s)")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
