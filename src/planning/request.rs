//! One entry point for planning, as OMPL has one: a [`Planner`] (its name, whether it needs
//! a stored C-space, the settings it reads and the limits it keeps), a [`PlanRequest`] whose
//! unset fields take the defaults documented here, [`plan`] over a scene's [`Oracles`] and an
//! optional stored C-space, and one [`PlanOutcome`] with one [`PlanStatus`]. The CLI, the
//! viewer's server and the Python package only parse a request and print its outcome, so
//! that the same request gives the same path, byte for byte, whichever of them is asked.
//!
//! Paths come back in one convention: unwrapped (no move jumps a period on a circular
//! axis) and anchored at the start exactly as the user gave it, so that a controller
//! handed the path never turns a full revolution between two equal poses.

use super::{check_cspace_matches, free_cell, GridPlanner, DEFAULT_SPEED};
use crate::collision::{Method, Oracles};
use crate::cspace::{CSpace, Meta, Regions};
use crate::plan::{
    self, ContinuousOptions, ContinuousStatus, Cost, Grid, Limits, MotionSpace, Neighbourhood,
};
use crate::profile::{path_times, unwrap};
use crate::scene::{PairName, Scene};
pub use crate::verify::DEFAULT_METHOD;
use crate::verify::{axis_ranges, Certifier};
use crate::{Error, Result};
use std::sync::Arc;
use std::time::Instant;

/// Samples the continuous planners draw at most when `max_iterations` is not set.
pub const DEFAULT_ITERATIONS: usize = 20_000;
/// Shortcutting rounds after a continuous planner when `shortcut` is not set (the grid
/// planners' paths are not shortcut unless asked: they are the grid's optimum already).
pub const DEFAULT_SHORTCUT_ROUNDS: usize = 200;
/// The seed of the continuous planners' and shortcutting's samples when `seed` is not set.
pub const DEFAULT_SEED: u64 = 1;
/// MiB of a store's chunks a grid search keeps when `chunk_cache` is not set.
pub const DEFAULT_CHUNK_CACHE_MIB: f64 = 256.0;
/// A planner: grid searches over a stored C-space, or sampling planners over the axes'
/// continuous ranges with every motion certified.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Planner {
    /// A* over all axes at once.
    #[default]
    Astar,
    /// The paper's decomposition: A* on sections over each group of axes in turn.
    Astar2d2d,
    /// Two random trees grown toward each other.
    RrtConnect,
    /// A random tree rewired toward shorter paths.
    RrtStar,
    /// A probabilistic roadmap.
    Prm,
}

impl Planner {
    /// Every planner, in the order help texts list them.
    pub const ALL: [Planner; 5] = [
        Planner::Astar,
        Planner::Astar2d2d,
        Planner::RrtConnect,
        Planner::RrtStar,
        Planner::Prm,
    ];

    /// The planner's name, as every front end spells it.
    pub fn name(self) -> &'static str {
        match self {
            Planner::Astar => "astar",
            Planner::Astar2d2d => "astar-2d2d",
            Planner::RrtConnect => "rrt-connect",
            Planner::RrtStar => "rrt-star",
            Planner::Prm => "prm",
        }
    }

    /// What the planner does, in a line.
    pub fn summary(self) -> &'static str {
        match self {
            Planner::Astar => "A* over all axes at once, on a stored C-space",
            Planner::Astar2d2d => {
                "the paper's decomposition: A* on 2-D sections, one axis group after another"
            }
            Planner::RrtConnect => "two random trees grown toward each other, motions certified",
            Planner::RrtStar => "a random tree rewired toward shorter paths, motions certified",
            Planner::Prm => "a probabilistic roadmap, motions certified",
        }
    }

    /// The planner called `name` ([`Planner::name`]).
    pub fn from_name(name: &str) -> Result<Planner> {
        Planner::ALL
            .into_iter()
            .find(|p| p.name() == name)
            .ok_or_else(|| Error::Setting {
                setting: PlanSetting::Planner.name().into(),
                message: format!("`{name}`: give one of {}", names(&Planner::ALL)),
            })
    }

    /// Whether it searches a stored C-space (otherwise it plans over the continuous ranges).
    pub fn needs_grid(self) -> bool {
        matches!(self, Planner::Astar | Planner::Astar2d2d)
    }

    /// The limits it keeps: a request that sets another limit is refused, since its user
    /// relies on it holding.
    pub fn limits(self) -> &'static [PlanSetting] {
        if self.needs_grid() {
            &[
                PlanSetting::MaxCells,
                PlanSetting::TimeLimit,
                PlanSetting::MemoryLimit,
            ]
        } else {
            &[PlanSetting::MaxIterations]
        }
    }

    /// Whether it reads `setting` when shortcutting `shortcuts` (a grid path is shortcut
    /// only when asked, and only then reads the seed and the method).
    pub fn reads(self, setting: PlanSetting, shortcuts: bool) -> bool {
        use PlanSetting as S;
        match setting {
            S::Planner | S::Speeds | S::Shortcut => true,
            _ if setting.is_limit() => self.limits().contains(&setting),
            S::CSpace | S::Neighbourhood | S::Cost | S::ChunkCache => self.needs_grid(),
            S::Order => self == Planner::Astar2d2d,
            S::Extend => !self.needs_grid(),
            S::Seed | S::Method => !self.needs_grid() || shortcuts,
            S::MaxCells | S::TimeLimit | S::MemoryLimit | S::MaxIterations => {
                unreachable!("limits are matched above")
            }
        }
    }
}

