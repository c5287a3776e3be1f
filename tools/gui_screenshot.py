"""The README's screenshot of `scenefam gui`: serve a landscape, place Fig 7's route by typing
it, show the route's trough with quiver arrows, run the agent to its end at 20 and at 10 px
(the runs table holds both, the map both paths), save the page.

Run: .venv/bin/python tools/gui_screenshot.py runs/reproduce/cache/lab_corridor.h5 docs/figures/gui.png
"""

from __future__ import annotations

import shutil
import socket
import sys
import time

ROUTE = "6,8; 10,12; 14,18; 17,24; 22,28; 28,30; 33,34; 37,40"
_TEXT = (
    "e => [...(e.shadowRoot || e).children].filter(c => !['STYLE', 'LINK'].includes(c.tagName))"
    ".map(c => c.innerText).join(' ')"
)


def main() -> None:
    from playwright.sync_api import sync_playwright

    from sim.gui import serve

    landscape, out = sys.argv[1], sys.argv[2]
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = serve([landscape], port=port, threaded=True)
    time.sleep(2)
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=shutil.which("chromium"), args=["--no-sandbox"])
            page = browser.new_page(viewport={"width": 1500, "height": 1150})
            page.goto(f"http://127.0.0.1:{port}/")
            page.wait_for_selector(".run-status", timeout=60000)
            field = page.locator(".w-route input")
            field.fill(ROUTE)
            field.press("Enter")
            time.sleep(1)
            page.get_by_label("analysis", exact=True).select_option("route trough and quiver")
            previous = ""
            for resolution in ("20", "10"):
                n = page.locator(".w-resolution input")
                n.fill(resolution)
                n.press("Enter")
                time.sleep(1)
                page.locator(".btn-run button").click()
                deadline = time.monotonic() + 300
                while not (status := page.locator(".run-status").evaluate(_TEXT)).startswith("finished") or (
                    status == previous
                ):
                    if time.monotonic() > deadline:
                        raise SystemExit("the run did not end in 5 minutes")
                    time.sleep(0.5)
                previous = status
                print(status)
            time.sleep(1)
            page.screenshot(path=out)
            print(page.locator(".run-status").evaluate(_TEXT))
            browser.close()
    finally:
        server.stop()


if __name__ == "__main__":
    main()
