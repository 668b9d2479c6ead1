//! Conversion and validation of numpy input: any numeric dtype, any contiguity; shapes and
//! finiteness checked here, once, with messages that name the argument.

use numpy::{PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn value_error(msg: String) -> PyErr {
    PyValueError::new_err(msg)
}

/// `obj` as a float64 numpy array: zero-copy when it already is one, otherwise converted
/// through `numpy.asarray` after checking that its dtype is numeric (integer or float).
pub fn f64_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(array.readonly());
    }
    let py = obj.py();
    let numpy = py.import("numpy")?;
    let array = numpy
        .call_method1("asarray", (obj,))
        .map_err(|e| value_error(format!("{name}: cannot be read as an array ({e})")))?;
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(value_error(format!(
            "{name}: expected a numeric (integer or float) array, got dtype {}",
            dtype.str()?
        )));
    }
    let array = array.call_method1("astype", ("float64",))?;
    Ok(array.cast_into::<PyArrayDyn<f64>>()?.readonly())
}

/// Check the shape of `array` against `expected` (`None` = any size on that axis).
pub fn check_shape(
    array: &PyReadonlyArrayDyn<'_, f64>,
    name: &str,
    expected: &[Option<usize>],
) -> PyResult<()> {
    let shape = array.shape();
    let ok = shape.len() == expected.len()
        && shape
            .iter()
            .zip(expected)
            .all(|(s, e)| e.is_none_or(|e| *s == e));
    if ok {
        return Ok(());
    }
    let want: Vec<String> = expected
        .iter()
        .enumerate()
        .map(|(k, e)| e.map_or_else(|| ["B", "T", "K"][k.min(2)].to_string(), |v| v.to_string()))
        .collect();
    Err(value_error(format!(
        "{name}: expected shape ({}), got {:?}",
        want.join(", "),
        shape
    )))
}

/// The array's numbers in row-major (C) order, copied only if it is not contiguous.
pub fn values<'a>(array: &'a PyReadonlyArrayDyn<'_, f64>) -> std::borrow::Cow<'a, [f64]> {
    // `as_slice` also accepts Fortran order, whose memory order is not the logical one.
    match array.as_slice() {
        Ok(slice) if array.is_c_contiguous() => std::borrow::Cow::Borrowed(slice),
        _ => std::borrow::Cow::Owned(array.as_array().iter().copied().collect()),
    }
}

/// An output array the caller passes (`out=`): float64, C-contiguous, of exactly `shape`;
/// anything else is a `ValueError` naming what is wrong (nothing is converted). Whether it is
/// writeable and not an input's memory is checked when it is borrowed for writing.
pub fn out_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let array = obj
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| value_error(format!("{name}: expected a float64 numpy array")))?;
    if array.shape() != shape {
        return Err(value_error(format!(
            "{name}: expected shape {shape:?}, got {:?}",
            array.shape()
        )));
    }
    if !array.is_c_contiguous() {
        return Err(value_error(format!("{name}: must be C-contiguous")));
    }
    Ok(array.clone())
}

/// Reject NaN and infinities, naming the first bad index.
pub fn check_finite(values: &[f64], shape: &[usize], name: &str) -> PyResult<()> {
    // One vectorised pass; the search for the culprit only on failure.
    if values.iter().fold(true, |ok, v| ok & v.is_finite()) {
        return Ok(());
    }
    if let Some(pos) = values.iter().position(|v| !v.is_finite()) {
        let mut index = Vec::with_capacity(shape.len());
        let mut rest = pos;
        for dim in shape.iter().rev() {
            index.push(rest % dim.max(&1));
            rest /= dim.max(&1);
        }
        index.reverse();
        return Err(value_error(format!(
            "{name}: value at index {index:?} is not finite ({})",
            values[pos]
        )));
    }
    Ok(())
}

/// A finite `(rows, 3)` table (rows given or free) as `[f64; 3]` rows.
pub fn rows3(obj: &Bound<'_, PyAny>, name: &str, rows: Option<usize>) -> PyResult<Vec<[f64; 3]>> {
    let array = f64_array(obj, name)?;
    check_shape(&array, name, &[rows, Some(3)])?;
    let v = values(&array);
    check_finite(&v, array.shape(), name)?;
    Ok(v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect())
}

/// A finite 1-D vector of `len` numbers (or any length).
pub fn vector(obj: &Bound<'_, PyAny>, name: &str, len: Option<usize>) -> PyResult<Vec<f64>> {
    let array = f64_array(obj, name)?;
    check_shape(&array, name, &[len])?;
    let v = values(&array).into_owned();
    check_finite(&v, array.shape(), name)?;
    Ok(v)
}

/// Row-major `(k, 3)` numbers of 3-vectors.
pub fn flat_vectors(v: &[trunk_kinematics::Vec3]) -> Vec<f64> {
    v.iter().flat_map(|p| [p.x, p.y, p.z]).collect()
}

/// Row-major `(k, 3, 3)` numbers of matrices (nalgebra stores columns first).
pub fn flat_matrices(m: &[trunk_kinematics::Mat3]) -> Vec<f64> {
    m.iter()
        .flat_map(|r| (0..9).map(move |k| r[(k / 3, k % 3)]))
        .collect()
}

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string())
}

/// A number argument (anything with `__float__`; not a str or bytes, and not a bool), or a
/// `ValueError` naming it: Python would raise `TypeError` here, but the binding's one policy
/// is `ValueError` for every bad argument value or type.
pub fn float_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let bad = || value_error(format!("{name}: expected a number, got {}", type_name(obj)));
    if obj.is_instance_of::<pyo3::types::PyBool>()
        || obj.is_instance_of::<pyo3::types::PyString>()
        || obj.is_instance_of::<pyo3::types::PyBytes>()
    {
        return Err(bad());
    }
    obj.extract::<f64>().map_err(|_| bad())
}

/// An optional number argument (`None` is the default).
pub fn opt_float_arg(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<f64>> {
    obj.filter(|o| !o.is_none())
        .map(|o| float_arg(o, name))
        .transpose()
}

/// A non-negative integer argument (a Python or numpy integer, not a bool), or a `ValueError`
/// naming it (also for negative or too large values).
pub fn count_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    let bad = || {
        value_error(format!(
            "{name}: expected a non-negative integer, got {}",
            obj.repr()
                .map_or_else(|_| type_name(obj), |r| r.to_string_lossy().into_owned())
        ))
    };
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(bad());
    }
    let index = obj.call_method0("__index__").map_err(|_| bad())?;
    index.extract::<usize>().map_err(|_| bad())
}

/// An optional non-negative integer argument (`None` is the default).
pub fn opt_count_arg(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<usize>> {
    obj.filter(|o| !o.is_none())
        .map(|o| count_arg(o, name))
        .transpose()
}

/// A `str` argument, or a `ValueError` naming it.
pub fn str_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    obj.cast::<pyo3::types::PyString>()
        .map_err(|_| value_error(format!("{name}: expected a str, got {}", type_name(obj))))?
        .to_str()
        .map(str::to_owned)
        .map_err(|e| value_error(format!("{name}: {e}")))
}

/// A `bool` argument (Python or numpy bool), or a `ValueError` naming it.
pub fn bool_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
    obj.extract::<bool>()
        .map_err(|_| value_error(format!("{name}: expected a bool, got {}", type_name(obj))))
}
