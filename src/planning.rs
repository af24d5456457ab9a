//! Planning for a scene: what joins a stored C-space, the scene it was computed for and the
//! planners of [`crate::plan`] (which know grids and motion spaces, not robots). The CLI's
//! `plan` and the Python package's `Scene.plan` both stand on these.

use crate::cspace::CSpace;
use crate::plan::{Grid, MotionSpace};
use crate::scene::{GridAxis, Scene};
use crate::verify::Certifier;
use crate::{Error, Method, Result};
use std::path::Path;

/// Axis speed (task units per second) of the time cost where the description does not give
/// every axis a velocity limit.
pub const DEFAULT_SPEED: f64 = 2.0;

/// Axis acceleration (task units per second squared) of motion profiles where the task's
/// `joint_limits` file does not give every axis one.
pub const DEFAULT_ACCELERATION: f64 = 4.0;

/// The description's velocity limits, when every axis has one (task units per second).
pub fn description_speeds(scene: &Scene) -> Option<Vec<f64>> {
    scene.axis_velocities.iter().copied().collect()
}

/// The `joint_limits` file's accelerations, when every axis has one.
pub fn description_accelerations(scene: &Scene) -> Option<Vec<f64>> {
    scene.axis_accelerations.iter().copied().collect()
}

/// Refuses a C-space computed for another task (other axes, or other inputs behind the same
/// axes): planning on it would answer for another robot or another workspace. `file` names
/// the C-space in the message.
pub fn check_cspace_matches(scene: &Scene, cspace: &CSpace, file: &Path) -> Result<()> {
    if cspace.meta.axes != scene.axes || cspace.meta.input_hash != scene.input_hash {
        return Err(Error::CSpaceFile {
            path: file.into(),
            message: format!(
                "computed for another task (or an earlier version of {}): compute it again \
                 with `cspace compute`",
                scene.task_path.display()
            ),
        });
    }
    Ok(())
}

/// The grid cell of `config` (task units), refused when it is off the grid or occupied; an
/// occupied cell's message names the pairs whose factors block it. `location` says where
/// the configuration came from (`--start`), `shown` how the user wrote it.
pub fn free_cell(
    cspace: &CSpace,
    config: &[f64],
    location: &str,
    shown: &str,
) -> Result<Vec<usize>> {
    let index = cspace.cell_of(config, location)?;
    if cspace.occupancy[cspace.flat_index(&index)] == 1 {
        let pairs: Vec<String> = cspace
            .blocking(&index)
            .iter()
            .map(|f| format!("{}-{}", f.a, f.b))
            .collect();
        return Err(Error::Config {
            location: location.into(),
            message: format!(
                "{shown} is in collision{}",
                if pairs.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", pairs.join(", "))
                }
            ),
        });
    }
    Ok(index)
}

/// The planners' view of a C-space: its occupancy over the axes, wrapping where they do.
pub fn grid(cspace: &CSpace) -> Grid<'_> {
    Grid {
        shape: cspace.shape(),
        wraps: cspace.meta.axes.iter().map(|a| a.wraps).collect(),
        cells: &cspace.occupancy,
    }
}

/// A path of cells as configurations (task units).
pub fn cell_values(axes: &[GridAxis], cells: &[Vec<usize>]) -> Vec<Vec<f64>> {
    cells
        .iter()
        .map(|cell| cell.iter().zip(axes).map(|(&i, a)| a.value(i)).collect())
        .collect()
}

/// Runs `f` with the scene's motion certifier for `method` (the continuous planners' and
/// shortcutting's motion space), and a count of the exact distances it has measured.
pub fn with_certifier<R>(
    scene: &Scene,
    method: Method,
    f: impl FnOnce(&dyn MotionSpace, &dyn Fn() -> u64) -> R,
) -> R {
    match method {
        Method::PointCloud => {
            let c = Certifier::point_cloud(scene);
            f(&c, &|| c.distance_queries())
        }
        Method::Surface { solid } => {
            let c = Certifier::surface(scene, solid);
            f(&c, &|| c.distance_queries())
        }
    }
}
