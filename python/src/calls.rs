//! How a call runs: off the GIL on a thread of its own, Ctrl-C polled, and its Python
//! arguments (steps, methods, dicts) converted to the library's.

use crate::errors::raise;
use cspace::scene::LoadOptions;
use cspace::{Error, Method};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

/// Any serde value as the Python value `json.loads` makes of it (dicts, lists, numbers).
pub(crate) fn to_python<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// Runs `work` on a thread of its own (with the main thread's stack) with the GIL released; every 50 ms the calling thread
/// checks for Ctrl-C (setting `cancel`, which the work sees at its next progress report) and
/// calls `tick`. The work's result, or the first Python error.
pub(crate) fn off_the_gil<T: Send>(
    py: Python<'_>,
    cancel: &AtomicBool,
    work: impl FnOnce() -> Result<T, Error> + Send,
    mut tick: impl FnMut(Python<'_>) -> PyResult<()>,
) -> PyResult<T> {
    std::thread::scope(|s| {
        // The main thread's 8 MiB rather than a spawned thread's 2 MiB: the same work from the
        // CLI runs on the main thread, and the same inputs must not fail only from Python.
        let handle = std::thread::Builder::new()
            .stack_size(8 << 20)
            .spawn_scoped(s, work)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start a thread: {e}")))?;
        let mut failure = None;
        while !handle.is_finished() {
            py.detach(|| std::thread::sleep(Duration::from_millis(50)));
            if failure.is_none() {
                if let Err(e) = py.check_signals().and_then(|()| tick(py)) {
                    cancel.store(true, Ordering::Relaxed);
                    failure = Some(e);
                }
            }
        }
        let outcome = py.detach(|| handle.join());
        match (failure, outcome) {
            (Some(e), _) => Err(e),
            (None, Ok(result)) => result.map_err(raise),
            (None, Err(_)) => Err(PyRuntimeError::new_err(
                "cspace panicked (a bug): please report it with the inputs",
            )),
        }
    })
}

/// A step for every axis (one number) or one per axis, as `cspace compute --step` takes them.
#[derive(FromPyObject)]
pub(crate) enum Steps {
    One(f64),
    PerAxis(Vec<f64>),
}

pub(crate) fn load_options(
    package_paths: Option<Vec<PathBuf>>,
    xacro_args: Option<BTreeMap<String, String>>,
    steps: Option<Steps>,
) -> LoadOptions {
    LoadOptions {
        package_paths: package_paths.unwrap_or_default(),
        xacro_args: xacro_args.unwrap_or_default().into_iter().collect(),
        steps: steps.map(|s| match s {
            Steps::One(step) => vec![step],
            Steps::PerAxis(steps) => steps,
        }),
        ..LoadOptions::default()
    }
}

pub(crate) fn parse_method(method: &str, solid: bool) -> PyResult<Method> {
    match method {
        "point-cloud" if solid => Err(PyValueError::new_err(
            "solid=True needs method=\"surface\": point clouds are sampled surfaces or volumes \
             as the task's `sampling` says",
        )),
        "point-cloud" => Ok(Method::PointCloud),
        "surface" => Ok(Method::Surface { solid }),
        other => Err(PyValueError::new_err(format!(
            "method={other:?}: give \"point-cloud\" or \"surface\""
        ))),
    }
}

/// A method given by name, `None` when neither `method` nor `solid` is (the library's
/// default then applies); `solid` alone means the solid surfaces.
pub(crate) fn optional_method(method: Option<&str>, solid: bool) -> PyResult<Option<Method>> {
    match (method, solid) {
        (None, false) => Ok(None),
        (None, true) => Ok(Some(Method::Surface { solid: true })),
        (Some(m), solid) => parse_method(m, solid).map(Some),
    }
}
