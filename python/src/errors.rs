//! The Python exceptions, one class per kind of [`cspace::Error`], and the conversion of a
//! library error into one.

use cspace::Error;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

pyo3::create_exception!(
    cspace,
    CspaceError,
    PyException,
    "Base class of every error cspace raises."
);
pyo3::create_exception!(
    cspace,
    TooLargeError,
    CspaceError,
    "Work, memory or output beyond a limit, refused before it starts."
);
pyo3::create_exception!(
    cspace,
    TaskError,
    CspaceError,
    "The task is not valid TOML, or a field has a value that cannot be used."
);
pyo3::create_exception!(
    cspace,
    UrdfError,
    CspaceError,
    "The URDF could not be parsed or describes an invalid robot."
);
pyo3::create_exception!(
    cspace,
    XacroError,
    CspaceError,
    "A xacro file could not be expanded."
);
pyo3::create_exception!(
    cspace,
    SrdfError,
    CspaceError,
    "The SRDF could not be parsed or names unknown links."
);
pyo3::create_exception!(
    cspace,
    MeshError,
    CspaceError,
    "A mesh file could not be read or is unusable."
);
pyo3::create_exception!(
    cspace,
    PackageNotFoundError,
    CspaceError,
    "A package:// URI names a package on no search path."
);
pyo3::create_exception!(
    cspace,
    MismatchError,
    CspaceError,
    "Two C-spaces that must share their grid do not."
);
pyo3::create_exception!(
    cspace,
    CSpaceFileError,
    CspaceError,
    "A C-space file is not one this version can read."
);

/// The exceptions that are also Python's own, where Python code catches them: `ValueError`s
/// for a value it passed that cannot be used (`ConfigError`, `BlockedError`, a
/// `ConfigError`, and `SettingError`), `OSError`s for a file that cannot be read or written
/// (`FileError`) and an output path that cannot be used (`OutputError`). Made at run time
/// because a class of two bases (`CspaceError` and Python's) is not one `create_exception!`
/// can declare.
pub(crate) struct ValueErrors {
    pub(crate) config: Py<PyType>,
    pub(crate) blocked: Py<PyType>,
    pub(crate) setting: Py<PyType>,
    pub(crate) file: Py<PyType>,
    pub(crate) output: Py<PyType>,
}

pub(crate) static VALUE_ERRORS: PyOnceLock<ValueErrors> = PyOnceLock::new();

pub(crate) fn value_errors(py: Python<'_>) -> PyResult<&ValueErrors> {
    VALUE_ERRORS.get_or_try_init(py, || {
        let class = |name: &str, bases: Vec<Bound<'_, PyAny>>, doc: &str| -> PyResult<Py<PyType>> {
            let namespace = PyDict::new(py);
            namespace.set_item("__doc__", doc)?;
            namespace.set_item("__module__", "cspace")?;
            let made =
                py.get_type::<PyType>()
                    .call1((name, PyTuple::new(py, bases)?, namespace))?;
            Ok(made.cast_into::<PyType>()?.unbind())
        };
        let base = py.get_type::<CspaceError>().into_any();
        let value = py.get_type::<PyValueError>().into_any();
        let config = class(
            "ConfigError",
            vec![base.clone(), value.clone()],
            "A configuration (or another value given to a call) cannot be used.",
        )?;
        let blocked = class(
            "BlockedError",
            vec![config.bind(py).clone().into_any()],
            "A configuration that must be free (a start or goal) is in collision; `pairs` \
             lists the pairs `(a, b)` that block it.",
        )?;
        let setting = class(
            "SettingError",
            vec![base.clone(), value],
            "A setting given to a call (threads, a resolution, speeds, a planner's limits, a \
             combination of options) cannot be used.",
        )?;
        let os = py.get_type::<pyo3::exceptions::PyOSError>().into_any();
        let file = class(
            "FileError",
            vec![base.clone(), os.clone()],
            "A file could not be read or written.",
        )?;
        let output = class(
            "OutputError",
            vec![base, os],
            "An output path cannot be used (it is an input, or its directory cannot be written).",
        )?;
        Ok(ValueErrors {
            config,
            blocked,
            setting,
            file,
            output,
        })
    })
}

/// An exception of a class made at run time ([`value_errors`]).
pub(crate) fn value_error(
    py: Python<'_>,
    pick: fn(&ValueErrors) -> &Py<PyType>,
    message: String,
) -> PyErr {
    match value_errors(py) {
        Ok(types) => PyErr::from_type(pick(types).bind(py).clone(), message),
        Err(failed) => failed,
    }
}

/// The Python exception for a library error; its message names the file, field or value.
pub(crate) fn raise(error: Error) -> PyErr {
    let message = error.to_string();
    match error {
        Error::Io { .. } => Python::attach(|py| value_error(py, |t| &t.file, message)),
        Error::Output { .. } => Python::attach(|py| value_error(py, |t| &t.output, message)),
        Error::TooLarge { .. } | Error::GridTooLarge { .. } => TooLargeError::new_err(message),
        Error::TaskSyntax { .. } | Error::TaskField { .. } => TaskError::new_err(message),
        Error::Urdf { .. } => UrdfError::new_err(message),
        Error::Xacro { .. } => XacroError::new_err(message),
        Error::Srdf { .. } => SrdfError::new_err(message),
        Error::Mesh { .. } => MeshError::new_err(message),
        Error::PackageNotFound { .. } => PackageNotFoundError::new_err(message),
        Error::Config { .. } => Python::attach(|py| value_error(py, |t| &t.config, message)),
        Error::Blocked { pairs, .. } => Python::attach(|py| {
            let error = value_error(py, |t| &t.blocked, message);
            let pairs: Vec<(String, String)> = pairs.into_iter().map(|p| (p.a, p.b)).collect();
            match error.value(py).setattr("pairs", pairs) {
                Ok(()) => error,
                Err(failed) => failed,
            }
        }),
        Error::Setting { .. } => Python::attach(|py| value_error(py, |t| &t.setting, message)),
        Error::Mismatch { .. } => MismatchError::new_err(message),
        Error::CSpaceFile { .. } => CSpaceFileError::new_err(message),
        Error::Interrupted => PyKeyboardInterrupt::new_err(message),
        _ => CspaceError::new_err(message),
    }
}
