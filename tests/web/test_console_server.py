"""The console over a real uvicorn on 127.0.0.1 (HTTP through the socket), the loopback rule, and
``aquachat console`` as a process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

try:
    import uvicorn  # noqa: F401
except ImportError:  # CI installs the web extra: there, a missing uvicorn is a failure
    if os.environ.get("CI"):
        raise
    pytest.skip("uvicorn is not installed (pip install 'aquachat[web]')",
                allow_module_level=True)

from aquachat.cli import app
from aquachat.web.server import BindRefused, check_bind_host, is_loopback


def _request(url: str, body: Any = None, headers: dict[str, str] | None = None
             ) -> tuple[int, dict[str, Any]]:
    data = None if body is None else json.dumps(body).encode()
    request = urllib.request.Request(url, data=data, headers={
        **({"Content-Type": "application/json"} if data is not None else {}), **(headers or {})})
    try:
        with urllib.request.urlopen(request, timeout=30) as response:
            return response.status, json.loads(response.read())
    except urllib.error.HTTPError as err:
        return err.code, json.loads(err.read())


def test_real_server_answers_json_and_refuses_malformed_requests(console_url: str) -> None:
    status, options = _request(console_url + "/api/options")
    assert status == 200 and "hap" in options["approaches"]
    status, refused = _request(console_url + "/api/plan", {"instruction": ["not", "text"]})
    assert status == 422 and "instruction" in refused["error"]
    status, refused = _request(console_url + "/api/decision", {"action": "approve"})
    assert status == 409
    status, refused = _request(console_url + "/api/options",
                               headers={"Host": "rebind.example:80"})
    assert status == 421


def test_real_server_serves_plotly_from_the_plotly_package(console_url: str) -> None:
    from aquachat.web.app import plotly_js_path

    with urllib.request.urlopen(console_url + "/vendor/plotly.min.js", timeout=30) as response:
        assert response.read() == plotly_js_path().read_bytes()


@pytest.mark.parametrize("host", ["127.0.0.1", "127.0.0.5", "::1", "localhost"])
def test_loopback_hosts_are_allowed_without_asking(host: str) -> None:
    assert check_bind_host(host, explicit=False) is True


@pytest.mark.parametrize("host", ["0.0.0.0", "192.0.2.10", "::"])
def test_a_bind_beyond_loopback_needs_an_explicit_host(host: str) -> None:
    with pytest.raises(BindRefused, match="not a loopback address"):
        check_bind_host(host, explicit=False)
    assert check_bind_host(host, explicit=True) is False
    assert not is_loopback(host)


def test_an_unresolvable_host_is_refused() -> None:
    with pytest.raises(BindRefused, match="does not resolve"):
        check_bind_host("no-such-host.invalid", explicit=True)


def test_cli_refuses_an_unresolvable_host_and_a_bad_scenario() -> None:
    result = CliRunner().invoke(app, ["console", "--host", "no-such-host.invalid"])
    assert result.exit_code == 2
    assert "does not resolve" in result.output
    result = CliRunner().invoke(app, ["console", "--scenario", "paper-w99"])
    assert result.exit_code == 2 and "paper-w99" in result.output
    result = CliRunner().invoke(app, ["console", "--llm", "gpt4"])
    assert result.exit_code == 2 and "--llm" in result.output


def test_cli_console_listens_on_loopback_by_default(tmp_path: Path) -> None:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    process = subprocess.Popen(
        [sys.executable, "-m", "aquachat", "console", "--port", "0", "--runs",
         str(tmp_path / "runs")], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        env=env, cwd=tmp_path)
    try:
        url = None
        deadline = time.monotonic() + 60
        lines = []
        assert process.stdout is not None
        while url is None and time.monotonic() < deadline:
            line = process.stdout.readline()
            if not line:
                break
            lines.append(line)
            if "Uvicorn running on " in line:
                url = line.split("Uvicorn running on ")[1].split()[0]
        assert url is not None, "".join(lines)
        assert url.startswith("http://127.0.0.1:")
        status, options = _request(url + "/api/options")
        assert status == 200 and options["approaches"][0] == "exact"
    finally:
        process.terminate()
        try:
            process.wait(timeout=15)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait(timeout=5)
