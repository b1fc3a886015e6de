"""Fixtures of the console tests: a real uvicorn server on 127.0.0.1 and headless Chromium.

``console_url`` (module scope) serves :func:`aquachat.web.app.create_app` with uvicorn on a free
loopback port in a thread and yields ``http://127.0.0.1:PORT``. ``browser`` launches Debian's
``/usr/bin/chromium`` through Playwright (``playwright install`` cannot download here). Without
FastAPI/uvicorn/Playwright or the browser the tests are skipped, except on CI (``CI`` set), where
that is a failure with the reason: CI installs the ``web`` extra and the chromium package.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking"]


def missing(what: str) -> None:
    """Skip the test, or fail it on CI, because ``what`` is missing."""
    if os.environ.get("CI"):
        pytest.fail(f"{what} (CI must install it: scripts/test.sh installs the web extra and "
                    "Debian's chromium)", pytrace=False)
    pytest.skip(what)


def need_web_stack() -> None:
    """FastAPI, uvicorn and httpx (TestClient) importable, else skip/fail."""
    for module in ("fastapi", "uvicorn"):
        try:
            __import__(module)
        except ImportError:
            missing(f"{module} is not installed (pip install 'aquachat[web]')")


@pytest.fixture(scope="module")
def console_settings(tmp_path_factory: pytest.TempPathFactory) -> Any:
    need_web_stack()
    from aquachat.web.session import ConsoleSettings

    return ConsoleSettings(work_dir=tmp_path_factory.mktemp("console-runs"))


@pytest.fixture(scope="module")
def console_url(console_settings: Any) -> Iterator[str]:
    """A real console (uvicorn, loopback, free port) for the module's tests."""
    import uvicorn

    from aquachat.web.app import LOOPBACK_HOSTS, create_app

    app = create_app(console_settings, allowed_hosts=LOOPBACK_HOSTS)
    server = uvicorn.Server(uvicorn.Config(app, host="127.0.0.1", port=0, log_level="warning",
                                           access_log=False))
    thread = threading.Thread(target=server.run, name="console-test-server", daemon=True)
    thread.start()
    deadline = time.monotonic() + 30.0
    while not server.started:
        if time.monotonic() > deadline or not thread.is_alive():
            pytest.fail("the console server did not start within 30 s")
        time.sleep(0.05)
    port = server.servers[0].sockets[0].getsockname()[1]
    yield f"http://127.0.0.1:{port}"
    server.should_exit = True
    thread.join(timeout=10.0)


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    """Headless Debian chromium driven by Playwright."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        missing("playwright is not installed (pip install 'aquachat[web]')")
    if not CHROMIUM.exists():
        missing(f"{CHROMIUM} is missing (apt-get install chromium)")
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(executable_path=str(CHROMIUM), headless=True,
                                              args=CHROMIUM_ARGS)
        yield chromium
        chromium.close()


@pytest.fixture
def artifacts_dir(tmp_path: Path) -> Path:
    """Where a test leaves what a person looks at (screenshots): a pytest tmp folder; also
    copied into ``$AQUACHAT_ARTIFACTS`` when set."""
    return tmp_path
