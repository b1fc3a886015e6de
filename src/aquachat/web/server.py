"""Serving the console with uvicorn, bound to loopback unless the caller says otherwise.

The console has no login: whoever reaches its port can plan and fly missions and download run
records. :func:`check_bind_host` therefore refuses any address beyond loopback unless the host
was named explicitly (``aquachat console --host ADDR``); a loopback console also refuses
requests whose ``Host`` header is not a loopback name (a guard against DNS rebinding).
"""

from __future__ import annotations

import ipaddress
import socket

from aquachat.web.app import LOOPBACK_HOSTS, create_app
from aquachat.web.session import ConsoleSettings

__all__ = ["DEFAULT_HOST", "DEFAULT_PORT", "BindRefused", "check_bind_host", "is_loopback",
           "serve"]

DEFAULT_HOST = "127.0.0.1"
DEFAULT_PORT = 8765


class BindRefused(ValueError):
    """The console would listen beyond loopback without being told to, or the host cannot be
    resolved."""


def is_loopback(host: str) -> bool:
    """Every address ``host`` resolves to is a loopback address (127.0.0.0/8, ::1).

    Raises
    ------
    BindRefused
        The name does not resolve.
    """
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        pass
    try:
        infos = socket.getaddrinfo(host, None)
    except socket.gaierror as err:
        raise BindRefused(f"--host: {host!r} does not resolve ({err.strerror})") from None
    return bool(infos) and all(ipaddress.ip_address(i[4][0]).is_loopback for i in infos)


def check_bind_host(host: str, *, explicit: bool) -> bool:
    """Whether binding ``host`` is allowed; True when it is loopback.

    Parameters
    ----------
    host : str
        Address or name to listen on.
    explicit : bool
        The operator named it (``--host``); only then may it be beyond loopback.

    Raises
    ------
    BindRefused
        A non-loopback address that was not named explicitly, or a name that does not resolve.
    """
    loopback = is_loopback(host)
    if not loopback and not explicit:
        raise BindRefused(
            f"refusing to listen on {host!r}: it is not a loopback address and the console has "
            "no login (anyone who reaches the port can plan, fly and download); pass --host "
            f"{host} to mean it, or use the default {DEFAULT_HOST}")
    return loopback


def serve(settings: ConsoleSettings, host: str = DEFAULT_HOST, port: int = DEFAULT_PORT, *,
          explicit_host: bool = False, log_level: str = "info") -> None:
    """Run the console until interrupted.

    Raises
    ------
    BindRefused
        See :func:`check_bind_host`.
    """
    import uvicorn

    loopback = check_bind_host(host, explicit=explicit_host)
    allowed = tuple(dict.fromkeys((*LOOPBACK_HOSTS, host.strip("[]")))) if loopback else None
    app = create_app(settings, allowed_hosts=allowed)
    uvicorn.run(app, host=host, port=port, log_level=log_level, access_log=False,
                server_header=False)
