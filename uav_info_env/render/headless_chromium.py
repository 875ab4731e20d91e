"""Headless Chromium driven by Selenium through the Debian ``chromedriver``: both paths are
given, so nothing is downloaded. For the browser tests and the replay's still image."""

from __future__ import annotations

import io
import os
import shutil
from contextlib import contextmanager

import numpy as np
from PIL import Image

from ..optional import require

INSTALL_HINT = (
    "headless Chromium is not installed: apt-get install chromium chromium-driver "
    "(Debian packages; .ci/run installs them) and pip install selenium (the test extra)"
)


def find_chromium() -> tuple[str, str] | None:
    """(browser, driver) paths, or ``None`` when either is missing."""
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    return (browser, driver) if browser and driver else None


@contextmanager
def chromium(width: int = 1280, height: int = 900):
    """A headless Chromium session that records the console (its ``browser`` log). Raises
    ``RuntimeError`` with `INSTALL_HINT` when the browser or its driver is missing."""
    webdriver = require("selenium.webdriver", "headless Chromium")
    found = find_chromium()
    if found is None:
        raise RuntimeError(INSTALL_HINT)
    browser, driver = found
    os.environ.setdefault("SE_OFFLINE", "true")  # Selenium Manager must not look for drivers online
    options = webdriver.ChromeOptions()
    options.binary_location = browser
    for argument in (
        "--headless=new",
        "--no-sandbox",  # CI runs as root
        "--disable-dev-shm-usage",
        f"--window-size={width},{height}",
        # WebGL (plotly's 3-D scenes) on the CPU: these machines have no GPU.
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--no-first-run",
        "--disable-extensions",
    ):
        options.add_argument(argument)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    service = webdriver.chrome.service.Service(executable_path=driver)
    session = webdriver.Chrome(options=options, service=service)
    try:
        yield session
    finally:
        session.quit()


def console_errors(session) -> list[str]:
    """The console's errors since the last call."""
    return [entry["message"] for entry in session.get_log("browser") if entry["level"] == "SEVERE"]


def screenshot(session) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(session.get_screenshot_as_png())).convert("RGB"))
