//! `cost_surface` and `cost_surface_on_costmap`: accumulated-cost surfaces
//! of the core (`offroad_core::planners::surface`) as dicts of numpy arrays;
//! the flood runs with the GIL released. The public face is
//! `offroad.cost_surface` (python/offroad/surface.py).

use numpy::PyReadonlyArray2;
use offroad_core::grid::{Cell, GridShape};
use offroad_core::heading::Gradient;
use offroad_core::planners::{self, CostSurface, SurfaceQuery};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::config::{cell_size, plan_options, vehicle as read_vehicle};
use crate::errors::{guard, InvalidInputError};
use crate::interrupt::interruptible;
use crate::view::{shape_of, slice2, to_2d, Layers};

/// `(row, col)` pairs as cells, each inside the map (`what k (r, c) is
/// outside ...` otherwise, as the core says it).
fn cells_arg(what: &str, cells: Vec<(i64, i64)>, shape: GridShape) -> PyResult<Vec<Cell>> {
    let inside = |v: i64, n: usize| usize::try_from(v).ok().filter(|&u| u < n);
    cells
        .into_iter()
        .enumerate()
        .map(|(k, c)| match (inside(c.0, shape.rows), inside(c.1, shape.cols)) {
            (Some(r), Some(col)) => Ok((r, col)),
            _ => Err(InvalidInputError::new_err(format!(
                "{what} {k} {c:?} is outside the map of {} rows x {} columns",
                shape.rows, shape.cols
            ))),
        })
        .collect()
}

/// The query of a call (limits from the plan options when there are any).
fn query(
    (sources, targets): (Vec<Cell>, Vec<Cell>),
    max_cost: Option<f64>,
    backward: bool,
    allocation: bool,
) -> SurfaceQuery {
    SurfaceQuery { sources, targets, max_cost, backward, allocation, ..SurfaceQuery::default() }
}

/// The surface as a dict: `cost` (float64), `direction` (uint8, 255 = none),
/// `source_index` (int32, -1 = none; `None` unless asked), `steps` (the
/// `(dr, dc)` of each direction code), `settled`, `time_ms`.
fn surface_dict(py: Python<'_>, s: CostSurface) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let shape = s.shape;
    d.set_item("cost", to_2d(py, s.cost, shape)?)?;
    d.set_item("direction", to_2d(py, s.direction, shape)?)?;
    match s.source_index {
        Some(v) => d.set_item("source_index", to_2d(py, v, shape)?)?,
        None => d.set_item("source_index", py.None())?,
    }
    d.set_item("steps", s.steps)?;
    d.set_item("settled", s.settled)?;
    d.set_item("time_ms", s.time_ms)?;
    Ok(d)
}

/// The surface on a terrain with `optimal`'s graph for `options` and `vehicle`.
#[pyfunction]
#[pyo3(signature = (terrain, sources, targets, max_cost, backward, allocation, options, vehicle=None, source_costs=None))]
#[allow(clippy::too_many_arguments)] // the Python call's keywords, one each
pub fn cost_surface<'py>(
    py: Python<'py>,
    terrain: &Bound<'py, PyAny>,
    sources: Vec<(i64, i64)>,
    targets: Vec<(i64, i64)>,
    max_cost: Option<f64>,
    backward: bool,
    allocation: bool,
    options: &Bound<'py, PyAny>,
    vehicle: Option<&Bound<'py, PyAny>>,
    source_costs: Option<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = plan_options(options)?;
    let vehicle = vehicle.map(read_vehicle).transpose()?.unwrap_or_default();
    let layers = Layers::from_terrain(terrain)?;
    let view = layers.view()?;
    let shape = view.shape;
    let ends = (cells_arg("source", sources, shape)?, cells_arg("target", targets, shape)?);
    let mut q = query(ends, max_cost, backward, allocation);
    q.source_costs = source_costs.unwrap_or_default();
    run_on_terrain(py, terrain, (&layers, &view), q, (&opts, &vehicle))
}

