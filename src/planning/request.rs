//! What a plan is asked for, as OMPL's problem definition says it: a [`Planner`] (its name,
//! whether it needs a stored C-space, the settings it reads and the limits it keeps), a
//! [`Setting`] per setting by the one name every front end uses, and a [`PlanRequest`]
//! whose unset fields take the defaults documented here, checked before any work
//! ([`PlanRequest::check`]). [`super::plan`] runs it. The CLI, the viewer's server and the
//! Python package only parse a request and print its outcome, so that the same request gives
//! the same path, byte for byte, whichever of them is asked.

use super::DEFAULT_SPEED;
use crate::collision::Method;
use crate::plan::Neighbourhood;
use crate::scene::Scene;
pub use crate::verify::DEFAULT_METHOD;
use crate::{Result, Setting};

/// Samples the continuous planners draw at most when `max_iterations` is not set.
pub use crate::plan::DEFAULT_ITERATIONS;
/// Shortcutting rounds after a continuous planner when `shortcut` is not set (the grid
/// planners' paths are not shortcut unless asked: they are the grid's optimum already).
pub const DEFAULT_SHORTCUT_ROUNDS: usize = 200;
/// The seed of the continuous planners' and shortcutting's samples when `seed` is not set.
pub use crate::plan::DEFAULT_SEED;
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
            .ok_or_else(|| {
                Setting::Planner.refuse(format!("`{name}`: give one of {}", names(&Planner::ALL)))
            })
    }

    /// Whether it searches a stored C-space (otherwise it plans over the continuous ranges).
    pub fn needs_grid(self) -> bool {
        matches!(self, Planner::Astar | Planner::Astar2d2d)
    }

    /// The limits it keeps: a request that sets another limit is refused, since its user
    /// relies on it holding.
    pub fn limits(self) -> &'static [Setting] {
        if self.needs_grid() {
            &[Setting::MaxCells, Setting::TimeLimit, Setting::MemoryLimit]
        } else {
            &[Setting::MaxIterations, Setting::TimeLimit]
        }
    }

    /// Whether it reads `setting` when shortcutting `shortcuts` (a grid path is shortcut
    /// only when asked, and only then reads the seed and the method).
    pub fn reads(self, setting: Setting, shortcuts: bool) -> bool {
        use Setting as S;
        match setting {
            S::Planner | S::Speeds | S::Shortcut => true,
            S::MaxCells | S::TimeLimit | S::MemoryLimit | S::MaxIterations => {
                self.limits().contains(&setting)
            }
            S::CSpace | S::Neighbourhood | S::Cost | S::ChunkCache => self.needs_grid(),
            S::Order => self == Planner::Astar2d2d,
            S::Extend | S::Seeds => !self.needs_grid(),
            S::Seed | S::Method => !self.needs_grid() || shortcuts,
            // Not a setting of a plan.
            _ => false,
        }
    }
}

/// Searches a continuous planner may run at once (`seeds`).
pub const MAX_SEEDS: usize = 64;

/// The settings of a [`PlanRequest`], in the order help texts list them.
pub const PLAN_SETTINGS: [Setting; 16] = [
    Setting::Planner,
    Setting::CSpace,
    Setting::Order,
    Setting::Neighbourhood,
    Setting::Cost,
    Setting::Speeds,
    Setting::Method,
    Setting::Seed,
    Setting::Seeds,
    Setting::MaxIterations,
    Setting::Extend,
    Setting::Shortcut,
    Setting::MaxCells,
    Setting::TimeLimit,
    Setting::MemoryLimit,
    Setting::ChunkCache,
];

/// Whether `setting` bounds a search's work.
pub fn is_limit(setting: Setting) -> bool {
    matches!(
        setting,
        Setting::MaxCells | Setting::TimeLimit | Setting::MemoryLimit | Setting::MaxIterations
    )
}

