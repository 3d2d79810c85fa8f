//! A strict parser of the ESRI ASCII grid format (`.asc`), the text DEM
//! format of Arc/Info, GDAL's `AAIGrid` driver and most GIS tools.
//!
//! The file is a header of `key value` lines (keys case-insensitive, any
//! order, each at most once), then exactly `nrows × ncols` numbers, row 0 at
//! the top (north, D1). Keys: `ncols`, `nrows`, one of `xllcorner` /
//! `xllcenter`, one of `yllcorner` / `yllcenter`, `cellsize` or both `dx` and
//! `dy`, and optionally `NODATA_value` (cells equal to it become NaN).
//!
//! Strictness, so that a damaged file is never read as a plausible DEM:
//! every byte must be printable ASCII or whitespace; every number must be
//! finite; a missing, duplicate or unknown key, too few values (truncated)
//! or too many (corrupt) is an error naming the problem. Absurd sizes are
//! refused before allocating: the values are counted first, so the one
//! allocation is bounded by the file's own length, and `nrows × ncols` is
//! capped at [`MAX_CELLS`].
//!
//! ```
//! let g = offroad_core::asc::parse(b"ncols 2\nnrows 1\nxllcorner 10\nyllcorner 20\ncellsize 5\n1 2\n").unwrap();
//! assert_eq!((g.rows, g.cols, g.dx, g.dy), (1, 2, 5.0, 5.0));
//! assert_eq!(g.values, vec![1.0, 2.0]);
//! assert_eq!(g.origin(), (10.0, 25.0)); // top-left corner
//! ```

use crate::error::{invalid, Result};

/// The largest `nrows × ncols` accepted (2³² cells, 32 GiB of `f64`): beyond
/// it the header is taken as corrupt.
pub const MAX_CELLS: u64 = 1 << 32;

/// The header keys, lower case.
const KEYS: [&str; 10] = [
    "ncols",
    "nrows",
    "xllcorner",
    "xllcenter",
    "yllcorner",
    "yllcenter",
    "cellsize",
    "dx",
    "dy",
    "nodata_value",
];

/// A parsed ESRI ASCII grid.
#[derive(Debug, Clone, PartialEq)]
pub struct AscGrid {
    /// Number of rows (`nrows`).
    pub rows: usize,
    /// Number of columns (`ncols`).
    pub cols: usize,
    /// Cell width in CRS units (`cellsize` or `dx`).
    pub dx: f64,
    /// Cell height in CRS units (`cellsize` or `dy`).
    pub dy: f64,
    /// x of the grid's lower-left corner (`xllcorner`, or `xllcenter − dx/2`).
    pub x_ll: f64,
    /// y of the grid's lower-left corner (`yllcorner`, or `yllcenter − dy/2`).
    pub y_ll: f64,
    /// The `NODATA_value`, if the header has one.
    pub nodata: Option<f64>,
    /// The values, row-major, row 0 north; nodata cells are NaN.
    pub values: Vec<f64>,
}

impl AscGrid {
    /// The top-left corner `(x0, y0)` of the grid (D1's origin).
    pub fn origin(&self) -> (f64, f64) {
        (self.x_ll, self.y_ll + self.rows as f64 * self.dy)
    }
}

/// Splits on ASCII whitespace without allocating.
fn tokens(text: &[u8]) -> impl Iterator<Item = &[u8]> {
    text.split(u8::is_ascii_whitespace).filter(|t| !t.is_empty())
}

/// A token for a message: at most 40 characters (the text is ASCII, checked first).
fn shown(token: &[u8]) -> String {
    let s = String::from_utf8_lossy(token);
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.into_owned()
    }
}

