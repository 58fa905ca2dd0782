"""``tvo web`` in a real headless Chromium (Debian's ``chromium``): the page shows the console,
with the map, the lunch closure and the route drawn in the map's own colours. Skips cleanly when
no browser is installed."""

from __future__ import annotations

import asyncio
import base64
import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

import numpy as np
import pytest
from PIL import Image

from tvo_tui import palette as P

from .helpers import ROOT

BROWSER = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = pytest.mark.skipif(BROWSER is None, reason="no chromium installed (apt install chromium)")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for(url: str, seconds: float = 20) -> None:
    deadline = time.monotonic() + seconds
    while True:
        try:
            urllib.request.urlopen(url, timeout=1).read()
            return
        except OSError:
            if time.monotonic() > deadline:
                raise
            time.sleep(0.1)


def colour_share(png: bytes, hex_colour: str, tolerance: int = 12) -> float:
    """How much of the screenshot is (near) ``hex_colour``."""
    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)
    target = np.array([int(hex_colour[i : i + 2], 16) for i in (1, 3, 5)])
    return float((np.abs(pixels - target).max(axis=2) <= tolerance).mean())


async def screenshots(url: str, debug_port: int, seconds: float):
    """Load ``url`` in headless Chromium and yield a screenshot (PNG bytes) about every second."""
    import aiohttp

    profile = tempfile.mkdtemp()
    browser = subprocess.Popen(
        [BROWSER, "--headless=new", "--no-sandbox", "--disable-gpu", f"--remote-debugging-port={debug_port}",
         f"--user-data-dir={profile}", "--window-size=1400,900", "about:blank"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
    )  # fmt: skip
    try:
        wait_for(f"http://127.0.0.1:{debug_port}/json/version")
        targets = json.load(urllib.request.urlopen(f"http://127.0.0.1:{debug_port}/json"))
        page = next(t for t in targets if t["type"] == "page")
        async with aiohttp.ClientSession() as session:
            async with session.ws_connect(page["webSocketDebuggerUrl"], max_msg_size=0) as ws:
                ids = iter(range(1, 10_000))

                async def call(method: str, **params):
                    ident = next(ids)
                    await ws.send_json({"id": ident, "method": method, "params": params})
                    while True:
                        message = await ws.receive_json()
                        if message.get("id") == ident:
                            return message.get("result", {})

                await call("Page.navigate", url=url)
                deadline = time.monotonic() + seconds
                while time.monotonic() < deadline:
                    await asyncio.sleep(1)
                    shot = await call("Page.captureScreenshot", format="png")
                    yield base64.b64decode(shot["data"])
    finally:
        os.killpg(browser.pid, signal.SIGKILL)
        browser.wait(timeout=60)
        shutil.rmtree(profile, ignore_errors=True)


async def test_the_console_in_a_browser_draws_the_map_the_closure_and_the_route():
    port = free_port()
    server = subprocess.Popen(
        [sys.executable, "-m", "tvo_tui.launcher", "web", "--port", str(port), "--at", "2026-12-14T12:00"],
        cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, start_new_session=True,
    )  # fmt: skip
    try:
        wait_for(f"http://127.0.0.1:{port}/")
        shares: dict[str, float] = {}
        async for png in screenshots(f"http://127.0.0.1:{port}/", free_port(), seconds=40):
            shares = {name: colour_share(png, P.HEX[code]) for name, code in
                      (("free", P.FREE), ("wall", P.WALL), ("route", P.PATH), ("closed", P.ACTIVE))}  # fmt: skip
            if shares["route"] > 0.003 and shares["free"] > 0.1:
                break
        assert shares["free"] > 0.1, f"the map's free space is on the page: {shares}"
        assert shares["route"] > 0.003, f"the purple route is drawn: {shares}"
        assert shares["closed"] > 0.0003, f"the lunch closure is drawn red (closed at 12:00): {shares}"
    finally:
        os.killpg(server.pid, signal.SIGTERM)
        try:
            server.wait(timeout=60)
        except subprocess.TimeoutExpired:
            os.killpg(server.pid, signal.SIGKILL)


def test_tvo_web_refuses_a_bad_port():
    out = subprocess.run(
        [sys.executable, "-m", "tvo_tui.launcher", "web", "--port", "70000"], capture_output=True, text=True, timeout=60
    )
    assert out.returncode == 2 and "--port 70000" in out.stderr and "Traceback" not in out.stderr


@pytest.mark.parametrize("content", [None, "version: 1\ntimezone: UTC\nplaces:\n  a: [1, 2]\n  - id: x\n"])
def test_tvo_web_says_what_is_wrong_with_its_file_before_serving_a_page(tmp_path, content):
    path = tmp_path / "site.yaml"
    if content is not None:
        path.write_text(content)
    out = subprocess.run(
        [sys.executable, "-m", "tvo_tui.launcher", "web", str(path), "--port", "1"],
        capture_output=True,
        text=True,
        timeout=120,  # a hang-stopper: a served page would never return
    )
    said = "file not found" if content is None else "YAML does not parse"
    assert out.returncode == 2 and str(path) in out.stderr and said in out.stderr and "Traceback" not in out.stderr