fn names(planners: &[Planner]) -> String {
    let names: Vec<&str> = planners.iter().map(|p| p.name()).collect();
    names.join(", ")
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
    /// Further goals, for the continuous planners: a goal set, the path ending at whichever
    /// of `goal` and these the planner reaches (empty by default).
    pub more_goals: Vec<Vec<f64>>,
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
    /// Continuous planners: searches run at once (1 by default), with the seeds from `seed`
    /// on; the lowest seed that finds a path gives it, so the path does not depend on the
    /// threads (without a time limit), and once one finds, the searches of higher seeds stop.
    pub seeds: Option<usize>,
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
    /// Seconds at most (unbounded by default): a grid search, or a continuous planner's
    /// search and shortcutting together.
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
        (None, None) => (
            vec![DEFAULT_SPEED; scene.axes().len()],
            SpeedSource::Default,
        ),
    }
}

/// The axis accelerations of a scene's motion profiles: `given` when set, else the task's
/// `joint_limits` file's when it gives every axis one, else [`super::DEFAULT_ACCELERATION`].
pub fn axis_accelerations(scene: &Scene, given: Option<&[f64]>) -> Vec<f64> {
    match (given, super::description_accelerations(scene)) {
        (Some(v), _) => v.to_vec(),
        (None, Some(v)) => v,
        (None, None) => vec![super::DEFAULT_ACCELERATION; scene.axes().len()],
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
                    _ => Err(Setting::Order.refuse(format!(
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

    /// `goal` and then `more_goals`: the goal set.
    pub fn goals(&self) -> Vec<Vec<f64>> {
        std::iter::once(self.goal.clone())
            .chain(self.more_goals.iter().cloned())
            .collect()
    }

    /// How a front end names goal `k` of [`PlanRequest::goals`]: `goal` when there is one,
    /// else `goal 1`, `goal 2`, ...
    pub fn goal_name(&self, k: usize) -> String {
        if self.more_goals.is_empty() {
            "goal".into()
        } else {
            format!("goal {}", k + 1)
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
    pub fn given(&self) -> Vec<Setting> {
        use Setting as S;
        [
            (S::Method, self.method.is_some()),
            (S::Order, self.order.is_some()),
            (S::Neighbourhood, self.neighbourhood.is_some()),
            (S::Cost, self.cost.is_some()),
            (S::Speeds, self.speeds.is_some()),
            (S::Seed, self.seed.is_some()),
            (S::Seeds, self.seeds.is_some()),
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
    pub fn unread(&self, with_cspace: bool) -> Vec<Setting> {
        let shortcuts = self.shortcut_rounds() > 0;
        let mut given = self.given();
        if with_cspace {
            given.insert(0, Setting::CSpace);
        }
        given
            .into_iter()
            .filter(|&s| !is_limit(s) && !self.planner.reads(s, shortcuts))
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
            .find(|&s| is_limit(s) && !planner.limits().contains(&s))
        {
            let (bounded, kept) = if planner.needs_grid() {
                (
                    "the continuous planners (rrt-connect, rrt-star, prm)",
                    "max_cells, time_limit and memory_limit",
                )
            } else {
                (
                    "the grid planners (astar, astar-2d2d)",
                    "max_iterations and time_limit, over the continuous ranges with exact distances",
                )
            };
            return Err(limit.refuse(format!(
                "bounds {bounded}; {} is bounded by {kept}",
                planner.name()
            )));
        }
        let n = scene.axes().len();
        if let Some(speeds) = &self.speeds {
            positive_per_axis(speeds, n, Setting::Speeds)?;
        }
        for (setting, value, unit) in [
            (Setting::TimeLimit, self.time_limit, "seconds"),
            (Setting::MemoryLimit, self.memory_limit, "MiB"),
            (Setting::ChunkCache, self.chunk_cache, "MiB"),
        ] {
            if let Some(v) = value.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(setting.refuse(format!("{v} is not a positive number of {unit}")));
            }
        }
        if let Some(v) = self.extend.filter(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(
                Setting::Extend.refuse(format!("extension step {v} is not a positive length"))
            );
        }
        if let Some(n) = self.seeds.filter(|n| !(1..=MAX_SEEDS).contains(n)) {
            return Err(Setting::Seeds.refuse(format!("{n} searches: give 1 to {MAX_SEEDS}")));
        }
        if self.max_iterations == Some(0) {
            return Err(Setting::MaxIterations.refuse("the iteration budget is 0"));
        }
        if let Some(groups) = &self.order {
            let mut named: Vec<usize> = groups.iter().flatten().copied().collect();
            named.sort_unstable();
            if named != (0..n).collect::<Vec<_>>() || groups.iter().any(Vec::is_empty) {
                return Err(Setting::Order.refuse(format!(
                    "{}: name every axis (1 to {n}) once, e.g. {}",
                    order_text(groups),
                    order_text(&default_order(n))
                )));
            }
        }
        if !self.more_goals.is_empty() && planner.needs_grid() {
            return Err(Setting::Planner.refuse(format!(
                "{} plans to one goal; a goal set ({} goals) is planned by the continuous \
                 planners (rrt-connect, rrt-star, prm)",
                planner.name(),
                self.more_goals.len() + 1
            )));
        }
        scene.check_config(&self.start, "start")?;
        for (k, goal) in self.goals().iter().enumerate() {
            scene.check_config(goal, &self.goal_name(k))?;
        }
        Ok(())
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

fn positive_per_axis(values: &[f64], axes: usize, setting: Setting) -> Result<()> {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::collision::Oracles;
    use crate::planning::plan;
    use crate::testutil::example_scene;
    use crate::Error;

    #[test]
    fn every_planner_has_one_name_and_the_settings_it_reads() {
        for p in Planner::ALL {
            assert_eq!(Planner::from_name(p.name()).unwrap(), p);
            for s in PLAN_SETTINGS {
                if is_limit(s) {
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
            [Setting::Order, Setting::Seed],
            "astar reads neither an order nor, without shortcutting, a seed"
        );
        request.planner = Planner::Prm;
        assert_eq!(request.unread(true), [Setting::CSpace, Setting::Order]);
    }

    #[test]
    fn requests_that_cannot_mean_what_they_say_are_refused() {
        let (_dir, scene) = example_scene(&[10.0, 10.0, 10.0, 10.0]);
        let base = PlanRequest::new(vec![0.0; 4], vec![10.0, 0.0, 0.0, 0.0], Planner::RrtConnect);
        let refused = |request: PlanRequest, setting: Setting| {
            let err = request.check(&scene).unwrap_err();
            assert!(
                matches!(&err, Error::Setting { setting: s, .. } if *s == setting),
                "{setting}: {err}"
            );
        };
        refused(
            PlanRequest {
                max_cells: Some(5),
                ..base.clone()
            },
            Setting::MaxCells,
        );
        refused(
            PlanRequest {
                time_limit: Some(-1.0),
                ..base.clone()
            },
            Setting::TimeLimit,
        );
        refused(
            PlanRequest {
                planner: Planner::Astar,
                max_iterations: Some(5),
                ..base.clone()
            },
            Setting::MaxIterations,
        );
        refused(
            PlanRequest {
                speeds: Some(vec![1.0, 2.0]),
                ..base.clone()
            },
            Setting::Speeds,
        );
        refused(
            PlanRequest {
                extend: Some(f64::NAN),
                ..base.clone()
            },
            Setting::Extend,
        );
        refused(
            PlanRequest {
                planner: Planner::Astar2d2d,
                order: Some(vec![vec![0, 1], vec![1, 2]]),
                ..base.clone()
            },
            Setting::Order,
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
            matches!(
                &err,
                Error::Setting {
                    setting: Setting::CSpace,
                    ..
                }
            ),
            "{err}"
        );
    }
}