fn names(planners: &[Planner]) -> String {
    let names: Vec<&str> = planners.iter().map(|p| p.name()).collect();
    names.join(", ")
}

/// A setting of a [`PlanRequest`], by the name the library and Python give it. The CLI maps
/// each to its flag in one table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanSetting {
    /// [`PlanRequest::planner`].
    Planner,
    /// The stored C-space a grid planner searches.
    CSpace,
    /// [`PlanRequest::order`].
    Order,
    /// [`PlanRequest::neighbourhood`].
    Neighbourhood,
    /// [`PlanRequest::cost`].
    Cost,
    /// [`PlanRequest::speeds`].
    Speeds,
    /// [`PlanRequest::method`].
    Method,
    /// [`PlanRequest::seed`].
    Seed,
    /// [`PlanRequest::max_iterations`].
    MaxIterations,
    /// [`PlanRequest::extend`].
    Extend,
    /// [`PlanRequest::shortcut`].
    Shortcut,
    /// [`PlanRequest::max_cells`].
    MaxCells,
    /// [`PlanRequest::time_limit`].
    TimeLimit,
    /// [`PlanRequest::memory_limit`].
    MemoryLimit,
    /// [`PlanRequest::chunk_cache`].
    ChunkCache,
}

impl PlanSetting {
    /// Every setting.
    pub const ALL: [PlanSetting; 15] = [
        PlanSetting::Planner,
        PlanSetting::CSpace,
        PlanSetting::Order,
        PlanSetting::Neighbourhood,
        PlanSetting::Cost,
        PlanSetting::Speeds,
        PlanSetting::Method,
        PlanSetting::Seed,
        PlanSetting::MaxIterations,
        PlanSetting::Extend,
        PlanSetting::Shortcut,
        PlanSetting::MaxCells,
        PlanSetting::TimeLimit,
        PlanSetting::MemoryLimit,
        PlanSetting::ChunkCache,
    ];

    /// Its name in errors, in Python's keyword arguments and in the viewer's queries.
    pub fn name(self) -> &'static str {
        match self {
            PlanSetting::Planner => "planner",
            PlanSetting::CSpace => "cspace",
            PlanSetting::Order => "order",
            PlanSetting::Neighbourhood => "neighbourhood",
            PlanSetting::Cost => "cost",
            PlanSetting::Speeds => "speeds",
            PlanSetting::Method => "method",
            PlanSetting::Seed => "seed",
            PlanSetting::MaxIterations => "max_iterations",
            PlanSetting::Extend => "extend",
            PlanSetting::Shortcut => "shortcut",
            PlanSetting::MaxCells => "max_cells",
            PlanSetting::TimeLimit => "time_limit",
            PlanSetting::MemoryLimit => "memory_limit",
            PlanSetting::ChunkCache => "chunk_cache",
        }
    }

    /// Whether it bounds a search's work.
    pub fn is_limit(self) -> bool {
        matches!(
            self,
            PlanSetting::MaxCells
                | PlanSetting::TimeLimit
                | PlanSetting::MemoryLimit
                | PlanSetting::MaxIterations
        )
    }

    fn refuse(self, message: impl Into<String>) -> Error {
        Error::Setting {
            setting: self.name().into(),
            message: message.into(),
        }
    }
}

/// What a path's cost counts on the grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CostKind {
    /// Time, each axis at its speed, a step taking the time of its slowest axis.
    #[default]
    Time,
    /// Euclidean length in joint space (task units).
    Euclidean,
}

impl CostKind {
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            CostKind::Time => "time",
            CostKind::Euclidean => "euclidean",
        }
    }
}

