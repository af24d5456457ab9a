//! A scene as plain data (`cspace info TASK --json`): the joints, the axes' grid values, every
//! body's shapes and the checked pairs, in metres and radians, so that another program
//! (a benchmark on another library, a notebook) sees exactly the geometry and kinematics
//! cspace checks.

use super::Scene;
use crate::geometry::Shape;
use crate::kinematics::JointKind;
use glam::{DAffine3, DVec3};
use serde::Serialize;

/// The scene as data.
#[derive(Debug, Serialize)]
pub struct SceneDescription {
    /// Delta (m).
    pub safe_distance: f64,
    /// The joints of the kinematic tree.
    pub joints: Vec<JointDescription>,
    /// Mimic joints in the order their values are set (leaders first).
    pub mimic_order: Vec<usize>,
    /// Every joint in an order that places a parent link before its children: link poses
    /// are `pose[child] = pose[parent] * origin * motion(value)` in this order.
    pub pose_order: Vec<usize>,
    /// The root link (at the identity).
    pub root: usize,
    /// The grid's axes, in task order.
    pub axes: Vec<AxisDescription>,
    /// Every body with collision geometry.
    pub bodies: Vec<BodyDescription>,
    /// The checked pairs.
    pub pairs: Vec<PairDescription>,
}

/// One joint: the child's pose in the parent's frame is `origin * motion(value)`.
#[derive(Debug, Serialize)]
pub struct JointDescription {
    /// URDF name.
    pub name: String,
    /// `fixed`, `revolute`, `continuous` or `prismatic`.
    pub kind: &'static str,
    /// Parent and child link indices.
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// The joint frame in the parent link's frame, a row-major 4 x 4 matrix.
    pub origin: [[f64; 4]; 4],
    /// The unit axis in the joint frame.
    pub axis: [f64; 3],
    /// The value the joint keeps when no axis drives it (rad or m).
    pub value: f64,
    /// `[leader, multiplier, offset]`: the joint's value is `multiplier * q[leader] + offset`.
    pub mimic: Option<(usize, f64, f64)>,
    /// `[lower, upper]` (rad or m): the description's limits, a full turn for a continuous
    /// joint, none for a fixed one.
    pub limits: Option<(f64, f64)>,
}

/// One axis of the grid.
#[derive(Debug, Serialize)]
pub struct AxisDescription {
    /// The joint it drives (index into `joints`).
    pub joint: usize,
    /// The grid's values in internal units (rad or m).
    pub values: Vec<f64>,
}

/// A body and its collision shapes in its link's frame.
#[derive(Debug, Serialize)]
pub struct BodyDescription {
    /// The link's name.
    pub name: String,
    /// The link's index.
    pub link: usize,
    /// The shapes.
    pub shapes: Vec<ShapeDescription>,
}

/// A collision shape, placed by `origin` (row-major 4 x 4) in its link's frame.
#[derive(Debug, Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum ShapeDescription {
    /// A box centred on its origin.
    Box {
        /// The shape's pose in the link's frame.
        origin: [[f64; 4]; 4],
        /// Half extents (m).
        half_extents: [f64; 3],
    },
    /// A cylinder along its frame's z, centred on its origin.
    Cylinder {
        /// The shape's pose in the link's frame.
        origin: [[f64; 4]; 4],
        /// Radius (m).
        radius: f64,
        /// Half of its length (m).
        half_length: f64,
    },
    /// A sphere centred on its origin.
    Sphere {
        /// The shape's pose in the link's frame.
        origin: [[f64; 4]; 4],
        /// Radius (m).
        radius: f64,
    },
    /// A triangle mesh, scaled.
    Mesh {
        /// The shape's pose in the link's frame.
        origin: [[f64; 4]; 4],
        /// Vertices (m).
        vertices: Vec<[f64; 3]>,
        /// Vertex indices of each triangle.
        triangles: Vec<[u32; 3]>,
    },
}

/// A checked pair: the joints from the bodies' common ancestor link down to each.
#[derive(Debug, Serialize)]
pub struct PairDescription {
    /// First body (index into `bodies`).
    pub a: usize,
    /// Second body.
    pub b: usize,
    /// The axes the pair depends on (indices into `axes`).
    pub axes: Vec<usize>,
    /// Joints from the common ancestor down to body `a`'s link.
    pub path_a: Vec<usize>,
    /// Joints from the common ancestor down to body `b`'s link.
    pub path_b: Vec<usize>,
}

fn matrix(pose: &DAffine3) -> [[f64; 4]; 4] {
    let m = glam::DMat4::from(*pose).transpose();
    m.to_cols_array_2d()
}

fn array(v: DVec3) -> [f64; 3] {
    v.to_array()
}

impl SceneDescription {
    /// The description of `scene`.
    pub fn of(scene: &Scene) -> Self {
        let tree = &scene.tree;
        let joints = tree
            .joints
            .iter()
            .enumerate()
            .map(|(j, joint)| JointDescription {
                name: joint.name.clone(),
                kind: match joint.kind {
                    JointKind::Fixed => "fixed",
                    JointKind::Revolute { .. } => "revolute",
                    JointKind::Continuous => "continuous",
                    JointKind::Prismatic { .. } => "prismatic",
                },
                parent: joint.parent,
                child: joint.child,
                origin: matrix(&joint.origin),
                axis: array(joint.axis),
                value: scene.base_joint_values[j],
                mimic: joint.mimic.map(|m| (m.leader, m.multiplier, m.offset)),
                limits: match joint.kind {
                    JointKind::Fixed => None,
                    JointKind::Revolute { lower, upper }
                    | JointKind::Prismatic { lower, upper } => Some((lower, upper)),
                    JointKind::Continuous => Some((-std::f64::consts::PI, std::f64::consts::PI)),
                },
            })
            .collect();
        let axes = scene
            .axes
            .iter()
            .zip(&scene.axis_joints)
            .map(|(a, &joint)| AxisDescription {
                joint,
                values: (0..a.count).map(|i| a.to_internal(a.value(i))).collect(),
            })
            .collect();
        let bodies = scene
            .bodies
            .iter()
            .map(|b| BodyDescription {
                name: b.name.clone(),
                link: b.link,
                shapes: b
                    .shapes
                    .iter()
                    .map(|s| {
                        let origin = matrix(&s.origin);
                        match &s.shape {
                            Shape::Cuboid { half_extents } => ShapeDescription::Box {
                                origin,
                                half_extents: array(*half_extents),
                            },
                            Shape::Cylinder {
                                radius,
                                half_length,
                            } => ShapeDescription::Cylinder {
                                origin,
                                radius: *radius,
                                half_length: *half_length,
                            },
                            Shape::Sphere { radius } => ShapeDescription::Sphere {
                                origin,
                                radius: *radius,
                            },
                            Shape::Mesh(m) => ShapeDescription::Mesh {
                                origin,
                                vertices: m.vertices.iter().map(|v| array(*v)).collect(),
                                triangles: m.triangles.clone(),
                            },
                        }
                    })
                    .collect(),
            })
            .collect();
        let pairs = scene
            .pairs
            .iter()
            .map(|p| PairDescription {
                a: p.a,
                b: p.b,
                axes: p.axes.clone(),
                path_a: p.path_a.clone(),
                path_b: p.path_b.clone(),
            })
            .collect();
        SceneDescription {
            safe_distance: scene.safe_distance,
            joints,
            mimic_order: tree.mimic_order().to_vec(),
            pose_order: tree.pose_order().to_vec(),
            root: tree.root(),
            axes,
            bodies,
            pairs,
        }
    }
}
