//! Every conversion between Python and the core, in one place.
//!
//! In: numpy input of any numeric dtype and any contiguity, shapes and finiteness checked once
//! with messages that name the argument; scalar, string, path and option arguments taken as
//! Python objects and converted here, so that a wrong type is a `ValueError` (the policy of
//! [`crate::errors`]), not pyo3's `TypeError`. Every array is borrowed through [`readonly`] or
//! [`readwrite`] (an array another call is writing is a `ValueError` naming the argument, not
//! a panic). Out: numpy arrays owning their numbers, every one allocated by [`zeros`]
//! (`MemoryError` when numpy cannot allocate it, not a panic).

use std::path::PathBuf;

use numpy::npyffi::{PY_ARRAY_API, npy_intp};
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyReadwriteArrayDyn,
    PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyMemoryError;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBool, PyBytes, PyString, PyTuple};
use trunk_kinematics::{ColumnMut, Correction, Element, Sphere, Vec3};

use crate::errors::{invalid, to_py};

// --- arrays in ---------------------------------------------------------------------------

/// `obj` as a float64 numpy array: zero-copy when it already is one, otherwise converted
/// through `numpy.asarray` after checking that its dtype is numeric (integer or float).
pub fn f64_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
        return readonly(array, name);
    }
    let py = obj.py();
    let numpy = py.import("numpy")?;
    let array = numpy
        .call_method1("asarray", (obj,))
        .map_err(|e| invalid(format!("{name}: cannot be read as an array ({e})")))?;
    let dtype = array.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(invalid(format!(
            "{name}: expected a numeric (integer or float) array, got dtype {}",
            dtype.str()?
        )));
    }
    let array = array.call_method1("astype", ("float64",))?;
    readonly(&array.cast_into::<PyArrayDyn<f64>>()?, name)
}

/// Borrow an input array for reading: a `ValueError` naming the argument while another call
/// writes into it (an `out=` of `fk_batch` on another thread, say), instead of numpy's
/// panic.
pub fn readonly<'py, T: numpy::Element>(
    array: &Bound<'py, PyArrayDyn<T>>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, T>> {
    array.try_readonly().map_err(|_| {
        invalid(format!(
            "{name}: the array is being written by another call (the out= of a call in \
             progress); pass a copy, or wait for that call"
        ))
    })
}

/// Borrow an array for writing: a `ValueError` naming the argument when it is read-only,
/// or read or written by another call (an input of this one included).
pub fn readwrite<'py, T: numpy::Element>(
    array: &Bound<'py, PyArrayDyn<T>>,
    name: &str,
) -> PyResult<PyReadwriteArrayDyn<'py, T>> {
    array.try_readwrite().map_err(|e| {
        invalid(format!(
            "{name}: not writeable or shared with an input or another call in progress ({e:?})"
        ))
    })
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
    let want = if want.len() == 1 {
        format!("({},)", want[0])
    } else {
        format!("({})", want.join(", "))
    };
    Err(invalid(format!(
        "{name}: expected shape {want}, got {}",
        shape_text(shape)
    )))
}

/// A shape in Python's notation, the one of every message: `(3,)`, `(6, 3)`, `()`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => {
            let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
            format!("({})", dims.join(", "))
        }
    }
}

/// The array's numbers in row-major (C) order, copied only if it is not contiguous (a view
/// such as `np.broadcast_to` can describe more numbers than memory holds: `MemoryError`).
pub fn values<'a>(
    array: &'a PyReadonlyArrayDyn<'_, f64>,
    name: &str,
) -> PyResult<std::borrow::Cow<'a, [f64]>> {
    // `as_slice` also accepts Fortran order, whose memory order is not the logical one.
    match array.as_slice() {
        Ok(slice) if array.is_c_contiguous() => Ok(std::borrow::Cow::Borrowed(slice)),
        _ => {
            let len = array.len();
            let mut copy = fallible_vec(name, len)?;
            copy.extend(array.as_array().iter().copied());
            Ok(std::borrow::Cow::Owned(copy))
        }
    }
}

