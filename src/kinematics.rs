//! Kinematics: the tree of links and joints, forward kinematics, and which joints move what.
//!
//! A joint's motion is a rotation about its axis through the joint origin (the paper's
//! equations (5)-(8): translate the pivot to the origin, rotate, translate back) or a
//! translation along its axis. Poses compose from the root: `pose(child) = pose(parent) *
//! origin * motion(q)`, all in `f64`.

use glam::{DAffine3, DMat3, DVec3};

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// No motion.
    Fixed,
    /// Rotation within limits (rad).
    Revolute {
        /// Lower limit (rad).
        lower: f64,
        /// Upper limit (rad).
        upper: f64,
    },
    /// Rotation without limits.
    Continuous,
    /// Translation within limits (m).
    Prismatic {
        /// Lower limit (m).
        lower: f64,
        /// Upper limit (m).
        upper: f64,
    },
}

impl JointKind {
    /// Whether the joint rotates (its task-file values are in degrees).
    pub fn is_rotation(self) -> bool {
        matches!(self, JointKind::Revolute { .. } | JointKind::Continuous)
    }

    /// The joint's limits, if it has any.
    pub fn limits(self) -> Option<(f64, f64)> {
        match self {
            JointKind::Revolute { lower, upper } | JointKind::Prismatic { lower, upper } => {
                Some((lower, upper))
            }
            JointKind::Fixed | JointKind::Continuous => None,
        }
    }
}

/// A joint that copies another: `q = multiplier * q_leader + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mimic {
    /// Index of the joint followed.
    pub leader: usize,
    /// Factor on the leader's value.
    pub multiplier: f64,
    /// Added to the scaled value (rad or m).
    pub offset: f64,
}

/// One joint of the tree.
#[derive(Debug, Clone)]
pub struct Joint {
    /// The URDF name.
    pub name: String,
    /// How it moves.
    pub kind: JointKind,
    /// Index of the parent link.
    pub parent: usize,
    /// Index of the child link.
    pub child: usize,
    /// Pose of the joint frame in the parent link's frame.
    pub origin: DAffine3,
    /// Unit axis in the joint frame.
    pub axis: DVec3,
    /// Set when the joint follows another.
    pub mimic: Option<Mimic>,
}

impl Joint {
    /// The child's pose in the parent's frame at joint value `q`.
    pub fn transform(&self, q: f64) -> DAffine3 {
        match self.kind {
            JointKind::Fixed => self.origin,
            JointKind::Revolute { .. } | JointKind::Continuous => {
                self.origin * DAffine3::from_axis_angle(self.axis, q)
            }
            JointKind::Prismatic { .. } => self.origin * DAffine3::from_translation(self.axis * q),
        }
    }
}

/// Links and joints as a tree rooted at the one link that is nobody's child.
#[derive(Debug, Clone)]
pub struct KinematicTree {
    /// Link names, in URDF order.
    pub links: Vec<String>,
    /// Joints, in URDF order.
    pub joints: Vec<Joint>,
    root: usize,
    parent_joint: Vec<Option<usize>>,
    /// Joints ordered so that a parent's pose is known before its children's.
    order: Vec<usize>,
    /// Mimic joints ordered so that leaders come before followers.
    mimic_order: Vec<usize>,
}

/// Why a set of links and joints is not a tree.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TreeError {
    /// No link, or more than one link, has no parent.
    #[error("expected exactly one root link, found {0:?}")]
    Roots(Vec<String>),
    /// A link is the child of two joints.
    #[error("link `{0}` is the child of more than one joint")]
    TwoParents(String),
    /// The joints form a loop.
    #[error("the joints form a loop through link `{0}`")]
    Loop(String),
    /// Mimic joints follow each other in a circle.
    #[error("mimic joints follow each other in a circle through `{0}`")]
    MimicLoop(String),
}

