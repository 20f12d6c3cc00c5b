"""Names a package loads on first use (PEP 562): a package lists where each of its names
lives, and importing the package costs only what it imports itself; a name's module loads
when the name is first used, and the name is then kept in the package."""

from __future__ import annotations

import importlib
import importlib.util
import sys


def lazy_names(package: str, homes: dict, public, submodules: bool = False):
    """The ``__getattr__`` and ``__dir__`` of `package`, whose names live in the modules of
    ``homes = {module: (name, ...)}`` (relative to the package); `public` is its ``__all__``.
    With `submodules`, any other name that is a submodule (``goalassist.study``) is imported."""
    home_of = {name: module for module, names in homes.items() for name in names}
    namespace = sys.modules[package].__dict__

    def __getattr__(name: str):
        module = home_of.get(name)
        if module is None:
            if submodules and not name.startswith("_") and importlib.util.find_spec(f"{package}.{name}") is not None:
                return importlib.import_module(f".{name}", package)
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(f".{module}", package), name)
        namespace[name] = value
        return value

    def __dir__():
        return sorted(set(namespace) | set(public))

    return __getattr__, __dir__
