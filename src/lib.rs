//! # cspace
//!
//! Configuration spaces of several robots, turrets or arms that share one workspace, computed
//! with the point-cloud method of Yerlikaya & Balkan (*Obtaining High-Dimensional
//! Configuration Space for Robotic Systems Operating in a Common Environment*).
//!
//! The pipeline, one module per stage:
//!
//! 1. [`scene`] reads a task file (TOML), its URDF robot and meshes, and builds a
//!    [`scene::Scene`]: bodies with point clouds at spacing `d_m`, the grid axes, the pairs
//!    to check.
//! 2. [`geometry`] holds shapes, sampling and bounding boxes; [`kinematics`] places links.
//! 3. [`collision`] decides whether a configuration collides: the
//!    [`collision::ReferenceEngine`] is the paper's Algorithm 2.
//! 4. [`sweep`] runs an engine over every cell of the grid (Algorithm 1), in parallel.
//! 5. [`cspace`] holds the result, a [`cspace::CSpace`], and writes `.npz` / `.npy`.
//!
//! ```no_run
//! use cspace::{collision::{ReferenceEngine, Variant}, scene::{LoadOptions, Scene}};
//! let scene = Scene::load("task.toml".as_ref(), &LoadOptions::default())?;
//! let engine = ReferenceEngine::new(&scene, Variant::Corrected);
//! let occupancy = cspace::sweep::sweep(&scene, &engine, None, &|_| {})?;
//! println!("{} of {} cells collide", occupancy.iter().filter(|&&c| c == 1).count(), occupancy.len());
//! # Ok::<(), cspace::Error>(())
//! ```

#![warn(missing_docs)]

pub mod collision;
pub mod cspace;
mod error;
pub mod geometry;
pub mod kinematics;
pub mod scene;
pub mod sweep;
#[cfg(test)]
mod testutil;

pub use error::{Error, Result};
