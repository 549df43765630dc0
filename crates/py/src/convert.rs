//! numpy <-> Rust conversions, with the argument checks every binding shares: real dtype, shape,
//! length and finiteness. A C-contiguous `float64` array is read without conversion; lists and
//! integer or other float arrays are converted once by `numpy.asarray`.

use nalgebra::{DVector, Dim, Isometry3, Matrix, Matrix3, RawStorage, Vector3};
use numpy::ndarray::{Array2, Array3};
use numpy::{
    PyArray1, PyArray2, PyArray3, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

use crate::error::input_error;

static NUMPY_ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

/// `obj` as a `float64` numpy array of any shape; only real (integer or float) input is accepted.
pub(crate) fn float_array<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
        return Ok(array.clone());
    }
    let py = obj.py();
    let asarray = NUMPY_ASARRAY.import(py, "numpy", "asarray")?;
    let array = asarray
        .call1((obj,))
        .map_err(|err| input_error(format!("{name}: cannot be read as an array ({err})")))?;
    let untyped = array.cast::<PyUntypedArray>()?;
    let dtype = untyped.dtype();
    if !matches!(dtype.kind(), b'f' | b'i' | b'u') {
        return Err(input_error(format!(
            "{name}: expected real numbers, got an array of dtype {}",
            dtype.str()?
        )));
    }
    Ok(array
        .call_method1("astype", ("float64",))?
        .cast_into::<PyArrayDyn<f64>>()?)
}

fn shape_text(shape: &[usize]) -> String {
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    }
}

/// Copies `obj`, which must have exactly `shape`, into `out` (row-major), checking every element
/// is finite.
pub(crate) fn read_exact(
    obj: &Bound<'_, PyAny>,
    name: &str,
    shape: &[usize],
    out: &mut [f64],
) -> PyResult<()> {
    debug_assert_eq!(shape.iter().product::<usize>(), out.len());
    // Fast path: a 1-D contiguous float64 array, the common case in a control loop.
    if shape.len() == 1
        && let Ok(array) = obj.cast::<PyArray1<f64>>()
    {
        let view = array
            .try_readonly()
            .map_err(|err| input_error(format!("{name}: {err}")))?;
        if let Ok(slice) = view.as_slice() {
            if slice.len() != out.len() {
                return Err(input_error(format!(
                    "{name} has shape ({},), expected {}",
                    slice.len(),
                    shape_text(shape)
                )));
            }
            out.copy_from_slice(slice);
            return check_finite(name, out);
        }
    }
    let array = float_array(obj, name)?;
    if array.shape() != shape {
        return Err(input_error(format!(
            "{name} has shape {}, expected {}",
            shape_text(array.shape()),
            shape_text(shape)
        )));
    }
    let view = array
        .try_readonly()
        .map_err(|err| input_error(format!("{name}: {err}")))?;
    for (dst, src) in out.iter_mut().zip(view.as_array().iter()) {
        *dst = *src;
    }
    check_finite(name, out)
}

/// A 1-D argument of any length, checked finite.
pub(crate) fn read_vec(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let array = float_array(obj, name)?;
    if array.ndim() != 1 {
        return Err(input_error(format!(
            "{name} has shape {}, expected a 1-D array",
            shape_text(array.shape())
        )));
    }
    let mut out = vec![0.0; array.len()];
    read_exact(array.as_any(), name, &[out.len()], &mut out)?;
    Ok(out)
}

fn check_finite(name: &str, values: &[f64]) -> PyResult<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(input_error(format!(
            "{name}[{index}] = {} is not finite",
            values[index]
        ))),
    }
}

/// A 3-vector argument.
pub(crate) fn read_vector3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    let mut v = [0.0; 3];
    read_exact(obj, name, &[3], &mut v)?;
    Ok(Vector3::from(v))
}

/// A 3x3 matrix argument.
pub(crate) fn read_matrix3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Matrix3<f64>> {
    let mut m = [0.0; 9];
    read_exact(obj, name, &[3, 3], &mut m)?;
    Ok(Matrix3::from_row_slice(&m))
}

/// A `(n,)` array.
pub(crate) fn vector<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A `(rows, cols)` array from a column-major nalgebra matrix of any size (`M(q)`, a Jacobian,
/// an inertia, a homogeneous pose).
pub(crate) fn matrix<'py, R: Dim, C: Dim, S: RawStorage<f64, R, C>>(
    py: Python<'py>,
    m: &Matrix<f64, R, C, S>,
) -> Bound<'py, PyArray2<f64>> {
    PyArray2::from_owned_array(py, Array2::from_shape_fn(m.shape(), |(i, j)| m[(i, j)]))
}

