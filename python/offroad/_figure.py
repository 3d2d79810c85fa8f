"""The matplotlib plumbing every plot module shares: an axes when the caller gives
none, a standalone figure, and an atomic PNG write.

matplotlib is imported inside these functions only, so ``import offroad`` stays
light; every other module that draws goes through them or imports matplotlib
inside its own functions, never at module level.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from offroad._atomic import atomic_path

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

__all__ = ["new_axes", "new_figure", "save_png"]

#: Resolution of every PNG offroad writes, dots per inch.
PNG_DPI = 110


def new_axes(ax: Axes | None, figsize: tuple[float, float], **subplot_kw: Any) -> Axes:
    """``ax`` itself, or (``ax=None``, interactive use) new axes on a new pyplot figure
    of ``figsize`` inches; ``subplot_kw`` as for ``plt.subplots`` (e.g. ``projection``)."""
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, new = plt.subplots(figsize=figsize, subplot_kw=subplot_kw or None)
    return new


def new_figure(figsize: tuple[float, float], *, constrained: bool = False) -> Figure:
    """A standalone ``Figure`` rendered by Agg: pyplot never sees it, so writing
    figures leaves no pyplot state behind."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize, layout="constrained" if constrained else None)


def save_png(fig: Figure, path: str | os.PathLike[str]) -> Path:
    """Writes ``fig`` as a PNG to ``path`` atomically (temp file + rename) and returns
    the path; the parent directory is created if needed."""
    target = Path(path)
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format="png", dpi=PNG_DPI, bbox_inches="tight")
    return target
