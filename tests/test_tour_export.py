"""`oim tour`: every bundled step renders headless, and a real browser opens the page it writes."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow  # the whole tour rendered, then a real browser

# Appended to a copy of the page beside it: once the page has loaded, say what decoded.
CHECK_SCRIPT = """<script>window.addEventListener("load", function () {
  var images = Array.from(document.images).map(function (image) {
    return {src: image.getAttribute("src"), width: image.complete ? image.naturalWidth : -1, height: image.naturalHeight};
  });
  var out = document.createElement("pre"); out.id = "page-check";
  out.textContent = JSON.stringify({sections: document.querySelectorAll("section").length, images: images,
                                    scripts: document.scripts.length});
  document.body.appendChild(out);
});</script>"""


@pytest.fixture(scope="module")
def exported(tmp_path_factory, gl_ctx):
    out = tmp_path_factory.mktemp("tour")
    run = subprocess.run([sys.executable, "-m", "oim", "tour", "--out-dir", str(out), "--size", "128"], capture_output=True,
                         text=True, cwd=ROOT, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    return out, run


def test_every_bundled_step_is_rendered_with_its_numbers(exported):
    from oim.tour.steps import load_tour

    out, run = exported
    tour = load_tour()
    page = (out / "index.html").read_text()
    assert page.count("<section") == len(tour.steps)
    for number in range(1, len(tour.steps) + 1):
        assert (out / "images" / f"step-{number:02d}.png").stat().st_size > 1000
        assert f"Step {number} of {len(tour.steps)}" in page
    assert "{" not in re.sub(r"<style>.*?</style>", "", page, flags=re.S)  # every placeholder filled
    assert "L = (0.30, 0.51, 0.81)" in page and "RMSE 3." in page  # live numbers of step 1 (per-vertex RMSE 3.7)
    assert "http" not in page.split('<aside id="sources">')[0]  # offline: the only addresses are the Sources' links
    assert all(src.startswith("live/") for src in re.findall(r'<script src="([^"]+)"', page))  # the live page's own scripts, beside it
    assert "<script>" not in page  # and no inline script: without scripts the page is the static one
    assert "━" not in run.stderr  # piped: a plain line per step, no progress-bar characters
    pictures = {}
    for number in range(1, len(tour.steps) + 1):  # each step shows what it is about, not another step's picture
        pictures.setdefault((out / "images" / f"step-{number:02d}.png").read_bytes(), []).append(number)
    assert [numbers for numbers in pictures.values() if len(numbers) > 1] == []


def test_a_real_browser_decodes_every_image_of_the_page(chromium, exported):
    out, _ = exported
    page = (out / "index.html").read_text()
    (out / "check.html").write_text(page.replace("</body>", CHECK_SCRIPT + "</body>"))
    run = subprocess.run([chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=20000",
                          "--dump-dom", (out / "check.html").as_uri()], capture_output=True, text=True, timeout=120)
    found = re.search(r'<pre id="page-check">(.*?)</pre>', run.stdout)
    assert found, run.stderr[-2000:]
    result = json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    assert result["sections"] == page.count("<section")
    assert len(result["images"]) == page.count("<img")
    assert all(image["width"] > 100 and image["height"] > 100 for image in result["images"]), result["images"]
