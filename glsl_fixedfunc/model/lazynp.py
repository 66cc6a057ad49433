"""numpy, imported on first use: ``from .lazynp import np`` in the modules that
``import glsl_fixedfunc`` loads (the scene model), so that importing the
package does not import numpy (about 0.1 s of the 0.15 s it may take); anything
that reads an array imports it then.

The first attribute read imports numpy and keeps the attribute on the proxy,
so later reads are plain attribute lookups."""

from __future__ import annotations

from typing import Any


class _Numpy:
    def __getattr__(self, name: str) -> Any:
        import numpy

        value = getattr(numpy, name)
        setattr(self, name, value)
        return value


np: Any = _Numpy()
"""The numpy module, imported when an attribute is first read."""
