//! numpy <-> row-major slices, with errors that name the argument and the shape expected.
//!
//! Inputs accept anything numpy can turn into numbers (arrays of any real dtype, lists);
//! a C-contiguous float64 array is read in place, a C-contiguous float32 one widened
//! without numpy, anything else is converted once (by numpy).
//! Outputs are either a new float64 array or the caller's `out=` array, which must be
//! float64, C-contiguous, writeable and exactly the shape asked for (never reallocated).

use numpy::{
    IxDyn, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

static NUMPY: PyOnceLock<Py<PyModule>> = PyOnceLock::new();

fn numpy(py: Python<'_>) -> PyResult<&Bound<'_, PyModule>> {
    Ok(NUMPY
        .get_or_try_init(py, || py.import("numpy").map(Bound::unbind))?
        .bind(py))
}

/// Shape as Python prints it: `(1024, 3)`, `(5,)`.
pub(crate) fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// `obj` as a C-contiguous numpy array of `dtype` (float64, int64, bool), converting when
/// needed. `expected` describes the shape for the error message.
fn as_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    dtype: &str,
    kinds: &[u8],
    expected: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    if obj.is_none() {
        return Err(PyTypeError::new_err(format!(
            "`{name}` must be an array shaped {expected}, got None"
        )));
    }
    let np = numpy(obj.py())?;
    // Lists and scalars are read by numpy as they are first, so that their own kind is
    // checked (`[0.9, 2.2]` is not a list of indices), then converted.
    let source = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => np
            .call_method1("asarray", (obj,))
            .and_then(|a| Ok(a.cast_into::<PyUntypedArray>()?))
            .map_err(|e| {
                PyTypeError::new_err(format!(
                    "`{name}` must be an array of numbers shaped {expected}: {e}"
                ))
            })?,
    };
    let kind = source.dtype().kind();
    // An empty list is float64 to numpy, and holds no value of the wrong kind.
    let empty_list = source.len() == 0 && !obj.is_instance_of::<PyUntypedArray>();
    if !kinds.contains(&kind) && !empty_list {
        return Err(PyTypeError::new_err(format!(
            "`{name}` must be a numeric array shaped {expected} (dtype {dtype}), got dtype {}",
            source.dtype()
        )));
    }
    // An unsigned value above the int64 range would wrap to a negative index.
    if dtype == "int64" && kind == b'u' && source.len() > 0 {
        let max = source.call_method0("max")?;
        if max.gt(i64::MAX)? {
            return Err(PyValueError::new_err(format!(
                "`{name}`: {max} is out of range (at most {})",
                i64::MAX
            )));
        }
    }
    let converted = np
        .call_method1("ascontiguousarray", (source, dtype))
        .map_err(|e| {
            PyTypeError::new_err(format!(
                "`{name}` must be an array of numbers shaped {expected}: {e}"
            ))
        })?;
    let a = converted.cast_into::<PyUntypedArray>()?;
    if !kinds.contains(&a.dtype().kind()) {
        return Err(PyTypeError::new_err(format!(
            "`{name}` must be numeric, shaped {expected}"
        )));
    }
    Ok(a)
}

const REAL: &[u8] = b"biuf";

/// Calls `f` with `obj` read as a row-major float64 slice shaped (`rows`, `width`)
/// (`width == 0` means a 1-D array of `rows`). With `broadcast`, a single row shaped
/// (`width`,) (or a scalar, for 1-D) is repeated for every row. `meaning` names the
/// columns in the error message, e.g. "[throttle, brake, steer]".
/// The length of `obj`'s first axis: an array's first dimension or a sequence's length
/// (0 when it has neither; [`with_rows`] then names what shape it wants).
pub(crate) fn leading_len(obj: &Bound<'_, PyAny>) -> usize {
    obj.getattr("shape")
        .ok()
        .and_then(|s| s.extract::<Vec<usize>>().ok())
        .and_then(|s| s.first().copied())
        .or_else(|| obj.len().ok())
        .unwrap_or(0)
}

