#!/usr/bin/env python3
"""The report's first screen answers the question, as a person sees it.

    first_screen.py REPORT.html SCREENSHOT.png

Opens the report in headless Chromium at a laptop's viewport (1280 x 800,
over the DevTools pipe) and checks, from the laid-out page:
  - the Summary block lies wholly within the first viewport, with the
    optimum D* (and its 95% interval, or the reason there is none), the lens
    distance, the laser on-time limit and the count of what to look at;
  - it comes before anything else of substance (only the title above it);
  - the first screen is not blank.
The screenshot of the first viewport is kept at SCREENSHOT.png.
"""
import base64
import os
import re
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "video"))
from review_page_browser import DevTools, fail  # noqa: E402  (the shared DevTools client)

WIDTH, HEIGHT = 1280, 800


def main():
    if len(sys.argv) != 3:
        fail("usage: first_screen.py REPORT.html SCREENSHOT.png")
    report, shot = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    profile = tempfile.mkdtemp(prefix="first_screen_")
    chrome = DevTools(profile)
    try:
        chrome.open_page(report, WIDTH, HEIGHT)
        layout = chrome.evaluate("""(() => {
          const h = [...document.querySelectorAll('h2')].find(e => e.textContent.trim() === 'Summary');
          if (!h) return null;
          let end = h.nextElementSibling;
          const parts = [h];
          while (end && end.tagName !== 'H2') { parts.push(end); end = end.nextElementSibling; }
          const bottom = Math.max(...parts.map(e => e.getBoundingClientRect().bottom));
          const before = [];
          for (let e = h.previousElementSibling; e; e = e.previousElementSibling) before.push(e.tagName);
          return {top: h.getBoundingClientRect().top, bottom: bottom,
                  text: parts.map(e => e.innerText).join('\\n'), before: before,
                  viewport: [window.innerWidth, window.innerHeight],
                  scrollWidth: document.documentElement.scrollWidth};
        })()""")
        if layout is None:
            fail("the report has no Summary heading")
        if layout["viewport"] != [WIDTH, HEIGHT]:
            fail("viewport %r" % layout["viewport"])
        if layout["bottom"] > HEIGHT:
            fail("the Summary block ends at %.0f px, below the first %d px" % (layout["bottom"], HEIGHT))
        if layout["scrollWidth"] > WIDTH:
            fail("the page is %d px wide: it scrolls sideways at %d px" % (layout["scrollWidth"], WIDTH))
        if any(tag not in ("H1", "P", "STYLE", "SCRIPT") for tag in layout["before"]):
            fail("before the Summary: %r" % layout["before"])
        text = layout["text"]
        for what, pattern in [("the optimum", r"D\*"),
                              ("the peak pierce constant, or no optimum", r"C\*|none"),
                              ("its interval or why there is none", r"95%|no optimum|not reported|undetermined"),
                              ("the lens distance", r"lens distance\s+[0-9.]+ mm"),
                              ("the on-time limit", r"on-time limit\s+[0-9.]+ s"),
                              ("what to look at", r"data flags?")]:
            if not re.search(pattern, text):
                fail("the Summary does not show %s (/%s/):\n%s" % (what, pattern, text))
        png = base64.b64decode(chrome.call("Page.captureScreenshot", format="png")["data"])
    finally:
        chrome.close()
        shutil.rmtree(profile, ignore_errors=True)
    os.makedirs(os.path.dirname(shot), exist_ok=True)
    with open(shot, "wb") as f:
        f.write(png)
    # Size from the PNG header; not blank: the compressed size of a white page
    # of this size is a few KB.
    width, height = int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")
    if (width, height) != (WIDTH, HEIGHT):
        fail("screenshot is %dx%d" % (width, height))
    if len(png) < 20000:
        fail("the first screen is nearly blank (%d bytes of PNG)" % len(png))
    print("ok: %s: the Summary ends at %.0f px of %d; screenshot %s (%d bytes)"
          % (os.path.basename(os.path.dirname(report)), layout["bottom"], HEIGHT, shot, len(png)))


if __name__ == "__main__":
    main()