/// A planning request. Every field left `None` takes the default its doc names; a field
/// that the planner does not read is reported by [`PlanRequest::unread`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanRequest {
    /// The start (task units; on the grid for the grid planners).
    pub start: Vec<f64>,
    /// The goal (task units; on the grid for the grid planners).
    pub goal: Vec<f64>,
    /// The planner ([`Planner::Astar`] by default).
    pub planner: Planner,
    /// How motions are certified by the continuous planners and shortcutting
    /// ([`DEFAULT_METHOD`] by default).
    pub method: Option<Method>,
    /// [`Planner::Astar2d2d`]: the axis groups driven one after another, 0-based
    /// (consecutive pairs of axes by default: `[[0, 1], [2, 3], ...]`).
    pub order: Option<Vec<Vec<usize>>>,
    /// Grid planners: which cells neighbour a cell (all `3^n - 1` by default).
    pub neighbourhood: Option<Neighbourhood>,
    /// Grid planners: what a path costs (time by default).
    pub cost: Option<CostKind>,
    /// Axis speeds of the time cost and of the path's times (task units per second, one
    /// per axis; by default the description's velocity limits when every axis has one,
    /// otherwise [`DEFAULT_SPEED`]).
    pub speeds: Option<Vec<f64>>,
    /// The continuous planners' and shortcutting's seed ([`DEFAULT_SEED`] by default).
    pub seed: Option<u64>,
    /// Continuous planners: samples drawn at most ([`DEFAULT_ITERATIONS`] by default).
    pub max_iterations: Option<usize>,
    /// Continuous planners: the longest motion added at once (task units; by default a
    /// twentieth of the diagonal of the axes' ranges).
    pub extend: Option<f64>,
    /// Shortcutting rounds, each motion certified ([`DEFAULT_SHORTCUT_ROUNDS`] for the
    /// continuous planners, 0 for the grid planners by default).
    pub shortcut: Option<usize>,
    /// Grid planners: cells expanded at most (unbounded by default).
    pub max_cells: Option<usize>,
    /// Grid planners: seconds at most (unbounded by default).
    pub time_limit: Option<f64>,
    /// Grid planners: MiB the search's arrays and the chunk cache may take (the free memory
    /// by default).
    pub memory_limit: Option<f64>,
    /// Grid planners on a store: MiB of chunks kept ([`DEFAULT_CHUNK_CACHE_MIB`] by default).
    pub chunk_cache: Option<f64>,
}

/// Where the path's axis speeds came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpeedSource {
    /// The request's `speeds`.
    Given,
    /// The description's velocity limits.
    Description,
    /// [`DEFAULT_SPEED`] on every axis.
    Default,
}

/// The axis speeds of a scene: `given` when set, else the description's velocity limits when
/// every axis has one, else [`DEFAULT_SPEED`].
pub fn axis_speeds(scene: &Scene, given: Option<&[f64]>) -> (Vec<f64>, SpeedSource) {
    match (given, super::description_speeds(scene)) {
        (Some(v), _) => (v.to_vec(), SpeedSource::Given),
        (None, Some(v)) => (v, SpeedSource::Description),
        (None, None) => (vec![DEFAULT_SPEED; scene.axes.len()], SpeedSource::Default),
    }
}

/// The axis accelerations of a scene's motion profiles: `given` when set, else the task's
/// `joint_limits` file's when it gives every axis one, else [`super::DEFAULT_ACCELERATION`].
pub fn axis_accelerations(scene: &Scene, given: Option<&[f64]>) -> Vec<f64> {
    match (given, super::description_accelerations(scene)) {
        (Some(v), _) => v.to_vec(),
        (None, Some(v)) => v,
        (None, None) => vec![super::DEFAULT_ACCELERATION; scene.axes.len()],
    }
}

/// The 2-D + 2-D decomposition's groups when none are given: consecutive pairs of axes
/// (the last one alone when their number is odd).
pub fn default_order(axes: usize) -> Vec<Vec<usize>> {
    (0..axes)
        .collect::<Vec<_>>()
        .chunks(2)
        .map(<[usize]>::to_vec)
        .collect()
}

/// Axis groups written as `1,2:3,4` (1-based, as a user counts axes) into 0-based groups.
/// The groups are checked by [`PlanRequest::check`].
pub fn parse_order(text: &str) -> Result<Vec<Vec<usize>>> {
    text.split(':')
        .map(|group| {
            group
                .split(',')
                .map(|v| match v.trim().parse::<usize>() {
                    Ok(k) if k >= 1 => Ok(k - 1),
                    _ => Err(PlanSetting::Order.refuse(format!(
                        "`{v}` is not an axis number (axes count from 1, e.g. 1,2:3,4)"
                    ))),
                })
                .collect()
        })
        .collect()
}

impl PlanRequest {
    /// A request for `planner` from `start` to `goal`, every setting at its default.
    pub fn new(start: Vec<f64>, goal: Vec<f64>, planner: Planner) -> Self {
        PlanRequest {
            start,
            goal,
            planner,
            ..PlanRequest::default()
        }
    }

    /// The method motions are certified by.
    pub fn method(&self) -> Method {
        self.method.unwrap_or(DEFAULT_METHOD)
    }

    /// The seed of the samples.
    pub fn seed(&self) -> u64 {
        self.seed.unwrap_or(DEFAULT_SEED)
    }

    /// The shortcutting rounds.
    pub fn shortcut_rounds(&self) -> usize {
        self.shortcut.unwrap_or(if self.planner.needs_grid() {
            0
        } else {
            DEFAULT_SHORTCUT_ROUNDS
        })
    }

