//! Boxes of joint values proven free across one plane between a pair's bodies: their motion
//! bounded along the plane's normal, smaller boxes tried across the same plane.

use super::bounds::Placed;
use super::{FastEngine, BOX_LEVELS, EXTENT_TOLERANCE, HALVING_REACH};
use crate::collision::SLACK;
use crate::geometry::Primitive;
use glam::DVec3;

impl<P: Primitive> FastEngine<P> {
    /// Whether the bodies of pair `pair` stay farther apart than `delta` over the box of
    /// joint values reaching `half` either side of the centre they are `placed` at ([`Across`]; as
    /// [`FastEngine::box_reach`] takes them), proven across one plane, on whose normal the
    /// bodies' projections are `gap` apart at the centre ([`SphereTree::plane_gap`]). The
    /// normal (in the pair's frame) is `normal` where given, a larger box's around this one
    /// (the bodies move little between their centres, and GJK costs more than the rest of the
    /// certificate), else GJK's between the bodies' outlines; it is left in `normal` for
    /// the smaller boxes.
    ///
    /// [`FastEngine::box_reach`] bounds how far a point moves in any direction; across a
    /// plane only the motion along its normal `n` counts. Take the box's joints one at a
    /// time, each path from the body up: each joint then turns about its axis as placed at
    /// the centre (the joints above it have not moved yet), carrying points that the joints
    /// below have moved by at most `carried`. Turning by `a <= t` about a unit axis `w`
    /// through `o` moves a point `p` along `n` by `sin a (p - o).(n x w) + (1 - cos a)
    /// (w x (w x (p - o))).n`: at most `t (s + carried |n x w|) + t^2 / 2 r`, with `s` the
    /// largest `|(x - o).(n x w)|` over the body at the centre (from its top boxes) and `r` the
    /// bound on the distance from the axis that `box_reach` uses. A link reaching towards
    /// the other body, turning about an axis across the plane, moves along `n` by its
    /// width, not by its length. A slide by `t` along `w` moves points by `t |w.n|`.
    pub(super) fn apart_across_plane(
        &self,
        pair: usize,
        placed: &Placed,
        half: &[f64],
        delta: f64,
        normal: &mut Option<DVec3>,
    ) -> Across {
        let scene = &self.scene;
        let p = &scene.pairs()[pair];
        let (pose_a, pose_b) = (placed[0].1, placed[1].1);
        let (tree_a, tree_b) = (&self.trees[p.a], &self.trees[p.b]);
        let enough = delta + 2.0 * SLACK;
        let along = normal.map(|n| pose_b.matrix3.transpose() * n);
        let Some((gap, towards_a)) = tree_a.plane_gap(
            tree_b,
            &(pose_b.inverse() * pose_a),
            EXTENT_TOLERANCE,
            along,
        ) else {
            return Across::Fails;
        };
        let normal = *normal.insert(pose_b.transform_vector3(towards_a));
        if gap <= enough {
            return Across::Fails;
        }
        let mut motion = 0.0;
        for (side, (path, body)) in [(&p.path_a, p.a), (&p.path_b, p.b)].into_iter().enumerate() {
            let (frames, pose) = &placed[side];
            let tree = &self.trees[body];
            // At least `max |(x - o).u|` over the body placed at the centre, from its extents
            // along `u` and `-u` in its own frame.
            let reach_along = |o: DVec3, u: DVec3| {
                let local = pose.matrix3.transpose() * u;
                let offset = (pose.translation - o).dot(u);
                (tree.box_extent(local, BOX_LEVELS) + offset)
                    .max(tree.box_extent(-local, BOX_LEVELS) - offset)
            };
            let (centre, radius) = self.spheres[body];
            let centre = pose.transform_point3(centre);
            let mut carried = 0.0;
            for i in (0..path.len()).rev() {
                let Some((slot, multiplier)) = self.drivers[pair][side][i] else {
                    continue;
                };
                let joint = &scene.tree().joints[path[i]];
                let turn = half[slot] * multiplier;
                let frame = &frames[i];
                let axis = frame.transform_vector3(joint.axis).normalize();
                let (moved, along) = if joint.kind.is_rotation() {
                    let from_axis = (centre - frame.translation).cross(axis).length();
                    let r = from_axis + radius + carried;
                    let u = normal.cross(axis);
                    let s = reach_along(frame.translation, u);
                    (
                        turn * r,
                        turn * (s + carried * u.length()) + turn * turn / 2.0 * r,
                    )
                } else {
                    (turn, turn * axis.dot(normal).abs())
                };
                let moved = moved * (1.0 + 1e-12);
                motion += along.min(moved) * (1.0 + 1e-12);
                if gap - motion / HALVING_REACH <= enough {
                    return Across::Fails;
                }
                carried += moved;
            }
        }
        if gap - motion > enough {
            Across::Apart
        } else {
            Across::Close
        }
    }
}

/// What [`FastEngine::apart_across_plane`] proves of a box.
#[derive(Debug, Clone, Copy)]
pub(super) enum Across {
    Apart,
    /// Not proven, but the bodies' motion along the normal came to less than
    /// [`HALVING_REACH`] times what the gap allows: smaller boxes may be proven across the
    /// same plane.
    Close,
    /// Not proven, and not worth halving.
    Fails,
}
