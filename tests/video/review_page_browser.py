#!/usr/bin/env python3
"""The review page's correction round trip, driven in headless Chromium.

Times two shipped videos with `stemcut time --review`, opens the page in
Debian's chromium over the DevTools protocol (on a pipe: no port, no network),
and acts as an engineer does, with real input events: types initials, steps
frames with the arrow keys, presses 2 to set the pierce at the frame on
screen, goes to the next video, marks its detach as not having happened
(Shift+3), and clicks Export. The CSV the browser downloads is checked
against what the page showed, then fed back to `stemcut time --corrections`,
whose JSON must carry the set events (and the detected times beside them).
Also: exporting before initials are typed downloads nothing and says why.

With --split, the same round trip on one recording of two laser cycles
(rendered with `stemcut synth video`, joined with ffmpeg) timed with
--split-trials: the page lists its trials as recording.mp4#1 and #2, and the
exported CSV, read back with --split-trials, corrects those trials.

usage: review_page_browser.py STEMCUT VIDEO_DIR WORK_DIR [--split]
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import time

CHROMIUM = "/usr/bin/chromium"


def fail(message):
    print("FAIL: " + message)
    sys.exit(1)


class DevTools:
    """A DevTools protocol client over chromium's --remote-debugging-pipe."""

    def __init__(self, profile):
        self.to_browser_r, self.to_browser_w = os.pipe()
        self.from_browser_r, self.from_browser_w = os.pipe()
        args = [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                "--disable-extensions", "--disable-sync", "--no-first-run", "--no-default-browser-check",
                "--disable-component-update", "--mute-audio", "--window-size=1400,1000",
                "--user-data-dir=" + profile, "--remote-debugging-pipe", "about:blank"]
        # chromium reads commands on fd 3 and writes on fd 4.
        shell = 'exec "$@" 3<&%d 4>&%d' % (self.to_browser_r, self.from_browser_w)
        self.proc = subprocess.Popen(["/bin/sh", "-c", shell, "sh"] + args,
                                     pass_fds=(self.to_browser_r, self.from_browser_w),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(self.to_browser_r)
        os.close(self.from_browser_w)
        self.buffer = b""
        self.next_id = 0
        self.events = []
        self.session = None

    def close(self):
        try:
            self.call("Browser.close", browser=True)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()

    def _read_message(self, deadline):
        while b"\0" not in self.buffer:
            if time.time() > deadline:
                fail("chromium did not answer in time")
            chunk = os.read(self.from_browser_r, 1 << 16)
            if not chunk:
                fail("chromium closed the DevTools pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method, browser=False, timeout=20, **params):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params}
        if self.session and not browser:
            message["sessionId"] = self.session
        os.write(self.to_browser_w, json.dumps(message).encode() + b"\0")
        deadline = time.time() + timeout
        while True:
            reply = self._read_message(deadline)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    fail("%s: %s" % (method, reply["error"]))
                return reply.get("result", {})
            self.events.append(reply)

    def wait_event(self, method, predicate=lambda p: True, timeout=20):
        deadline = time.time() + timeout
        while True:
            for i, e in enumerate(self.events):
                if e.get("method") == method and predicate(e.get("params", {})):
                    return self.events.pop(i)["params"]
            self.events.append(self._read_message(deadline))

    def open_page(self, path, width, height):
        """Attach to the browser's page, lay it out at width x height CSS
        pixels (scale 1) and load the file at `path`."""
        targets = self.call("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        self.session = self.call("Target.attachToTarget", targetId=page["targetId"], flatten=True)["sessionId"]
        self.call("Emulation.setDeviceMetricsOverride", width=width, height=height, deviceScaleFactor=1,
                  mobile=False)
        self.call("Page.enable")
        self.call("Page.navigate", url="file://" + os.path.abspath(path))
        self.wait_event("Page.loadEventFired")

    def evaluate(self, expression):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        if "exceptionDetails" in result:
            fail("page script error: %s" % result["exceptionDetails"])
        return result["result"].get("value")

    # Real input events, as a person's mouse and keyboard make them.
    def click(self, selector):
        box = self.evaluate("(() => { const r = document.querySelector(%s).getBoundingClientRect();"
                            " return [r.x + r.width / 2, r.y + r.height / 2]; })()" % json.dumps(selector))
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", type=kind, x=box[0], y=box[1], button="left", clickCount=1)

    def key(self, key, code, vk, text="", shift=False):
        modifiers = 8 if shift else 0
        down = {"type": "keyDown" if text else "rawKeyDown", "key": key, "code": code,
                "windowsVirtualKeyCode": vk, "modifiers": modifiers}
        if text:
            down["text"] = text
        self.call("Input.dispatchKeyEvent", **down)
        self.call("Input.dispatchKeyEvent", type="keyUp", key=key, code=code, windowsVirtualKeyCode=vk,
                  modifiers=modifiers)

    def type_text(self, text):
        for ch in text:
            self.key(ch, "Key" + ch.upper(), ord(ch.upper()), text=ch)


def name_of(v):
    """The name a result goes by on the page and in the CSV."""
    return v["path"] + ("#%d" % v["trial"]["index"] if "trial" in v else "")


def split_recording(run, work):
    """recording.mp4: two 5 s laser cycles, a pierce and a cut."""
    for k, extra in enumerate((["--pierce-time", "0.45"], ["--pierce-time", "0.5", "--cut-time", "0.9"])):
        r = run("synth", "video", "clip%d.mp4" % k, "--duration", "5", "--fps", "30", "--seed", str(21 + k),
                "--laser-on", "1.2", *extra)
        if r.returncode != 0:
            fail("synth: " + r.stderr)
    open(os.path.join(work, "list.txt"), "w").write("file 'clip0.mp4'\nfile 'clip1.mp4'\n")
    r = subprocess.run(["ffmpeg", "-nostdin", "-loglevel", "error", "-f", "concat", "-safe", "0", "-i", "list.txt",
                        "-c", "copy", "recording.mp4"], cwd=work, capture_output=True, text=True)
    if r.returncode != 0:
        fail("ffmpeg concat: " + r.stderr)


def main():
    split = sys.argv[4:] == ["--split"]
    if len(sys.argv) != 4 and not split:
        fail("usage: review_page_browser.py STEMCUT VIDEO_DIR WORK_DIR [--split]")
    stemcut, video_dir, work = (os.path.abspath(a) for a in sys.argv[1:4])
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    run = lambda *args: subprocess.run([stemcut, *args], cwd=work, capture_output=True, text=True)
    if split:
        split_recording(run, work)
        inputs, mode = ["recording.mp4"], ["--split-trials"]
        videos = ["recording.mp4#1", "recording.mp4#2"]
    else:
        videos = ["trial01_pierce_30fps.mp4", "trial03_cut_120fps.mp4"]
        inputs, mode = videos, []
        for v in videos:
            shutil.copy(os.path.join(video_dir, v), work)
    timed = run("time", *inputs, *mode, "--no-cache", "--review", "review", "-o", "detected.json")
    if timed.returncode != 0:
        fail("stemcut time --review: %s" % timed.stderr)
    detected = {name_of(v): v for v in json.load(open(os.path.join(work, "detected.json")))["videos"]}
    page = os.path.join(work, "review", "index.html")
    downloads = os.path.join(work, "downloads")
    os.makedirs(downloads)

    chrome = DevTools(os.path.join(work, "profile"))
    try:
        targets = chrome.call("Target.getTargets")["targetInfos"]
        page_target = next(t for t in targets if t["type"] == "page")
        chrome.session = chrome.call("Target.attachToTarget", targetId=page_target["targetId"],
                                     flatten=True)["sessionId"]
        chrome.call("Browser.setDownloadBehavior", browser=True, behavior="allow", downloadPath=downloads,
                    eventsEnabled=True)
        chrome.call("Page.enable")
        chrome.call("Runtime.enable")
        chrome.call("Page.navigate", url="file://" + os.path.abspath(page))
        chrome.wait_event("Page.loadEventFired")
        errors = [e for e in chrome.events if e.get("method") == "Runtime.exceptionThrown"]
        if errors:
            fail("the page threw: %s" % errors[0]["params"])

        # The page lists both videos with the detected times.
        rows = chrome.evaluate("[...document.querySelectorAll('#videoRows tr')].map(r => r.cells[0].textContent)")
        if rows != videos:
            fail("video list %r, expected %r" % (rows, videos))

        # Set the pierce of the first video by hand: three frames after its laser_on.
        chrome.click("#frame")
        for _ in range(3):
            chrome.key("ArrowRight", "ArrowRight", 39)
        shown_frame = int(chrome.evaluate("document.getElementById('frameLabel').dataset.frame"))
        shown_time = float(chrome.evaluate("document.getElementById('frameLabel').dataset.time"))
        laser_on = detected[videos[0]]["events"]["laser_on"]
        if shown_frame != laser_on["frame"] + 3:
            fail("after three steps the page shows frame %d, expected %d" % (shown_frame, laser_on["frame"] + 3))
        chrome.key("2", "Digit2", 50, text="2")

        # Exporting without initials downloads nothing and says what is missing.
        chrome.click("#export")
        status = chrome.evaluate("document.getElementById('status').textContent")
        if "who" not in status:
            fail("export without initials: status %r does not ask for who" % status)
        time.sleep(0.5)
        if os.listdir(downloads):
            fail("export without initials downloaded %s" % os.listdir(downloads))

        # The second video: its detach did not happen (Shift+3).
        chrome.key("PageDown", "PageDown", 34)
        name = chrome.evaluate("document.getElementById('videoName').textContent")
        if name != videos[1]:
            fail("PageDown shows %r, expected %r" % (name, videos[1]))
        chrome.key("#", "Digit3", 51, text="#", shift=True)

        chrome.click("#who")
        chrome.type_text("qa")
        chrome.key("Escape", "Escape", 27)
        chrome.click("#export")
        chrome.wait_event("Browser.downloadProgress", lambda p: p.get("state") == "completed")
        screenshot = chrome.call("Page.captureScreenshot", format="png")["data"]
        open(os.path.join(work, "review.png"), "wb").write(__import__("base64").b64decode(screenshot))
    finally:
        chrome.close()

    exported = os.path.join(downloads, "corrections.csv")
    if not os.path.exists(exported):
        fail("no corrections.csv among the downloads: %s" % os.listdir(downloads))
    rows = list(csv.DictReader(open(exported, newline="")))
    if [r["video"] + " " + r["event"] for r in rows] != [videos[0] + " pierce", videos[1] + " detach"]:
        fail("exported rows %r" % rows)
    pierce, detach = rows
    if float(pierce["time_s"]) != shown_time:
        fail("exported pierce time %s, the page showed %r" % (pierce["time_s"], shown_time))
    if detach["time_s"] != "none":
        fail("exported detach time %r, expected none" % detach["time_s"])
    for r in rows:
        if r["who"] != "qa" or not r["why"].strip():
            fail("row without who/why: %r" % r)

    # The exported file is what stemcut time takes.
    corrected = run("time", *inputs, *mode, "--no-cache", "--corrections", exported, "-o", "corrected.json")
    if corrected.returncode != 0:
        fail("stemcut time --corrections on the exported CSV: %s" % corrected.stderr)
    out = {name_of(v): v for v in json.load(open(os.path.join(work, "corrected.json")))["videos"]}
    p = out[videos[0]]
    if p["events"]["pierce"]["time_s"] != shown_time:
        fail("corrected pierce %r, expected %r" % (p["events"]["pierce"]["time_s"], shown_time))
    if p["corrections"]["pierce"]["detected_time_s"] != detected[videos[0]]["events"]["pierce"]["time_s"]:
        fail("the detected pierce time is not kept beside the correction: %r" % p["corrections"])
    if abs(p["pierce_time_s"] - (shown_time - laser_on["time_s"])) > 1e-9:
        fail("pierce_time_s %r does not follow the correction" % p["pierce_time_s"])
    c = out[videos[1]]
    if c["events"]["detach"] is not None or c["cut_time_s"] is not None:
        fail("the cut video's detach is still %r" % c["events"]["detach"])
    if c["corrections"]["detach"]["who"] != "qa":
        fail("correction of detach: %r" % c["corrections"])
    print("PASS: review page round trip%s: pierce set at frame %d (%.6f s) and a detach marked none, exported, "
          "read back by stemcut time --corrections" % (" of a split recording" if split else "", shown_frame,
                                                       shown_time))


if __name__ == "__main__":
    main()
