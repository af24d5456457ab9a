//! Certified motions: the continuous planners' [`MotionSpace`] for a scene, over its
//! [`Oracle`]. A configuration is valid when no pair is within delta; a straight motion is
//! valid when the oracle certifies every configuration on it ([`Oracle::motion_free`]).

use crate::collision::Method;
use crate::collision::Oracle;
use crate::plan::{MotionSpace, Range};
use crate::scene::{GridAxis, Scene};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// The continuous ranges of grid axes: the grid's, since the displacement gains bound
/// prismatic joints by the grid's ends. A circular axis spans its full period.
pub fn axis_ranges(axes: &[GridAxis]) -> Vec<Range> {
    axes.iter()
        .map(|a| Range {
            lo: a.start,
            hi: a.start + a.period().unwrap_or(a.value(a.count - 1) - a.start),
            wraps: a.wraps,
        })
        .collect()
}

/// Free configurations and certified motions of a scene by one method.
pub struct Certifier {
    oracle: Arc<Oracle>,
    ranges: Vec<Range>,
    stop: Option<Arc<AtomicBool>>,
}

impl Certifier {
    /// Builds the scene's oracle for `method`.
    pub fn new(scene: Arc<Scene>, method: Method) -> Self {
        Self::from_oracle(Arc::new(Oracle::new(scene, method)))
    }

    /// Answers over an oracle already built (and perhaps shared: building one samples the
    /// trees).
    pub fn from_oracle(oracle: Arc<Oracle>) -> Self {
        let ranges = axis_ranges(oracle.scene().axes());
        Certifier {
            oracle,
            ranges,
            stop: None,
        }
    }

    /// Stops answering "free" once `stop` is set: every configuration and motion is then
    /// called blocked, so a planner asked to stop runs out of samples at once and never
    /// builds on an answer it was not given.
    pub fn stopped_by(mut self, stop: Arc<AtomicBool>) -> Self {
        self.stop = Some(stop);
        self
    }

    fn stopped(&self) -> bool {
        self.stop
            .as_ref()
            .is_some_and(|s| s.load(Ordering::Relaxed))
    }

    /// The oracle it asks.
    pub fn oracle(&self) -> &Oracle {
        &self.oracle
    }
}

impl MotionSpace for Certifier {
    fn ranges(&self) -> &[Range] {
        &self.ranges
    }

    fn valid(&self, config: &[f64]) -> bool {
        !self.stopped()
            && (0..self.oracle.scene().pairs().len()).all(|p| !self.oracle.pair_within(p, config))
    }

    fn motion_valid(&self, a: &[f64], b: &[f64]) -> bool {
        if self.stopped() {
            return false;
        }
        let moves: Vec<f64> = self
            .ranges
            .iter()
            .zip(a.iter().zip(b))
            .map(|(r, (x, y))| r.delta(*x, *y))
            .collect();
        self.oracle.motion_free(a, &moves)
    }
}