    /// The settings given (fields that are `Some`).
    pub fn given(&self) -> Vec<PlanSetting> {
        use PlanSetting as S;
        [
            (S::Method, self.method.is_some()),
            (S::Order, self.order.is_some()),
            (S::Neighbourhood, self.neighbourhood.is_some()),
            (S::Cost, self.cost.is_some()),
            (S::Speeds, self.speeds.is_some()),
            (S::Seed, self.seed.is_some()),
            (S::MaxIterations, self.max_iterations.is_some()),
            (S::Extend, self.extend.is_some()),
            (S::Shortcut, self.shortcut.is_some()),
            (S::MaxCells, self.max_cells.is_some()),
            (S::TimeLimit, self.time_limit.is_some()),
            (S::MemoryLimit, self.memory_limit.is_some()),
            (S::ChunkCache, self.chunk_cache.is_some()),
        ]
        .into_iter()
        .filter_map(|(s, given)| given.then_some(s))
        .collect()
    }

    /// The settings given that the planner does not read (`with_cspace`: a stored C-space
    /// is given too), for a front end to name: a script that gives every planner the same
    /// settings still runs.
    pub fn unread(&self, with_cspace: bool) -> Vec<PlanSetting> {
        let shortcuts = self.shortcut_rounds() > 0;
        let mut given = self.given();
        if with_cspace {
            given.insert(0, PlanSetting::CSpace);
        }
        given
            .into_iter()
            .filter(|&s| !s.is_limit() && !self.planner.reads(s, shortcuts))
            .collect()
    }

    /// Refuses, before any work, a request that cannot mean what it says: a limit the
    /// planner would not keep, values that are not finite and positive, speeds of the
    /// wrong count, decomposition groups that do not name every axis once, and a start or
    /// goal off the axes' ranges (`scene`'s).
    pub fn check(&self, scene: &Scene) -> Result<()> {
        let planner = self.planner;
        if let Some(limit) = self
            .given()
            .into_iter()
            .find(|s| s.is_limit() && !planner.limits().contains(s))
        {
            let (bounded, kept) = if planner.needs_grid() {
                (
                    "the continuous planners (rrt-connect, rrt-star, prm)",
                    "max_cells, time_limit and memory_limit",
                )
            } else {
                (
                    "the grid planners (astar, astar-2d2d)",
                    "max_iterations, over the continuous ranges with exact distances",
                )
            };
            return Err(limit.refuse(format!(
                "bounds {bounded}; {} is bounded by {kept}",
                planner.name()
            )));
        }
        let n = scene.axes.len();
        if let Some(speeds) = &self.speeds {
            positive_per_axis(speeds, n, PlanSetting::Speeds)?;
        }
        for (setting, value, unit) in [
            (PlanSetting::TimeLimit, self.time_limit, "seconds"),
            (PlanSetting::MemoryLimit, self.memory_limit, "MiB"),
            (PlanSetting::ChunkCache, self.chunk_cache, "MiB"),
        ] {
            if let Some(v) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(setting.refuse(format!("{v} is not a positive number of {unit}")));
            }
        }
        if let Some(v) = self.extend.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(
                PlanSetting::Extend.refuse(format!("extension step {v} is not a positive length"))
            );
        }
        if self.max_iterations == Some(0) {
            return Err(PlanSetting::MaxIterations.refuse("the iteration budget is 0"));
        }
        if let Some(groups) = &self.order {
            let mut named: Vec<usize> = groups.iter().flatten().copied().collect();
            named.sort_unstable();
            if named != (0..n).collect::<Vec<_>>() || groups.iter().any(Vec::is_empty) {
                return Err(PlanSetting::Order.refuse(format!(
                    "{}: name every axis (1 to {n}) once, e.g. {}",
                    order_text(groups),
                    order_text(&default_order(n))
                )));
            }
        }
        scene.check_config(&self.start, "start")?;
        scene.check_config(&self.goal, "goal")
    }
}

/// Axis groups as a user writes them: `1,2:3,4`.
fn order_text(groups: &[Vec<usize>]) -> String {
    let groups: Vec<String> = groups
        .iter()
        .map(|g| {
            let axes: Vec<String> = g.iter().map(|k| (k + 1).to_string()).collect();
            axes.join(",")
        })
        .collect();
    groups.join(":")
}

fn positive_per_axis(values: &[f64], axes: usize, setting: PlanSetting) -> Result<()> {
    if values.len() != axes {
        return Err(setting.refuse(format!(
            "{} values for {axes} axes: give one per axis",
            values.len()
        )));
    }
    match values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
        Some(v) => Err(setting.refuse(format!("{v} is not a positive finite value"))),
        None => Ok(()),
    }
}

/// A stored C-space a grid planner searches: in memory, or a finished store read a chunk at
/// a time.
#[derive(Clone, Copy)]
pub enum StoredGrid<'a> {
    /// A C-space in memory.
    Memory(&'a CSpace),
    /// A finished Zarr store.
    #[cfg(feature = "zarr")]
    Store(&'a Arc<crate::store::StoredCSpace>),
}

#[cfg(feature = "zarr")]
impl<'a> From<&'a crate::store::Opened> for StoredGrid<'a> {
    fn from(opened: &'a crate::store::Opened) -> Self {
        match opened {
            crate::store::Opened::Memory(c) => StoredGrid::Memory(c),
            crate::store::Opened::Store(s) => StoredGrid::Store(s),
        }
    }
}

