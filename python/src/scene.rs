//! `cspace.Scene`: a task loaded, and every call on it (compute, query, plan, verify,
//! profile, stores).

use crate::calls::{
    briefly, load_options, off_the_gil, optional_method, parse_method, to_python, Steps,
};
use crate::cspace_class::CSpace;
use crate::errors::raise;
use cspace::collision::{Oracles, Variant};
use cspace::scene::Scene as Loaded;
use cspace::{ComputeOptions, Engine, Error, Method};
use numpy::{PyArray, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;

/// Exact-surface queries of at most this many configurations run without a thread of their
/// own ([`briefly`]): some 0.2 ms each on the paper's example, a few milliseconds on an arm
/// among shelves, too short for Ctrl-C to matter.
const BRIEF_SURFACE_QUERY: usize = 16;

/// A task and everything it refers to, loaded and checked: the robots' bodies with their
/// point clouds and pieces, the grid's axes, and the pairs to check.
#[pyclass(frozen, module = "cspace")]
pub(crate) struct Scene {
    pub(crate) inner: Arc<Loaded>,
    /// How it was made, to be made again when unpickled in another process.
    made: Made,
    /// The exact answers of `query`, one engine per method and CheckLap, built the first
    /// time each is asked for and kept.
    queries: std::sync::Mutex<KeptQueries>,
    /// Its oracles, each built the first time a call needs it and kept: building samples
    /// the trees.
    pub(crate) oracles: Oracles,
}

/// Query engines kept by method and CheckLap (`true` for the paper's).
type KeptQueries = Vec<((Method, bool), Arc<cspace::collision::QueryEngine>)>;

/// What a scene was loaded from: a task file, or a task's text (from a dict), with the
/// options it was loaded with.
#[derive(Clone)]
struct Made {
    /// The task file, or `<dict>` in its base directory.
    path: PathBuf,
    /// The task's text, for a scene made from a dict.
    text: Option<String>,
    package_paths: Vec<PathBuf>,
    xacro_args: BTreeMap<String, String>,
    steps: Option<Vec<f64>>,
}

impl Scene {
    fn new(scene: Loaded, made: Made) -> Self {
        let inner = Arc::new(scene);
        Scene {
            oracles: Oracles::new(inner.clone()),
            inner,
            made,
            queries: std::sync::Mutex::default(),
        }
    }

    /// The kept query engine of `method` and `variant`, built when first asked for.
    fn query_engine(
        &self,
        method: Method,
        variant: Variant,
    ) -> Arc<cspace::collision::QueryEngine> {
        let key = (method, variant == Variant::PaperLiteral);
        let mut kept = self.queries.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((_, engine)) = kept.iter().find(|(k, _)| *k == key) {
            return engine.clone();
        }
        let engine = Arc::new(cspace::collision::QueryEngine::new(
            self.inner.clone(),
            method,
            variant,
        ));
        kept.push((key, engine.clone()));
        engine
    }

    /// The Zarr store at `store` for this scene, created when new.
    fn open_store(
        &self,
        store: &std::path::Path,
        method: Method,
        options: cspace::store::StoreOptions,
        chunks: Option<Vec<usize>>,
    ) -> Result<cspace::store::Store, Error> {
        cspace::store::Store::open(store, self.inner.clone(), method, options, chunks)
    }

    /// An `(n, axes)` array (or one configuration of `axes` values) as configurations, and
    /// whether it was one. The values are checked where they are used.
    fn configs_of(
        &self,
        py: Python<'_>,
        configs: &Bound<'_, PyAny>,
        location: &str,
    ) -> PyResult<(Vec<Vec<f64>>, bool)> {
        // C order, whatever the caller's layout: a Fortran-ordered array (`Q.T`) read in its
        // memory order would be configurations the caller never gave, and a sliced view is
        // not contiguous at all.
        let array = py
            .import("numpy")?
            .call_method1("ascontiguousarray", (configs, "float64"))
            .map_err(|e| {
                raise(Error::Config {
                    location: location.into(),
                    message: format!("not an array of numbers: {e}"),
                })
            })?
            .cast_into::<PyArrayDyn<f64>>()?;
        let axes = self.inner.axes().len();
        let shape = array.shape().to_vec();
        let one = match shape.as_slice() {
            [n] if *n == axes => true,
            [_, m] if *m == axes => false,
            _ => {
                return Err(raise(Error::Config {
                    location: location.into(),
                    message: format!(
                        "an array of shape {shape:?}: give (n, {axes}) or ({axes},), one value \
                         per axis ({})",
                        self.inner.axis_names().join(", ")
                    ),
                }))
            }
        };
        let values: Vec<f64> = array.to_vec()?;
        Ok((values.chunks(axes).map(<[f64]>::to_vec).collect(), one))
    }

    /// A path as configurations, each checked (finite, within the axes' ranges).
    fn path_of(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<Vec<Vec<f64>>> {
        let (path, _) = self.configs_of(py, path, "path")?;
        for (k, c) in path.iter().enumerate() {
            self.inner
                .check_config(c, &format!("path row {}", k + 1))
                .map_err(raise)?;
        }
        Ok(path)
    }

    /// Per-axis values: one for all axes, or one per axis, each positive and finite.
    fn per_axis(&self, values: Option<Vec<f64>>, name: &str) -> PyResult<Option<Vec<f64>>> {
        let n = self.inner.axes().len();
        let Some(values) = values else {
            return Ok(None);
        };
        let values = match values.len() {
            1 => vec![values[0]; n],
            k if k == n => values,
            k => {
                return Err(PyValueError::new_err(format!(
                    "{name}: {k} values, give one or {n} (one per axis)"
                )))
            }
        };
        if let Some(v) = values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(PyValueError::new_err(format!(
                "{name}: {v} is not a positive finite value"
            )));
        }
        Ok(Some(values))
    }
}

impl Scene {
    /// The scene of the task file `path`, or of the task text `text` named `path` (a dict's),
    /// loaded with `options`, and recorded as made so (for pickling).
    fn made_from(
        py: Python<'_>,
        path: PathBuf,
        text: Option<String>,
        options: cspace::scene::LoadOptions,
    ) -> PyResult<Scene> {
        let cancel = AtomicBool::new(false);
        let scene = off_the_gil(
            py,
            &cancel,
            || match &text {
                Some(text) => Loaded::from_text(text, &path, &options),
                None => Loaded::load(&path, &options),
            },
            |_| Ok(()),
        )?;
        let made = Made {
            path,
            text,
            package_paths: options.package_paths.clone(),
            xacro_args: options.xacro_args.iter().cloned().collect(),
            steps: options.steps.clone(),
        };
        Ok(Scene::new(scene, made))
    }
}

#[pymethods]
impl Scene {
    /// Pickled as what it was loaded from (the task file or a dict's text, with the
    /// options): loaded again where it is unpickled, and refused there when its files no
    /// longer give the same scene (its input hash).
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let restore = py.get_type::<Scene>().getattr("_restore")?;
        let m = &self.made;
        let args = (
            m.path.clone(),
            m.text.clone(),
            m.package_paths.clone(),
            m.xacro_args.clone(),
            m.steps.clone(),
            self.inner.input_hash().to_string(),
        )
            .into_pyobject(py)?;
        PyTuple::new(py, [restore, args.into_any()])
    }

    /// Loads a pickled scene again (see `__reduce__`); not for direct use.
    #[staticmethod]
    fn _restore(
        py: Python<'_>,
        path: PathBuf,
        text: Option<String>,
        package_paths: Vec<PathBuf>,
        xacro_args: BTreeMap<String, String>,
        steps: Option<Vec<f64>>,
        input_hash: String,
    ) -> PyResult<Scene> {
        let options = load_options(
            Some(package_paths),
            Some(xacro_args),
            steps.map(Steps::PerAxis),
        );
        let scene = Scene::made_from(py, path.clone(), text, options)?;
        if scene.inner.input_hash() != input_hash {
            return Err(raise(Error::TaskField {
                path,
                field: "(unpickled)".into(),
                message: "its files no longer give the scene that was pickled (its input hash \
                          differs): they changed between the processes"
                    .into(),
            }));
        }
        Ok(scene)
    }

    /// Loads a task file (TOML), its URDF or xacro robots, meshes and SRDFs.
    ///
    /// `package_paths` are searched for `package://` URIs before `ROS_PACKAGE_PATH`;
    /// `xacro_args` override the task's; `steps` replaces the task's steps (one for every
    /// axis or one per axis, in task units, as `cspace compute --step`: a C-space computed
    /// that way is the scene's at the same steps). Raises a `CspaceError` subclass naming
    /// the file, line or field at fault.
    #[staticmethod]
    #[pyo3(signature = (path, package_paths=None, xacro_args=None, steps=None))]
    fn load(
        py: Python<'_>,
        path: PathBuf,
        package_paths: Option<Vec<PathBuf>>,
        xacro_args: Option<BTreeMap<String, String>>,
        steps: Option<Steps>,
    ) -> PyResult<Scene> {
        Scene::made_from(
            py,
            path,
            None,
            load_options(package_paths, xacro_args, steps),
        )
    }

    /// Builds a scene from a task given as a dict (the task file's tables and arrays as
    /// dicts and lists), so that a notebook needs no file. Relative paths in it start at
    /// `base_dir` (the current directory by default); messages name the task `<dict>`.
    #[staticmethod]
    #[pyo3(signature = (task, base_dir=None, package_paths=None, xacro_args=None, steps=None))]
    fn from_dict(
        py: Python<'_>,
        task: &Bound<'_, PyDict>,
        base_dir: Option<PathBuf>,
        package_paths: Option<Vec<PathBuf>>,
        xacro_args: Option<BTreeMap<String, String>>,
        steps: Option<Steps>,
    ) -> PyResult<Scene> {
        let path = base_dir
            .unwrap_or_else(|| PathBuf::from("."))
            .join("<dict>");
        let json: String = py
            .import("json")?
            .call_method1("dumps", (task,))?
            .extract()?;
        let syntax = |message: String| {
            raise(Error::TaskSyntax {
                path: path.clone(),
                message,
            })
        };
        let value: toml::Value = serde_json::from_str(&json).map_err(|e| syntax(e.to_string()))?;
        let text = toml::to_string(&value).map_err(|e| syntax(e.to_string()))?;
        Scene::made_from(
            py,
            path,
            Some(text),
            load_options(package_paths, xacro_args, steps),
        )
    }

    /// The grid's axes in task order: dicts with `joint`, `start`, `step`, `count`,
    /// `unit` (and what else the task file records of them).
    #[getter]
    fn axes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.inner.axes())
    }

    /// The bodies (links with collision geometry and obstacles): dicts with `name`,
    /// `points` (the size of its cloud) and `axes` (the indices of the axes moving it).
    #[getter]
    fn bodies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let bodies: Vec<serde_json::Value> = self
            .inner
            .bodies()
            .iter()
            .map(|b| serde_json::json!({"name": b.name, "points": b.points.len(), "axes": b.axes}))
            .collect();
        to_python(py, &bodies)
    }

    /// The checked pairs, in the order of query columns and factors: `(a, b)` body names.
    #[getter]
    fn pairs(&self) -> Vec<(String, String)> {
        let name = |i: usize| self.inner.bodies()[i].name.clone();
        self.inner
            .pairs()
            .iter()
            .map(|p| (name(p.a), name(p.b)))
            .collect()
    }

    /// Computes the C-space.
    ///
    /// `method`: "point-cloud" (the paper's first way) or "surface" (exact clearance
    /// between the collision geometry; `solid=True` also counts a shape inside a closed
    /// mesh). `engine`: "fast" (factors and certified boxes) or "reference" (the paper's
    /// Algorithm 2 on every cell; `paper_literal=True` uses its CheckLap as printed).
    /// `threads`: worker threads (all cores by default). `certify_motion`: keep delta plus
    /// half a grid step's motion, so that moves between free neighbours are safe.
    /// `reuse`: an earlier C-space of the fast engine whose unchanged pair factors are taken
    /// instead of computed (matched by each pair's inputs). `checkpoint`: a directory where
    /// finished factors are saved as they finish and from which an interrupted compute
    /// resumes, to the same bytes. `occupancy_only`: the fast engine keeps no pair factors
    /// and each pair decides only the cells the pairs before it left free: the same
    /// occupancy, far fewer exact checks on arms, but `blocking` and `compare` get no pairs
    /// from it and `reuse` nothing.
    /// `progress(done, total)` is called about every 50 ms. Ctrl-C stops the work within a
    /// second (KeyboardInterrupt).
    #[pyo3(signature = (method="point-cloud", engine="fast", threads=None, certify_motion=false, solid=false, paper_literal=false, progress=None, reuse=None, checkpoint=None, occupancy_only=false))]
    #[allow(clippy::too_many_arguments)]
    fn compute(
        &self,
        py: Python<'_>,
        method: &str,
        engine: &str,
        threads: Option<usize>,
        certify_motion: bool,
        solid: bool,
        paper_literal: bool,
        progress: Option<Py<PyAny>>,
        reuse: Option<Bound<'_, CSpace>>,
        checkpoint: Option<PathBuf>,
        occupancy_only: bool,
    ) -> PyResult<CSpace> {
        let method = parse_method(method, solid)?;
        let engine = match (engine, paper_literal) {
            ("fast", false) => Engine::Fast,
            ("fast", true) => {
                return Err(PyValueError::new_err(
                    "paper_literal=True needs engine=\"reference\": the fast engine gives the \
                     corrected CheckLap's answers",
                ))
            }
            ("reference", false) => Engine::Reference(Variant::Corrected),
            ("reference", true) => Engine::Reference(Variant::PaperLiteral),
            (other, _) => {
                return Err(PyValueError::new_err(format!(
                    "engine={other:?}: give \"fast\" or \"reference\""
                )))
            }
        };
        let cancel = AtomicBool::new(false);
        let done = AtomicU64::new(0);
        let total = cspace::work(&self.inner, engine);
        let options = ComputeOptions {
            engine,
            method,
            threads,
            certify_motion,
            cancel: Some(&cancel),
            reuse: reuse.as_ref().map(|c| &c.get().inner),
            checkpoint: checkpoint.as_deref(),
            occupancy_only,
        };
        let scene = &self.inner;
        let stored = off_the_gil(
            py,
            &cancel,
            || {
                cspace::compute(scene, &options, &|n| {
                    done.fetch_add(n, Ordering::Relaxed);
                })
            },
            |py| match &progress {
                Some(callback) => callback
                    .call1(py, (done.load(Ordering::Relaxed), total))
                    .map(drop),
                None => Ok(()),
            },
        )?;
        if let Some(callback) = &progress {
            callback.call1(py, (done.load(Ordering::Relaxed), total))?;
        }
        Ok(CSpace { inner: stored })
    }

    /// Every checked pair's exact distance (m) and collision flag at each configuration:
    /// `configs` is an `(n, axes)` array (or one configuration of `axes` values) in task
    /// units. Returns `(distances, collides)`, `(n, pairs)` arrays (or `(pairs,)` for one
    /// configuration), columns in the order of `pairs`. `method`: "surface" (the exact
    /// surfaces, by default: what the robot is, and some 300 times faster than the point
    /// clouds) or "point-cloud" (the paper's first way, as a point-cloud C-space holds its
    /// cells; `paper_literal=True` implies it).
    #[pyo3(signature = (configs, method=None, solid=false, paper_literal=false))]
    fn query<'py>(
        &self,
        py: Python<'py>,
        configs: &Bound<'py, PyAny>,
        method: Option<&str>,
        solid: bool,
        paper_literal: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let method = match (optional_method(method, solid)?, paper_literal) {
            (Some(m), _) => m,
            (None, true) => Method::PointCloud,
            (None, false) => cspace::verify::DEFAULT_METHOD,
        };
        if paper_literal && method != Method::PointCloud {
            return Err(PyValueError::new_err(
                "paper_literal=True is the point-cloud method's CheckLap",
            ));
        }
        let (configs, one) = self.configs_of(py, configs, "configs")?;
        let rows = configs.len();
        let variant = if paper_literal {
            Variant::PaperLiteral
        } else {
            Variant::Corrected
        };
        let cancel = AtomicBool::new(false);
        let engine = self.query_engine(method, variant);
        // A few exact-surface configurations take well under a millisecond each: run where
        // the call is, without a thread of its own, so a planner asking one state at a time
        // pays microseconds a call. Anything longer can be interrupted with Ctrl-C.
        let reports = if matches!(method, Method::Surface { .. }) && rows <= BRIEF_SURFACE_QUERY {
            briefly(py, |parallel| {
                if parallel {
                    engine.query(&configs, None)
                } else {
                    engine.query_here(&configs)
                }
            })?
        } else {
            off_the_gil(
                py,
                &cancel,
                || engine.query(&configs, Some(&cancel)),
                |_| Ok(()),
            )?
        };
        let pairs = self.inner.pairs().len();
        let distances: Vec<f64> = reports
            .iter()
            .flat_map(|r| r.pairs.iter().map(|p| p.distance))
            .collect();
        let collides: Vec<bool> = reports
            .iter()
            .flat_map(|r| r.pairs.iter().map(|p| p.collision))
            .collect();
        let shape: Vec<usize> = if one { vec![pairs] } else { vec![rows, pairs] };
        let distances = PyArray::from_vec(py, distances).reshape(shape.clone())?;
        let collides = PyArray::from_vec(py, collides).reshape(shape)?;
        PyTuple::new(py, [distances.into_any(), collides.into_any()])
    }

    /// Whether each configuration is free, as the continuous planners decide it: no pair
    /// within the safe distance by `method` ("surface" by default). One configuration gives
    /// a bool, an `(n, axes)` array a bool array. A state validity checker for a planner of
    /// one's own (OMPL's, say): the pairs are tried in turn and the first within delta ends
    /// the check.
    #[pyo3(signature = (configs, method=None, solid=false))]
    fn free<'py>(
        &self,
        py: Python<'py>,
        configs: &Bound<'py, PyAny>,
        method: Option<&str>,
        solid: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let method = optional_method(method, solid)?.unwrap_or(cspace::verify::DEFAULT_METHOD);
        let (configs, one) = self.configs_of(py, configs, "configs")?;
        for (k, c) in configs.iter().enumerate() {
            self.inner
                .check_config(c, &format!("configuration {}", k + 1))
                .map_err(raise)?;
        }
        let certifier = cspace::verify::Certifier::from_oracle(self.oracles.get(method, false));
        let valid = |c: &Vec<f64>| cspace::plan::MotionSpace::valid(&certifier, c);
        // A planner's one state at a time where the call is; a batch in parallel, with
        // Ctrl-C heard.
        let free: Vec<bool> = if configs.len() <= BRIEF_SURFACE_QUERY {
            briefly(py, |_| Ok(configs.iter().map(valid).collect()))?
        } else {
            use rayon::prelude::*;
            let cancel = AtomicBool::new(false);
            off_the_gil(
                py,
                &cancel,
                || {
                    configs
                        .par_iter()
                        .map(|c| (!cancel.load(Ordering::Relaxed)).then(|| valid(c)))
                        .collect::<Option<Vec<bool>>>()
                        .ok_or(Error::Interrupted)
                },
                |_| Ok(()),
            )?
        };
        if one {
            Ok(pyo3::types::PyBool::new(py, free[0]).to_owned().into_any())
        } else {
            Ok(PyArray::from_vec(py, free).into_any())
        }
    }

    /// Whether the straight motion from `a` to `b` (task units; a circular axis the short way
    /// round) is free over its whole length, certified as the continuous planners certify
    /// every motion (conservative advancement on exact distances and the displacement
    /// bound, not samples along it): a motion validator for a planner of one's own.
    #[pyo3(signature = (a, b, method=None, solid=false))]
    fn motion_free(
        &self,
        py: Python<'_>,
        a: Vec<f64>,
        b: Vec<f64>,
        method: Option<&str>,
        solid: bool,
    ) -> PyResult<bool> {
        let method = optional_method(method, solid)?.unwrap_or(cspace::verify::DEFAULT_METHOD);
        self.inner.check_config(&a, "a").map_err(raise)?;
        self.inner.check_config(&b, "b").map_err(raise)?;
        let certifier = cspace::verify::Certifier::from_oracle(self.oracles.get(method, false));
        briefly(py, |_| {
            Ok(cspace::plan::MotionSpace::motion_valid(&certifier, &a, &b))
        })
    }

    /// Plans a path from `start` to `goal` (task units), as `cspace plan` plans it: the
    /// library's planner of that name, every setting left `None` at the library's default.
    /// `goal` may be a goal set, one configuration per row, for the continuous planners: the
    /// path ends at whichever goal they reach. `start` and `goal` may name a state of the
    /// task's SRDF (`"home"`).
    ///
    /// Grid planners ("astar", "astar-2d2d") search `cspace` (a `CSpace` computed for this
    /// scene; start and goal on its grid), with `neighbourhood` ("full" or "axis"), `cost`
    /// ("time" at `speeds`, or "euclidean"), `order` (the axis groups of "astar-2d2d",
    /// 0-based; consecutive pairs by default), `max_cells`, `time_limit` and
    /// `memory_limit` (MiB). Continuous planners ("rrt-connect", "rrt-star", "prm") certify
    /// every motion by exact distances (`method`, "surface" by default, or "point-cloud";
    /// `solid`), with `seed`, `max_iterations` and `time_limit` (their search and
    /// shortcutting); `seeds` searches at once, the lowest seed that finds a path giving it
    /// (its seed in "seed"). `shortcut` rounds (0 on the grid, 200 otherwise by default, fewer
    /// once they stop gaining) shorten the path, each motion certified.
    ///
    /// Returns `(status, path)`: `status` a dict whose "status" is "found", "infeasible",
    /// "limit-reached" or "too-large" (with "cost", "expanded", "iterations", "length",
    /// "seconds", "shortcut_rounds" and "shortcut_checks" as they apply; a continuous
    /// planner that gave up says whether the time limit stopped it, "timed_out", and how
    /// close it came, "closest"), `path` an `(n, axes)` array (empty unless found), unwrapped
    /// on circular axes and starting at `start` exactly, as the CLI's CSV. A start or goal
    /// in collision raises `BlockedError` naming the blocking pairs.
    #[pyo3(signature = (start, goal, planner="astar", cspace=None, order=None, neighbourhood=None, cost=None, speeds=None, method=None, solid=false, seed=None, seeds=None, max_iterations=None, shortcut=None, max_cells=None, time_limit=None, memory_limit=None))]
    #[allow(clippy::too_many_arguments)]
    fn plan<'py>(
        &self,
        py: Python<'py>,
        start: Bound<'py, PyAny>,
        goal: Bound<'py, PyAny>,
        planner: &str,
        cspace: Option<Bound<'py, CSpace>>,
        order: Option<Vec<Vec<usize>>>,
        neighbourhood: Option<&str>,
        cost: Option<&str>,
        speeds: Option<Vec<f64>>,
        method: Option<&str>,
        solid: bool,
        seed: Option<u64>,
        seeds: Option<usize>,
        max_iterations: Option<usize>,
        shortcut: Option<usize>,
        max_cells: Option<usize>,
        time_limit: Option<f64>,
        memory_limit: Option<f64>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        use cspace::plan::Neighbourhood;
        use cspace::planning::{self, CostKind, PlanRequest, Planner, StoredGrid};
        let n = self.inner.axes().len();
        // A configuration, or the name of one of the SRDF's named states.
        let config = |value: &Bound<'py, PyAny>, location: &str| -> PyResult<Option<Vec<f64>>> {
            if let Ok(name) = value.extract::<String>() {
                return self
                    .inner
                    .state_config(&name, location)
                    .map(Some)
                    .map_err(raise);
            }
            Ok(value.extract::<Vec<f64>>().ok())
        };
        let start = config(&start, "start")?.ok_or_else(|| {
            PyValueError::new_err(
                "start: give a configuration (a sequence of numbers, one per axis) or a named state",
            )
        })?;
        // A list of numbers (or a state's name) is one goal (an empty one is refused as too
        // short by the request's check); a list of lists, a goal set of at least one.
        let mut goals: Vec<Vec<f64>> = match config(&goal, "goal")? {
            Some(one) => vec![one],
            None => goal.extract().map_err(|_| {
                PyValueError::new_err(
                    "goal: give one configuration (a sequence of numbers, one per axis), a \
                     named state, or a goal set (one configuration per row)",
                )
            })?,
        };
        let more_goals = goals.split_off(1);
        let request = PlanRequest {
            start,
            goal: goals.remove(0),
            more_goals,
            planner: Planner::from_name(planner).map_err(raise)?,
            method: optional_method(method, solid)?,
            order,
            neighbourhood: match neighbourhood {
                None => None,
                Some("full") => Some(Neighbourhood::Full),
                Some("axis") => Some(Neighbourhood::AxisAligned),
                Some(other) => {
                    return Err(PyValueError::new_err(format!(
                        "neighbourhood={other:?}: give \"full\" or \"axis\""
                    )))
                }
            },
            cost: match cost {
                None => None,
                Some("time") => Some(CostKind::Time),
                Some("euclidean") => Some(CostKind::Euclidean),
                Some(other) => {
                    return Err(PyValueError::new_err(format!(
                        "cost={other:?}: give \"time\" or \"euclidean\""
                    )))
                }
            },
            speeds: self.per_axis(speeds, "speeds")?,
            seed,
            seeds,
            max_iterations,
            extend: None,
            shortcut,
            max_cells,
            time_limit,
            memory_limit,
            chunk_cache: None,
        };
        let stored = cspace.as_ref().map(|c| c.get());
        let grid = stored
            .filter(|_| request.planner.needs_grid())
            .map(|c| StoredGrid::Memory(&c.inner));
        let cancel = AtomicBool::new(false);
        let outcome = off_the_gil(
            py,
            &cancel,
            || planning::plan(&self.oracles, grid, &request),
            |_| Ok(()),
        )?;
        if let Some(e) = outcome.refusal(&request) {
            return Err(raise(e));
        }
        let report = PyDict::new(py);
        report.set_item("status", outcome.status.name())?;
        if let planning::PlanStatus::TooLarge { bytes } = outcome.status {
            report.set_item("bytes", bytes)?;
        }
        if let Some((total, _)) = outcome.cost {
            report.set_item("cost", total)?;
        }
        if let Some(expanded) = outcome.expanded {
            report.set_item("expanded", expanded)?;
        }
        if let Some(iterations) = outcome.iterations {
            report.set_item("iterations", iterations)?;
            report.set_item("seed", outcome.seed)?;
        }
        if let Some(gave_up) = outcome.gave_up {
            report.set_item("timed_out", gave_up.timed_out)?;
            report.set_item("closest", gave_up.closest)?;
        }
        if let Some(s) = outcome.shortcut {
            report.set_item("shortcut_rounds", s.rounds)?;
            report.set_item("shortcut_checks", s.checks)?;
        }
        if let Some(full) = outcome.full_search {
            report.set_item("full_search_found", full.steps.is_some())?;
        }
        if !outcome.path.is_empty() {
            report.set_item("length", outcome.length)?;
        }
        report.set_item("seconds", outcome.seconds)?;
        let rows = outcome.path.len();
        let flat: Vec<f64> = outcome.path.into_iter().flatten().collect();
        let path = PyArray::from_vec(py, flat).reshape(vec![rows, n])?;
        PyTuple::new(py, [report.into_any(), path.into_any()])
    }

    /// Replays `path` (an `(n, axes)` array, task units) with exact distances at most
    /// `resolution` apart per axis (a tenth of each axis's step by default) and returns its
    /// smallest clearance, as `cspace verify` does: by `method` ("surface", the exact
    /// clearance, by default; or "point-cloud"). A dict with "safe" (no pair within delta
    /// anywhere), "distance" (m), "a" and "b" (the closest pair), "config", "along" (in
    /// path segments) and "samples".
    #[pyo3(signature = (path, method=None, solid=false, resolution=None))]
    fn verify<'py>(
        &self,
        py: Python<'py>,
        path: &Bound<'py, PyAny>,
        method: Option<&str>,
        solid: bool,
        resolution: Option<Vec<f64>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let method = optional_method(method, solid)?.unwrap_or(cspace::verify::DEFAULT_METHOD);
        let path = self.path_of(py, path)?;
        let resolution = self
            .per_axis(resolution, "resolution")?
            .unwrap_or_else(|| cspace::verify::default_resolution(&self.inner));
        let cancel = AtomicBool::new(false);
        let clearance = off_the_gil(
            py,
            &cancel,
            || cspace::verify::verify(&self.oracles.get(method, false), &path, &resolution),
            |_| Ok(()),
        )?;
        match clearance {
            Some(c) => to_python(py, &c),
            None => Err(raise(Error::Config {
                location: "path".into(),
                message: "no configuration of the path has a checked pair".into(),
            })),
        }
    }

    /// A time-parameterised motion along `path` (task units): trapezoidal speed profiles
    /// per straight run, within `max_speed` and `max_accel` (one value or one per axis; by
    /// default the description's velocity limits and the task's `joint_limits`
    /// accelerations where every axis has one, else 2 and 4), sampled every `dt` seconds.
    /// Circular axes are unwrapped. With `blend`, corners are passed without stopping where
    /// the blend's box is certified free by `method` (as `cspace plan --blend`), and the
    /// motion stops at the others. Returns `(times, positions)`: `(k,)` and `(k, axes)`.
    #[pyo3(signature = (path, max_speed=None, max_accel=None, dt=0.05, blend=false, method=None, solid=false))]
    #[allow(clippy::too_many_arguments)]
    fn profile<'py>(
        &self,
        py: Python<'py>,
        path: &Bound<'py, PyAny>,
        max_speed: Option<Vec<f64>>,
        max_accel: Option<Vec<f64>>,
        dt: f64,
        blend: bool,
        method: Option<&str>,
        solid: bool,
    ) -> PyResult<Bound<'py, PyTuple>> {
        use cspace::planning;
        let path = self.path_of(py, path)?;
        let scene = &self.inner;
        let n = scene.axes().len();
        let (speeds, _) =
            planning::axis_speeds(scene, self.per_axis(max_speed, "max_speed")?.as_deref());
        let accels =
            planning::axis_accelerations(scene, self.per_axis(max_accel, "max_accel")?.as_deref());
        let profile = if blend {
            let method = optional_method(method, solid)?.unwrap_or(cspace::verify::DEFAULT_METHOD);
            let certifier = cspace::verify::Certifier::from_oracle(self.oracles.get(method, false));
            let cancel = AtomicBool::new(false);
            off_the_gil(
                py,
                &cancel,
                || planning::blended_profile(&certifier, &path, &speeds, &accels, dt),
                |_| Ok(()),
            )?
            .0
        } else {
            planning::motion_profile(scene, &path, &speeds, &accels, dt).map_err(raise)?
        };
        let rows = profile.positions.len();
        let times = PyArray::from_vec(py, profile.times);
        let flat: Vec<f64> = profile.positions.into_iter().flatten().collect();
        let positions = PyArray::from_vec(py, flat).reshape(vec![rows, n])?;
        PyTuple::new(py, [times.into_any(), positions.into_any()])
    }

    /// Opens (creating it when new) the Zarr store at `store` for this scene by `method`,
    /// and returns its units' names: `(factor_units, occupancy_units)`. The occupancy units
    /// need every factor unit done. `chunks`: the occupancy's chunk shape (default about
    /// 4 MiB per chunk). `occupancy_only`: as for `compute`; the pairs spanning every axis
    /// the chunks cut are then decided in the occupancy units, and the finished store names
    /// no factors. What `cspace.distributed.compute` submits to a cluster.
    #[pyo3(signature = (store, method="point-cloud", solid=false, certify_motion=false, chunks=None, occupancy_only=false))]
    #[allow(clippy::too_many_arguments)]
    fn store_units(
        &self,
        py: Python<'_>,
        store: PathBuf,
        method: &str,
        solid: bool,
        certify_motion: bool,
        chunks: Option<Vec<usize>>,
        occupancy_only: bool,
    ) -> PyResult<(Vec<String>, Vec<String>)> {
        let method = parse_method(method, solid)?;
        let options = cspace::store::StoreOptions {
            certify_motion,
            occupancy_only,
        };
        let cancel = AtomicBool::new(false);
        let opened = off_the_gil(
            py,
            &cancel,
            || self.open_store(&store, method, options, chunks),
            |_| Ok(()),
        )?;
        let names = |units: Vec<cspace::store::Unit>| units.iter().map(|u| u.name()).collect();
        Ok((names(opened.factor_units()), names(opened.or_units())))
    }

    /// Runs the unit called `unit` of the store at `store` (see `store_units`): writes its
    /// chunks, then its marker. Running a unit twice writes the same bytes. Returns False
    /// when the unit was done already (nothing is run).
    #[pyo3(signature = (store, unit, method="point-cloud", solid=false, certify_motion=false, occupancy_only=false))]
    #[allow(clippy::too_many_arguments)]
    fn run_unit(
        &self,
        py: Python<'_>,
        store: PathBuf,
        unit: &str,
        method: &str,
        solid: bool,
        certify_motion: bool,
        occupancy_only: bool,
    ) -> PyResult<bool> {
        let method = parse_method(method, solid)?;
        let options = cspace::store::StoreOptions {
            certify_motion,
            occupancy_only,
        };
        let cancel = AtomicBool::new(false);
        off_the_gil(
            py,
            &cancel,
            || {
                let opened = self.open_store(&store, method, options, None)?;
                let found = opened.unit(unit).ok_or_else(|| Error::Setting {
                    setting: cspace::Setting::Unit,
                    message: format!("the store has no unit `{unit}`"),
                })?;
                if opened.is_done(found) {
                    return Ok(false);
                }
                opened.run(&self.oracles.get(method, certify_motion), found)?;
                Ok(true)
            },
            |_| Ok(()),
        )
    }

    /// Checks that every unit of the store at `store` is done (raising CSpaceFileError
    /// naming the missing ones) and writes its metadata; returns it as a dict. The store
    /// then opens with `cspace.load`, zarr-python or `dask.array.from_zarr`.
    #[pyo3(signature = (store, method="point-cloud", solid=false, certify_motion=false, occupancy_only=false))]
    fn finish_store<'py>(
        &self,
        py: Python<'py>,
        store: PathBuf,
        method: &str,
        solid: bool,
        certify_motion: bool,
        occupancy_only: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let method = parse_method(method, solid)?;
        let options = cspace::store::StoreOptions {
            certify_motion,
            occupancy_only,
        };
        let cancel = AtomicBool::new(false);
        let meta = off_the_gil(
            py,
            &cancel,
            || self.open_store(&store, method, options, None)?.finish(),
            |_| Ok(()),
        )?;
        to_python(py, &meta)
    }

    fn __repr__(&self) -> String {
        format!(
            "<cspace.Scene {}: {} axes ({}), {} bodies, {} pairs, {} cells>",
            self.inner.task_path().display(),
            self.inner.axes().len(),
            self.inner.axis_names().join(", "),
            self.inner.bodies().len(),
            self.inner.pairs().len(),
            self.inner.cell_count()
        )
    }
}