impl KinematicTree {
    /// Checks that `joints` join `links` into one tree and orders it.
    pub fn new(links: Vec<String>, joints: Vec<Joint>) -> Result<Self, TreeError> {
        let mut parent_joint = vec![None; links.len()];
        for (j, joint) in joints.iter().enumerate() {
            if parent_joint[joint.child].replace(j).is_some() {
                return Err(TreeError::TwoParents(links[joint.child].clone()));
            }
        }
        let roots: Vec<usize> = (0..links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        if roots.len() != 1 {
            return Err(TreeError::Roots(
                roots.iter().map(|&l| links[l].clone()).collect(),
            ));
        }
        let root = roots[0];
        let mut order = Vec::with_capacity(joints.len());
        let mut frontier = vec![root];
        while let Some(link) = frontier.pop() {
            for (j, joint) in joints.iter().enumerate() {
                if joint.parent == link {
                    order.push(j);
                    frontier.push(joint.child);
                }
            }
            if order.len() > joints.len() {
                return Err(TreeError::Loop(links[link].clone()));
            }
        }
        if order.len() != joints.len() {
            let unreached = joints
                .iter()
                .find(|j| !order.iter().any(|&o| joints[o].child == j.child))
                .expect("some joint is unreached");
            return Err(TreeError::Loop(links[unreached.child].clone()));
        }
        let mut mimic_order = Vec::new();
        let mut placed = vec![false; joints.len()];
        for start in 0..joints.len() {
            let mut chain = Vec::new();
            let mut j = start;
            while let (Some(m), false) = (joints[j].mimic, placed[j]) {
                if chain.contains(&j) {
                    return Err(TreeError::MimicLoop(joints[j].name.clone()));
                }
                chain.push(j);
                j = m.leader;
            }
            for &j in chain.iter().rev() {
                placed[j] = true;
                mimic_order.push(j);
            }
        }
        Ok(KinematicTree {
            links,
            joints,
            root,
            parent_joint,
            order,
            mimic_order,
        })
    }

    /// Index of the link with this name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.links.iter().position(|l| l == name)
    }

    /// Index of the joint with this name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// Sets every mimic joint's value from its leader's.
    pub fn apply_mimics(&self, q: &mut [f64]) {
        for &j in &self.mimic_order {
            let m = self.joints[j]
                .mimic
                .expect("mimic_order holds mimic joints");
            q[j] = m.multiplier * q[m.leader] + m.offset;
        }
    }

    /// Joints ordered so that a parent's pose is known before its children's.
    pub fn pose_order(&self) -> &[usize] {
        &self.order
    }

    /// The root link.
    pub fn root(&self) -> usize {
        self.root
    }

    /// The mimic joints in the order [`KinematicTree::apply_mimics`] sets them (leaders first).
    pub fn mimic_order(&self) -> &[usize] {
        &self.mimic_order
    }

    /// The independent joint whose value sets joint `j` (itself unless it mimics another).
    pub fn driver(&self, mut j: usize) -> usize {
        while let Some(m) = self.joints[j].mimic {
            j = m.leader;
        }
        j
    }

    /// World pose of every link for joint values `q` (one per joint, mimics applied).
    pub fn link_poses(&self, q: &[f64], poses: &mut [DAffine3]) {
        poses[self.root] = DAffine3::IDENTITY;
        for &j in &self.order {
            let joint = &self.joints[j];
            poses[joint.child] = poses[joint.parent] * joint.transform(q[j]);
        }
    }

    /// The joints from the root down to `link`, root first.
    pub fn path_from_root(&self, mut link: usize) -> Vec<usize> {
        let mut path = Vec::new();
        while let Some(j) = self.parent_joint[link] {
            path.push(j);
            link = self.joints[j].parent;
        }
        path.reverse();
        path
    }

