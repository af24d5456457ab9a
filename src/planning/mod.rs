//! Planning for a scene: what joins a stored C-space, the scene it was computed for and the
//! planners of [`crate::plan`] (which know grids and motion spaces, not robots), and what
//! turns a planned path into a motion (unwrapped, timed, profiled). The CLI's `plan` and the
//! Python package's `Scene.plan` both stand on these.

use crate::collision::Method;
use crate::collision::{Oracle, Variant};
use crate::cspace::{regions, CSpace, Meta, Regions};
use crate::plan::{
    astar, decomposed, path_length, prm, rrt_connect, rrt_star, ContinuousOptions,
    ContinuousStatus, Cost, Grid, Limits, MotionSpace, Neighbourhood, PlanStatus as GridStatus,
};
use crate::profile::{path_times, time_parameterize, unwrap, Profile};
use crate::scene::{GridAxis, LoadOptions, PairName, Scene};
use crate::verify::axis_ranges;
use crate::{Error, Result};
use std::path::Path;
use std::sync::Arc;

mod request;
mod run;

pub use request::{
    axis_accelerations, axis_speeds, default_order, is_limit, parse_order, CostKind, PlanRequest,
    Planner, SpeedSource, DEFAULT_CHUNK_CACHE_MIB, DEFAULT_ITERATIONS, DEFAULT_METHOD,
    DEFAULT_SEED, DEFAULT_SHORTCUT_ROUNDS, PLAN_SETTINGS,
};
pub use run::{
    plan, plan_until, ChunkReads, FullSearch, GaveUp, PlanOutcome, PlanStatus, ShortcutReport,
    StoredGrid,
};

/// Axis speed (task units per second) of the time cost where the description does not give
/// every axis a velocity limit.
pub const DEFAULT_SPEED: f64 = 2.0;

/// Axis acceleration (task units per second squared) of motion profiles where the task's
/// `joint_limits` file does not give every axis one.
pub const DEFAULT_ACCELERATION: f64 = 4.0;

/// The description's velocity limits, when every axis has one (task units per second).
pub fn description_speeds(scene: &Scene) -> Option<Vec<f64>> {
    scene.axis_velocities().iter().copied().collect()
}

/// The `joint_limits` file's accelerations, when every axis has one.
pub fn description_accelerations(scene: &Scene) -> Option<Vec<f64>> {
    scene.axis_accelerations().iter().copied().collect()
}

/// Refuses a C-space computed for another task (other axes, or other inputs behind the same
/// axes): planning on it would answer for another robot or another workspace. `file` names
/// the C-space in the message.
pub fn check_cspace_matches(scene: &Scene, meta: &Meta, file: &Path) -> Result<()> {
    if meta.axes != scene.axes() || meta.input_hash != scene.input_hash() {
        return Err(Error::CSpaceFile {
            path: file.into(),
            message: format!(
                "computed for another task (or an earlier version of {}): compute it again \
                 with `cspace compute`",
                scene.task_path().display()
            ),
        });
    }
    Ok(())
}

/// Loads `task` for the C-space `meta` describes (`file` names it in messages): as written,
/// or, when the C-space was computed over other steps or another point spacing than the
/// task's (`cspace compute --step`, `--point-spacing`), at the C-space's. Refused unless the
/// scene is then the one the C-space was computed for (see [`check_cspace_matches`]): every
/// other input must be the same.
pub fn load_for_cspace(
    task: &Path,
    options: &LoadOptions,
    meta: &Meta,
    file: &Path,
) -> Result<Scene> {
    let scene = Scene::load(task, options)?;
    let matched = check_cspace_matches(&scene, meta, file);
    let steps: Vec<f64> = meta.axes.iter().map(|a| a.step).collect();
    let regridded = scene.axes().len() == steps.len()
        && (scene.axes().iter().zip(&steps).any(|(a, &s)| a.step != s)
            || scene.point_spacing() != meta.point_spacing);
    if matched.is_ok() || !regridded {
        return matched.map(|()| scene);
    }
    let options = LoadOptions {
        steps: Some(steps),
        point_spacing: Some(meta.point_spacing),
        ..options.clone()
    };
    match Scene::load(task, &options) {
        Ok(again) if check_cspace_matches(&again, meta, file).is_ok() => Ok(again),
        _ => matched.map(|()| scene),
    }
}

