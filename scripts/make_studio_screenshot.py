"""docs/studio.png and docs/studio_phone.png: the studio's page after a clip was rendered
with a fitted face, at a desktop's width (1280 px) and a phone's (390 px) (a real server and
Debian's chromium, as tests/test_studio.py drives them).

    python scripts/make_studio_screenshot.py
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from test_studio import ARGS, CHROMIUM, FIXTURES, Server, ready, render  # noqa: E402


def main() -> None:
    from playwright.sync_api import sync_playwright
    with tempfile.TemporaryDirectory() as state, sync_playwright() as p:
        server = Server(Path(state))
        try:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
            for width, name in ((1280, "studio.png"), (390, "studio_phone.png")):
                page = browser.new_page(viewport={"width": width, "height": 1000})
                page.goto(server.url)
                ready(page)
                page.set_input_files("#photo", str(FIXTURES / "astronaut.jpg"))
                page.click("#fit")
                page.wait_for_selector("#fit-result:not([hidden])", timeout=60_000)
                page.select_option("#expression", "joy")
                page.fill("#caption", "Eileen Collins | Astronaut")
                render(page, "Hello from the studio. Type, choose, render.")
                page.locator("#clips video").first.evaluate("v => { v.currentTime = 1.0; }")
                page.locator("#clips .developers summary").first.click()
                page.wait_for_timeout(800)
                page.screenshot(path=str(ROOT / "docs" / name), full_page=True)
                page.close()
            browser.close()
        finally:
            server.stop()
    print("wrote docs/studio.png and docs/studio_phone.png")


if __name__ == "__main__":
    main()
