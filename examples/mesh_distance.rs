//! Times exact mesh-to-mesh distance on two STL meshes at given relative poses, for the
//! side-by-side comparison with FCL in `bench/fcl_compare.py`.
//!
//! `cargo run --release --example mesh_distance -- A.stl B.stl poses.txt DELTA`, where each
//! line of `poses.txt` is a 3x4 row-major matrix (12 numbers) placing A in B's frame. Prints
//! one distance per pose, the mean time per distance, then the mean time of the decision a
//! C-space cell needs ("is some pair within DELTA?") and how many poses were within.

use cspace::geometry::{Piece, PieceTree};
use cspace::scene::load_mesh;
use glam::{DAffine3, DMat3, DVec3};
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    anyhow::ensure!(
        args.len() == 5,
        "usage: mesh_distance A.stl B.stl poses.txt DELTA"
    );
    let delta: f64 = args[4].parse()?;
    anyhow::ensure!(
        delta.is_finite() && delta > 0.0,
        "DELTA must be a positive distance"
    );
    let tree = |path: &str| -> anyhow::Result<PieceTree> {
        let mesh = load_mesh(path.as_ref(), DVec3::ONE)?;
        let triangles: Vec<Piece> = mesh
            .triangles
            .iter()
            .map(|t| Piece::Triangle(mesh.corners(*t)))
            .collect();
        Ok(PieceTree::new(&triangles))
    };
    let (a, b) = (tree(&args[1])?, tree(&args[2])?);
    let poses: Vec<DAffine3> = std::fs::read_to_string(&args[3])?
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            let m = DMat3::from_cols(
                DVec3::new(v[0], v[4], v[8]),
                DVec3::new(v[1], v[5], v[9]),
                DVec3::new(v[2], v[6], v[10]),
            );
            DAffine3::from_mat3_translation(m, DVec3::new(v[3], v[7], v[11]))
        })
        .collect();
    let mut distances = Vec::new();
    let repeats = 5;
    let started = Instant::now();
    for _ in 0..repeats {
        distances.clear();
        for pose in &poses {
            distances.push(a.min_distance(&b, pose));
        }
    }
    let per_query = started.elapsed().as_secs_f64() / (repeats * poses.len()) as f64;
    for d in &distances {
        println!("{d:.9}");
    }
    println!("mean ms per query: {:.4}", per_query * 1e3);
    let mut within = 0;
    let started = Instant::now();
    for _ in 0..repeats {
        within = poses
            .iter()
            .filter(|pose| a.any_within(pose, &b, &DAffine3::IDENTITY, delta, 1e-9))
            .count();
    }
    let per_decision = started.elapsed().as_secs_f64() / (repeats * poses.len()) as f64;
    println!("mean ms per decision: {:.4}", per_decision * 1e3);
    println!("within: {within}");
    Ok(())
}
