//! One mapping from each core error variant to exactly one Python exception
//! class (one enum in the core, one hierarchy in Python, mapped once here),
//! and [`guard`], which turns any panic into `offroad.InternalError`. The
//! classes live here so that `offroad.errors` re-exports the very objects
//! the native code raises.

use offroad_core::OffroadError as CoreError;
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(offroad, OffroadError, PyException, "Base class of every error offroad raises.");
create_exception!(offroad, InvalidInputError, OffroadError, "An input array, file or value is unusable.");
create_exception!(offroad, InvalidParameterError, OffroadError, "A configuration value is out of range.");
create_exception!(offroad, UnknownNameError, OffroadError, "An unknown planner, smoother or method name.");
create_exception!(offroad, PlanningError, OffroadError, "Base class of the reasons a plan has no path.");
create_exception!(offroad, StartOutsideMapError, PlanningError, "The start lies outside the map.");
create_exception!(offroad, GoalOutsideMapError, PlanningError, "The goal lies outside the map.");
create_exception!(offroad, StartBlockedError, PlanningError, "The start is on an impassable cell.");
create_exception!(offroad, GoalBlockedError, PlanningError, "The goal is on an impassable cell.");
create_exception!(offroad, NoPathError, PlanningError, "The search exhausted every reachable cell.");
create_exception!(offroad, PlannerTimeoutError, PlanningError, "A search limit was hit before the goal.");
create_exception!(offroad, TooLargeError, OffroadError, "The input is too large to process.");
create_exception!(offroad, InternalError, OffroadError, "A bug in offroad: please report it.");

/// Converts a core error into the Python exception of its variant.
#[allow(clippy::needless_pass_by_value)] // consumed by `guard`'s `map_err`
pub fn to_py(err: CoreError) -> PyErr {
    let msg = err.to_string();
    match err {
        CoreError::InvalidInput(_) => InvalidInputError::new_err(msg),
        CoreError::InvalidParameter(_) => InvalidParameterError::new_err(msg),
        CoreError::UnknownName { .. } => UnknownNameError::new_err(msg),
        CoreError::StartOutsideMap(..) => StartOutsideMapError::new_err(msg),
        CoreError::GoalOutsideMap(..) => GoalOutsideMapError::new_err(msg),
        CoreError::StartBlocked(_) | CoreError::StartInFootprint { .. } => StartBlockedError::new_err(msg),
        CoreError::GoalBlocked(_) | CoreError::GoalInFootprint { .. } => GoalBlockedError::new_err(msg),
        CoreError::NoPath(..) => NoPathError::new_err(msg),
        CoreError::Timeout { .. } => PlannerTimeoutError::new_err(msg),
        CoreError::TooLarge(_) => TooLargeError::new_err(msg),
        CoreError::Cancelled => pyo3::exceptions::PyKeyboardInterrupt::new_err(msg),
    }
}

/// Runs `f`, turning a panic into `offroad.InternalError` (last resort: no
/// panic may cross the Python boundary).
pub fn guard<T>(f: impl FnOnce() -> Result<T, CoreError> + std::panic::UnwindSafe) -> PyResult<T> {
    match std::panic::catch_unwind(f) {
        Ok(r) => r.map_err(to_py),
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(ToString::to_string)
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(InternalError::new_err(format!(
                "internal error in offroad's core ({what}); please report this as a bug with the input that caused it"
            )))
        }
    }
}

/// Test hook: panics inside [`guard`], which must turn it into
/// `offroad.InternalError` with the bug-report message (it proves a core
/// panic never crosses the Python boundary).
#[pyfunction]
pub fn _panic_for_tests() -> PyResult<()> {
    guard(|| -> Result<(), CoreError> { panic!("deliberate panic for the test suite") })
}

/// Adds the exception classes and the panic test hook to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("OffroadError", py.get_type::<OffroadError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    m.add("InvalidParameterError", py.get_type::<InvalidParameterError>())?;
    m.add("UnknownNameError", py.get_type::<UnknownNameError>())?;
    m.add("PlanningError", py.get_type::<PlanningError>())?;
    m.add("StartOutsideMapError", py.get_type::<StartOutsideMapError>())?;
    m.add("GoalOutsideMapError", py.get_type::<GoalOutsideMapError>())?;
    m.add("StartBlockedError", py.get_type::<StartBlockedError>())?;
    m.add("GoalBlockedError", py.get_type::<GoalBlockedError>())?;
    m.add("NoPathError", py.get_type::<NoPathError>())?;
    m.add("PlannerTimeoutError", py.get_type::<PlannerTimeoutError>())?;
    m.add("TooLargeError", py.get_type::<TooLargeError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    // An attribute, not an export: `add_function` would list it in `__all__`.
    m.setattr("_panic_for_tests", wrap_pyfunction!(_panic_for_tests, m)?)?;
    Ok(())
}
