#!/usr/bin/env python3
"""Loads the console's page in headless Chromium (Debian's) and checks it as a person would look at it,
through the DevTools protocol (python3-websockets): the sim time in #sim-time advances, the plots have
points; then saves a screenshot.

  page_check.py URL --screenshot FILE [--wait S] [--expect-plot-points N] [--uplink]
Exit 0 only if the page showed what it should; the reason otherwise. Chromium binds its DevTools port on
127.0.0.1 only and keeps its profile in a temporary folder.
"""
import argparse
import asyncio
import base64
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

import websockets


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Page:
    def __init__(self, ws):
        self.ws, self.next_id = ws, 0

    async def call(self, method, **params):
        self.next_id += 1
        my = self.next_id
        await self.ws.send(json.dumps({"id": my, "method": method, "params": params}))
        while True:
            m = json.loads(await asyncio.wait_for(self.ws.recv(), timeout=60))
            if m.get("id") == my:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m["result"]

    async def eval(self, expr):
        r = await self.call("Runtime.evaluate", expression=expr, returnByValue=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"{expr}: {r['exceptionDetails']}")
        return r["result"].get("value")


async def check(args, devtools_port):
    targets = json.loads(urllib.request.urlopen(f"http://127.0.0.1:{devtools_port}/json/list", timeout=10).read())
    page = next(t for t in targets if t["type"] == "page")
    async with websockets.connect(page["webSocketDebuggerUrl"], max_size=None) as ws:
        p = Page(ws)
        await p.call("Page.enable")
        await p.call("Emulation.setDeviceMetricsOverride", width=args.width, height=args.height, deviceScaleFactor=1,
                     mobile=False)
        await p.call("Page.navigate", url=args.url)
        await asyncio.sleep(args.wait / 2)
        t1 = await p.eval("document.getElementById('sim-time').textContent")
        await asyncio.sleep(args.wait / 2)
        t2 = await p.eval("document.getElementById('sim-time').textContent")
        link = await p.eval("document.getElementById('link').textContent")
        points = await p.eval("S.plots.map(q => q.chart.data.datasets[0].data.length)")
        labels = await p.eval("S.plots.map(q => q.chart.data.datasets[0].label)")
        print(f"#sim-time {t1} -> {t2}; link: {link}; plots {labels} with {points} points", flush=True)
        if args.expect_no_uplink:
            disabled = await p.eval("document.getElementById('uplink-send').disabled")
            result = await p.eval("document.getElementById('uplink-result').textContent")
            print(f"uplink button disabled: {disabled}; {result}", flush=True)
            if not disabled or "not allowed" not in result:
                raise SystemExit(f"this console's page offers an uplink: disabled {disabled}, {result!r}")
        if args.uplink is not None:
            # The form as a person fills it: TC_NOOP (the first command) in UPLINK seconds of sim time.
            await p.eval(f"document.getElementById('uplink-delay').value = '{args.uplink}';"
                         "document.getElementById('uplink-send').click()")
            state, result = "", ""
            for _ in range(100):
                await asyncio.sleep(0.2)
                result = await p.eval("document.getElementById('uplink-result').textContent")
                m = re.match(r"✓ sent #(\d+)", result)
                if result.startswith("✗"):
                    break
                if m:
                    state = await p.eval(f"[...S.tcs.values()].filter(r => r.seq === {m.group(1)}).map(r => r.state)"
                                         ".join()")
                    if state in ("ACK", "executed"):
                        break
            print(f"uplink: {result}; its state in the telecommand list: {state}", flush=True)
            if not result.startswith("✓") or state not in ("ACK", "executed"):
                raise SystemExit(f"the page's uplink was not acknowledged: {result!r}, state {state!r}")
        shot = await p.call("Page.captureScreenshot", format="png")
        with open(args.screenshot, "wb") as f:
            f.write(base64.b64decode(shot["data"]))
        if not args.recording:
            try:
                if not float(t2) > float(t1):
                    raise SystemExit(f"#sim-time did not advance: {t1} -> {t2}")
            except ValueError:
                raise SystemExit(f"#sim-time is not a number: {t1!r}, {t2!r}")
        if not points or min(points) < args.expect_plot_points:
            raise SystemExit(f"plots with {points} points: fewer than {args.expect_plot_points}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("url")
    ap.add_argument("--screenshot", required=True)
    ap.add_argument("--wait", type=float, default=6)
    ap.add_argument("--expect-plot-points", type=int, default=2)
    ap.add_argument("--width", type=int, default=1500)
    ap.add_argument("--height", type=int, default=1250)
    ap.add_argument("--uplink", type=float, help="send TC_NOOP from the form, due in this many sim seconds, and wait for its ACK")
    ap.add_argument("--expect-no-uplink", action="store_true", help="the console may not uplink: the form says so")
    ap.add_argument("--recording", action="store_true", help="a paused recording: the time need not advance")
    args = ap.parse_args()
    chromium = shutil.which("chromium")
    if not chromium:
        print("page_check: chromium is not installed (scripts/setup.sh installs it)", file=sys.stderr)
        sys.exit(1)
    port = free_port()
    profile = tempfile.mkdtemp(prefix="satsim-chromium-")
    proc = subprocess.Popen([chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
                             "--disable-background-networking", "--disable-extensions", "--disable-sync",
                             "--disable-component-update", "--metrics-recording-only", "--mute-audio",
                             f"--remote-debugging-port={port}", "--remote-debugging-address=127.0.0.1",
                             f"--user-data-dir={profile}", "about:blank"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.time() + 30
        while True:
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}/json/version", timeout=1).read()
                break
            except OSError:
                if time.time() > deadline or proc.poll() is not None:
                    raise SystemExit("chromium did not open its DevTools port within 30 s")
                time.sleep(0.2)
        asyncio.run(check(args, port))
    finally:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
        shutil.rmtree(profile, ignore_errors=True)


if __name__ == "__main__":
    main()