    /// The nearest link that is an ancestor of both (or either link itself).
    pub fn common_ancestor(&self, a: usize, b: usize) -> usize {
        let (pa, pb) = (self.path_from_root(a), self.path_from_root(b));
        let common = pa.iter().zip(&pb).take_while(|(x, y)| x == y).count();
        match common {
            0 => self.root,
            n => self.joints[pa[n - 1]].child,
        }
    }

    /// The joints from `ancestor` down to `link`, in order (`ancestor` must be an ancestor of
    /// `link` or the link itself).
    pub fn path_between(&self, ancestor: usize, link: usize) -> Vec<usize> {
        let full = self.path_from_root(link);
        let skip = self.path_from_root(ancestor).len();
        full[skip..].to_vec()
    }

    /// The pose, in its ancestor's frame, of the link at the end of `path` (from
    /// [`KinematicTree::path_between`]), composed joint by joint from the ancestor. From the
    /// root this is exactly [`KinematicTree::link_poses`]'s product.
    pub fn pose_along(&self, path: &[usize], q: &[f64]) -> DAffine3 {
        path.iter().fold(DAffine3::IDENTITY, |pose, &j| {
            pose * self.joints[j].transform(q[j])
        })
    }

    /// The joints between two links: those on the path from each up to their common ancestor.
    /// Only these can change the pose of one link relative to the other.
    pub fn joints_between(&self, a: usize, b: usize) -> Vec<usize> {
        let (pa, pb) = (self.path_from_root(a), self.path_from_root(b));
        let common = pa.iter().zip(&pb).take_while(|(x, y)| x == y).count();
        let mut joints: Vec<usize> = pa[common..].iter().chain(&pb[common..]).copied().collect();
        joints.sort_unstable();
        joints
    }

    /// Whether one link is the other's parent through a single joint.
    pub fn adjacent(&self, a: usize, b: usize) -> bool {
        self.joints
            .iter()
            .any(|j| (j.parent == a && j.child == b) || (j.parent == b && j.child == a))
    }

    /// Adjacency as MoveIt's Setup Assistant has it: each link with geometry is adjacent to
    /// the nearest link above it that has geometry, links without geometry (and the joints
    /// joining them, fixed or not) seen through. Siblings are never adjacent, and a link
    /// fixed to another with geometry is adjacent to that link alone: a tool fixed to an
    /// arm's last link stays checked against the link before (it can fold back into it),
    /// and obstacles fixed to a `world` without geometry stay checked against what moves
    /// there. Capsule links that touch their neighbours by design are disabled by the
    /// robot's SRDF (`<disable_default_collisions>`), as MoveIt does.
    pub fn adjacency(&self, has_geometry: &[bool]) -> Adjacency {
        let mut pairs = Vec::new();
        for l in (0..self.links.len()).filter(|&l| has_geometry[l]) {
            let mut above = self.parent_joint[l].map(|j| self.joints[j].parent);
            while let Some(p) = above {
                if has_geometry[p] {
                    pairs.push((l.min(p), l.max(p)));
                    break;
                }
                above = self.parent_joint[p].map(|j| self.joints[j].parent);
            }
        }
        Adjacency { pairs }
    }
}

/// Which links are adjacent in MoveIt's sense ([`KinematicTree::adjacency`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Adjacency {
    /// Adjacent links, smaller index first.
    pub pairs: Vec<(usize, usize)>,
}

impl Adjacency {
    /// Whether links `a` and `b` are adjacent.
    pub fn adjacent(&self, a: usize, b: usize) -> bool {
        self.pairs.contains(&(a.min(b), a.max(b)))
    }
}

/// URDF's roll-pitch-yaw: fixed axes x, then y, then z, i.e. `Rz(yaw) * Ry(pitch) * Rx(roll)`.
pub fn rpy_matrix(roll: f64, pitch: f64, yaw: f64) -> DMat3 {
    DMat3::from_rotation_z(yaw) * DMat3::from_rotation_y(pitch) * DMat3::from_rotation_x(roll)
}