impl StoredGrid<'_> {
    fn regions(&self) -> &dyn Regions {
        match self {
            StoredGrid::Memory(c) => *c,
            #[cfg(feature = "zarr")]
            StoredGrid::Store(s) => s.as_ref(),
        }
    }

    fn meta(&self) -> &Meta {
        self.regions().meta()
    }
}

/// How a plan ended.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanStatus {
    /// A path was found.
    Found,
    /// Proven: no path exists on the grid (for the decomposition, see
    /// [`PlanOutcome::full_search`]).
    Infeasible,
    /// A limit was reached first: no answer either way. Sampling planners end here when no
    /// path was found, since they cannot prove that none exists.
    LimitReached,
    /// The search's arrays would take more than the memory limit: nothing was searched.
    TooLarge {
        /// Bytes the search needs.
        bytes: u64,
    },
    /// The start is in collision.
    InvalidStart {
        /// The pairs that block it (empty when they cannot be named).
        pairs: Vec<PairName>,
    },
    /// The goal is in collision.
    InvalidGoal {
        /// The pairs that block it.
        pairs: Vec<PairName>,
    },
    /// The request cannot be planned with (a planner's own refusal of its options).
    InvalidOptions {
        /// The setting at fault.
        setting: PlanSetting,
        /// Why.
        message: String,
    },
}

impl PlanStatus {
    /// The status's name: `found`, `infeasible`, `limit-reached`, `too-large`,
    /// `invalid-start`, `invalid-goal` or `invalid-options`.
    pub fn name(&self) -> &'static str {
        match self {
            PlanStatus::Found => "found",
            PlanStatus::Infeasible => "infeasible",
            PlanStatus::LimitReached => "limit-reached",
            PlanStatus::TooLarge { .. } => "too-large",
            PlanStatus::InvalidStart { .. } => "invalid-start",
            PlanStatus::InvalidGoal { .. } => "invalid-goal",
            PlanStatus::InvalidOptions { .. } => "invalid-options",
        }
    }
}

/// What the decomposition's fallback, the full search, answered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FullSearch {
    /// Steps of the path it found; `None` when it proved that none exists or gave up.
    pub steps: Option<usize>,
    /// The cost of that path.
    pub cost: Option<f64>,
}

/// What shortcutting did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ShortcutReport {
    /// Rounds run.
    pub rounds: usize,
    /// Configurations before.
    pub before: usize,
    /// Configurations after.
    pub after: usize,
}

/// What a store's chunk cache read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ChunkReads {
    /// Chunks read.
    pub loads: u64,
    /// Chunks the cache holds at most.
    pub capacity: usize,
    /// Bytes the cache holds at most.
    pub bytes: u64,
}

/// A plan's outcome: the status, the path (empty unless found) and what the search reports.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOutcome {
    /// How it ended.
    pub status: PlanStatus,
    /// The planner that ran.
    pub planner: Planner,
    /// The path (task units), unwrapped and starting at the request's start exactly.
    pub path: Vec<Vec<f64>>,
    /// Arrival time at each configuration (s), each move at its slowest axis's speed.
    pub times: Vec<f64>,
    /// Length in task units (Euclidean, the short way round on circular axes).
    pub length: f64,
    /// The axis speeds of `times` and of the time cost.
    pub speeds: Vec<f64>,
    /// Where they came from.
    pub speed_source: SpeedSource,
    /// The method motions were certified by (continuous planners and shortcutting).
    pub method: Method,
    /// The seed of the samples.
    pub seed: u64,
    /// Grid planners: the found path's cost, and what that cost counts.
    pub cost: Option<(f64, CostKind)>,
    /// Grid planners: cells expanded.
    pub expanded: Option<usize>,
    /// Continuous planners: samples drawn.
    pub iterations: Option<usize>,
    /// Exact distances measured by the certified motions.
    pub distance_queries: u64,
    /// The search's time (s), shortcutting included.
    pub seconds: f64,
    /// When the decomposition proved that it finds no path: the full search's answer, which
    /// tells a closed section from a closed C-space.
    pub full_search: Option<FullSearch>,
    /// Shortcutting, when it ran.
    pub shortcut: Option<ShortcutReport>,
    /// A store's chunk reads.
    pub chunks: Option<ChunkReads>,
}

impl PlanOutcome {
    /// The error a front end raises for an outcome that is a refusal of the request (a start
    /// or goal in collision, options the planner refused); `None` otherwise.
    pub fn refusal(&self, request: &PlanRequest) -> Option<Error> {
        let shown = |c: &[f64]| {
            let values: Vec<String> = c.iter().map(f64::to_string).collect();
            values.join(",")
        };
        match &self.status {
            PlanStatus::InvalidStart { pairs } => Some(Error::Blocked {
                location: "start".into(),
                shown: shown(&request.start),
                pairs: pairs.clone(),
            }),
            PlanStatus::InvalidGoal { pairs } => Some(Error::Blocked {
                location: "goal".into(),
                shown: shown(&request.goal),
                pairs: pairs.clone(),
            }),
            PlanStatus::InvalidOptions { setting, message } => Some(setting.refuse(message)),
            _ => None,
        }
    }
}

