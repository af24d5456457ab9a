//! Helpers shared by the unit tests.

use glam::DVec3;

/// A seeded xorshift generator: reproducible random test data without a dependency.
pub struct Rng(pub u64);

impl Rng {
    /// A uniform value in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform point in the cube [0, 1)^3.
    pub fn point(&mut self) -> DVec3 {
        DVec3::new(self.next(), self.next(), self.next())
    }
}

/// A random piece near the origin, any of the four kinds, 2-22 cm across.
pub fn random_piece(rng: &mut Rng) -> crate::geometry::Piece {
    use crate::geometry::Piece;
    let c = (rng.point() - DVec3::splat(0.5)) * 0.8;
    let size = 0.02 + 0.2 * rng.next();
    let turn = glam::DQuat::from_axis_angle(
        (rng.point() - DVec3::splat(0.5)).normalize(),
        rng.next() * 6.0,
    );
    match (rng.next() * 4.0) as u32 {
        0 => Piece::Triangle([0, 1, 2].map(|_| c + (rng.point() - DVec3::splat(0.5)) * size)),
        1 => Piece::Sphere {
            centre: c,
            radius: size / 2.0,
        },
        2 => Piece::Cylinder {
            ends: [c, c + turn * DVec3::X * size],
            radius: size / 3.0,
        },
        _ => {
            let half = DVec3::new(size, size / 2.0, size / 5.0);
            Piece::Cuboid {
                centre: c,
                half_axes: [
                    turn * DVec3::X * half.x,
                    turn * DVec3::Y * half.y,
                    turn * DVec3::Z * half.z,
                ],
            }
        }
    }
}

/// A C-space of free cells over prismatic axes of `counts` values (0 to count - 1 m), with
/// no bodies, pairs or factors: for tests of what reads cells.
pub fn cspace_of(counts: &[usize]) -> crate::cspace::CSpace {
    use crate::scene::{GridAxis, Unit};
    let axes = counts
        .iter()
        .enumerate()
        .map(|(k, &n)| GridAxis::new(&format!("j{k}"), Unit::Metre, 0.0, n as f64 - 1.0, 1.0))
        .collect();
    crate::cspace::CSpace::from_parts(
        crate::cspace::Meta {
            format: crate::cspace::FORMAT_VERSION,
            cspace_version: String::new(),
            task: String::new(),
            robot: String::new(),
            axes,
            safe_distance: 0.0,
            point_spacing: 0.0,
            sampling: String::new(),
            method: String::new(),
            engine: String::new(),
            variant: String::new(),
            input_hash: String::new(),
            bodies: Vec::new(),
            pairs: Vec::new(),
            occupied_cells: 0,
            occupancy_sha256: None,
            compute_seconds: 0.0,
            certify_motion: false,
            factors: Vec::new(),
            stats: None,
        },
        vec![0; counts.iter().product()],
        Vec::new(),
    )
}

/// The paper's double-turret example written to a temporary directory and loaded at `steps`
/// (one per axis, degrees): the directory lives as long as the scene is used.
pub fn example_scene(steps: &[f64]) -> (tempfile::TempDir, std::sync::Arc<crate::scene::Scene>) {
    use crate::scene::{LoadOptions, Scene};
    let dir = tempfile::tempdir().unwrap();
    let files = crate::scene::example::write_double_turret(dir.path()).unwrap();
    let scene = Scene::load(
        &files.task,
        &LoadOptions {
            steps: Some(steps.to_vec()),
            ..LoadOptions::default()
        },
    )
    .unwrap();
    (dir, std::sync::Arc::new(scene))
}