/// Names the pairs that block cells of a stored C-space. A C-space with factors names them
/// from its factors. One without (`--occupancy-only`, the reference engine) has them found at
/// the cell by the fast engine of its method on `scene`, the task it was computed for (see
/// [`check_cspace_matches`]), with `certify_motion` when the file has it; not for the paper's
/// CheckLap as printed, which the fast engine does not reproduce. Build it once for many
/// cells: the oracle samples the scene's trees.
pub struct BlockingPairs<'a> {
    cspace: &'a dyn Regions,
    oracle: Option<Arc<Oracle>>,
}

impl<'a> BlockingPairs<'a> {
    /// Names `cspace`'s blocking pairs, from `scene` where its factors cannot.
    pub fn new(cspace: &'a dyn Regions, scene: Option<&Arc<Scene>>) -> Self {
        Self::with_oracles(cspace, scene, |scene, method| {
            Arc::new(Oracle::new(scene.clone(), method))
        })
    }

    /// As [`BlockingPairs::new`], taking the oracle of a method from `oracle` (a cache that
    /// keeps them, built on `scene`) rather than building one; a C-space computed with
    /// `certify_motion` still has its own built, with the widened safe distance.
    pub fn with_oracles(
        cspace: &'a dyn Regions,
        scene: Option<&Arc<Scene>>,
        oracle: impl FnOnce(&Arc<Scene>, Method) -> Arc<Oracle>,
    ) -> Self {
        let meta = cspace.meta();
        let by_oracle = meta.factors.is_empty() && meta.variant != Variant::PaperLiteral.name();
        let oracle = match (by_oracle, scene, Method::from_name(&meta.method)) {
            (true, Some(scene), Some(method)) if meta.certify_motion => Some(Arc::new(
                Oracle::new(scene.clone(), method).certify_motion(),
            )),
            (true, Some(scene), Some(method)) => Some(oracle(scene, method)),
            _ => None,
        };
        BlockingPairs { cspace, oracle }
    }

    /// The oracle that names the pairs of a C-space without factors; `None` when it has
    /// factors, or when they cannot be named.
    pub fn naming_oracle(&self) -> Option<&Arc<Oracle>> {
        self.oracle.as_ref()
    }

    /// Whether the pairs can be named: the C-space has factors, or a scene was given.
    pub fn can_name(&self) -> bool {
        !self.cspace.meta().factors.is_empty() || self.oracle.is_some()
    }

    /// Whether cell `index` is occupied, and the pairs (first and second body) that block
    /// it; none when they cannot be named (see [`BlockingPairs::can_name`]). A cell whose
    /// occupancy and pairs disagree is refused: the C-space or its task is inconsistent.
    pub fn at(&self, index: &[usize]) -> Result<(bool, Vec<PairName>)> {
        let meta = self.cspace.meta();
        let Some(oracle) = &self.oracle else {
            let (occupied, by) = regions::cell_state(self.cspace, index)?;
            let pairs = by
                .into_iter()
                .map(|k| PairName {
                    a: meta.factors[k].a.clone(),
                    b: meta.factors[k].b.clone(),
                })
                .collect();
            return Ok((occupied, pairs));
        };
        let occupied = regions::occupied(self.cspace, index)?;
        let at: Vec<f64> = meta
            .axes
            .iter()
            .zip(index)
            .map(|(a, &i)| a.value(i))
            .collect();
        let scene = oracle.scene();
        let pairs: Vec<PairName> = oracle
            .blocking(&at)
            .into_iter()
            .map(|p| scene.pair_name(p))
            .collect();
        if occupied == pairs.is_empty() {
            return Err(contradicted(meta, index, occupied));
        }
        Ok((occupied, pairs))
    }
}