/// The pose URDF writes as `<origin xyz=".." rpy=".."/>`.
pub fn urdf_pose(xyz: [f64; 3], rpy: [f64; 3]) -> DAffine3 {
    DAffine3::from_mat3_translation(rpy_matrix(rpy[0], rpy[1], rpy[2]), DVec3::from(xyz))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    fn joint(name: &str, kind: JointKind, parent: usize, child: usize) -> Joint {
        Joint {
            name: name.into(),
            kind,
            parent,
            child,
            origin: DAffine3::IDENTITY,
            axis: DVec3::Z,
            mimic: None,
        }
    }

    fn close(a: DVec3, b: DVec3) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn revolute_rotates_about_an_axis_through_the_joint_origin() {
        // Pivot at (1, 0, 0.5); a point 1 m along x from the pivot, turned 90 deg about z,
        // goes to 1 m along y from the pivot: the paper's eq. (8).
        let mut j = joint("j", JointKind::Continuous, 0, 1);
        j.origin = DAffine3::from_translation(DVec3::new(1.0, 0.0, 0.5));
        let tree = KinematicTree::new(vec!["a".into(), "b".into()], vec![j]).unwrap();
        let mut poses = vec![DAffine3::IDENTITY; 2];
        tree.link_poses(&[FRAC_PI_2], &mut poses);
        let p = poses[1].transform_point3(DVec3::X);
        assert!(close(p, DVec3::new(1.0, 1.0, 0.5)), "{p}");
    }

    #[test]
    fn prismatic_translates_along_its_axis_in_the_joint_frame() {
        let mut j = joint(
            "slide",
            JointKind::Prismatic {
                lower: -1.0,
                upper: 1.0,
            },
            0,
            1,
        );
        j.origin = urdf_pose([0.0, 0.0, 1.0], [0.0, 0.0, FRAC_PI_2]);
        j.axis = DVec3::X;
        let tree = KinematicTree::new(vec!["a".into(), "b".into()], vec![j]).unwrap();
        let mut poses = vec![DAffine3::IDENTITY; 2];
        tree.link_poses(&[0.3], &mut poses);
        // The joint frame is yawed 90 deg, so its x is the world's y.
        assert!(close(
            poses[1].transform_point3(DVec3::ZERO),
            DVec3::new(0.0, 0.3, 1.0)
        ));
    }

    #[test]
    fn rpy_is_fixed_axis_roll_then_pitch_then_yaw() {
        // roll 90 deg then yaw 90 deg about the fixed axes: y goes to z (roll), z stays z.
        let r = rpy_matrix(FRAC_PI_2, 0.0, FRAC_PI_2);
        assert!(close(r * DVec3::Y, DVec3::Z));
        // x: roll keeps x, yaw sends it to y.
        assert!(close(r * DVec3::X, DVec3::Y));
        // pitch 90 deg alone sends x to -z.
        assert!(close(rpy_matrix(0.0, FRAC_PI_2, 0.0) * DVec3::X, -DVec3::Z));
    }

    #[test]
    fn chained_turret_pose_matches_hand_computation() {
        // A hull turning about z, a gun on a trunnion 0.2 m up, elevating about -y (so that
        // positive values raise the muzzle).
        let mut traverse = joint("traverse", JointKind::Continuous, 0, 1);
        traverse.origin = DAffine3::from_translation(DVec3::new(2.0, 0.0, 0.0));
        let mut elevation = joint(
            "elevation",
            JointKind::Revolute {
                lower: -0.2,
                upper: 1.1,
            },
            1,
            2,
        );
        elevation.origin = DAffine3::from_translation(DVec3::new(0.0, 0.0, 0.2));
        elevation.axis = -DVec3::Y;
        let tree = KinematicTree::new(
            vec!["base".into(), "hull".into(), "gun".into()],
            vec![traverse, elevation],
        )
        .unwrap();
        let (t, e) = (30f64.to_radians(), 20f64.to_radians());
        let mut poses = vec![DAffine3::IDENTITY; 3];
        tree.link_poses(&[t, e], &mut poses);
        let muzzle = poses[2].transform_point3(DVec3::X);
        let expected = DVec3::new(2.0 + e.cos() * t.cos(), e.cos() * t.sin(), 0.2 + e.sin());
        assert!(close(muzzle, expected), "{muzzle} vs {expected}");
        assert_eq!(tree.joints_between(2, 0), vec![0, 1]);
        assert_eq!(tree.common_ancestor(2, 1), 1);
        assert_eq!(tree.common_ancestor(2, 0), 0);
        assert_eq!(tree.path_between(0, 2), vec![0, 1]);
        assert_eq!(tree.pose_along(&[0, 1], &[t, e]), poses[2]);
        assert_eq!(tree.joints_between(2, 1), vec![1]);
        assert!(tree.adjacent(1, 2) && !tree.adjacent(0, 2));
    }

    #[test]
    fn adjacency_sees_through_links_without_geometry_only() {
        // base -j1-> arm1 (+ arm1_sc fixed) -j2-> hub (no geometry) -j3-> arm2 (+ arm2_sc)
        let links = ["base", "arm1", "arm1_sc", "hub", "arm2", "arm2_sc"].map(String::from);
        let rev = JointKind::Continuous;
        let tree = KinematicTree::new(
            links.to_vec(),
            vec![
                joint("j1", rev, 0, 1),
                joint("f1", JointKind::Fixed, 1, 2),
                joint("j2", rev, 1, 3),
                joint("j3", rev, 3, 4),
                joint("f2", JointKind::Fixed, 4, 5),
            ],
        )
        .unwrap();
        let a = tree.adjacency(&[true, true, true, false, true, true]);
        assert!(a.adjacent(0, 1) && a.adjacent(1, 2), "parent and child");
        assert!(a.adjacent(1, 4), "through the hub");
        assert!(a.adjacent(4, 5));
        assert!(
            !a.adjacent(0, 2),
            "a link fixed to arm1 is not base's neighbour"
        );
        assert!(!a.adjacent(2, 4) && !a.adjacent(1, 5), "nor the next arm's");
        // An obstacle fixed to a world without geometry is no neighbour of what moves there.
        let links = ["world", "obstacle", "turret"].map(String::from);
        let tree = KinematicTree::new(
            links.to_vec(),
            vec![
                joint("mount", JointKind::Fixed, 0, 1),
                joint("traverse", rev, 0, 2),
            ],
        )
        .unwrap();
        assert!(!tree.adjacency(&[false, true, true]).adjacent(1, 2));
    }

    #[test]
    fn mimic_follows_its_leader_in_chains() {
        let mut a = joint("a", JointKind::Continuous, 0, 1);
        a.mimic = Some(Mimic {
            leader: 1,
            multiplier: 2.0,
            offset: 0.5,
        });
        let b = joint("b", JointKind::Continuous, 0, 2);
        let mut c = joint("c", JointKind::Continuous, 0, 3);
        c.mimic = Some(Mimic {
            leader: 0,
            multiplier: -1.0,
            offset: 0.0,
        });
        let links = (0..4).map(|i| i.to_string()).collect();
        let tree = KinematicTree::new(links, vec![a, b, c]).unwrap();
        let mut q = [0.0, 1.0, 0.0];
        tree.apply_mimics(&mut q);
        assert_eq!(q, [2.5, 1.0, -2.5]);
        assert_eq!(tree.driver(2), 1);
    }

    #[test]
    fn a_forest_is_refused() {
        let links = vec!["a".into(), "b".into(), "c".into()];
        let err = KinematicTree::new(links, vec![joint("j", JointKind::Fixed, 0, 1)]).unwrap_err();
        assert_eq!(err, TreeError::Roots(vec!["a".into(), "c".into()]));
    }
}
