#!/usr/bin/env python3
"""The annotation page (`torsobench annotate --html`) in headless Chromium, driven as a user
would: real mouse events through the DevTools protocol (over a pipe: nothing but the standard
library). It picks three frames other than the automatic ones by clicking the curve and the pick
buttons, paints one stroke into a mask, saves, and checks that the downloaded files are what was
done and that `torsobench inspect` accepts the patient with them in place.

Usage: test_annotate_page.py --cli build/apps/torsobench --work DIR
Exit 0 pass, 1 fail, 77 skip (no chromium here)."""

import argparse
import base64
import json
import os
import select
import shutil
import struct
import subprocess
import sys
import time
import zlib

PATIENT = "CI_001"
HALF_WIDTH = 3
BRUSH = 12  # the page's default brush radius (px)


def fail(message):
    print("FAIL: " + message, file=sys.stderr)
    sys.exit(1)


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        fail(" ".join(cmd) + f" exited {r.returncode}:\n{r.stdout}")
    return r.stdout


def read_grey_png(path):
    """An 8-bit greyscale PNG's pixels, all five row filters handled."""
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        fail(f"{path}: not a PNG")
    pos, idat, width = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            if depth != 8 or colour != 0:
                fail(f"{path}: bit depth {depth}, colour type {colour}; want 8-bit grey")
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, out, prev = zlib.decompress(idat), bytearray(), bytearray(width)
    for y in range(height):
        f, row = raw[y * (width + 1)], bytearray(raw[y * (width + 1) + 1:(y + 1) * (width + 1)])
        for x in range(width):
            a, b = (row[x - 1] if x else 0), prev[x]
            c = prev[x - 1] if x else 0
            if f == 1:
                row[x] = (row[x] + a) & 255
            elif f == 2:
                row[x] = (row[x] + b) & 255
            elif f == 3:
                row[x] = (row[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                row[x] = (row[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += row
        prev = row
    return width, height, bytes(out)


class Chromium:
    """CDP over --remote-debugging-pipe: JSON messages, NUL-terminated, on fds 3 and 4."""

    def __init__(self, profile):
        to_browser_r, self.to_browser = os.pipe()
        self.from_browser, from_browser_w = os.pipe()

        def fds():
            a, b = os.dup(to_browser_r), os.dup(from_browser_w)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen(
            ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe",
             "--user-data-dir=" + profile, "--window-size=1200,1400", "about:blank"],
            preexec_fn=fds, close_fds=False, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_browser_r)
        os.close(from_browser_w)
        self.buffer, self.next_id, self.events, self.session = b"", 0, [], None

    def _wait(self, predicate, timeout):
        for m in self.events:
            if predicate(m):
                self.events.remove(m)
                return m
        end = time.time() + timeout
        while time.time() < end:
            while b"\0" in self.buffer:
                raw, self.buffer = self.buffer.split(b"\0", 1)
                m = json.loads(raw)
                if predicate(m):
                    return m
                self.events.append(m)
            ready, _, _ = select.select([self.from_browser], [], [], 0.2)
            if ready:
                chunk = os.read(self.from_browser, 1 << 20)
                if not chunk:
                    fail("chromium exited")
                self.buffer += chunk
        fail(f"no answer from chromium within {timeout} s")

    def send(self, method, params=None, browser=False, timeout=60):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if self.session and not browser:
            message["sessionId"] = self.session
        os.write(self.to_browser, json.dumps(message).encode() + b"\0")
        answer = self._wait(lambda m: m.get("id") == self.next_id, timeout)
        if "error" in answer:
            fail(f"{method}: {answer['error']}")
        return answer.get("result", {})

    def event(self, method, timeout=60, where=lambda p: True):
        return self._wait(lambda m: m.get("method") == method and where(m["params"]), timeout)

    def js(self, expression):
        r = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                           "awaitPromise": True})
        if "exceptionDetails" in r:
            fail(f"{expression}: {r['exceptionDetails']}")
        return r["result"].get("value")

    def mouse(self, kind, x, y, buttons=0):
        self.send("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": "left",
                                               "buttons": buttons, "clickCount": 1})

    def click(self, x, y):
        self.mouse("mouseMoved", x, y)
        self.mouse("mousePressed", x, y, 1)
        self.mouse("mouseReleased", x, y)

    def click_element(self, selector):
        r = self.js(f"(() => {{ const e = document.querySelector({json.dumps(selector)});"
                    "e.scrollIntoView({block: 'center'}); const r = e.getBoundingClientRect();"
                    "return [r.left + r.width / 2, r.top + r.height / 2]; })()")
        self.click(*r)

    def close(self):
        self.proc.kill()
        self.proc.wait()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    if not shutil.which("chromium"):
        print("SKIP: no chromium (Debian's chromium; scripts/install-deps.sh installs it)")
        return 77
    work = os.path.abspath(args.work)
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    dataset, downloads = os.path.join(work, "dataset"), os.path.join(work, "downloads")
    os.makedirs(downloads)
    run([args.cli, "synth", "--preset", "ci", "--patients", "1", "--out", dataset])
    patient_dir = os.path.join(dataset, PATIENT)
    shutil.rmtree(os.path.join(patient_dir, "annotations"))
    run([args.cli, "annotate", "--dataset", dataset, "--patient", PATIENT, "--html",
         "--interval-half-width", str(HALF_WIDTH)])
    masks_dir = os.path.join(patient_dir, "annotations", "masks")
    before = {n: read_grey_png(os.path.join(masks_dir, n + ".png"))
              for n in ("wPC_F", "rPC_F", "rPC_R", "rPC_L")}
    page = os.path.join(patient_dir, "annotations", "review", "annotate.html")

    browser = Chromium(os.path.join(work, "profile"))
    try:
        targets = browser.send("Target.getTargets")["targetInfos"]
        target = next(t for t in targets if t["type"] == "page")
        browser.send("Browser.setDownloadBehavior",
                     {"behavior": "allow", "downloadPath": downloads, "eventsEnabled": True,
                      "browserContextId": target["browserContextId"]})
        browser.session = browser.send("Target.attachToTarget", {"targetId": target["targetId"],
                                                                 "flatten": True})["sessionId"]
        browser.send("Page.enable")
        browser.send("Page.navigate", {"url": "file://" + page})
        browser.event("Page.loadEventFired", timeout=120)
        end = time.time() + 60
        while not browser.js("window.tbPage && window.tbPage.ready"):
            if time.time() > end:
                fail("the page never became ready: " + str(browser.js(
                    "document.getElementById('status').textContent")))
            time.sleep(0.2)

        automatic = browser.js("window.tbPage.state.picks.slice()")
        index = [browser.js(f"window.tbPage.indexOf({i})") for i in automatic]
        wanted_index = [index[0] + 2, index[1] - 3, index[2] + 1]
        wanted = [browser.js(f"tbPage.frameId({i})") for i in wanted_index]
        for v, (name, i) in enumerate(zip(("left", "frontal", "right"), wanted_index)):
            # A click on the curve at the frame's x shows that frame; the button picks it.
            x, y = browser.js(f"(() => {{ const c = document.getElementById('curve');"
                              f"c.scrollIntoView({{block: 'center'}});"
                              f"const r = c.getBoundingClientRect();"
                              f"return [r.left + tbPage.frameX({i}) * r.width / c.width,"
                              f"r.top + r.height / 2]; }})()")
            browser.click(x, y)
            shown = browser.js("tbPage.state.current")
            if shown != i:
                fail(f"a click on the curve at frame {i} showed frame {shown}")
            browser.click_element(f"#pick-{name}")
        picks = browser.js("tbPage.state.picks.slice()")
        if picks != wanted:
            fail(f"the picks are {picks} after clicking {wanted}")

        # One paint stroke into rPC_F, in mask pixels, turned into the canvas's client pixels.
        browser.click_element("input[name=maskname][value=rPC_F]")
        if browser.js("tbPage.state.mask") != "rPC_F":
            fail("clicking rPC_F did not select it")
        path = [(30, 30), (120, 36), (210, 44), (210, 110)]
        left, top, scale_x, scale_y = browser.js(
            "(() => { const c = document.getElementById('mask'); c.scrollIntoView({block: 'center'});"
            "const r = c.getBoundingClientRect(); return [r.left, r.top, r.width / c.width,"
            "r.height / c.height]; })()")
        client = [(left + (px + 0.5) * scale_x, top + (py + 0.5) * scale_y) for px, py in path]
        browser.mouse("mouseMoved", *client[0])
        browser.mouse("mousePressed", *client[0], 1)
        for a, b in zip(client, client[1:]):
            for s in range(1, 9):
                browser.mouse("mouseMoved", a[0] + (b[0] - a[0]) * s / 8,
                              a[1] + (b[1] - a[1]) * s / 8, 1)
        browser.mouse("mouseReleased", *client[-1])

        browser.click_element("#save")
        done = set()
        while len(done) < 5:
            p = browser.event("Browser.downloadProgress", timeout=60,
                              where=lambda p: p["state"] in ("completed", "canceled"))["params"]
            if p["state"] != "completed":
                fail("a download was cancelled")
            done.add(p["guid"])
        shot = browser.send("Page.captureScreenshot", {"format": "png"})
        with open(os.path.join(work, "page.png"), "wb") as f:
            f.write(base64.b64decode(shot["data"]))
    finally:
        browser.close()

    saved = sorted(os.listdir(downloads))
    expected = sorted(["poses.yaml", "wPC_F.png", "rPC_F.png", "rPC_R.png", "rPC_L.png"])
    if saved != expected:
        fail(f"downloaded {saved}, expected {expected}")
    yaml = open(os.path.join(downloads, "poses.yaml")).read()
    for name, pick in zip(("left", "frontal", "right"), wanted):
        if f"  {name}: {pick}\n" not in yaml or \
                f"  {name}: [{pick - HALF_WIDTH}, {pick + HALF_WIDTH}]\n" not in yaml:
            fail(f"poses.yaml does not pick {name} {pick} with its interval:\n{yaml}")

    def near_path(x, y, margin):
        for (x0, y0), (x1, y1) in zip(path, path[1:]):
            dx, dy = x1 - x0, y1 - y0
            t = max(0.0, min(1.0, ((x - x0) * dx + (y - y0) * dy) / float(dx * dx + dy * dy)))
            if (x - x0 - t * dx) ** 2 + (y - y0 - t * dy) ** 2 <= margin * margin:
                return True
        return False

    for name, (w, h, old) in before.items():
        w2, h2, new = read_grey_png(os.path.join(downloads, name + ".png"))
        if (w2, h2) != (w, h):
            fail(f"{name}: saved {w2}x{h2}, was {w}x{h}")
        if set(new) - {0, 255}:
            fail(f"{name}: values other than 0 and 255")
        changed = [(k % w, k // w) for k in range(w * h) if new[k] != old[k]]
        if name != "rPC_F":
            if changed:
                fail(f"{name}: {len(changed)} pixels changed without a stroke")
            continue
        # Within the brush of the path every pixel is painted; beyond it (+1 px for the
        # half-pixel of the events' coordinates) nothing changed. The stroke must change
        # pixels (it crosses background), else the check proves nothing.
        far = [p for p in changed if not near_path(p[0], p[1], BRUSH + 1.5)]
        if far:
            fail(f"rPC_F: {len(far)} pixels changed away from the stroke, e.g. {far[:3]}")
        unpainted = [(x, y) for y in range(h) for x in range(0, 260)
                     if y < 140 and near_path(x, y, BRUSH - 1.5) and new[y * w + x] != 255]
        if unpainted:
            fail(f"rPC_F: {len(unpainted)} pixels under the stroke not painted, e.g. {unpainted[:3]}")
        if len(changed) < 2000:
            fail(f"rPC_F: the stroke changed only {len(changed)} pixels")
        print(f"rPC_F: the stroke painted {len(changed)} pixels")

    annotations = os.path.join(patient_dir, "annotations")
    shutil.copy(os.path.join(downloads, "poses.yaml"), annotations)
    for name in before:
        shutil.copy(os.path.join(downloads, name + ".png"), masks_dir)
    print(run([args.cli, "inspect", "--dataset", dataset]).strip().splitlines()[-1])
    print(f"picked {wanted} (automatic {automatic}); saved {len(saved)} files; inspect accepts them")
    return 0


if __name__ == "__main__":
    sys.exit(main())