/// The error for cell `index` of a C-space without factors, stored `occupied` or not, where
/// the fast engine on the task finds the other state.
pub(crate) fn contradicted(meta: &Meta, index: &[usize], occupied: bool) -> Error {
    Error::Setting {
        setting: crate::Setting::CSpace,
        message: format!(
            "cell {index:?} is {} while the {} engine finds {} there: the C-space was not \
             computed for this task",
            if occupied { "occupied" } else { "free" },
            meta.method,
            if occupied {
                "no pair within the safe distance"
            } else {
                "a pair within the safe distance"
            }
        ),
    }
}

/// The grid cell of `config` (task units), refused when it is off the grid or occupied; an
/// occupied cell's message names the pairs that block it (see [`BlockingPairs`], which
/// `scene` serves). `location` says where the configuration came from (`--start`), `shown`
/// how the user wrote it. Reads the cell alone (and the factors there when it is occupied).
pub fn free_cell(
    cspace: &dyn Regions,
    config: &[f64],
    location: &str,
    shown: &str,
    scene: Option<&Arc<Scene>>,
) -> Result<Vec<usize>> {
    let index = cspace.meta().cell_of(config, location)?;
    if regions::occupied(cspace, &index)? {
        let (_, pairs) = BlockingPairs::new(cspace, scene).at(&index)?;
        return Err(Error::Blocked {
            location: location.into(),
            shown: shown.into(),
            pairs,
        });
    }
    Ok(index)
}

/// The planners' view of a C-space: its occupancy over the axes, wrapping where they do.
pub fn grid(cspace: &CSpace) -> Grid<'_> {
    Grid::dense(cspace.grid_shape(), cspace.occupancy())
}

/// A path of cells as configurations (task units).
pub fn cell_values(axes: &[GridAxis], cells: &[Vec<usize>]) -> Vec<Vec<f64>> {
    cells
        .iter()
        .map(|cell| cell.iter().zip(axes).map(|(&i, a)| a.value(i)).collect())
        .collect()
}

/// A search over a stored C-space's grid.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum GridPlanner {
    /// A* over all axes at once.
    Astar,
    /// The paper's decomposition: A* on sections over each group of axes (0-based) in turn.
    Decomposed(Vec<Vec<usize>>),
}

/// What a grid search answered.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct GridPlan {
    /// The search's answer.
    pub(crate) status: GridStatus,
    /// When the decomposition proved that it finds no path: the full search's answer, which
    /// tells a closed section from a closed C-space.
    pub(crate) full_search: Option<GridStatus>,
}

/// Searches `grid` (a C-space's, see [`grid`]) from cell `start` to cell `goal` (see
/// [`free_cell`]). When the 2-D + 2-D decomposition finds none, the full A* is run as well:
/// the decomposition can miss a path that moves the axis groups together.
pub(crate) fn search_grid(
    grid: &Grid,
    start: &[usize],
    goal: &[usize],
    planner: &GridPlanner,
    neighbourhood: Neighbourhood,
    cost: &Cost,
    limits: Limits,
) -> GridPlan {
    let full = || astar(grid, start, goal, neighbourhood, cost, limits.clone());
    match planner {
        GridPlanner::Astar => GridPlan {
            status: full(),
            full_search: None,
        },
        GridPlanner::Decomposed(groups) => {
            let status = decomposed(
                grid,
                groups,
                start,
                goal,
                neighbourhood,
                cost,
                limits.clone(),
            );
            let full_search = matches!(status, GridStatus::Infeasible { .. }).then(full);
            GridPlan {
                status,
                full_search,
            }
        }
    }
}

/// A sampling planner over the continuous ranges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ContinuousPlanner {
    /// Two random trees grown toward each other.
    RrtConnect,
    /// A random tree rewired toward shorter paths.
    RrtStar,
    /// A probabilistic roadmap.
    Prm,
}