/// A finite decimal number, or `None`. Rust's float syntax, minus `inf`/`nan`.
fn number(token: &[u8]) -> Option<f64> {
    let s = std::str::from_utf8(token).ok()?;
    s.parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Parses an ESRI ASCII grid (see the module notes for the format and checks).
///
/// # Errors
/// [`crate::OffroadError::InvalidInput`] with a message naming the problem:
/// a non-ASCII byte, an unknown / duplicate / missing header key, a key
/// without a value, a non-numeric or non-finite number, `ncols`/`nrows` not
/// positive integers, a size above [`MAX_CELLS`], a cell size that is not
/// finite and positive, or too few (truncated) or too many (corrupt) values.
pub fn parse(text: &[u8]) -> Result<AscGrid> {
    if let Some(at) = text.iter().position(|&b| !(b.is_ascii_graphic() || b.is_ascii_whitespace())) {
        return Err(invalid(format!(
            "cannot read as an ASCII grid: byte 0x{:02x} at offset {at} is not printable ASCII",
            text[at]
        )));
    }
    let mut header: [Option<f64>; KEYS.len()] = [None; KEYS.len()];
    let mut toks = tokens(text).peekable();
    let mut body_start = 0usize;
    while let Some(&tok) = toks.peek() {
        if !tok[0].is_ascii_alphabetic() {
            break;
        }
        toks.next();
        body_start += 1;
        let key = String::from_utf8_lossy(tok).to_ascii_lowercase();
        let Some(k) = KEYS.iter().position(|&name| name == key) else {
            return Err(invalid(format!("unknown ASCII grid header key '{}'", shown(tok))));
        };
        if header[k].is_some() {
            return Err(invalid(format!("header key '{}' appears twice", shown(tok))));
        }
        let Some(value) = toks.next() else {
            return Err(invalid(format!("header key '{}' has no value", shown(tok))));
        };
        body_start += 1;
        let Some(v) = number(value) else {
            return Err(invalid(format!("header '{key}' has a non-numeric value '{}'", shown(value))));
        };
        header[k] = Some(v);
    }
    let get = |name: &str| header[KEYS.iter().position(|&k| k == name).unwrap_or(0)];
    let (rows, cols) = size(get("nrows"), get("ncols"))?;
    let (dx, dy) = match (get("cellsize"), get("dx"), get("dy")) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return Err(invalid("give either 'cellsize' or 'dx'/'dy', not both"));
        }
        (Some(s), None, None) => (s, s),
        (None, Some(dx), Some(dy)) => (dx, dy),
        _ => return Err(invalid("the ASCII grid header lacks 'cellsize' (or 'dx' and 'dy')")),
    };
    if !(dx > 0.0 && dy > 0.0) {
        return Err(invalid(format!("cell_size_m must be finite and positive, got ({dx}, {dy})")));
    }
    let x_ll = corner(get("xllcorner"), get("xllcenter"), dx, "xllcorner/xllcenter")?;
    let y_ll = corner(get("yllcorner"), get("yllcenter"), dy, "yllcorner/yllcenter")?;
    // Count before allocating: the allocation is then bounded by the text.
    let expected = rows * cols;
    let found = tokens(text).skip(body_start).count();
    if found != expected {
        let what = if found < expected { "truncated" } else { "corrupt" };
        return Err(invalid(format!(
            "{what} ASCII grid: expected {rows} × {cols} = {expected} values, found {found}"
        )));
    }
    let nodata = get("nodata_value");
    let mut values = Vec::with_capacity(expected);
    for tok in tokens(text).skip(body_start) {
        let Some(v) = number(tok) else {
            return Err(invalid(format!("corrupt ASCII grid: '{}' is not a number", shown(tok))));
        };
        values.push(if Some(v) == nodata { f64::NAN } else { v });
    }
    Ok(AscGrid { rows, cols, dx, dy, x_ll, y_ll, nodata, values })
}

/// `(nrows, ncols)` as positive integers whose product is at most [`MAX_CELLS`].
fn size(nrows: Option<f64>, ncols: Option<f64>) -> Result<(usize, usize)> {
    let Some(ncols) = ncols else {
        return Err(invalid("the ASCII grid header lacks 'ncols'"));
    };
    let Some(nrows) = nrows else {
        return Err(invalid("the ASCII grid header lacks 'nrows'"));
    };
    if nrows.fract() != 0.0 || ncols.fract() != 0.0 || nrows < 1.0 || ncols < 1.0 {
        return Err(invalid(format!("ncols and nrows must be positive integers, got {ncols} and {nrows}")));
    }
    // Both are finite and >= 1 here; the product is compared as a float
    // first so that a 1e300 header cannot overflow the integer conversion.
    if nrows * ncols > MAX_CELLS as f64 {
        return Err(invalid(format!(
            "the ASCII grid header declares {nrows} × {ncols} cells, more than the {MAX_CELLS} this reader accepts"
        )));
    }
    Ok((nrows as usize, ncols as usize))
}

