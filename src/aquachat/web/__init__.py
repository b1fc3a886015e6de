"""The human-in-the-loop console: a local web page over :mod:`aquachat.api` (``aquachat
console``).

:mod:`~aquachat.web.app` (FastAPI application, JSON API, security guards),
:mod:`~aquachat.web.session` (per-browser session state, the HAP operator on the page, background
planning and simulation), :mod:`~aquachat.web.views` (world, plan, findings and runs as plotly
traces and JSON), :mod:`~aquachat.web.requests` (request bodies), :mod:`~aquachat.web.server`
(uvicorn, loopback only unless told otherwise); the page itself is ``static/``. Needs the
``web`` extra (FastAPI, uvicorn); nothing here is imported by ``import aquachat``.
"""

__all__: list[str] = []