/// An empty vector with room for `len` items, or `MemoryError` naming the argument whose size
/// asked for it: every allocation whose size comes from the input goes through here (or
/// through the core's, which reports [`trunk_kinematics::Error`]), never an abort.
pub fn fallible_vec<T>(name: &str, len: usize) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(|_| {
        let bytes = (len as f64) * std::mem::size_of::<T>() as f64;
        pyo3::exceptions::PyMemoryError::new_err(format!(
            "{name}: cannot allocate {bytes:.3e} bytes for its {len} values"
        ))
    })?;
    Ok(v)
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
        return Err(invalid(format!(
            "{name}: value at index {} is not finite ({})",
            shape_text(&index),
            values[pos]
        )));
    }
    Ok(())
}

/// A finite numeric array of the `expected` shape (`None` = any size on that axis), its
/// row-major numbers handed to `read`.
pub fn finite<R>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    expected: &[Option<usize>],
    read: impl FnOnce(&[f64]) -> R,
) -> PyResult<R> {
    let array = f64_array(obj, name)?;
    check_shape(&array, name, expected)?;
    let v = values(&array, name)?;
    check_finite(&v, array.shape(), name)?;
    Ok(read(&v))
}

/// Obstacle spheres: a finite `(k, 4)` array named `name`, rows `(x, y, z, radius)` (the core
/// checks the radii).
pub fn spheres(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<Sphere>> {
    let array = f64_array(obj, name)?;
    if !matches!(array.shape(), [_, 4]) {
        return Err(invalid(format!(
            "{name}: expected (k, 4): x, y, z, radius, got shape {}",
            shape_text(array.shape())
        )));
    }
    let v = values(&array, name)?;
    check_finite(&v, array.shape(), name)?;
    let mut out = fallible_vec(name, v.len() / 4)?;
    out.extend(
        v.chunks_exact(4)
            .map(|c| Sphere::new(Vec3::new(c[0], c[1], c[2]), c[3])),
    );
    Ok(out)
}

/// A finite `(rows, 3)` table (rows given or free) as `[f64; 3]` rows.
pub fn rows3(obj: &Bound<'_, PyAny>, name: &str, rows: Option<usize>) -> PyResult<Vec<[f64; 3]>> {
    finite(obj, name, &[rows, Some(3)], |v| {
        let rows = v.as_chunks::<3>().0;
        let mut out = fallible_vec(name, rows.len())?;
        out.extend_from_slice(rows);
        Ok(out)
    })?
}

/// The activation angles of one configuration of `n` links: a finite `(n, 3)` array, or the
/// same numbers flat, `(3n,)` (`angles.ravel()`, a row of a CSV file), as rows.
pub fn configuration(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<[f64; 3]>> {
    let array = f64_array(obj, name)?;
    let shape = array.shape();
    if shape != [n, 3] && shape != [3 * n] {
        return Err(invalid(format!(
            "{name}: expected shape ({n}, 3) or ({},), got {}",
            3 * n,
            shape_text(shape)
        )));
    }
    let v = values(&array, name)?;
    check_finite(&v, shape, name)?;
    let mut out = fallible_vec(name, n)?;
    out.extend_from_slice(v.as_chunks::<3>().0);
    Ok(out)
}

/// Raw numbers of an array of exactly `shape` (any values, NaN included), row-major: the state
/// of a pickled result, which holds what the result held.
pub fn exact(obj: &Bound<'_, PyAny>, name: &str, shape: &[usize]) -> PyResult<Vec<f64>> {
    let array = f64_array(obj, name)?;
    if array.shape() != shape {
        return Err(invalid(format!(
            "{name}: expected shape {}, got {}",
            shape_text(shape),
            shape_text(array.shape())
        )));
    }
    Ok(values(&array, name)?.into_owned())
}

/// The `len` items of a pickled result's state (a tuple), or a `ValueError` naming `name`.
pub fn state_items<'py>(
    state: &Bound<'py, PyAny>,
    name: &str,
    len: usize,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let items: Vec<Bound<'py, PyAny>> = state
        .cast::<PyTuple>()
        .map(|t| t.iter().collect())
        .map_err(|_| invalid(format!("{name}: expected a tuple of {len} items")))?;
    if items.len() != len {
        return Err(invalid(format!("{name}: expected a tuple of {len} items")));
    }
    Ok(items)
}

/// One finite 3-vector.
pub fn vec3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    finite(obj, name, &[Some(3)], |v| [v[0], v[1], v[2]])
}

/// A finite 1-D vector of `len` numbers (or any length).
pub fn vector(obj: &Bound<'_, PyAny>, name: &str, len: Option<usize>) -> PyResult<Vec<f64>> {
    finite(obj, name, &[len], |v| {
        let mut out = fallible_vec(name, v.len())?;
        out.extend_from_slice(v);
        Ok(out)
    })?
}

