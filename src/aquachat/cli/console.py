"""``aquachat console``: serve the human-in-the-loop web console (:mod:`aquachat.web`) on
loopback."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from aquachat.cli.common import ScenarioOpt, api_errors, err, fail

__all__ = ["console_cmd", "register"]


def console_cmd(
    scenario: ScenarioOpt = None,
    llm: Annotated[str | None, typer.Option(
        "--llm", help="Model spec offered first on the page (openai:MODEL, local[:PATH.gguf], "
        "replay:FILE.jsonl); the bundled transcripts are always offered.")] = None,
    port: Annotated[int, typer.Option("--port", min=0, max=65535,
                                      help="TCP port (0: any free port).")] = 8765,
    host: Annotated[str | None, typer.Option(
        "--host", help="Address to listen on; default 127.0.0.1. An address beyond loopback "
        "must be named here: the console has no login.")] = None,
    runs: Annotated[Path, typer.Option(
        "--runs", help="Folder for the run records of the console's simulations.")] =
        Path("runs") / "console",
) -> None:
    """Serve the web console: pick a world, plan (exact, llm+exact, clp, hap, mas), review and
    approve or give feedback, simulate, download."""
    try:
        from aquachat.web.server import DEFAULT_HOST, BindRefused, check_bind_host, serve
        from aquachat.web.session import ConsoleSettings
    except ImportError as error:
        raise fail(f"the console needs the web extra (pip install 'aquachat[web]'): "
                   f"{error}") from None
    from aquachat import api

    bind = host if host is not None else DEFAULT_HOST
    try:
        loopback = check_bind_host(bind, explicit=host is not None)
    except BindRefused as error:
        raise fail(str(error)) from None
    with api_errors():
        world = api.load_scenario(scenario)
    if llm is not None:
        from aquachat.llm.spec import parse_spec

        try:
            parse_spec(llm)
        except ValueError as error:
            raise fail(f"--llm: {error}") from None
    if not loopback:
        err.print(f"warning: listening on {bind}, beyond loopback; anyone who reaches port "
                  f"{port} can use the console", markup=False)
    settings = ConsoleSettings(scenario=scenario or world.id, llm=llm, work_dir=runs)
    shown = f"[{bind}]" if ":" in bind else bind
    err.print(f"aquachat console on http://{shown}:{port}/ (Ctrl-C stops it)", markup=False)
    serve(settings, bind, port, explicit_host=host is not None)


def register(app: typer.Typer) -> None:
    """Add ``console`` to the application."""
    app.command("console")(console_cmd)