/// The lower-left corner coordinate from exactly one of the corner / centre keys.
fn corner(at_corner: Option<f64>, at_center: Option<f64>, cell: f64, names: &str) -> Result<f64> {
    match (at_corner, at_center) {
        (Some(v), None) => Ok(v),
        (None, Some(v)) => Ok(v - 0.5 * cell),
        _ => Err(invalid(format!("the ASCII grid header needs exactly one of {names}"))),
    }
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // values parsed from short decimal text are exact
mod tests {
    use super::*;

    const HEADER: &str = "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n";

    fn err(text: &str) -> String {
        parse(text.as_bytes()).unwrap_err().to_string()
    }

    #[test]
    fn reads_centre_keys_nodata_and_dx_dy() {
        let g = parse(
            b"NCOLS 3\nNROWS 2\nXLLCENTER 10.5\nYLLCENTER 20.5\nDX 1\nDY 2\nNODATA_value -1\n1 2 3\n4 -1 6\n",
        )
        .unwrap();
        assert_eq!((g.rows, g.cols, g.dx, g.dy, g.x_ll, g.y_ll), (2, 3, 1.0, 2.0, 10.0, 19.5));
        assert_eq!(g.nodata, Some(-1.0));
        assert!(g.values[4].is_nan());
        assert_eq!(g.values[5], 6.0);
        assert_eq!(g.origin(), (10.0, 23.5));
    }

    #[test]
    fn every_error_names_its_problem() {
        let cases = [
            (format!("{HEADER}1 2\n3\n"), "truncated ASCII grid: expected 2 × 2 = 4 values, found 3"),
            (format!("{HEADER}1 2\n3 4 5\n"), "corrupt ASCII grid: expected 2 × 2 = 4 values, found 5"),
            (format!("{HEADER}1 2\n3 x4\n"), "corrupt ASCII grid: 'x4' is not a number"),
            (format!("{HEADER}1 2\n3 1e999\n"), "'1e999' is not a number"),
            (HEADER.replace("ncols 2", "ncols 2.5"), "positive integers"),
            (HEADER.replace("ncols 2", "ncols two"), "non-numeric value 'two'"),
            (HEADER.replace("ncols 2", "ncols nan"), "non-numeric value 'nan'"),
            (format!("{HEADER}ncols 2\n1 2 3 4"), "appears twice"),
            (HEADER.replace("cellsize", "colour"), "unknown ASCII grid header key 'colour'"),
            (format!("{HEADER}dx 1\ndy 1\n1 2 3 4"), "either 'cellsize' or 'dx'/'dy'"),
            (HEADER.replace("cellsize 1", "cellsize 0"), "cell_size_m must be finite and positive"),
            (HEADER.replace("yllcorner 0", "yllcenter 0 yllcorner 0"), "exactly one of yllcorner/yllcenter"),
            (String::new(), "lacks 'ncols'"),
            ("ncols".to_string(), "header key 'ncols' has no value"),
            ("ncols 100000 nrows 100000 xllcorner 0 yllcorner 0 cellsize 1".to_string(), "more than the"),
            ("ncols 1e300 nrows 1e300 xllcorner 0 yllcorner 0 cellsize 1".to_string(), "more than the"),
            ("ncols 2 nrows 2\u{7f}".to_string(), "byte 0x7f at offset 15"),
        ];
        for (text, want) in cases {
            let got = err(&text);
            assert!(got.contains(want), "{text:?}: got {got:?}, want {want:?}");
        }
    }

    #[test]
    fn a_huge_declared_size_with_few_values_is_refused_without_allocating() {
        // 4e9 cells declared (32 GB as f64): refused by counting, not by allocating.
        let got = err("ncols 65536 nrows 65536 xllcorner 0 yllcorner 0 cellsize 1\n1 2 3");
        assert!(got.contains("truncated") && got.contains("found 3"), "{got}");
    }
}