/// A batch of configurations, `name` of shape `(B, n, 3)`, handed to `work` as `B * n` rows
/// with `B`. Finiteness is left to the core, which checks it next to the work (in parallel,
/// chunk by chunk); when `work` fails on a non-finite value, the error names it by its
/// `(B, n, 3)` index instead.
pub fn configurations<R>(
    obj: &Bound<'_, PyAny>,
    name: &str,
    n: usize,
    work: impl FnOnce(&[[f64; 3]], usize) -> PyResult<R>,
) -> PyResult<R> {
    let array = f64_array(obj, name)?;
    check_shape(&array, name, &[None, Some(n), Some(3)])?;
    let v = values(&array, name)?;
    work(v.as_chunks::<3>().0, array.shape()[0]).map_err(|e| {
        // Only the core's ValueError can be about a non-finite value (not a KeyboardInterrupt,
        // which must not wait for a pass over the whole input).
        if !e.is_instance_of::<pyo3::exceptions::PyValueError>(obj.py()) {
            return e;
        }
        check_finite(&v, array.shape(), name).err().unwrap_or(e)
    })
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
        .map_err(|_| invalid(format!("{name}: expected a float64 numpy array")))?;
    if array.shape() != shape {
        return Err(invalid(format!(
            "{name}: expected shape {}, got {}",
            shape_text(shape),
            shape_text(array.shape())
        )));
    }
    if !array.is_c_contiguous() {
        return Err(invalid(format!("{name}: must be C-contiguous")));
    }
    Ok(array.clone())
}

// --- scalars, strings and paths in ---------------------------------------------------------

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "?".into(), |n| n.to_string())
}

/// `repr(obj)` (its type name if even that fails), for messages.
fn shown(obj: &Bound<'_, PyAny>) -> String {
    obj.repr()
        .map_or_else(|_| type_name(obj), |r| r.to_string_lossy().into_owned())
}

/// A number argument (anything with `__float__`; not a str or bytes, and not a bool), or a
/// `ValueError` naming it: Python would raise `TypeError` here, but the binding's one policy
/// is `ValueError` for every bad argument value or type.
pub fn float_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    let bad = || invalid(format!("{name}: expected a number, got {}", type_name(obj)));
    if obj.is_instance_of::<PyBool>()
        || obj.is_instance_of::<PyString>()
        || obj.is_instance_of::<PyBytes>()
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

/// An integer argument (a Python or numpy integer, anything with `__index__`, not a bool)
/// that fits `T`, or a `ValueError` "`name`: expected `what`, got ..." (also for values out of
/// `T`'s range).
pub fn integer_arg<'py, T: FromPyObjectOwned<'py>>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    what: &str,
) -> PyResult<T> {
    let bad = || invalid(format!("{name}: expected {what}, got {}", shown(obj)));
    if obj.is_exact_instance_of::<pyo3::types::PyInt>() {
        // A plain int, the common case: no `__index__` call to look up.
        return obj.extract::<T>().map_err(|_| bad());
    }
    if obj.is_instance_of::<PyBool>() {
        return Err(bad());
    }
    let index = obj.call_method0("__index__").map_err(|_| bad())?;
    index.extract::<T>().map_err(|_| bad())
}

/// A non-negative integer argument (see [`integer_arg`]).
pub fn count_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<usize> {
    integer_arg(obj, name, "a non-negative integer")
}

/// An optional non-negative integer argument (`None` is the default).
pub fn opt_count_arg(obj: Option<&Bound<'_, PyAny>>, name: &str) -> PyResult<Option<usize>> {
    obj.filter(|o| !o.is_none())
        .map(|o| count_arg(o, name))
        .transpose()
}

/// A `str` argument, or a `ValueError` naming it.
pub fn str_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    obj.cast::<PyString>()
        .map_err(|_| invalid(format!("{name}: expected a str, got {}", type_name(obj))))?
        .to_str()
        .map(str::to_owned)
        .map_err(|e| invalid(format!("{name}: {e}")))
}

