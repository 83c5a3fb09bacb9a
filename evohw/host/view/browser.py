"""The system Chromium, driven by Playwright for Python: screenshots of the page, the viewer's
benchmark and its browser tests. No browser is ever downloaded: Debian's ``chromium`` package
(``apt-get install chromium``) is used where it is installed, and nothing else."""

import contextlib
import shutil
import tempfile
from pathlib import Path

__all__ = ["CHROMIUM_ARGS", "PANELS", "find_chromium", "chromium_page", "wait_ready",
           "screenshot"]

#: Headless, without a sandbox (containers), GPU or any network of its own.
CHROMIUM_ARGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync")
_CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser")


def find_chromium():
    """The system Chromium's executable, or None when it is not installed."""
    for path in _CANDIDATES:
        if Path(path).exists():
            return path
    return shutil.which("chromium") or shutil.which("chromium-browser")


@contextlib.contextmanager
def chromium_page(width=1000, height=900):
    """A fresh page of a headless system Chromium (its own temporary profile), closed on exit.
    RuntimeError when Chromium is not installed."""
    executable = find_chromium()
    if executable is None:
        raise RuntimeError("no system Chromium found (apt-get install chromium)")
    from playwright.sync_api import sync_playwright
    with sync_playwright() as p, tempfile.TemporaryDirectory(prefix="evohw-chromium-") as profile:
        context = p.chromium.launch_persistent_context(
            profile, executable_path=executable, headless=True, args=list(CHROMIUM_ARGS),
            viewport=dict(width=width, height=height))
        try:
            yield context.pages[0] if context.pages else context.new_page()
        finally:
            context.close()


def wait_ready(page, timeout_s=30):
    """Wait until the page has drawn its data (or said why it cannot)."""
    page.wait_for_function("window.evohwView && window.evohwView.ready", timeout=timeout_s * 1000)
    return page.evaluate("window.evohwView.error")


#: panel name -> the page's element
PANELS = {"motion": "#motion-panel", "table": "#table-panel", "evolution": "#chart-panel",
          "circuit": "#circuit-panel", "runs": "#children-panel", "files": "#files-panel"}


def screenshot(run_dir, out, *, ms=None, panels=None):
    """A PNG of the page of ``run_dir`` as Chromium draws it, the motion at ``ms`` (simulated
    ms), the whole page or only the given ``panels`` (names of :data:`PANELS`)."""
    from evohw.host.view.live import open_view
    unknown = sorted(set(panels or ()) - set(PANELS))
    if unknown:
        raise ValueError(f"unknown panel(s) {', '.join(unknown)}; the panels are "
                         f"{', '.join(PANELS)}")
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    url, stop = open_view(run_dir)                # a run that cannot be shown fails here
    try:
        with chromium_page() as page:
            _shoot(page, url, out, ms, panels, run_dir)
    finally:
        stop()
    return out


def _shoot(page, url, out, ms, panels, run_dir):
    page.goto(url)
    error = wait_ready(page)
    if error:
        raise ValueError(f"{run_dir}: the page says: {error}")
    if ms is not None:
        page.evaluate(f"window.evohwView.seekMs({float(ms)})")
    if not panels:
        page.screenshot(path=str(out), full_page=True)
        return
    boxes = [page.locator(PANELS[name]).bounding_box() for name in panels]
    if None in boxes:
        missing = [name for name, box in zip(panels, boxes) if box is None]
        raise ValueError(f"{run_dir}: the page has no {', '.join(missing)} panel")
    x0, y0 = min(b["x"] for b in boxes), min(b["y"] for b in boxes)
    x1 = max(b["x"] + b["width"] for b in boxes)
    y1 = max(b["y"] + b["height"] for b in boxes)
    page.screenshot(path=str(out), full_page=True,
                    clip=dict(x=x0 - 4, y=y0 - 4, width=x1 - x0 + 8, height=y1 - y0 + 8))
