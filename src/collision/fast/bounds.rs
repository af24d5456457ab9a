//! How far a pair's bodies may move over a box of joint values: each joint's frame at the
//! box's centre, and the reach of the joints below it, from which the certificates of
//! [`super::FastEngine`] bound the pair's motion.

use super::FastEngine;
use crate::geometry::Primitive;
use crate::kinematics::JointKind;
use crate::scene::{Pair, Scene};
use glam::DAffine3;

impl<P: Primitive> FastEngine<P> {
    /// How far (m) the bodies of pair `pair` may come closer over a box of joint values
    /// around the centre its paths are `placed` at ([`joint_frames`]), per pair axis, the
    /// box reaching `half[k]` (internal units) either side on pair axis `k`.
    ///
    /// A rotation by at most `h` about an axis moves a point at most `r h`, `r` its largest
    /// distance from the axis over the box. That distance is bounded at the box's centre
    /// from the body's sphere, placed, plus how far the joints below can carry the body
    /// within the box (joints above move axis and body together). Walking each path from the
    /// body up gives every joint's bound from those below: far tighter on an arm than one
    /// radius for the whole chain.
    pub(super) fn box_reach(&self, pair: usize, placed: &Placed, half: &[f64], reach: &mut [f64]) {
        let scene = &self.scene;
        let p = &scene.pairs()[pair];
        reach.iter_mut().for_each(|r| *r = 0.0);
        for (side, (path, body)) in [(&p.path_a, p.a), (&p.path_b, p.b)].into_iter().enumerate() {
            let drivers = &self.drivers[pair][side];
            let (frames, pose) = &placed[side];
            let (centre, radius) = self.spheres[body];
            let centre = pose.transform_point3(centre);
            // How far the joints below the current one carry the body over the box.
            let mut carried = 0.0;
            for i in (0..path.len()).rev() {
                let Some((slot, multiplier)) = drivers[i] else {
                    continue;
                };
                let joint = &scene.tree().joints[path[i]];
                let turn = half[slot] * multiplier;
                let moved = if joint.kind.is_rotation() {
                    let frame = &frames[i];
                    let axis = frame.transform_vector3(joint.axis).normalize();
                    let from_axis = (centre - frame.translation).cross(axis).length();
                    turn * (from_axis + radius + carried) * (1.0 + 1e-12)
                } else {
                    turn
                };
                reach[slot] += moved;
                carried += moved;
            }
        }
    }
}

/// Each joint's frame along a pair's paths and the body's pose at their end ([`joint_frames`]),
/// at a box's centre.
pub(super) type Placed = [(Vec<DAffine3>, DAffine3); 2];

/// Each joint's frame along `path` (its axis through the frame's origin) and the body's
/// pose at its end, in the frame the path starts from, at the joint values `q`.
pub(super) fn joint_frames(scene: &Scene, path: &[usize], q: &[f64]) -> (Vec<DAffine3>, DAffine3) {
    let mut frames = Vec::with_capacity(path.len());
    let mut pose = DAffine3::IDENTITY;
    for &j in path {
        let joint = &scene.tree().joints[j];
        frames.push(pose * joint.origin);
        pose *= joint.transform(q[j]);
    }
    (frames, pose)
}

/// For each prismatic joint, the largest |value| it takes on the grid (0 for others): values
/// are linear in one axis, so the grid's ends bound them.
pub(super) fn prismatic_extremes(scene: &Scene) -> Vec<f64> {
    let ends = |first: bool| -> Vec<f64> {
        let config: Vec<f64> = scene
            .axes()
            .iter()
            .map(|a| if first { a.start } else { a.value(a.count - 1) })
            .collect();
        let mut q = Vec::new();
        scene.joint_values(&config, &mut q);
        q
    };
    let (lo, hi) = (ends(true), ends(false));
    scene
        .tree()
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| match joint.kind {
            JointKind::Prismatic { .. } => lo[j].abs().max(hi[j].abs()),
            _ => 0.0,
        })
        .collect()
}

/// How far, per unit of each of the pair's axes, a point of `points` (placed along `path`)
/// can move. A rotation by `t` about a joint's axis moves a point `r` from the axis by at
/// most `r t`; `r` is bounded by the lengths of the links below the joint plus the body's
/// radius. Motions of the joints along the path add up.
pub(super) fn motion_gains(
    scene: &Scene,
    pair: &Pair,
    path: &[usize],
    radius: f64,
    prismatic: &[f64],
) -> Vec<f64> {
    let tree = scene.tree();
    let mut gains = vec![0.0; pair.axes.len()];
    for (i, &j) in path.iter().enumerate() {
        let (driver, multiplier) = drive(scene, j);
        let Some(axis) = scene.axis_joints().iter().position(|&a| a == driver) else {
            continue;
        };
        let slot = pair
            .axes
            .iter()
            .position(|&k| k == axis)
            .expect("the pair's axes hold every axis on its paths");
        gains[slot] += multiplier.abs()
            * if tree.joints[j].kind.is_rotation() {
                let below: f64 = path[i + 1..]
                    .iter()
                    .map(|&l| tree.joints[l].origin.translation.length() + prismatic[l])
                    .sum();
                (below + radius) * (1.0 + 1e-12)
            } else {
                1.0
            };
    }
    gains
}

/// The joint whose value drives joint `j`, and the factor on it through mimic chains.
pub(super) fn drive(scene: &Scene, mut j: usize) -> (usize, f64) {
    let mut factor = 1.0;
    while let Some(m) = scene.tree().joints[j].mimic {
        factor *= m.multiplier;
        j = m.leader;
    }
    (j, factor)
}
