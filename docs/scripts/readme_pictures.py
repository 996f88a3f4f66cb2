"""The README's pictures, made again from the current code: headless shots, the tour page's step 5
and its live canvas in headless Chromium, and the viewer's window (with its interface) under Xvfb.

    xvfb-run -a -s "-screen 0 1600x1000x24" .venv/bin/python docs/scripts/readme_pictures.py [OUT_DIR]

OUT_DIR defaults to docs/images. The bench's Pareto plot (`oim bench ... --out-dir`, minutes) and the
high-to-low picture (docs/scripts/high_to_low_speed.py's 100,000-face sphere) are made by their own
scripts. Each step prints what it wrote and how long it took.
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))


def oim(*args) -> None:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "oim", *map(str, args)], check=True, cwd=ROOT, stdout=subprocess.DEVNULL)
    print(f"oim {' '.join(map(str, args))}: {time.perf_counter() - start:.1f} s", file=sys.stderr)


def headless(out: Path) -> None:
    oim("shot", "--mode", "all", "--passes", "--out", out / "shot-all.png")  # also shot-all-passes.png
    oim("shot", "--passes", "--size", "360x360", "--out", out / "passes.gif")
    oim("shot", "--scene", "terrain", "--out", out / "terrain.png")
    with tempfile.TemporaryDirectory() as page:
        oim("tour", "--out-dir", page)
        shutil.copyfile(Path(page) / "images" / "step-05.png", out / "tour-step.png")


# Step 4 (L.N as six signed products) with the light moved to the left, after pass 5 of 6 and a pixel
# probed: what a student gets by dragging, the slider and a click.
LIVE_QUERY = "?step=4&light=-0.6,0.45,0.66&passes=5&probe=180,200"


def live_page(out: Path) -> None:
    """`oim tour --out-dir`'s page in headless Chromium (SwiftShader's WebGL2), cut to step 4's live
    box: the canvas, the slider, the plan and the probe table."""
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        print("chromium is not installed: live-page.png is not made", file=sys.stderr)
        return
    with tempfile.TemporaryDirectory() as folder:
        oim("tour", "--out-dir", folder)
        start = time.perf_counter()
        png = element_screenshot(chromium, (Path(folder) / "index.html").as_uri() + LIVE_QUERY, "#live-4",
                                 ready="document.querySelector('#live-4 pre.live-probe')?.textContent.length > 0")
    (out / "live-page.png").write_bytes(png)
    print(f"wrote {out / 'live-page.png'}: {time.perf_counter() - start:.1f} s", file=sys.stderr)


def element_screenshot(chromium: str, url: str, selector: str, ready: str, window=(1300, 1900), timeout_s: float = 120.0) -> bytes:
    """A PNG of one element of the page once `ready` (a script expression) holds, through the DevTools
    protocol on a pipe: Chromium's --screenshot draws a scrolled page blank, and cuts nothing."""
    commands, replies = os.pipe(), os.pipe()

    def descriptors():  # --remote-debugging-pipe: Chromium reads commands on fd 3 and replies on fd 4
        read, write = os.dup(commands[0]), os.dup(replies[1])  # copies first: either end may be fd 3 or 4 already
        os.dup2(read, 3)
        os.dup2(write, 4)

    browser = subprocess.Popen([chromium, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                                "--hide-scrollbars", f"--window-size={window[0]},{window[1]}", "--remote-debugging-pipe"],
                               preexec_fn=descriptors, close_fds=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(commands[0])
    os.close(replies[1])
    pending, sent = b"", 0

    def call(method: str, session: str | None = None, **params) -> dict:
        nonlocal pending, sent
        sent += 1
        message = {"id": sent, "method": method, "params": params} | ({"sessionId": session} if session else {})
        os.write(commands[1], json.dumps(message).encode() + b"\0")
        while True:
            while b"\0" not in pending:
                chunk = os.read(replies[0], 1 << 20)
                if not chunk:
                    raise RuntimeError(f"chromium closed the pipe during {method}")
                pending += chunk
            raw, pending = pending.split(b"\0", 1)
            reply = json.loads(raw)
            if reply.get("id") == sent:  # the rest are events
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply["result"]

    def evaluate(session: str, expression: str):
        return call("Runtime.evaluate", session, expression=expression, returnByValue=True)["result"].get("value")

    try:
        target = call("Target.createTarget", url=url)["targetId"]
        session = call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        deadline = time.perf_counter() + timeout_s
        while not evaluate(session, f"!!({ready})"):
            if time.perf_counter() > deadline:
                raise RuntimeError(f"{url}: not ready after {timeout_s:.0f} s ({ready})")
            time.sleep(0.25)
        time.sleep(0.5)  # the canvas's last draw reaches the screen
        x, y, width, height = evaluate(session, "(r => [r.left + scrollX, r.top + scrollY, r.width, r.height])"
                                                f"(document.querySelector({json.dumps(selector)}).getBoundingClientRect())")
        clip = {"x": x, "y": y, "width": width, "height": height, "scale": 1}
        return base64.b64decode(call("Page.captureScreenshot", session, format="png", clip=clip, captureBeyondViewport=True)["data"])
    finally:
        try:
            call("Browser.close")
        except (OSError, RuntimeError):
            pass
        browser.wait(timeout=30)
        os.close(commands[1])
        os.close(replies[0])


def window(out: Path) -> None:
    """The viewer as it opens (three panes, the pass strip, the menus), and the tour at step 5."""
    from viewer_driver import press, settle, through_transition

    from oim.compose import save_png
    from oim.tour.steps import load_tour
    from oim.viewer.app import Viewer

    viewer = Viewer(None, size=(1280, 720))
    try:
        settle(viewer)
        save_png(out / "viewer.png", viewer.screenshot_pixels(include_ui=True))
        print(f"wrote {out / 'viewer.png'}", file=sys.stderr)
    finally:
        viewer.close()
    viewer = Viewer(None, size=(1280, 720), tour=load_tour(None))
    try:
        settle(viewer)
        for _ in range(4):  # step 1 to step 5
            press(viewer, viewer.window.keys.RIGHT)
            through_transition(viewer)
        settle(viewer)
        save_png(out / "viewer-tour.png", viewer.screenshot_pixels(include_ui=True))
        print(f"wrote {out / 'viewer-tour.png'}", file=sys.stderr)
    finally:
        viewer.close()


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "images"
    target.mkdir(parents=True, exist_ok=True)
    headless(target)
    live_page(target)
    window(target)