/// Runs `q` on the terrain's view with `opts`' limits and the vehicle's
/// gradient (when its heading limits read it), interruptibly; the dict of
/// [`surface_dict`].
fn run_on_terrain<'py>(
    py: Python<'py>,
    terrain: &Bound<'py, PyAny>,
    (layers, view): (&Layers<'py>, &offroad_core::TerrainView<'_>),
    mut q: SurfaceQuery,
    (opts, vehicle): (&offroad_core::planners::PlanOptions, &offroad_core::Vehicle),
) -> PyResult<Bound<'py, PyDict>> {
    q.limits = opts.limits();
    let gradient = layers.gradient_for(terrain, vehicle)?;
    let grad = gradient.as_ref().map(|(east, north)| Gradient { east, north });
    let s = interruptible(py, view.shape.len(), || {
        guard(|| planners::cost_surface(view, grad, &q, opts, vehicle))
    })?;
    surface_dict(py, s)
}

/// The surface on a cost raster of cells `cell_size_m = (dx, dy)` metres.
#[pyfunction]
#[pyo3(signature = (cost, sources, targets, max_cost, backward, allocation, corner_cutting, cell_size_m=(1.0, 1.0)))]
#[allow(clippy::too_many_arguments, clippy::needless_pass_by_value)] // the Python call's keywords; pyo3 hands the array over
pub fn cost_surface_on_costmap<'py>(
    py: Python<'py>,
    cost: PyReadonlyArray2<'py, f64>,
    sources: Vec<(i64, i64)>,
    targets: Vec<(i64, i64)>,
    max_cost: Option<f64>,
    backward: bool,
    allocation: bool,
    corner_cutting: bool,
    cell_size_m: (f64, f64),
) -> PyResult<Bound<'py, PyDict>> {
    let cell = cell_size("cell_size_m", cell_size_m)?;
    let shape = shape_of(&cost);
    let data = slice2(&cost, "cost")?;
    let ends = (cells_arg("source", sources, shape)?, cells_arg("target", targets, shape)?);
    let q = query(ends, max_cost, backward, allocation);
    let s = interruptible(py, shape.len(), || {
        guard(|| planners::cost_surface_on_costmap(data, shape, cell, corner_cutting, &q))
    })?;
    surface_dict(py, s)
}

/// A flood of a terrain window from known costs: `labels` holds the cost
/// so far of each cell (`inf` where none); the cells where `roots` is true
/// start the flood at their label, the other finite labels only bound it
/// (a cell is settled, and expanded, only when found cheaper than its
/// label); no cell costing more than `max_cost` is settled. The tile step
/// of `offroad.tiled`'s exact search: `cost` is `inf` wherever the flood
/// settled nothing (not improved). Returns the dict of `cost_surface`.
#[pyfunction]
#[pyo3(signature = (terrain, labels, roots, max_cost, options, vehicle=None))]
#[allow(clippy::needless_pass_by_value)] // pyo3 hands the arrays over by value
pub fn flood_window<'py>(
    py: Python<'py>,
    terrain: &Bound<'py, PyAny>,
    labels: PyReadonlyArray2<'py, f64>,
    roots: PyReadonlyArray2<'py, bool>,
    max_cost: Option<f64>,
    options: &Bound<'py, PyAny>,
    vehicle: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = plan_options(options)?;
    let vehicle = vehicle.map(read_vehicle).transpose()?.unwrap_or_default();
    let layers = Layers::from_terrain(terrain)?;
    let view = layers.view()?;
    let shape = view.shape;
    if shape_of(&labels) != shape || shape_of(&roots) != shape {
        return Err(InvalidInputError::new_err("labels and roots must have the window's shape"));
    }
    let (known, start) = (slice2(&labels, "labels")?, slice2(&roots, "roots")?);
    let mut q = query((Vec::new(), Vec::new()), max_cost, false, false);
    for (o, (&g, &root)) in known.iter().zip(start).enumerate() {
        if g.is_finite() {
            if root {
                q.sources.push(shape.cell(o));
                q.source_costs.push(g);
            } else {
                q.bounds.push((shape.cell(o), g));
            }
        }
    }
    run_on_terrain(py, terrain, (&layers, &view), q, (&opts, &vehicle))
}