/// A `(rows, cols)` array from a row-major buffer.
pub(crate) fn rows<'py>(
    py: Python<'py>,
    nrows: usize,
    ncols: usize,
    data: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let array = Array2::from_shape_vec((nrows, ncols), data)
        .map_err(|err| crate::error::Error::new_err(format!("internal shape error: {err}")))?;
    Ok(PyArray2::from_owned_array(py, array))
}

/// `array`, marked read-only (`array.flags.writeable = False`): for the arrays of an immutable
/// result, which must stay equal to the data it pickles.
pub(crate) fn read_only<T>(array: Bound<'_, T>) -> PyResult<Py<T>> {
    array
        .as_any()
        .getattr("flags")?
        .setattr("writeable", false)?;
    Ok(array.unbind())
}

/// The 4x4 homogeneous matrix of a rigid transform.
pub(crate) fn pose<'py>(py: Python<'py>, iso: &Isometry3<f64>) -> Bound<'py, PyArray2<f64>> {
    matrix(py, &iso.to_homogeneous())
}

/// A `(n, 4, 4)` stack of homogeneous matrices.
pub(crate) fn poses<'py>(py: Python<'py>, isos: &[Isometry3<f64>]) -> Bound<'py, PyArray3<f64>> {
    let hs: Vec<_> = isos.iter().map(Isometry3::to_homogeneous).collect();
    PyArray3::from_owned_array(
        py,
        Array3::from_shape_fn((hs.len(), 4, 4), |(k, i, j)| hs[k][(i, j)]),
    )
}

/// A `(3,)` array.
pub(crate) fn vector3<'py>(py: Python<'py>, v: &Vector3<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A payload as Python sees it: `(mass, com_in_tool (3,), inertia_about_com (3, 3))`.
pub(crate) type PayloadTuple<'py> = (f64, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>);

/// `dynamics::Payload` → [`PayloadTuple`].
pub(crate) fn payload<'py>(py: Python<'py>, p: &dynamics::Payload) -> PayloadTuple<'py> {
    (
        p.mass,
        vector3(py, &p.com_in_tool),
        matrix(py, &p.inertia_about_com),
    )
}

/// A `(n,)` array from an nalgebra vector.
pub(crate) fn dvector<'py>(py: Python<'py>, v: &DVector<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// A Python value as the TOML value a case or parameter file would hold: bool, int, float,
/// str, a sequence (also a numpy array) or a dict with string keys. `name` is the argument, for
/// errors.
pub(crate) fn to_toml(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<toml::Value> {
    use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
    if obj.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| input_error(format!("{name}: integer {obj} is out of range")));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(obj.extract()?));
    }
    if let Ok(dict) = obj.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (key, value) in dict.iter() {
            let key: String = key
                .extract()
                .map_err(|_| input_error(format!("{name}: keys must be strings, not {key}")))?;
            let inner = to_toml(&value, &format!("{name}.{key}"))?;
            table.insert(key, inner);
        }
        return Ok(toml::Value::Table(table));
    }
    // numpy scalars and arrays: their Python equivalents
    if obj.hasattr("tolist")? {
        let plain = obj.call_method0("tolist")?;
        if !plain.is(obj) {
            return to_toml(&plain, name);
        }
    }
    if let Ok(items) = obj.try_iter() {
        return items
            .map(|item| to_toml(&item?, name))
            .collect::<PyResult<Vec<_>>>()
            .map(toml::Value::Array);
    }
    Err(input_error(format!(
        "{name}: cannot use a value of type {}",
        obj.get_type().name()?
    )))
}

/// A TOML value as the Python value it reads as.
pub(crate) fn from_toml<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::IntoPyObjectExt;
    use pyo3::types::{PyDict, PyList};
    Ok(match value {
        toml::Value::String(s) => s.into_bound_py_any(py)?,
        toml::Value::Integer(i) => i.into_bound_py_any(py)?,
        toml::Value::Float(x) => x.into_bound_py_any(py)?,
        toml::Value::Boolean(b) => b.into_bound_py_any(py)?,
        toml::Value::Datetime(d) => d.to_string().into_bound_py_any(py)?,
        toml::Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(from_toml(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(table) => {
            let dict = PyDict::new(py);
            for (key, item) in table {
                dict.set_item(key, from_toml(py, item)?)?;
            }
            dict.into_any()
        }
    })
}

/// JSON text as Python objects (`json.loads`).
pub(crate) fn json<'py>(py: Python<'py>, text: &[u8]) -> PyResult<Bound<'py, PyAny>> {
    static LOADS: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    LOADS
        .import(py, "json", "loads")?
        .call1((pyo3::types::PyBytes::new(py, text),))
}
