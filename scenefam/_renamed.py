"""Old names kept one release after a rename: a module's ``__getattr__`` that warns with the new
name and gives the new object."""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable


def renamed(old_module: str, new_module: str, names: dict[str, str] | None = None) -> Callable[[str], object]:
    """A ``__getattr__`` for ``old_module``: every public name of ``new_module`` (or ``names``'
    keys only, when ``old_module`` still exists on its own) is given with a DeprecationWarning;
    ``names`` maps old names to new ones."""
    names = names or {}
    whole_module = old_module != new_module

    def __getattr__(name: str) -> object:
        new = names.get(name, name)
        if name.startswith("__") or (not whole_module and name not in names):
            raise AttributeError(f"module {old_module!r} has no attribute {name!r}")
        target = importlib.import_module(new_module)
        if not hasattr(target, new):
            raise AttributeError(f"module {old_module!r} has no attribute {name!r}")
        warnings.warn(
            f"{old_module}.{name} is deprecated; use {new_module}.{new} (the old name goes in the next release)",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(target, new)

    return __getattr__