/// An optional `str` argument naming a choice the core parses (a method, a policy, an
/// activation order): `default` for `None`, else the core's `ValueError` for an unknown name.
pub fn choice_arg<T>(obj: Option<&Bound<'_, PyAny>>, name: &str, default: T) -> PyResult<T>
where
    T: std::str::FromStr<Err = trunk_kinematics::Error>,
{
    match obj.filter(|o| !o.is_none()) {
        None => Ok(default),
        Some(o) => str_arg(o, name)?.parse().map_err(to_py),
    }
}

/// A `bool` argument (Python or numpy bool), or a `ValueError` naming it.
pub fn bool_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<bool> {
    obj.extract::<bool>()
        .map_err(|_| invalid(format!("{name}: expected a bool, got {}", type_name(obj))))
}

/// A non-empty path argument (`str` or `os.PathLike`), or a `ValueError` naming it.
pub fn path_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<PathBuf> {
    let path: PathBuf = obj.extract().map_err(|_| {
        invalid(format!(
            "{name}: expected a str or os.PathLike, got {}",
            type_name(obj)
        ))
    })?;
    if path.as_os_str().is_empty() {
        return Err(invalid(format!("{name}: must not be empty")));
    }
    Ok(path)
}

// --- arrays out ----------------------------------------------------------------------------

/// A new zero-filled C-contiguous numpy array of `shape`: numpy's own allocation (calloc:
/// pages mapped on first touch; huge pages where the kernel offers them), and `MemoryError`
/// naming `what` (the call whose result it is) when it cannot be had, instead of numpy's
/// panic. Every array the binding returns is made here.
pub fn zeros<'py, T: numpy::Element>(
    py: Python<'py>,
    shape: &[usize],
    what: &str,
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let items = shape.iter().try_fold(1usize, |a, &d| a.checked_mul(d));
    let bytes = items
        .and_then(|k| k.checked_mul(std::mem::size_of::<T>()))
        .filter(|&b| isize::try_from(b).is_ok());
    let fail = |detail: String| {
        PyMemoryError::new_err(format!(
            "{what}: cannot allocate its result of shape {}{detail}",
            shape_text(shape)
        ))
    };
    let Some(bytes) = bytes else {
        return Err(fail(" (more bytes than an address space holds)".into()));
    };
    let mut dims: Vec<npy_intp> = shape.iter().map(|&d| d as npy_intp).collect();
    // SAFETY: `dims` holds `dims.len()` sizes whose product fits in `isize` bytes; numpy steals
    // the reference to the descriptor; the result is a new reference to an array of `T`, or
    // null with a Python exception set.
    unsafe {
        let ptr = PY_ARRAY_API.PyArray_Zeros(
            py,
            dims.len() as std::ffi::c_int,
            dims.as_mut_ptr(),
            T::get_dtype(py).into_dtype_ptr(),
            0,
        );
        if ptr.is_null() {
            let cause = PyErr::take(py).map_or_else(String::new, |e| format!(": {e}"));
            return Err(fail(format!(
                " ({bytes:.3e} bytes){cause}",
                bytes = bytes as f64
            )));
        }
        Ok(Bound::from_owned_ptr(py, ptr).cast_into_unchecked())
    }
}

/// A new zero-filled array of `shape` of `element`'s dtype (made by [`zeros`]): a column of
/// a per-step table ([`trunk_kinematics::COLUMNS`]).
pub fn zeros_of<'py>(
    py: Python<'py>,
    element: Element,
    shape: &[usize],
    what: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let array = match element {
        Element::F64 => zeros::<f64>(py, shape, what)?.into_any(),
        Element::U8 => zeros::<u8>(py, shape, what)?.into_any(),
        Element::U32 => zeros::<u32>(py, shape, what)?.into_any(),
    };
    Ok(array.cast_into::<PyUntypedArray>()?)
}

/// `obj` as a numpy array of `element`'s dtype exactly (no conversion), or a `ValueError`
/// naming `name`.
pub fn of_element<'py>(
    obj: Bound<'py, PyAny>,
    element: Element,
    name: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let fits = match element {
        Element::F64 => obj.cast::<PyArrayDyn<f64>>().is_ok(),
        Element::U8 => obj.cast::<PyArrayDyn<u8>>().is_ok(),
        Element::U32 => obj.cast::<PyArrayDyn<u32>>().is_ok(),
    };
    if !fits {
        return Err(invalid(format!(
            "{name}: expected a {} numpy array",
            element.name()
        )));
    }
    Ok(obj.cast_into::<PyUntypedArray>()?)
}