pub(crate) fn with_rows<R>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: usize,
    width: usize,
    broadcast: bool,
    meaning: &str,
    f: impl FnOnce(&[f64]) -> PyResult<R>,
) -> PyResult<R> {
    let dims = [rows, width];
    let want: &[usize] = if width == 0 { &dims[..1] } else { &dims };
    // Fast path: already a C-contiguous float64 array of the right shape (no message
    // formatted, nothing allocated).
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        if a.is_c_contiguous() && a.shape() == want {
            let ro = a
                .try_readonly()
                .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?;
            return f(ro
                .as_slice()
                .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?);
        }
    }
    // float32 (what gymnasium's Box spaces and most policies give), C-contiguous and of
    // the right shape: widened here (exactly, NaN kept) instead of through numpy's
    // `ascontiguousarray`, which cost 5-10 us per call.
    if let Ok(a) = obj.cast::<PyArrayDyn<f32>>() {
        if a.is_c_contiguous() && a.shape() == want {
            let ro = a
                .try_readonly()
                .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?;
            let wide: Vec<f64> = ro
                .as_slice()
                .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?
                .iter()
                .map(|&x| f64::from(x))
                .collect();
            return f(&wide);
        }
    }
    let expected = format!(
        "{}{}{}",
        shape_str(want),
        if meaning.is_empty() { "" } else { " " },
        meaning
    );
    let a = as_array(obj, name, "float64", REAL, &expected)?;
    let a = a.cast_into::<PyArrayDyn<f64>>()?;
    let shape = a.shape().to_vec();
    let ro = a
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?;
    let data = ro
        .as_slice()
        .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?;
    if shape == want {
        return f(data);
    }
    // numpy gives a scalar the shape (1,) here (`ascontiguousarray` is at least 1-D).
    let single: &[usize] = if width == 0 { &[1] } else { &[width] };
    if broadcast && shape == single && rows > 0 {
        let mut v = Vec::with_capacity(rows * width.max(1));
        for _ in 0..rows {
            v.extend_from_slice(data);
        }
        return f(&v);
    }
    Err(PyValueError::new_err(format!(
        "`{name}` must have shape {expected}{}, got {}",
        if broadcast {
            if width == 0 {
                " or a scalar".to_string()
            } else {
                format!(" or {}", shape_str(single))
            }
        } else {
            String::new()
        },
        shape_str(&shape)
    )))
}

/// 1-D bool array of `rows` (or a scalar when `broadcast`), as a Vec. Numbers are taken
/// when they are 0 or 1; any other value (NaN, 0.5, 2) is a `ValueError` naming its row.
pub(crate) fn bools(
    obj: &Bound<'_, PyAny>,
    name: &str,
    rows: usize,
    broadcast: bool,
) -> PyResult<Vec<bool>> {
    let expected = shape_str(&[rows]);
    let a = as_array(obj, name, "float64", b"biuf", &expected)?;
    let a = a.cast_into::<PyArrayDyn<f64>>()?;
    let ro = a
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?;
    let data = ro
        .as_slice()
        .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?;
    let values = match ro.shape() {
        [n] if *n == rows => data.to_vec(),
        [1] if broadcast && rows > 0 => vec![data[0]; rows],
        s => {
            return Err(PyValueError::new_err(format!(
                "`{name}` must have shape {expected}{}, got {}",
                if broadcast { " or a scalar" } else { "" },
                shape_str(s)
            )))
        }
    };
    values
        .iter()
        .enumerate()
        .map(|(row, &v)| match v {
            0.0 => Ok(false),
            1.0 => Ok(true),
            _ => Err(PyValueError::new_err(format!(
                "`{name}`: row {row} is {v}, not a bool (True/False or 0/1)"
            ))),
        })
        .collect()
}

