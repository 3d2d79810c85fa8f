//! The native module `offroad._core`: numpy arrays in → `offroad-core` → numpy
//! arrays out, with errors mapped to the `offroad.OffroadError` hierarchy.
//! No algorithm lives here (STYLE habit 2).

use pyo3::prelude::*;

mod errors;

/// The native module. Its public face is the `offroad` package.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    Ok(())
}