/// Runs `planner` from `start` to `goal` (task units) over `space` (a
/// [`crate::verify::Certifier`] for a scene: every motion certified).
pub(crate) fn search_continuous(
    space: &dyn MotionSpace,
    planner: ContinuousPlanner,
    start: &[f64],
    goals: &[Vec<f64>],
    options: &ContinuousOptions,
) -> ContinuousStatus {
    match planner {
        ContinuousPlanner::RrtConnect => rrt_connect(space, start, goals, options),
        ContinuousPlanner::RrtStar => rrt_star(space, start, goals, options),
        ContinuousPlanner::Prm => prm(space, start, goals, options),
    }
}

/// A path ready to be run: circular axes unwrapped so that no move jumps a period, and the
/// time each configuration is reached.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedPath {
    /// The configurations, circular axes continued past their period where the path crosses
    /// it.
    pub unwrapped: Vec<Vec<f64>>,
    /// Arrival times (s), each move at the speed of its slowest axis.
    pub times: Vec<f64>,
    /// Length in task units (Euclidean, the short way round on circular axes).
    pub length: f64,
}

/// Unwraps `path` (task units) on the scene's circular axes and times it at `speeds` (task
/// units per second, one per axis, each positive).
pub fn time_path(scene: &Scene, path: &[Vec<f64>], speeds: &[f64]) -> Result<TimedPath> {
    check_rates(scene, speeds, crate::Setting::Speeds)?;
    let unwrapped = unwrap(path, &periods(scene));
    Ok(TimedPath {
        times: path_times(&unwrapped, speeds),
        length: path_length(&axis_ranges(scene.axes()), path),
        unwrapped,
    })
}

/// A time-parameterised motion along `path` (task units): trapezoidal speed profiles per
/// straight run within `speeds` and `accelerations` (per axis, positive), sampled every `dt`
/// seconds, circular axes unwrapped.
pub fn motion_profile(
    scene: &Scene,
    path: &[Vec<f64>],
    speeds: &[f64],
    accelerations: &[f64],
    dt: f64,
) -> Result<Profile> {
    check_rates(scene, speeds, crate::Setting::MaxSpeed)?;
    check_rates(scene, accelerations, crate::Setting::MaxAccel)?;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::Setting {
            setting: crate::Setting::Dt,
            message: format!("{dt} is not a positive number of seconds"),
        });
    }
    time_parameterize(&unwrap(path, &periods(scene)), speeds, accelerations, dt)
}

/// [`motion_profile`] without stopping at the path's corners where the certifier shows the
/// blend's box free ([`crate::profile::blended`]): the same limits, every configuration
/// still certified, and how many corners were blended.
pub fn blended_profile(
    certifier: &crate::verify::Certifier,
    path: &[Vec<f64>],
    speeds: &[f64],
    accelerations: &[f64],
    dt: f64,
) -> Result<(Profile, crate::profile::BlendReport)> {
    let scene = certifier.oracle().scene();
    motion_profile(scene, path, speeds, accelerations, dt)?;
    crate::profile::blended(
        &unwrap(path, &periods(scene)),
        speeds,
        accelerations,
        dt,
        &|corner, radii| certifier.box_clear(corner, radii),
    )
}

/// The period of each of the scene's axes (`None` for axes that do not wrap).
pub fn periods(scene: &Scene) -> Vec<Option<f64>> {
    scene.axes().iter().map(GridAxis::period).collect()
}

fn check_rates(scene: &Scene, rates: &[f64], setting: crate::Setting) -> Result<()> {
    if rates.len() != scene.axes().len() {
        return Err(setting.refuse(format!(
            "{} values for {} axes",
            rates.len(),
            scene.axes().len()
        )));
    }
    match rates
        .iter()
        .zip(scene.axes())
        .find(|(r, _)| !(r.is_finite() && **r > 0.0))
    {
        Some((r, axis)) => Err(setting.refuse(format!("axis {}: {r} is not positive", axis.joint))),
        None => Ok(()),
    }
}
