//! The `cspace` Python package's native module (`cspace._cspace`): thin wrappers over the
//! library's public API, and nothing the library does not do. Long work runs with the GIL
//! released on a thread of its own, which signals the calling thread when it ends; the calling
//! thread checks for Ctrl-C (and reports progress) every 50 ms meanwhile (brief calls run where
//! they are called, see `calls::briefly`); errors become one Python exception class per kind
//! of [`cspace::Error`].

mod calls;
mod coordination;
mod cspace_class;
mod errors;
mod scene;

use crate::calls::{off_the_gil, to_python};
use crate::cspace_class::CSpace;
use crate::errors::*;
use crate::scene::Scene;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// Reads a C-space file (`.npz`) written by `cspace compute` or `CSpace.save`, checking its
/// format and that its occupancy and factors agree.
#[pyfunction]
fn load(py: Python<'_>, path: PathBuf) -> PyResult<CSpace> {
    let cancel = AtomicBool::new(false);
    let inner = off_the_gil(py, &cancel, || cspace::store::read(&path), |_| Ok(()))?;
    Ok(CSpace { inner })
}

/// The cells of `array` ("occupancy", or a factor's pair name "a--b") of the finished store
/// at `path` over the box `starts..stops` (one pair per axis of the array), read chunk by
/// chunk and each chunk checked against its unit's record (count and content hash), as
/// every reader of cspace's checks them: `cspace.distributed.open` builds Dask arrays of it.
#[pyfunction]
fn read_store_box<'py>(
    py: Python<'py>,
    path: PathBuf,
    array: &str,
    starts: Vec<usize>,
    stops: Vec<usize>,
) -> PyResult<Bound<'py, numpy::PyArray<u8, numpy::IxDyn>>> {
    use cspace::cspace::Regions;
    use numpy::PyArrayMethods;
    if starts.len() != stops.len() || starts.iter().zip(&stops).any(|(a, b)| a > b) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "starts {starts:?} and stops {stops:?}: give one start and one stop, no smaller, per axis"
        )));
    }
    let ranges: Vec<std::ops::Range<usize>> =
        starts.iter().zip(&stops).map(|(&a, &b)| a..b).collect();
    let cancel = AtomicBool::new(false);
    let cells = off_the_gil(
        py,
        &cancel,
        || {
            let store = cspace::store::StoredCSpace::open(&path)?;
            if array == "occupancy" {
                return store.occupancy_in(&ranges);
            }
            let k = store
                .meta()
                .factors
                .iter()
                .position(|f| format!("{}--{}", f.a, f.b) == array)
                .ok_or_else(|| cspace::Error::Setting {
                    setting: cspace::Setting::Factor,
                    message: format!(
                        "{array:?}: the store holds \"occupancy\" and the factors {:?}",
                        store
                            .meta()
                            .factors
                            .iter()
                            .map(|f| format!("{}--{}", f.a, f.b))
                            .collect::<Vec<_>>()
                    ),
                })?;
            store.factor(k, &ranges)
        },
        |_| Ok(()),
    )?;
    let shape: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
    numpy::PyArray::from_vec(py, cells).reshape(shape)
}

/// A C-space from `.npz` bytes (an unpickled `CSpace`), checked as `load` checks a file.
#[pyfunction]
fn _cspace_from_npz(py: Python<'_>, bytes: Vec<u8>) -> PyResult<CSpace> {
    let cancel = AtomicBool::new(false);
    let inner = off_the_gil(
        py,
        &cancel,
        || cspace::cspace::read_npz_bytes(&bytes, std::path::Path::new("<pickle>")),
        |_| Ok(()),
    )?;
    Ok(CSpace { inner })
}

/// Runs the `cspace` command line on `argv` (the program's name first) and returns its exit
/// status: the package's `cspace` console script. The work runs with the GIL released.
#[pyfunction]
fn _run_cli(py: Python<'_>, argv: Vec<String>) -> i32 {
    let code = py.detach(|| cspace::cli::main(argv));
    // ExitCode hides its number but compares: the one it equals (2 for an infeasible
    // coordination, 1 for an error, ...), as the binary would exit.
    (0..=255u8)
        .find(|&k| code == std::process::ExitCode::from(k))
        .map_or(1, i32::from)
}

/// Where two C-spaces over the same grid differ: a dict with "cells", "occupied_either",
/// "only_first", "only_second" and, per pair with factors in both, the differing cells its
/// factors account for ("pairs").
#[pyfunction]
fn compare<'py>(
    py: Python<'py>,
    first: &Bound<'py, CSpace>,
    second: &Bound<'py, CSpace>,
) -> PyResult<Bound<'py, PyAny>> {
    let (a, b) = (&first.get().inner, &second.get().inner);
    let cancel = AtomicBool::new(false);
    let comparison = off_the_gil(py, &cancel, || cspace::cspace::compare(a, b), |_| Ok(()))?;
    to_python(py, &comparison)
}

/// Writes the paper's double-turret example (URDF, meshes, `task.toml`) into `directory`
/// and returns the task file's path.
#[pyfunction]
fn write_example(directory: PathBuf) -> PyResult<PathBuf> {
    let files = cspace::scene::example::write_double_turret(&directory).map_err(raise)?;
    Ok(files.task)
}

#[pymodule]
fn _cspace(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Scene>()?;
    m.add_class::<CSpace>()?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(coordination::coordinate, m)?)?;
    m.add_function(wrap_pyfunction!(
        coordination::write_coordination_example,
        m
    )?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(read_store_box, m)?)?;
    m.add_function(wrap_pyfunction!(_cspace_from_npz, m)?)?;
    m.add_function(wrap_pyfunction!(_run_cli, m)?)?;
    m.add_function(wrap_pyfunction!(write_example, m)?)?;
    let py = m.py();
    m.add("CspaceError", py.get_type::<CspaceError>())?;
    m.add("TooLargeError", py.get_type::<TooLargeError>())?;
    m.add("TaskError", py.get_type::<TaskError>())?;
    m.add("UrdfError", py.get_type::<UrdfError>())?;
    m.add("XacroError", py.get_type::<XacroError>())?;
    m.add("SrdfError", py.get_type::<SrdfError>())?;
    m.add("MeshError", py.get_type::<MeshError>())?;
    m.add(
        "PackageNotFoundError",
        py.get_type::<PackageNotFoundError>(),
    )?;
    let made = value_errors(py)?;
    m.add("ConfigError", made.config.clone_ref(py))?;
    m.add("BlockedError", made.blocked.clone_ref(py))?;
    m.add("SettingError", made.setting.clone_ref(py))?;
    m.add("FileError", made.file.clone_ref(py))?;
    m.add("OutputError", made.output.clone_ref(py))?;
    m.add("MismatchError", py.get_type::<MismatchError>())?;
    m.add("CSpaceFileError", py.get_type::<CSpaceFileError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
