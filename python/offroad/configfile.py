"""Run configuration files: the cost model, the vehicle and the plan options of a
route in one TOML file (``offroad plan --config vehicle.toml``), and the effective
configuration written into every route output so that a route can be reproduced.

The file has up to three tables, each key a field name of its dataclass, so a
field added to one of them is accepted without a change here:

- ``[cost]``: the fields of :class:`~offroad.CostParams` (``surfaces`` as an
  array of tables ``[[cost.surfaces]]`` with the fields of
  :class:`~offroad.SurfaceClass`), and ``seed``, the seed of the sampled rolling
  resistance;
- ``[vehicle]``: the fields of :class:`~offroad.Vehicle`;
- ``[plan]``: the fields of :class:`~offroad.PlanOptions` (``planner`` among
  them), and ``smooth`` (bool) and ``smoother`` (``"bezier"`` or ``"g2"``).

An unknown table or key is an error naming it and the known ones; a value the
dataclass refuses is an error naming the file and the table. Command-line
options override the file, the file overrides the defaults. TOML has no null: a
key left out keeps its default (``water_level_m`` off, ``max_time_ms`` none).

>>> cfg = parse('''
... [cost]
... rho_und_m = 30.0
... seed = 7
... [vehicle]
... width_m = 2.4
... [plan]
... planner = "optimal"
... smooth = false
... ''')
>>> cfg.cost_params().rho_und_m, cfg.seed, cfg.vehicle().width_m, cfg.plan, cfg.smooth
(30.0, 7, 2.4, {'planner': 'optimal'}, False)
"""

from __future__ import annotations

import dataclasses
import os
import tomllib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from offroad.config import CostParams, SurfaceClass, Vehicle
from offroad.errors import InvalidInputError, OffroadError
from offroad.planning import PlanOptions, PlanResult
from offroad.smoothing import SMOOTHERS

__all__ = [
    "TABLES",
    "RunConfig",
    "effective_config",
    "load",
    "parse",
    "to_toml",
]

#: The keys of ``[cost]`` and ``[plan]`` that are not dataclass fields.
_COST_EXTRAS = ("seed",)
_PLAN_EXTRAS = ("smooth", "smoother")


def _names(cls: type) -> list[str]:
    return [f.name for f in dataclasses.fields(cls)]


#: Each table and the keys it accepts (computed from the dataclasses' fields).
TABLES: dict[str, list[str]] = {
    "cost": sorted([*_names(CostParams), *_COST_EXTRAS]),
    "vehicle": sorted(_names(Vehicle)),
    "plan": sorted([*_names(PlanOptions), *_PLAN_EXTRAS]),
}


@dataclass(frozen=True)
class RunConfig:
    """A parsed configuration file: the keys each table gives (``cost``,
    ``vehicle``, ``plan``: field name → value, ``surfaces`` already
    :class:`~offroad.SurfaceClass` objects) and the extras ``seed``, ``smooth``
    and ``smoother`` (``None`` when not given)."""

    cost: dict[str, Any] = field(default_factory=dict)
    vehicle_fields: dict[str, Any] = field(default_factory=dict)
    plan: dict[str, Any] = field(default_factory=dict)
    seed: int | None = None
    smooth: bool | None = None
    smoother: str | None = None
    source: str = "<config>"

    def cost_params(self, base: CostParams | None = None) -> CostParams:
        """``base`` (default: ``CostParams()``) with the ``[cost]`` fields of the file."""
        base = CostParams() if base is None else base
        return replace(base, **self.cost) if self.cost else base

    def vehicle(self, base: Vehicle | None = None) -> Vehicle:
        """``base`` (default: ``Vehicle()``) with the ``[vehicle]`` fields of the file."""
        base = Vehicle() if base is None else base
        return replace(base, **self.vehicle_fields) if self.vehicle_fields else base


def _surfaces(source: str, value: Any) -> tuple[SurfaceClass, ...]:
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        raise InvalidInputError(
            f"{source}: [cost] surfaces must be an array of tables ([[cost.surfaces]])"
        )
    known = _names(SurfaceClass)
    out = []
    for i, row in enumerate(value):
        unknown = sorted(set(row) - set(known))
        if unknown:
            raise InvalidInputError(
                f"{source}: unknown key '{unknown[0]}' in [[cost.surfaces]] #{i + 1}; "
                f"known: {', '.join(known)}"
            )
        try:
            out.append(SurfaceClass(**row))
        except TypeError as e:
            raise InvalidInputError(f"{source}: [[cost.surfaces]] #{i + 1}: {e}") from None
    return tuple(out)


def _check(source: str, table: str, cls: type, values: dict[str, Any]) -> None:
    """Builds ``cls(**values)`` once, so that a bad value is reported with the file."""
    try:
        cls(**values)
    except (OffroadError, TypeError, ValueError) as e:
        raise InvalidInputError(f"{source}: [{table}] {e}") from None


