"""Terrain layers of DEMs larger than memory, tile by tile on Dask (docs/tiled.md).

``offroad.tiled.build_layers(dem_path, out_path, tile_px=2048, client=None)`` reads the
DEM by windows, computes every layer of :data:`offroad.LAYER_NAMES` on tiles padded with
the halo their layers reach across (:mod:`offroad.tiled.halo`) with
:func:`dask.array.map_overlap` and :class:`offroad.Terrain`, and writes one tiled,
compressed GeoTIFF with a band per layer. The layers equal ``Terrain``'s on the whole
DEM. ``offroad.tiled.plan(layers_path, start, goal, mode="corridor" | "exact",
memory_gb=2.0)`` plans on such a file without loading it (:mod:`offroad.tiled.plan`:
an exact tile-by-tile Dijkstra, or coarse to fine in a corridor of tiles). It needs the
``dask`` extra: ``pip install offroad[dask]``.
"""

from __future__ import annotations

try:
    import dask.array  # noqa: F401
    import distributed  # noqa: F401
except ImportError as exc:
    raise ImportError(
        f"offroad.tiled needs the dask extra ({exc.name or 'dask'} is not installed): "
        "pip install offroad[dask]"
    ) from exc

from offroad.tiled.build import TERRAIN_OPTIONS, TiledLayers, build_layers
from offroad.tiled.halo import Halo, halo_cells
from offroad.tiled.layers import LAYER_DTYPE
from offroad.tiled.plan import MODES, plan
from offroad.tiled.run import connect

__all__ = [
    "LAYER_DTYPE",
    "MODES",
    "TERRAIN_OPTIONS",
    "Halo",
    "TiledLayers",
    "build_layers",
    "connect",
    "halo_cells",
    "plan",
]
