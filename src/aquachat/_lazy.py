"""Lazy re-exports (PEP 562) shared by the package ``__init__`` modules.

A package lists ``public name -> defining module`` and gets a module ``__getattr__`` that imports
the defining module on first use (caching the value in the package's namespace, so later
look-ups skip the function) and a ``__dir__`` that lists the names before they are loaded.
This keeps ``aquachat --help`` and light imports (``aquachat.vehicle.reference`` from guidance)
free of numba, pyarrow and the simulator. It imports nothing of aquachat: the lowest layer.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, exports: Mapping[str, str], namespace: dict[str, Any]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module ``__getattr__`` and ``__dir__`` of a package with lazy re-exports.

    Parameters
    ----------
    package : str
        The package's name (``__name__``), for the error message.
    exports : mapping
        Public name -> absolute name of the module that defines it.
    namespace : dict
        The package's ``globals()``; loaded values are cached there.

    Returns
    -------
    (getattr, dir)
        Assign them as ``__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())``.
    """

    def module_getattr(name: str) -> Any:
        try:
            module = exports[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value  # cache: later look-ups skip this function
        return value

    def module_dir() -> list[str]:
        return sorted([*namespace, *exports])

    return module_getattr, module_dir
