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
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// Runs `work`, which is known to be brief (a few milliseconds at most), with the GIL released
/// and no thread of its own: Ctrl-C is not polled, so that a call costs its work plus a few
/// microseconds (a one-configuration query from a planner's loop). With one thread to run on,
/// `work(false)` runs on the calling thread (handing it to the pool's one thread and back
/// cost some 30 us a call); otherwise `work(true)` runs in the package's pool, in parallel.
/// Longer work goes through [`off_the_gil`].
pub(crate) fn briefly<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(bool) -> Result<T, Error> + Send,
) -> PyResult<T> {
    let pool = worker_pool()?;
    py.detach(|| {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            if pool.current_num_threads() == 1 {
                work(false)
            } else {
                pool.install(|| work(true))
            }
        }))
    })
    .map_err(|_| panicked())?
    .map_err(raise)
}

fn panicked() -> PyErr {
    PyRuntimeError::new_err("cspace panicked (a bug): please report it with the inputs")
}

/// Any serde value as the Python value `json.loads` makes of it (dicts, lists, numbers).
pub(crate) fn to_python<'py>(
    py: Python<'py>,
    value: &impl serde::Serialize,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The thread pool the package's work runs in: rayon's global pool is not fork-safe (its
/// threads are not in a forked child, which then waits for them for ever: a
/// `multiprocessing` worker forked after any parallel call hung), so the package keeps a
/// pool of its own and makes it again in a process other than the one that made it.
fn worker_pool() -> PyResult<Arc<rayon::ThreadPool>> {
    static POOL: Mutex<Option<(u32, Arc<rayon::ThreadPool>)>> = Mutex::new(None);
    let mut held = POOL.lock().unwrap_or_else(|e| e.into_inner());
    let pid = std::process::id();
    if let Some((made_in, pool)) = held.as_ref() {
        if *made_in == pid {
            return Ok(pool.clone());
        }
        // A forked child's copy of the parent's pool: its threads are not here. Leaked, not
        // dropped: dropping would wait for them.
        std::mem::forget(held.take());
    }
    let pool = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .stack_size(8 << 20)
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start threads: {e}")))?,
    );
    *held = Some((pid, pool.clone()));
    Ok(pool)
}

/// Runs `work` on a thread of its own (with the main thread's stack) with the GIL released,
/// and returns as soon as it is done: the calling thread waits on a condition variable the
/// work's thread signals when it ends (polling every 50 ms made each call cost at least
/// 50 ms), so that a call costs the work plus some microseconds. While the work
/// runs, every 50 ms the calling thread checks for Ctrl-C (setting `cancel`, which the work
/// sees at its next progress report) and calls `tick`. The work's result, or the first Python
/// error.
pub(crate) fn off_the_gil<T: Send>(
    py: Python<'_>,
    cancel: &AtomicBool,
    work: impl FnOnce() -> Result<T, Error> + Send,
    mut tick: impl FnMut(Python<'_>) -> PyResult<()>,
) -> PyResult<T> {
    let finished = (std::sync::Mutex::new(false), std::sync::Condvar::new());
    let pool = worker_pool()?;
    std::thread::scope(|s| {
        // The main thread's 8 MiB rather than a spawned thread's 2 MiB: the same work from the
        // CLI runs on the main thread, and the same inputs must not fail only from Python.
        let handle = std::thread::Builder::new()
            .stack_size(8 << 20)
            .spawn_scoped(s, || {
                // Signalled however the work ends: a panic unwinds through the guard too.
                struct Signal<'a>(&'a (std::sync::Mutex<bool>, std::sync::Condvar));
                impl Drop for Signal<'_> {
                    fn drop(&mut self) {
                        *self.0 .0.lock().unwrap_or_else(|e| e.into_inner()) = true;
                        self.0 .1.notify_all();
                    }
                }
                let _signal = Signal(&finished);
                pool.install(work)
            })
            .map_err(|e| PyRuntimeError::new_err(format!("cannot start a thread: {e}")))?;
        let mut failure = None;
        loop {
            let done = py.detach(|| {
                let (lock, signal) = &finished;
                let guard = lock.lock().unwrap_or_else(|e| e.into_inner());
                let (guard, _) = signal
                    .wait_timeout_while(guard, Duration::from_millis(50), |done| !*done)
                    .unwrap_or_else(|e| e.into_inner());
                *guard
            });
            if done {
                break;
            }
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
            (None, Err(_)) => Err(panicked()),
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
