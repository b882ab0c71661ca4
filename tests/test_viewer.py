"""The HTML run viewer: its data (checked in Python) and the page itself in headless Chromium.

The browser test needs Playwright (the dev extra) and Debian's ``chromium``; without them it
skips, saying why, unless ``GROUNDNAV_REQUIRE_BROWSER=1`` (set by ``.ci/run``, which installs
the browser) turns the absence into a failure.
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import groundnav as gn
from groundnav.cli import app
from groundnav.errors import ConfigError
from groundnav.viz.html import MAX_MAP_SIDE, index_html, trace_payload, write_html

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


@pytest.fixture(scope="module")
def nav_trace() -> gn.Trace:
    return gn.run(gn.get_scenario("subgoal-12x12"), record_samples=True)


def _embedded(page: str) -> dict:
    m = re.search(r'<script id="run-data" type="application/json">(.*?)</script>', page, re.S)
    assert m, "no data block"
    return json.loads(m.group(1))


def test_payload_keeps_the_chosen_candidate_and_the_critics(nav_trace: gn.Trace) -> None:
    d = trace_payload(nav_trace, max_candidates=10)
    assert len(d["poses"]) == 3 * len(nav_trace.poses)
    assert np.allclose(np.array(d["poses"]).reshape(-1, 3)[:, :2] / 1000,
                       nav_trace.poses[:, :2], atol=6e-4)
    for k, s in enumerate(d["samples"][:50]):
        if s is None:
            continue
        trajs, cost = nav_trace.samples[k]
        chosen = nav_trace.sample_critics[k]["chosen"]
        assert len(s["trajs"]) <= 11 and 0 <= s["chosen"] < len(s["trajs"])
        assert s["cost"][s["chosen"]] == pytest.approx(float(cost[chosen]), abs=1e-6)
        # the chosen candidate is the trajectory the robot then followed (its first pose)
        first = np.array(s["trajs"][s["chosen"]][:2]) / 1000
        assert np.allclose(first, trajs[chosen, 0, :2], atol=6e-4)
        # the total cost is the weighted sum of the critics' scores
        total = sum(s["weights"][n] * s["scores"][n][s["chosen"]] for n in s["scores"])
        assert total == pytest.approx(s["cost"][s["chosen"]], rel=1e-5, abs=1e-5)


def test_grid_bits_decode_to_the_map_and_big_maps_are_pooled() -> None:
    rng = np.random.default_rng(1)
    occ = rng.random((37, 53)) < 0.3
    tr = gn.run(gn.get_scenario("subgoal-12x12"))
    tr.grid = gn.OccupancyGrid(occ, resolution=0.2, origin=(-1.0, 2.0))
    g = trace_payload(tr)["grid"]
    bits = np.unpackbits(np.frombuffer(base64.b64decode(g["bits"]), dtype=np.uint8))
    assert np.array_equal(bits[: occ.size].reshape(occ.shape).astype(bool), occ)
    big = np.zeros((MAX_MAP_SIDE * 2 + 3, 10), dtype=bool)
    big[-1, 0] = True
    tr.grid = gn.OccupancyGrid(big, resolution=0.05)
    g = trace_payload(tr)["grid"]
    assert g["rows"] <= MAX_MAP_SIDE and g["resolution"] == pytest.approx(0.15)
    bits = np.unpackbits(np.frombuffer(base64.b64decode(g["bits"]), dtype=np.uint8))
    pooled = bits[: g["rows"] * g["cols"]].reshape(g["rows"], g["cols"])
    assert pooled.sum() == 1 and pooled[-1, 0] == 1


def test_hostile_names_cannot_break_out_of_the_page(tmp_path: Path) -> None:
    tr = gn.run(gn.get_scenario("dwa-field"))
    tr.name = "</script><script>alert(1)</script>"
    page = write_html(tr, tmp_path / "x.html").read_text(encoding="utf-8")
    assert "<script>alert(1)" not in page
    assert _embedded(page)["name"] == tr.name
    assert "<script>alert" not in index_html("runs", [{"href": "a.html", "name": tr.name}])


@pytest.mark.parametrize(("kwargs", "field"), [({"max_candidates": 0}, "max_candidates"),
                                               ({"stride": 1000}, "stride")])
def test_bad_thinning_is_refused(nav_trace: gn.Trace, kwargs: dict, field: str) -> None:
    with pytest.raises(ConfigError, match=field):
        trace_payload(nav_trace, **kwargs)


def test_cli_writes_the_viewer_and_checks_the_path_first(tmp_path: Path) -> None:
    out = tmp_path / "sub" / "run.html"
    res = CliRunner().invoke(app, ["run", "dwa-field", "--html", str(out)])
    assert res.exit_code == 0, res.output
    d = _embedded(out.read_text(encoding="utf-8"))
    assert d["outcome"] == "reached" and d["samples"][0]["scores"]
    res = CliRunner().invoke(app, ["run", "dwa-field", "--html", str(tmp_path / "run.png")])
    assert res.exit_code == 2 and "--html" in res.output and ".html" in res.output


def _browser():
    """(sync_playwright, executable) or a skip/fail saying what is missing."""
    required = os.environ.get("GROUNDNAV_REQUIRE_BROWSER") == "1"
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        if required:
            pytest.fail("GROUNDNAV_REQUIRE_BROWSER=1 but playwright is not installed")
        pytest.skip("playwright is not installed (pip install -e '.[dev]')")
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        if required:
            pytest.fail("GROUNDNAV_REQUIRE_BROWSER=1 but no chromium on PATH")
        pytest.skip("no chromium on PATH (Debian: apt-get install chromium)")
    return sync_playwright, exe


def test_viewer_in_headless_chromium(nav_trace: gn.Trace, tmp_path: Path) -> None:
    sync_playwright, exe = _browser()
    page_file = write_html(nav_trace, tmp_path / "run.html")
    errors: list[str] = []
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS)
        try:
            page = browser.new_page(viewport={"width": 1280, "height": 900})
            page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.goto(page_file.as_uri())
            page.wait_for_selector("body[data-ready='1']", timeout=20_000)
            steps = len(nav_trace.poses)
            assert page.get_attribute("#slider", "max") == str(steps - 1)

            page.locator("#slider").fill("60")
            assert page.inner_text("#step-label").startswith("step 60 /")
            assert "(chosen)" in page.inner_text("#selected")

            # click a candidate other than the chosen one: the breakdown follows it
            cands = page.evaluate("window.groundnavViewer.candidatePoint(0)")
            box = page.locator("#map").bounding_box()
            page.mouse.click(box["x"] + cands[0], box["y"] + cands[1])
            sel = page.evaluate("window.groundnavViewer.selected")
            assert sel >= 0 and page.inner_text("#selected").startswith(f"#{sel}")
            rows = page.locator("#critics tbody tr").all_inner_texts()
            names = [r.split("\t")[0] for r in rows]
            assert names == ["to_goal", "speed", "obstacle", "total"]

            data = _embedded(page_file.read_text(encoding="utf-8"))["samples"][60]
            total = rows[-1].split("\t")[-1]
            want = data["cost"][sel]
            assert total == ("inf" if want is None else f"{want:.4f}")

            page.click("#play")
            page.wait_for_function("window.groundnavViewer.step > 60", timeout=10_000)
            page.click("#play")
            shot = page.locator("#map").screenshot()
        finally:
            browser.close()
    assert not errors, errors
    from io import BytesIO

    from PIL import Image

    img = np.asarray(Image.open(BytesIO(shot)).convert("RGB"))
    colours = np.unique(img.reshape(-1, 3), axis=0)
    assert len(colours) > 20 and img.std() > 10, "the canvas looks blank"


def test_sweep_index_links_to_a_viewer_per_run(tmp_path: Path) -> None:
    out = tmp_path / "sw"
    res = CliRunner().invoke(app, ["sweep", "dwa-field", "--param", "local_planner.max_speed",
                                   "--values", "0.8,1.2", "--out", str(out), "--workers", "1"])
    assert res.exit_code == 0, res.output
    index = (out / "index.html").read_text(encoding="utf-8")
    links = re.findall(r'href="(runs/\d+\.html)"', index)
    assert len(links) == 2
    for link in links:
        assert _embedded((out / link).read_text(encoding="utf-8"))["outcome"] == "reached"
