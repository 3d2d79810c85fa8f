"""Deprecated: the route figures moved to :mod:`offroad.plot`, the paper's figures
to :mod:`offroad.paper.figures`.

``offroad.figures.<name>`` still works for the names this module had, with a
``DeprecationWarning`` that names the new home; it will be removed in the next
release.
"""

from __future__ import annotations

import warnings
from types import ModuleType

from offroad import plot
from offroad.paper import figures as paper_figures

__all__: list[str] = []

#: Each former name of this module and the module it lives in now.
_MOVED: dict[str, ModuleType] = {
    "plot_route": plot,
    "plot_curvature": plot,
    "write_route_figure": plot,
    "FIGURES": paper_figures,
    "plot_efficiency": paper_figures,
    "write_figures": paper_figures,
}


def __getattr__(name: str) -> object:
    home = _MOVED.get(name)
    if home is None:
        raise AttributeError(f"module 'offroad.figures' has no attribute '{name}'")
    warnings.warn(
        f"offroad.figures.{name} is deprecated; use {home.__name__}.{name}",
        DeprecationWarning,
        stacklevel=2,
    )
    return getattr(home, name)
