"""Lazy attributes of a package (PEP 562): a name is imported on first use.

``import geodesia`` then costs little more than ``import numpy``; ``geodesia.march`` loads
the solvers, ``geodesia.io.read_swc`` only the SWC reader. Each package lists its names in
one table, and repeats them under ``TYPE_CHECKING`` for type checkers and readers.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping

__all__ = ["attach"]


def attach(package: str, names: Mapping[str, str]) -> tuple[Callable[[str], object], Callable[[], list[str]], list[str]]:
    """``__getattr__``, ``__dir__`` and ``__all__`` for ``package``.

    ``names`` maps each public name to the module that defines it: a child of
    ``package`` (``"domain"``), a relative name (``"..grid.metric"``), or ``""`` for the
    submodule of that name.

    Examples
    --------
    >>> getattr_, dir_, all_ = attach("geodesia", {"Grid": "grid.domain"})
    >>> getattr_("Grid").__name__, all_
    ('Grid', ['Grid'])
    """

    def __getattr__(name: str) -> object:
        try:
            module = names[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        if not module:
            value = importlib.import_module(f".{name}", package)
        else:
            value = getattr(importlib.import_module(module if module.startswith(".") else f".{module}", package), name)
        setattr(sys.modules[package], name, value)  # found directly from now on
        return value

    def __dir__() -> list[str]:
        return sorted(names)

    return __getattr__, __dir__, sorted(names)