/// 1-D integer array (any length), as i64.
pub(crate) fn indices(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<i64>> {
    let a = as_array(obj, name, "int64", b"iu", "(K,) of integers")?;
    let a = a.cast_into::<PyArrayDyn<i64>>()?;
    let ro = a
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?;
    match ro.shape() {
        [_] | [] => Ok(ro
            .as_slice()
            .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?
            .to_vec()),
        s => Err(PyValueError::new_err(format!(
            "`{name}` must be 1-D (K,), got shape {}",
            shape_str(s)
        ))),
    }
}

/// 2-D integer array shaped (ny, nx), returned with its shape.
pub(crate) fn grid_i64(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<i64>, usize, usize)> {
    grid(obj, name, "int64", b"iu", "(ny, nx) of integers")
}

/// 2-D float array shaped (ny, nx), returned row-major with its shape.
pub(crate) fn grid_f64(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f64>, usize, usize)> {
    grid(obj, name, "float64", REAL, "(ny, nx)")
}

/// 2-D array of `dtype` shaped (ny, nx), copied out row-major with its shape.
fn grid<T: numpy::Element + Copy>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    dtype: &str,
    kinds: &[u8],
    expected: &str,
) -> PyResult<(Vec<T>, usize, usize)> {
    let a = as_array(obj, name, dtype, kinds, expected)?;
    let a = a.cast_into::<PyArrayDyn<T>>()?;
    let ro = a
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?;
    match *ro.shape() {
        [ny, nx] => Ok((
            ro.as_slice()
                .map_err(|e| PyValueError::new_err(format!("`{name}`: {e}")))?
                .to_vec(),
            ny,
            nx,
        )),
        ref s => Err(PyValueError::new_err(format!(
            "`{name}` must be 2-D (ny, nx), got shape {}",
            shape_str(s)
        ))),
    }
}

/// Fills a float64 array shaped (`rows`, `width`) (or (`rows`,) when `width == 1` and
/// `squeeze`) through `f`: the caller's `out` when given (checked, never reallocated),
/// else a new one. Returns the array filled.
pub(crate) fn with_out<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    rows: usize,
    width: usize,
    squeeze: bool,
    f: impl FnOnce(&mut [f64]) -> PyResult<()>,
) -> PyResult<Bound<'py, PyAny>> {
    let want: Vec<usize> = if width == 1 && squeeze {
        vec![rows]
    } else {
        vec![rows, width]
    };
    let arr = match out {
        None => PyArrayDyn::<f64>::zeros(py, IxDyn(&want), false),
        Some(o) => {
            let a = o.cast::<PyArrayDyn<f64>>().map_err(|_| {
                let got = match o.cast::<PyUntypedArray>() {
                    Ok(u) => format!("an array of dtype {}", u.dtype()),
                    Err(_) => o
                        .get_type()
                        .name()
                        .map_or_else(|_| "?".into(), |n| n.to_string()),
                };
                PyTypeError::new_err(format!(
                    "`out` must be a numpy float64 array shaped {}, got {got}",
                    shape_str(&want)
                ))
            })?;
            if a.shape() != want.as_slice() {
                return Err(PyValueError::new_err(format!(
                    "`out` must have shape {}, got {}",
                    shape_str(&want),
                    shape_str(a.shape())
                )));
            }
            // rust-numpy's slices accept Fortran order too; rows must be C order.
            if !a.is_c_contiguous() {
                return Err(PyValueError::new_err("`out` must be C-contiguous"));
            }
            a.clone()
        }
    };
    {
        let mut rw = arr
            .try_readwrite()
            .map_err(|e| PyValueError::new_err(format!("`out` cannot be written: {e}")))?;
        let s = rw
            .as_slice_mut()
            .map_err(|_| PyValueError::new_err("`out` must be C-contiguous"))?;
        f(s)?;
    }
    Ok(arr.into_any())
}

/// A new float64 array of `shape` holding `data` (row-major).
pub(crate) fn new_array<'py>(
    py: Python<'py>,
    shape: &[usize],
    data: &[f64],
) -> PyResult<Bound<'py, PyAny>> {
    let arr = PyArrayDyn::<f64>::zeros(py, IxDyn(shape), false);
    arr.readwrite()
        .as_slice_mut()
        .map_err(|e| PyValueError::new_err(e.to_string()))?
        .copy_from_slice(data);
    Ok(arr.into_any())
}

/// A count from Python (`n` steps, `threads`): an int in `0..=max` as `T`, or a
/// `ValueError` naming it (PyO3's own conversion to an unsigned type raised a bare
/// `OverflowError` for -1, naming nothing).
pub(crate) fn count<T: TryFrom<i128>>(value: i128, name: &str, max: u128) -> PyResult<T> {
    let fits = u128::try_from(value).is_ok_and(|v| v <= max);
    fits.then(|| T::try_from(value).ok())
        .flatten()
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "`{name}` must be an integer in 0..={max}, got {value}"
            ))
        })
}