/// Plans `request` on the scene of `oracles`: on `stored` (a C-space computed for it) for
/// the grid planners, over the continuous ranges with motions certified by the oracle of the
/// request's method otherwise. Errors are refusals of the request before any search
/// ([`PlanRequest::check`], a grid planner without a C-space, a C-space of another task, a
/// start or goal off the grid); every end of a search is a [`PlanStatus`].
pub fn plan(
    oracles: &Oracles,
    stored: Option<StoredGrid<'_>>,
    request: &PlanRequest,
) -> Result<PlanOutcome> {
    let scene = oracles.scene();
    request.check(scene)?;
    let (speeds, speed_source) = axis_speeds(scene, request.speeds.as_deref());
    let clock = Instant::now();
    let mut outcome = PlanOutcome {
        status: PlanStatus::Found,
        planner: request.planner,
        path: Vec::new(),
        times: Vec::new(),
        length: 0.0,
        speeds,
        speed_source,
        method: request.method(),
        seed: request.seed(),
        cost: None,
        expanded: None,
        iterations: None,
        distance_queries: 0,
        seconds: 0.0,
        full_search: None,
        shortcut: None,
        chunks: None,
    };
    let new_certifier = || Certifier::from_oracle(oracles.get(request.method(), false));
    let (path, certifier) = if request.planner.needs_grid() {
        let Some(stored) = stored else {
            return Err(PlanSetting::CSpace.refuse(format!(
                "{} searches a stored C-space: give the one computed for the task (`cspace \
                 compute`), or use a continuous planner (rrt-connect, rrt-star, prm)",
                request.planner.name()
            )));
        };
        (on_grid(oracles, stored, request, &mut outcome)?, None)
    } else {
        let certifier = new_certifier();
        (
            on_ranges(&certifier, request, &mut outcome),
            Some(certifier),
        )
    };
    let Some(path) = path else {
        outcome.seconds = clock.elapsed().as_secs_f64();
        return Ok(outcome);
    };
    let rounds = request.shortcut_rounds();
    let path = if rounds > 0 {
        let certifier = certifier.unwrap_or_else(new_certifier);
        let shorter = plan::shortcut(&certifier, &path, rounds, request.seed());
        outcome.shortcut = Some(ShortcutReport {
            rounds,
            before: path.len(),
            after: shorter.len(),
        });
        outcome.distance_queries = certifier.oracle().distance_queries();
        shorter
    } else {
        path
    };
    outcome.seconds = clock.elapsed().as_secs_f64();
    outcome.path = anchored(scene, &path, &request.start, &request.goal);
    outcome.times = path_times(&outcome.path, &outcome.speeds);
    outcome.length = plan::path_length(&axis_ranges(&scene.axes), &outcome.path);
    Ok(outcome)
}