def parse(text: str, source: str = "<config>") -> RunConfig:
    """Parses the TOML ``text`` of a configuration file (see the module docstring).

    Raises:
        InvalidInputError: not TOML, an unknown table or key (the message names it
            and the known ones), or a value its dataclass refuses.
    """
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InvalidInputError(f"{source}: not a valid TOML file ({e})") from None
    unknown_tables = sorted(set(doc) - set(TABLES))
    if unknown_tables:
        raise InvalidInputError(
            f"{source}: unknown table [{unknown_tables[0]}]; known: "
            + ", ".join(f"[{t}]" for t in TABLES)
        )
    tables: dict[str, dict[str, Any]] = {}
    for name, keys in TABLES.items():
        table = doc.get(name, {})
        if not isinstance(table, dict):
            raise InvalidInputError(f"{source}: '{name}' must be a table ([{name}])")
        unknown = sorted(set(table) - set(keys))
        if unknown:
            raise InvalidInputError(
                f"{source}: unknown key '{unknown[0]}' in [{name}]; known: {', '.join(keys)}"
            )
        tables[name] = dict(table)
    cost, plan = tables["cost"], tables["plan"]
    seed = cost.pop("seed", None)
    if seed is not None and (not isinstance(seed, int) or isinstance(seed, bool) or seed < 0):
        raise InvalidInputError(f"{source}: [cost] seed must be an integer >= 0, got {seed!r}")
    if "surfaces" in cost:
        cost["surfaces"] = _surfaces(source, cost["surfaces"])
    smooth = plan.pop("smooth", None)
    if smooth is not None and not isinstance(smooth, bool):
        raise InvalidInputError(f"{source}: [plan] smooth must be true or false, got {smooth!r}")
    smoother = plan.pop("smoother", None)
    if smoother is not None and smoother not in SMOOTHERS:
        raise InvalidInputError(
            f"{source}: [plan] smoother must be one of {', '.join(SMOOTHERS)}, got {smoother!r}"
        )
    _check(source, "cost", CostParams, cost)
    _check(source, "vehicle", Vehicle, tables["vehicle"])
    _check(source, "plan", PlanOptions, plan)
    return RunConfig(
        cost=cost,
        vehicle_fields=tables["vehicle"],
        plan=plan,
        seed=seed,
        smooth=smooth,
        smoother=smoother,
        source=source,
    )


def load(path: str | os.PathLike[str]) -> RunConfig:
    """Reads and parses the configuration file at ``path`` (:func:`parse`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as e:
        raise InvalidInputError(f"{p}: cannot read the configuration file ({e})") from None
    return parse(text, str(p))


def _plain(obj: Any) -> dict[str, Any]:
    out = {}
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        if isinstance(v, tuple) and v and dataclasses.is_dataclass(v[0]):
            v = [dataclasses.asdict(x) for x in v]
        out[f.name] = v
    return out


def effective_config(
    params: CostParams,
    seed: int,
    vehicle: Vehicle,
    result: PlanResult,
    smooth: bool,
    smoother: str,
) -> dict[str, Any]:
    """The configuration a route was planned with, in the tables of the file
    (every field, defaults included; ``None`` for an unset optional value): what
    `offroad plan` writes as ``config`` into the GeoJSON's route properties and
    the ``--json`` document. :func:`to_toml` turns it back into a file."""
    opts = result.options if result.options is not None else PlanOptions()
    return {
        "cost": {**_plain(params), "seed": int(seed)},
        "vehicle": _plain(vehicle),
        "plan": {**_plain(opts), "smooth": bool(smooth), "smoother": smoother},
    }


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    raise InvalidInputError(f"cannot write {v!r} to a configuration file")


def to_toml(config: dict[str, Any]) -> str:
    """A configuration (the tables of :func:`effective_config`, or the ``config``
    member of a route output) as the text of a configuration file; ``None``
    values are left out (their default is "off").

    >>> print(to_toml({"cost": {"rho_und_m": 30.0, "water_level_m": None}, "plan": {"smooth": True}}))
    [cost]
    rho_und_m = 30.0
    <BLANKLINE>
    [plan]
    smooth = true
    <BLANKLINE>
    """
    lines: list[str] = []
    for table in TABLES:
        values = config.get(table)
        if not values:
            continue
        arrays = {k: v for k, v in values.items() if isinstance(v, list)}
        lines.append(f"[{table}]")
        lines += [
            f"{k} = {_toml_value(v)}"
            for k, v in values.items()
            if v is not None and not isinstance(v, list)
        ]
        lines.append("")
        for key, rows in arrays.items():
            for row in rows:
                lines.append(f"[[{table}.{key}]]")
                lines += [f"{k} = {_toml_value(v)}" for k, v in row.items() if v is not None]
                lines.append("")
    return "\n".join(lines)