/// An array of `element`'s dtype borrowed for writing ([`readwrite`]), to hand its numbers to
/// the core as a [`ColumnMut`].
pub enum Writing<'py> {
    /// A float64 array.
    F64(PyReadwriteArrayDyn<'py, f64>),
    /// A uint8 array.
    U8(PyReadwriteArrayDyn<'py, u8>),
    /// A uint32 array.
    U32(PyReadwriteArrayDyn<'py, u32>),
}

impl<'py> Writing<'py> {
    /// Borrow `array` (of `element`'s dtype) for writing; errors name `what`.
    pub fn new(
        array: &Bound<'py, PyUntypedArray>,
        element: Element,
        what: &str,
    ) -> PyResult<Writing<'py>> {
        Ok(match element {
            Element::F64 => Writing::F64(readwrite(array.cast::<PyArrayDyn<f64>>()?, what)?),
            Element::U8 => Writing::U8(readwrite(array.cast::<PyArrayDyn<u8>>()?, what)?),
            Element::U32 => Writing::U32(readwrite(array.cast::<PyArrayDyn<u32>>()?, what)?),
        })
    }

    /// The array's numbers, flat in row-major order (a `ValueError` naming `what` if it is not
    /// C-contiguous).
    pub fn column(&mut self, what: &str) -> PyResult<ColumnMut<'_>> {
        let contiguous = |e| invalid(format!("{what}: {e}"));
        Ok(match self {
            Writing::F64(a) => ColumnMut::F64(a.as_slice_mut().map_err(contiguous)?),
            Writing::U8(a) => ColumnMut::U8(a.as_slice_mut().map_err(contiguous)?),
            Writing::U32(a) => ColumnMut::U32(a.as_slice_mut().map_err(contiguous)?),
        })
    }
}

/// A numpy array of `shape` holding `v` (made by [`zeros`]; for the small results: a pose, a
/// solution, a Jacobian).
pub fn array<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    v: &[T],
    shape: &[usize],
    what: &str,
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let out = zeros::<T>(py, shape, what)?;
    readwrite(&out, what)?
        .as_slice_mut()
        .map_err(|e| invalid(format!("{what}: {e}")))?
        .copy_from_slice(v);
    Ok(out)
}

/// [`array`], read-only: what a robot was built from, which its getters show but cannot change
/// (assigning into one raises numpy's `ValueError`, rather than changing a copy silently).
pub fn frozen<'py, T: numpy::Element + Copy>(
    py: Python<'py>,
    v: &[T],
    shape: &[usize],
    what: &str,
) -> PyResult<Bound<'py, PyArrayDyn<T>>> {
    let out = array(py, v, shape, what)?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("write", false)?;
    out.call_method("setflags", (), Some(&kwargs))?;
    Ok(out)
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

/// Row-major `(k, 3)` numbers of rows of activation angles.
pub fn flat_rows(rows: &[[f64; 3]]) -> Vec<f64> {
    rows.as_flattened().to_vec()
}

/// The correction table of `n` links as `(fx, fy)` pairs, `(n, 2)` row-major, and sequence
/// codes S, `(n,)` (1: x then y, 2: y then x; [`trunk_kinematics::Sequence::index`]); NaN
/// pairs and code 0 without a table (`corrections` empty: the Jacobian baselines).
pub fn correction_table(corrections: &[Correction], n: usize) -> (Vec<f64>, Vec<u8>) {
    if corrections.len() != n {
        return (vec![f64::NAN; 2 * n], vec![0; n]);
    }
    let pairs = corrections.iter().flat_map(|c| [c.fx, c.fy]).collect();
    let sequences = corrections.iter().map(|c| c.sequence.index()).collect();
    (pairs, sequences)
}

/// The `trunk_kinematics.Status` member (a Python `IntEnum`) of a core status: the member of
/// its code ([`trunk_kinematics::Status::code`]), the members looked up once.
pub fn status<'py>(
    py: Python<'py>,
    status: trunk_kinematics::Status,
) -> PyResult<Bound<'py, PyAny>> {
    static MEMBERS: PyOnceLock<Py<PyTuple>> = PyOnceLock::new();
    let members = MEMBERS.get_or_try_init(py, || {
        let class = py.import("trunk_kinematics._status")?.getattr("Status")?;
        let members = (0..trunk_kinematics::STATUS_NAMES.len())
            .map(|code| class.call1((code,)))
            .collect::<PyResult<Vec<_>>>()?;
        PyResult::Ok(PyTuple::new(py, members)?.unbind())
    })?;
    members.bind(py).get_item(usize::from(status.code()))
}