/// A grid search; the path (cell values) when found, the status in `outcome` otherwise.
fn on_grid(
    oracles: &Oracles,
    stored: StoredGrid<'_>,
    request: &PlanRequest,
    outcome: &mut PlanOutcome,
) -> Result<Option<Vec<Vec<f64>>>> {
    let scene = oracles.scene();
    let regions = stored.regions();
    check_cspace_matches(scene, stored.meta(), "cspace".as_ref())?;
    let mut cells = Vec::with_capacity(2);
    for (config, location) in [(&request.start, "start"), (&request.goal, "goal")] {
        let shown: Vec<String> = config.iter().map(f64::to_string).collect();
        match free_cell(regions, config, location, &shown.join(","), Some(scene)) {
            Ok(cell) => cells.push(cell),
            Err(Error::Blocked { pairs, .. }) => {
                outcome.status = if location == "start" {
                    PlanStatus::InvalidStart { pairs }
                } else {
                    PlanStatus::InvalidGoal { pairs }
                };
                return Ok(None);
            }
            Err(e) => return Err(e),
        }
    }
    let (start, goal) = (&cells[0], &cells[1]);
    let axes = &stored.meta().axes;
    let steps: Vec<f64> = axes.iter().map(|a| a.step).collect();
    let kind = request.cost.unwrap_or_default();
    let cost = match kind {
        CostKind::Time => Cost::Time {
            steps,
            speeds: outcome.speeds.clone(),
        },
        CostKind::Euclidean => Cost::Euclidean { steps },
    };
    let planner = match request.planner {
        Planner::Astar2d2d => GridPlanner::Decomposed(
            request
                .order
                .clone()
                .unwrap_or_else(|| default_order(axes.len())),
        ),
        _ => GridPlanner::Astar,
    };
    let budget = request
        .memory_limit
        .map(|m| (m * 1048576.0) as u64)
        .or_else(crate::files::available_memory);
    let search = |grid: &Grid, held: u64| {
        let limits = Limits {
            cells: request.max_cells,
            seconds: request.time_limit,
            bytes: budget.map(|b| b.saturating_sub(held)),
        };
        super::search_grid(
            grid,
            start,
            goal,
            &planner,
            request.neighbourhood.unwrap_or(Neighbourhood::Full),
            &cost,
            limits,
        )
    };
    let planned = match stored {
        StoredGrid::Memory(c) => search(&super::grid(c), 0),
        #[cfg(feature = "zarr")]
        StoredGrid::Store(s) => {
            let mib = request.chunk_cache.unwrap_or(DEFAULT_CHUNK_CACHE_MIB);
            let cache = crate::store::ChunkCache::new(s.clone(), (mib * 1048576.0) as u64);
            let grid = Grid {
                shape: s.meta().grid_shape(),
                cells: plan::Cells::Lookup(&cache),
            };
            let planned = search(&grid, cache.bytes());
            if let Some(e) = cache.error() {
                return Err(e);
            }
            outcome.chunks = Some(ChunkReads {
                loads: cache.loads(),
                capacity: cache.capacity(),
                bytes: cache.bytes(),
            });
            planned
        }
    };
    outcome.full_search = planned.full_search.map(|full| match full {
        plan::PlanStatus::Found { path, cost, .. } => FullSearch {
            steps: Some(path.len() - 1),
            cost: Some(cost),
        },
        _ => FullSearch {
            steps: None,
            cost: None,
        },
    });
    Ok(match planned.status {
        plan::PlanStatus::Found {
            path,
            cost,
            expanded,
        } => {
            outcome.cost = Some((cost, kind));
            outcome.expanded = Some(expanded);
            Some(super::cell_values(axes, &path))
        }
        plan::PlanStatus::Infeasible { expanded } => {
            outcome.expanded = Some(expanded);
            outcome.status = PlanStatus::Infeasible;
            None
        }
        plan::PlanStatus::LimitReached { expanded } => {
            outcome.expanded = Some(expanded);
            outcome.status = PlanStatus::LimitReached;
            None
        }
        plan::PlanStatus::TooLarge { bytes } => {
            outcome.status = PlanStatus::TooLarge { bytes };
            None
        }
        plan::PlanStatus::InvalidStart(message) | plan::PlanStatus::InvalidGoal(message) => {
            return Err(Error::Config {
                location: "start/goal".into(),
                message,
            })
        }
    })
}

/// A sampling planner over the continuous ranges; the path when found.
fn on_ranges(
    certifier: &Certifier,
    request: &PlanRequest,
    outcome: &mut PlanOutcome,
) -> Option<Vec<Vec<f64>>> {
    let space: &dyn MotionSpace = certifier;
    let options = ContinuousOptions {
        seed: request.seed(),
        max_iterations: request.max_iterations.unwrap_or(DEFAULT_ITERATIONS),
        step: request
            .extend
            .unwrap_or_else(|| plan::default_step(space.ranges())),
        ..ContinuousOptions::default()
    };
    let planner = match request.planner {
        Planner::RrtConnect => super::ContinuousPlanner::RrtConnect,
        Planner::RrtStar => super::ContinuousPlanner::RrtStar,
        _ => super::ContinuousPlanner::Prm,
    };
    let (start, goal) = (&request.start, &request.goal);
    let status = super::search_continuous(space, planner, start, goal, &options);
    outcome.distance_queries = certifier.oracle().distance_queries();
    let blocking = |config: &[f64]| -> Vec<PairName> {
        let oracle = certifier.oracle();
        let scene = oracle.scene();
        oracle
            .blocking(config)
            .into_iter()
            .map(|p| scene.pair_name(p))
            .collect()
    };
    match status {
        ContinuousStatus::Found {
            path, iterations, ..
        } => {
            outcome.iterations = Some(iterations);
            return Some(path);
        }
        ContinuousStatus::InvalidStart => {
            outcome.status = PlanStatus::InvalidStart {
                pairs: blocking(start),
            }
        }
        ContinuousStatus::InvalidGoal => {
            outcome.status = PlanStatus::InvalidGoal {
                pairs: blocking(goal),
            }
        }
        ContinuousStatus::InvalidOptions(message) => {
            outcome.status = PlanStatus::InvalidOptions {
                setting: if request.extend.is_some() {
                    PlanSetting::Extend
                } else {
                    PlanSetting::MaxIterations
                },
                message,
            }
        }
        ContinuousStatus::LimitReached { iterations } => {
            outcome.iterations = Some(iterations);
            outcome.status = PlanStatus::LimitReached;
        }
    }
    None
}

