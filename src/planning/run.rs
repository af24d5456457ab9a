//! Running a [`PlanRequest`]: [`plan`] over a scene's oracles and an optional stored C-space,
//! the grid and sampling searches it hands the request to, and the [`PlanOutcome`] they
//! fill.
//!
//! Paths come back in one convention: unwrapped (no move jumps a period on a circular
//! axis) and anchored at the start exactly as the user gave it, so that a controller
//! handed the path never turns a full revolution between two equal poses.

#[cfg(feature = "zarr")]
use super::request::DEFAULT_CHUNK_CACHE_MIB;
use super::request::{
    axis_speeds, default_order, CostKind, PlanRequest, Planner, SpeedSource, DEFAULT_ITERATIONS,
};
use super::{check_cspace_matches, BlockingPairs, GridPlanner};
use crate::collision::{Method, Oracles};
use crate::cspace::{regions, CSpace, Meta, Regions};
use crate::plan::{
    self, ContinuousOptions, ContinuousStatus, Cost, Grid, Limits, MotionSpace, Neighbourhood,
};
use crate::profile::{path_times, unwrap};
use crate::scene::{PairName, Scene};
use crate::verify::{axis_ranges, Certifier};
use crate::Setting;
use crate::{Error, Result};
#[cfg(feature = "zarr")]
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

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
    /// A goal is in collision.
    InvalidGoal {
        /// Which goal of [`PlanRequest::goals`] (0: `goal`).
        goal: usize,
        /// The pairs that block it.
        pairs: Vec<PairName>,
    },
    /// The request cannot be planned with (a planner's own refusal of its options).
    InvalidOptions {
        /// The setting at fault.
        setting: Setting,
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
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShortcutReport {
    /// Rounds asked for.
    pub asked: usize,
    /// Rounds run: fewer than asked when the path stopped getting shorter
    /// ([`crate::plan::shortcut`]).
    pub rounds: usize,
    /// Motions checked.
    pub checks: usize,
    /// Shortcuts taken.
    pub taken: usize,
    /// Configurations before.
    pub before: usize,
    /// Configurations after.
    pub after: usize,
    /// Length before (task units, Euclidean).
    pub length_before: f64,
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
    /// How a continuous planner that found nothing ended: whether the time limit stopped
    /// it, and how close it came ([`crate::plan::ContinuousStatus::LimitReached`]).
    pub gave_up: Option<GaveUp>,
}

/// How a continuous search that found no path ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaveUp {
    /// The time limit ended it (else the sample budget).
    pub timed_out: bool,
    /// How close (task units, Euclidean) it came: RRT-Connect's trees to each other, RRT*'s
    /// tree to the goal (`None` for PRM).
    pub closest: Option<f64>,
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
            PlanStatus::InvalidGoal { goal, pairs } => Some(Error::Blocked {
                location: request.goal_name(*goal),
                shown: shown(&request.goals()[*goal]),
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
///
/// ```
/// use cspace::collision::Oracles;
/// use cspace::planning::{plan, PlanRequest, PlanStatus, Planner};
/// use cspace::scene::{example, LoadOptions, Scene};
/// use std::sync::Arc;
/// let dir = tempfile::tempdir()?;
/// let files = example::write_double_turret(dir.path())?;
/// let scene = Arc::new(Scene::load(&files.task, &LoadOptions::default())?);
/// let request = PlanRequest::new(
///     vec![40.0, -10.0, 160.0, 16.0],
///     vec![264.0, 0.0, 10.0, -10.0],
///     Planner::RrtConnect,
/// );
/// let outcome = plan(&Oracles::new(scene), None, &request)?;
/// assert!(matches!(outcome.status, PlanStatus::Found));
/// assert_eq!(outcome.path[0], request.start);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn plan(
    oracles: &Oracles,
    stored: Option<StoredGrid<'_>>,
    request: &PlanRequest,
) -> Result<PlanOutcome> {
    plan_until(oracles, stored, request, None)
}

/// [`plan()`], stopped with [`Error::Interrupted`] once `stop` is set (a request cancelled
/// from the page, Ctrl-C in Python): the search and the shortcutting see it within a
/// motion check, a grid search within 1,024 expansions. A stopped plan calls nothing free.
pub fn plan_until(
    oracles: &Oracles,
    stored: Option<StoredGrid<'_>>,
    request: &PlanRequest,
    stop: Option<Arc<AtomicBool>>,
) -> Result<PlanOutcome> {
    let stopped = || stop.as_ref().is_some_and(|s| s.load(Ordering::Relaxed));
    let outcome = planned(oracles, stored, request, stop.clone())?;
    if stopped() {
        return Err(Error::Interrupted);
    }
    Ok(outcome)
}

fn planned(
    oracles: &Oracles,
    stored: Option<StoredGrid<'_>>,
    request: &PlanRequest,
    stop: Option<Arc<AtomicBool>>,
) -> Result<PlanOutcome> {
    let scene = oracles.scene();
    request.check(scene)?;
    let (speeds, speed_source) = axis_speeds(scene, request.speeds.as_deref());
    let clock = Instant::now();
    // A continuous planner's time limit covers its search and its shortcutting; a grid
    // search keeps its own (`Limits`).
    let deadline = request
        .time_limit
        .filter(|_| !request.planner.needs_grid())
        .map(|t| clock + std::time::Duration::from_secs_f64(t));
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
        gave_up: None,
    };
    let new_certifier = || {
        let certifier = Certifier::from_oracle(oracles.get(request.method(), false));
        match &stop {
            Some(stop) => certifier.stopped_by(stop.clone()),
            None => certifier,
        }
    };
    if !request.planner.needs_grid() {
        // The continuous ranges are the grid's (the displacement bounds hold over them): a
        // value past the last grid value, though within the joint's limits, is refused as
        // that, not as a collision.
        let ranges = axis_ranges(scene.axes());
        // Grid ends are sums of steps: 0.4, not 0.39999999999999997.
        let shown = |v: f64| (v * 1e12).round() / 1e12;
        let goals = request.goals();
        let ends = std::iter::once(("start".to_string(), &request.start)).chain(
            goals
                .iter()
                .enumerate()
                .map(|(k, g)| (request.goal_name(k), g)),
        );
        for (name, config) in ends {
            for ((axis, range), &v) in scene.axes().iter().zip(&ranges).zip(config.iter()) {
                if !range.wraps && !(range.lo..=range.hi).contains(&v) {
                    return Err(Error::Config {
                        location: name,
                        message: format!(
                            "{} = {v} is outside {}..{}, the range the continuous planners search (the axis's grid, from its start to its last value; give a larger `end` or a finer `step` in the task to reach further)",
                            axis.joint,
                            shown(range.lo),
                            shown(range.hi)
                        ),
                    });
                }
            }
        }
    }
    let (path, certifier) = if request.planner.needs_grid() {
        let Some(stored) = stored else {
            return Err(Setting::CSpace.refuse(format!(
                "{} searches a stored C-space: give the one computed for the task (`cspace \
                 compute`), or use a continuous planner (rrt-connect, rrt-star, prm)",
                request.planner.name()
            )));
        };
        (
            on_grid(oracles, stored, request, &mut outcome, stop.clone())?,
            None,
        )
    } else {
        let certifier = new_certifier();
        (
            on_ranges(&certifier, request, &mut outcome, deadline, stop.clone()),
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
        let (shorter, stats) = plan::shortcut(&certifier, &path, rounds, outcome.seed, deadline);
        outcome.shortcut = Some(ShortcutReport {
            asked: rounds,
            rounds: stats.rounds,
            checks: stats.checks,
            taken: stats.taken,
            before: path.len(),
            after: shorter.len(),
            length_before: plan::path_length(&axis_ranges(scene.axes()), &path),
        });
        outcome.distance_queries = certifier.oracle().distance_queries();
        shorter
    } else {
        path
    };
    outcome.seconds = clock.elapsed().as_secs_f64();
    outcome.path = anchored(scene, &path, &request.start, &request.goals());
    outcome.times = path_times(&outcome.path, &outcome.speeds);
    outcome.length = plan::path_length(&axis_ranges(scene.axes()), &outcome.path);
    Ok(outcome)
}

/// A grid search; the path (cell values) when found, the status in `outcome` otherwise.
fn on_grid(
    oracles: &Oracles,
    stored: StoredGrid<'_>,
    request: &PlanRequest,
    outcome: &mut PlanOutcome,
    stop: Option<Arc<AtomicBool>>,
) -> Result<Option<Vec<Vec<f64>>>> {
    let scene = oracles.scene();
    let regions = stored.regions();
    check_cspace_matches(scene, stored.meta(), "cspace".as_ref())?;
    let cells = match grid_ends(oracles, regions, request)? {
        Ok(cells) => cells,
        Err(refused) => {
            outcome.status = refused;
            return Ok(None);
        }
    };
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
            stop: stop.clone(),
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
            if let Some(free) = crate::files::available_memory() {
                if cache.bytes() > free {
                    return Err(crate::Setting::ChunkCache.refuse(format!(
                        "a cache of {} MiB of the store's chunks is more than the {} MiB of \
                         free memory: give a smaller chunk_cache",
                        cache.bytes() >> 20,
                        free >> 20
                    )));
                }
            }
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
    record(planned, axes, kind, outcome)
}

/// The cells of the request's start and goal on the stored grid, or the status of an end
/// in collision (with the pairs that block it, named by `oracles` where the C-space has no
/// factors). An end off the grid is an error.
fn grid_ends(
    oracles: &Oracles,
    regions: &dyn Regions,
    request: &PlanRequest,
) -> Result<std::result::Result<[Vec<usize>; 2], PlanStatus>> {
    let scene = oracles.scene();
    // The cell of one end, or the pairs that block it.
    let end = |config: &[f64], location: &str| -> Result<std::result::Result<_, _>> {
        let index = regions.meta().cell_of(config, location)?;
        if !regions::occupied(regions, &index)? {
            return Ok(Ok(index));
        }
        let namer = BlockingPairs::with_oracles(regions, Some(scene), |_, method| {
            oracles.get(method, false)
        });
        Ok(Err(namer.at(&index)?.1))
    };
    let start = match end(&request.start, "start")? {
        Ok(cell) => cell,
        Err(pairs) => return Ok(Err(PlanStatus::InvalidStart { pairs })),
    };
    match end(&request.goal, "goal")? {
        Ok(goal) => Ok(Ok([start, goal])),
        Err(pairs) => Ok(Err(PlanStatus::InvalidGoal { goal: 0, pairs })),
    }
}

/// A grid search's answer into `outcome`; the path (cell values) when found.
fn record(
    planned: super::GridPlan,
    axes: &[crate::scene::GridAxis],
    kind: CostKind,
    outcome: &mut PlanOutcome,
) -> Result<Option<Vec<Vec<f64>>>> {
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
    deadline: Option<Instant>,
    stop: Option<Arc<AtomicBool>>,
) -> Option<Vec<Vec<f64>>> {
    let space: &dyn MotionSpace = certifier;
    let options = ContinuousOptions {
        seed: request.seed(),
        max_iterations: request.max_iterations.unwrap_or(DEFAULT_ITERATIONS),
        deadline,
        stop,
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
    let (start, goals) = (&request.start, &request.goals());
    let status = match request.seeds.unwrap_or(1) {
        1 => super::search_continuous(space, planner, start, goals, &options),
        seeds => {
            let (seed, status) = race(space, planner, start, goals, &options, seeds);
            outcome.seed = seed;
            status
        }
    };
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
            // The planner refuses the set; the first goal not free is the one to name.
            let goal = goals
                .iter()
                .position(|g| !space.valid(g))
                .unwrap_or_default();
            outcome.status = PlanStatus::InvalidGoal {
                goal,
                pairs: blocking(&goals[goal]),
            }
        }
        ContinuousStatus::InvalidOptions(message) => {
            outcome.status = PlanStatus::InvalidOptions {
                setting: if request.extend.is_some() {
                    Setting::Extend
                } else {
                    Setting::MaxIterations
                },
                message,
            }
        }
        ContinuousStatus::LimitReached {
            iterations,
            timed_out,
            closest,
        } => {
            outcome.iterations = Some(iterations);
            outcome.status = PlanStatus::LimitReached;
            outcome.gave_up = Some(GaveUp { timed_out, closest });
        }
    }
    None
}

/// `seeds` searches at once, with the seeds from `options.seed` on: the lowest seed that
/// finds a path gives it (and its seed), whatever the threads; a search stops once a lower
/// seed has found one. With none found: the samples of all, whether time ended any, and the
/// closest any came.
fn race(
    space: &dyn MotionSpace,
    planner: super::ContinuousPlanner,
    start: &[f64],
    goals: &[Vec<f64>],
    options: &ContinuousOptions,
    seeds: usize,
) -> (u64, ContinuousStatus) {
    use rayon::prelude::*;
    let found = Arc::new(std::sync::atomic::AtomicUsize::new(usize::MAX));
    let ends: Vec<ContinuousStatus> = (0..seeds)
        .into_par_iter()
        .map(|index| {
            let race = plan::Race {
                index,
                found: found.clone(),
            };
            let mine = ContinuousOptions {
                seed: options.seed.wrapping_add(index as u64),
                race: Some(race.clone()),
                ..options.clone()
            };
            let status = super::search_continuous(space, planner, start, goals, &mine);
            if matches!(status, ContinuousStatus::Found { .. }) {
                race.finished();
            }
            status
        })
        .collect();
    if let Some(k) = ends
        .iter()
        .position(|e| matches!(e, ContinuousStatus::Found { .. }))
    {
        return (options.seed.wrapping_add(k as u64), ends[k].clone());
    }
    let (mut iterations, mut timed_out, mut closest) = (0, false, None::<f64>);
    for end in &ends {
        match end {
            ContinuousStatus::LimitReached {
                iterations: i,
                timed_out: t,
                closest: c,
            } => {
                iterations += i;
                timed_out |= t;
                closest = match (closest, c) {
                    (Some(a), Some(b)) => Some(a.min(*b)),
                    (a, b) => a.or(*b),
                };
            }
            // Start, goal and options are the same for every seed: the first says it.
            other => return (options.seed, other.clone()),
        }
    }
    (
        options.seed,
        ContinuousStatus::LimitReached {
            iterations,
            timed_out,
            closest,
        },
    )
}

/// `path` unwrapped on the scene's circular axes and shifted by whole periods so that it
/// starts at `start` exactly; its first configuration is `start` itself, and its last is
/// the goal of `goals` it ends at (a whole number of periods away on circular axes) where
/// it lies there to rounding.
fn anchored(scene: &Scene, path: &[Vec<f64>], start: &[f64], goals: &[Vec<f64>]) -> Vec<Vec<f64>> {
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
    let ranges = axis_ranges(scene.axes());
    let end = out.last().cloned().unwrap_or_default();
    let goal = goals.iter().min_by(|a, b| {
        plan::distance(&ranges, a, &end).total_cmp(&plan::distance(&ranges, b, &end))
    });
    if let (true, Some(goal)) = (out.len() > 1, goal) {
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
    fn a_path_is_anchored_at_the_start_as_given() {
        let (_dir, scene) = example_scene(&[10.0, 10.0, 10.0, 10.0]);
        // The first axis wraps (0 to 350 by 10): a grid path from the cell of 180 through
        // the seam, given as a start of -180.
        assert!(scene.axes()[0].period().is_some());
        let path = vec![
            vec![180.0, 0.0, 0.0, 0.0],
            vec![0.0, 0.0, 0.0, 0.0],
            vec![350.0, 0.0, 0.0, 0.0],
        ];
        let out = anchored(
            &scene,
            &path,
            &[-180.0, 0.0, 0.0, 0.0],
            &[vec![-10.0, 0.0, 0.0, 0.0]],
        );
        assert_eq!(out[0], [-180.0, 0.0, 0.0, 0.0]);
        assert_eq!(out[2], [-370.0, 0.0, 0.0, 0.0]);
        let across = [vec![350.0, 0.0, 0.0, 0.0], vec![0.0, 0.0, 0.0, 0.0]];
        let out = anchored(&scene, &across, &[350.0, 0.0, 0.0, 0.0], &[vec![0.0; 4]]);
        assert_eq!(
            out[1][0], 360.0,
            "the goal a whole turn away, continuing the motion"
        );
    }

    /// A plan whose stop is set ends as interrupted, by a continuous planner and by A* on a
    /// stored C-space, and a stop left unset changes nothing.
    #[test]
    fn a_stopped_plan_is_interrupted_and_an_unstopped_one_unchanged() {
        let (_dir, scene) = example_scene(&[10.0, 10.0, 10.0, 10.0]);
        let oracles = Oracles::new(scene.clone());
        let request = PlanRequest {
            start: vec![40.0, -10.0, 160.0, 10.0],
            goal: vec![260.0, 0.0, 10.0, -10.0],
            planner: Planner::RrtConnect,
            ..PlanRequest::default()
        };
        let stop = Arc::new(AtomicBool::new(true));
        assert!(matches!(
            plan_until(&oracles, None, &request, Some(stop.clone())),
            Err(Error::Interrupted)
        ));
        let unstopped = plan_until(
            &oracles,
            None,
            &request,
            Some(Arc::new(AtomicBool::new(false))),
        )
        .unwrap();
        assert_eq!(unstopped.path, plan(&oracles, None, &request).unwrap().path);
        let c =
            crate::compute::compute(&scene, &crate::ComputeOptions::default(), &|_| {}).unwrap();
        let astar = PlanRequest {
            planner: Planner::Astar,
            ..request
        };
        let grid = || Some(StoredGrid::Memory(&c));
        assert!(matches!(
            plan_until(&oracles, grid(), &astar, Some(stop)),
            Err(Error::Interrupted)
        ));
        assert_eq!(
            plan(&oracles, grid(), &astar).unwrap().status,
            PlanStatus::Found
        );
    }
}
