//! Collision engines: given a configuration, does any checked pair come within the safe
//! distance, and how far apart is each pair?
//!
//! Engines sit behind [`CollisionEngine`] so that the sweep runs any of them. The
//! `reference` engine is the paper's Algorithm 2; later engines must give its answers.
//! Every later stage asks its questions (distances, decisions, certified boxes and motions)
//! of an [`Oracle`], the one place where the method picks an engine. Engines own their
//! scene through an `Arc`.

pub mod fast;
pub mod matrix;
mod oracle;
pub mod reference;
pub mod surface;

pub use fast::{FastEngine, Known, PairFactor, Stats};
pub use oracle::{Oracle, MOTION_FLOOR};
pub use reference::{ReferenceEngine, Variant};
pub use surface::{body_triangles, SurfaceReference};

/// Decides whether a configuration collides.
pub trait CollisionEngine: Sync {
    /// Per-thread working memory, reused from cell to cell.
    type Scratch: Send;

    /// Fresh working memory for one thread.
    fn scratch(&self) -> Self::Scratch;

    /// Whether any checked pair is within the safe distance at `config` (task units, one value
    /// per axis).
    fn collides(&self, config: &[f64], scratch: &mut Self::Scratch) -> bool;

    /// The engine's name, as recorded in C-space files.
    fn name(&self) -> &'static str;
}

/// One pair's result in a [`QueryReport`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PairReport {
    /// First body (the moving one, for moving-fixed pairs).
    pub a: String,
    /// Second body.
    pub b: String,
    /// Minimum point-to-point distance between the two clouds (m).
    pub distance: f64,
    /// Whether the pair collides.
    pub collision: bool,
}

/// Every checked pair's distance at one configuration.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct QueryReport {
    /// The configuration, task units, in axis order.
    pub config: Vec<f64>,
    /// Whether any pair collides.
    pub collision: bool,
    /// Every checked pair, in the scene's pair order.
    pub pairs: Vec<PairReport>,
}

impl QueryReport {
    /// The CSV header for [`QueryReport::csv_row`]: the axis names, one `distance:a:b` column
    /// per pair, then `collision` (0 or 1).
    pub fn csv_header(axis_names: &[&str], pairs: &[PairReport]) -> String {
        let mut cols: Vec<String> = axis_names.iter().map(|s| s.to_string()).collect();
        cols.extend(pairs.iter().map(|p| format!("distance:{}:{}", p.a, p.b)));
        cols.push("collision".into());
        cols.join(",")
    }

    /// One CSV row: the configuration, each pair's distance (m), the overall flag.
    pub fn csv_row(&self) -> String {
        let mut cols: Vec<String> = self.config.iter().map(|v| v.to_string()).collect();
        cols.extend(self.pairs.iter().map(|p| p.distance.to_string()));
        cols.push(u8::from(self.collision).to_string());
        cols.join(",")
    }
}