/// `path` unwrapped on the scene's circular axes and shifted by whole periods so that it
/// starts at `start` exactly; its first configuration is `start` itself, and its last is
/// `goal` (a whole number of periods away on circular axes) where it lies there to rounding.
fn anchored(scene: &Scene, path: &[Vec<f64>], start: &[f64], goal: &[f64]) -> Vec<Vec<f64>> {
    let periods = super::periods(scene);
    let mut out = unwrap(path, &periods);
    let Some(first) = out.first().cloned() else {
        return out;
    };
    for (k, period) in periods.iter().enumerate() {
        if let Some(period) = period {
            let shift = ((start[k] - first[k]) / period).round() * period;
            for config in &mut out {
                config[k] += shift;
            }
        }
    }
    out[0] = start.to_vec();
    if out.len() > 1 {
        let last = out.len() - 1;
        for (k, period) in periods.iter().enumerate() {
            let at = out[last][k];
            let target = match period {
                Some(p) => goal[k] + ((at - goal[k]) / p).round() * p,
                None => goal[k],
            };
            if (at - target).abs() <= 1e-9 * target.abs().max(1.0) {
                out[last][k] = target;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::example_scene;

    #[test]
    fn every_planner_has_one_name_and_the_settings_it_reads() {
        for p in Planner::ALL {
            assert_eq!(Planner::from_name(p.name()).unwrap(), p);
            for s in PlanSetting::ALL {
                if s.is_limit() {
                    assert_eq!(p.reads(s, false), p.limits().contains(&s), "{p:?} {s:?}");
                }
            }
        }
        assert!(Planner::from_name("dijkstra").is_err());
        let mut request = PlanRequest::new(vec![], vec![], Planner::Astar);
        request.seed = Some(3);
        request.order = Some(default_order(4));
        assert_eq!(
            request.unread(true),
            [PlanSetting::Order, PlanSetting::Seed],
            "astar reads neither an order nor, without shortcutting, a seed"
        );
        request.planner = Planner::Prm;
        assert_eq!(
            request.unread(true),
            [PlanSetting::CSpace, PlanSetting::Order]
        );
    }

    #[test]
    fn a_path_is_anchored_at_the_start_as_given() {
        let (_dir, scene) = example_scene(&[10.0, 10.0, 10.0, 10.0]);
        // The first axis wraps (0 to 350 by 10): a grid path from the cell of 180 through
        // the seam, given as a start of -180.
        assert!(scene.axes[0].period().is_some());
        let path = vec![
            vec![180.0, 0.0, 0.0, 0.0],
            vec![0.0, 0.0, 0.0, 0.0],
            vec![350.0, 0.0, 0.0, 0.0],
        ];
        let out = anchored(
            &scene,
            &path,
            &[-180.0, 0.0, 0.0, 0.0],
            &[-10.0, 0.0, 0.0, 0.0],
        );
        assert_eq!(out[0], [-180.0, 0.0, 0.0, 0.0]);
        assert_eq!(out[2], [-370.0, 0.0, 0.0, 0.0]);
        let across = [vec![350.0, 0.0, 0.0, 0.0], vec![0.0, 0.0, 0.0, 0.0]];
        let out = anchored(&scene, &across, &[350.0, 0.0, 0.0, 0.0], &[0.0; 4]);
        assert_eq!(
            out[1][0], 360.0,
            "the goal a whole turn away, continuing the motion"
        );
    }

    #[test]
    fn requests_that_cannot_mean_what_they_say_are_refused() {
        let (_dir, scene) = example_scene(&[10.0, 10.0, 10.0, 10.0]);
        let base = PlanRequest::new(vec![0.0; 4], vec![10.0, 0.0, 0.0, 0.0], Planner::RrtConnect);
        let refused = |request: PlanRequest, setting: &str| {
            let err = request.check(&scene).unwrap_err();
            assert!(
                matches!(&err, Error::Setting { setting: s, .. } if s == setting),
                "{setting}: {err}"
            );
        };
        refused(
            PlanRequest {
                time_limit: Some(5.0),
                ..base.clone()
            },
            "time_limit",
        );
        refused(
            PlanRequest {
                planner: Planner::Astar,
                max_iterations: Some(5),
                ..base.clone()
            },
            "max_iterations",
        );
        refused(
            PlanRequest {
                speeds: Some(vec![1.0, 2.0]),
                ..base.clone()
            },
            "speeds",
        );
        refused(
            PlanRequest {
                extend: Some(f64::NAN),
                ..base.clone()
            },
            "extend",
        );
        refused(
            PlanRequest {
                planner: Planner::Astar2d2d,
                order: Some(vec![vec![0, 1], vec![1, 2]]),
                ..base.clone()
            },
            "order",
        );
        assert!(parse_order("1,2:x").is_err() && parse_order("0,1").is_err());
        assert_eq!(parse_order("1,2:3,4").unwrap(), default_order(4));
        let oracles = Oracles::new(scene.clone());
        let err = plan(
            &oracles,
            None,
            &PlanRequest {
                planner: Planner::Astar,
                ..base
            },
        )
        .unwrap_err();
        assert!(
            matches!(&err, Error::Setting { setting, .. } if setting == "cspace"),
            "{err}"
        );
    }
}
