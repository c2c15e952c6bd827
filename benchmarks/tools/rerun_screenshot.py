"""Screenshot of the Rerun view for the README (optional tooling, not part of the tests).

    .venv/bin/python -m nlhinf bench two_link --out results
    .venv/bin/python -m nlhinf view results --scenario two_link --seed 0 --save /tmp/view.rrd
    .venv/bin/rerun --serve-web --web-viewer-port 9090 --port 9876 /tmp/view.rrd &
    python benchmarks/tools/rerun_screenshot.py docs/figures/rerun-two-link.png

Needs Debian's chromium and the `playwright` Python package (driving the
system browser; no browser download). Rerun's web viewer renders with the
software rasterizer (SwiftShader) in headless Chromium.
"""

import sys

from playwright.sync_api import sync_playwright

URL = "http://127.0.0.1:9090/?url=rerun%2Bhttp%3A%2F%2Flocalhost%3A9876%2Fproxy"
ARGS = [
    "--no-sandbox",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--ignore-gpu-blocklist",
    "--disable-quic",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

if __name__ == "__main__":
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        page = browser.new_page(viewport={"width": 1600, "height": 1000})
        page.goto(URL)
        page.wait_for_timeout(45000)  # the wasm viewer loads and lays out the recording
        page.screenshot(path=sys.argv[1])
        browser.close()
