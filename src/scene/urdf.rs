//! URDF robot descriptions (urdf-rs): the kinematic tree and each link's collision shapes.
//! Visual geometry is ignored; a link without collision geometry takes part in kinematics only.

use crate::geometry::Shape;
use crate::kinematics::{urdf_pose, Joint, JointKind, KinematicTree, Mimic};
use crate::scene::mesh::load_mesh;
use crate::scene::packages::PackageIndex;
use crate::scene::xacro::{expand, is_xacro};
use crate::{Error, Result};
use glam::{DAffine3, DVec3};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A collision shape placed in its link's frame.
#[derive(Debug, Clone)]
pub struct PlacedShape {
    /// The shape in its own frame.
    pub shape: Shape,
    /// The `<origin>` of the collision element.
    pub origin: DAffine3,
    /// What the URDF says it is, e.g. `box` or the resolved mesh path.
    pub source: String,
}

/// A robot read from URDF.
#[derive(Debug, Clone)]
pub struct RobotModel {
    /// The robot's name.
    pub name: String,
    /// Links and joints.
    pub tree: KinematicTree,
    /// Collision shapes of each link, by link index.
    pub collision: Vec<Vec<PlacedShape>>,
    /// Every mesh file read, in the order read.
    pub mesh_files: Vec<PathBuf>,
    /// Planar and floating joints, held at zero (fixed in `tree`).
    pub held_joints: Vec<String>,
    /// Each joint's `<limit velocity>` (rad/s or m/s), where it has a positive one.
    pub velocities: Vec<Option<f64>>,
}

/// Reads a URDF file, or a xacro file expanded with `xacro_args`; `package://` URIs and
/// `$(find)` are looked up in the packages below `package_paths`, then below the folders of
/// `ROS_PACKAGE_PATH` ([`PackageIndex`]).
pub fn load_urdf(
    path: &Path,
    packages: &PackageIndex,
    xacro_args: &[(String, String)],
) -> Result<RobotModel> {
    let xacro = is_xacro(path);
    let text = if xacro {
        expand(path, xacro_args, packages)?
    } else {
        crate::files::read_text(path)?
    };
    super::urdf_check::precheck(&text).map_err(|m| {
        if xacro {
            urdf_error(
                path,
                format!("{m} (a line of the expanded URDF: `cspace xacro` prints it)"),
            )
        } else {
            urdf_error(path, m)
        }
    })?;
    let base = path.parent().unwrap_or(Path::new("."));
    model_from_text(&text, path, base, packages)
}

/// A robot from URDF text that passed the pre-check; `path` names it in errors, relative
/// mesh paths are taken from `base`.
pub(crate) fn model_from_text(
    text: &str,
    path: &Path,
    base: &Path,
    packages: &PackageIndex,
) -> Result<RobotModel> {
    let robot = urdf_rs::read_from_string(text).map_err(|e| urdf_error(path, e.to_string()))?;
    let velocities: Vec<Option<f64>> = robot
        .joints
        .iter()
        .map(|j| {
            (j.limit.velocity > 0.0 && j.limit.velocity.is_finite()).then_some(j.limit.velocity)
        })
        .collect();
    let (tree, held_joints) = kinematic_tree(&robot, path)?;
    let (collision, mesh_files) = collision_shapes(&robot, path, base, packages)?;
    Ok(RobotModel {
        name: robot.name,
        tree,
        collision,
        mesh_files,
        held_joints,
        velocities,
    })
}

/// The robot's links and joints as a tree, and the joints held where the URDF puts them
/// (planar and floating ones).
fn kinematic_tree(robot: &urdf_rs::Robot, path: &Path) -> Result<(KinematicTree, Vec<String>)> {
    let links: Vec<String> = robot.links.iter().map(|l| l.name.clone()).collect();
    let link_index: HashMap<&str, usize> = links
        .iter()
        .enumerate()
        .map(|(i, l)| (l.as_str(), i))
        .collect();
    let find_link = |name: &str, joint: &str| {
        link_index.get(name).copied().ok_or_else(|| {
            urdf_error(
                path,
                format!("joint `{joint}` names link `{name}`, which does not exist"),
            )
        })
    };
    let mut joints = Vec::with_capacity(robot.joints.len());
    let mut held_joints = Vec::new();
    for j in &robot.joints {
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Revolute => JointKind::Revolute {
                lower: j.limit.lower,
                upper: j.limit.upper,
            },
            urdf_rs::JointType::Prismatic => JointKind::Prismatic {
                lower: j.limit.lower,
                upper: j.limit.upper,
            },
            // A parked mobile base or a free-floating object: held where the URDF puts
            // it (zero motion). Naming one as an axis or in [joints] is refused.
            urdf_rs::JointType::Floating | urdf_rs::JointType::Planar => {
                held_joints.push(j.name.clone());
                JointKind::Fixed
            }
            ref other => {
                return Err(urdf_error(
                    path,
                    format!(
                        "joint `{}` is {other:?}: only revolute, continuous, prismatic, fixed, \
                         and (held at zero) planar and floating joints are supported",
                        j.name
                    ),
                ))
            }
        };
        if let Some((lo, hi)) = kind.limits() {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(urdf_error(
                    path,
                    format!("joint `{}` has limits [{lo}, {hi}]", j.name),
                ));
            }
        }
        let axis = DVec3::from(j.axis.xyz.0);
        if kind != JointKind::Fixed && !(axis.is_finite() && axis.length() > 1e-12) {
            return Err(urdf_error(
                path,
                format!("joint `{}` has axis {axis}, which has no direction", j.name),
            ));
        }
        joints.push(Joint {
            name: j.name.clone(),
            kind,
            parent: find_link(&j.parent.link, &j.name)?,
            child: find_link(&j.child.link, &j.name)?,
            origin: urdf_pose(j.origin.xyz.0, j.origin.rpy.0),
            axis: axis.normalize_or_zero(),
            mimic: None,
        });
    }
    for (j, raw) in robot.joints.iter().enumerate() {
        if let Some(m) = &raw.mimic {
            let leader = robot
                .joints
                .iter()
                .position(|l| l.name == m.joint)
                .ok_or_else(|| {
                    urdf_error(
                        path,
                        format!(
                            "joint `{}` mimics `{}`, which does not exist",
                            raw.name, m.joint
                        ),
                    )
                })?;
            joints[j].mimic = Some(Mimic {
                leader,
                multiplier: m.multiplier.unwrap_or(1.0),
                offset: m.offset.unwrap_or(0.0),
            });
        }
    }
    let tree = KinematicTree::new(links, joints).map_err(|e| urdf_error(path, e.to_string()))?;
    Ok((tree, held_joints))
}

/// Each link's collision shapes placed in its frame, and the mesh files read (each file at
/// each scale loaded once).
fn collision_shapes(
    robot: &urdf_rs::Robot,
    path: &Path,
    base: &Path,
    packages: &PackageIndex,
) -> Result<(Vec<Vec<PlacedShape>>, Vec<PathBuf>)> {
    let mut meshes: HashMap<(PathBuf, [u64; 3]), Arc<crate::geometry::TriangleMesh>> =
        HashMap::new();
    let mut mesh_files = Vec::new();
    let mut collision = Vec::with_capacity(robot.links.len());
    for link in &robot.links {
        let mut shapes = Vec::new();
        for (k, c) in link.collision.iter().enumerate() {
            let origin = urdf_pose(c.origin.xyz.0, c.origin.rpy.0);
            let what = |m: &str| format!("link `{}` collision {k}: {m}", link.name);
            let positive = |v: f64, name: &str| {
                if v > 0.0 && v.is_finite() {
                    Ok(v)
                } else {
                    Err(urdf_error(
                        path,
                        what(&format!("{name} {v} is not positive")),
                    ))
                }
            };
            let (shape, source) = match &c.geometry {
                urdf_rs::Geometry::Box { size } => {
                    for v in size.0 {
                        positive(v, "box size")?;
                    }
                    let half = DVec3::from(size.0) / 2.0;
                    (Shape::Cuboid { half_extents: half }, "box".to_string())
                }
                urdf_rs::Geometry::Cylinder { radius, length } => (
                    Shape::Cylinder {
                        radius: positive(*radius, "cylinder radius")?,
                        half_length: positive(*length, "cylinder length")? / 2.0,
                    },
                    "cylinder".to_string(),
                ),
                urdf_rs::Geometry::Sphere { radius } => (
                    Shape::Sphere {
                        radius: positive(*radius, "sphere radius")?,
                    },
                    "sphere".to_string(),
                ),
                urdf_rs::Geometry::Capsule { .. } => {
                    return Err(urdf_error(
                        path,
                        what("capsules are not supported: use a cylinder and two spheres"),
                    ))
                }
                urdf_rs::Geometry::Mesh { filename, scale } => {
                    let scale = DVec3::from(scale.as_ref().map_or([1.0; 3], |s| s.0));
                    // A negative component mirrors the mesh (Talos, TIAGo and Centauro use
                    // `scale="1 -1 1"` for their left and right parts); zero flattens it.
                    for v in scale.to_array() {
                        if !(v.is_finite() && v != 0.0) {
                            return Err(urdf_error(
                                path,
                                what(&format!(
                                    "mesh scale {v} is not a non-zero number (a negative one mirrors the mesh)"
                                )),
                            ));
                        }
                    }
                    let file = resolve_uri(path, base, filename, packages)?;
                    let key = (file.clone(), scale.to_array().map(f64::to_bits));
                    let mesh = match meshes.get(&key) {
                        Some(m) => m.clone(),
                        None => {
                            let m = Arc::new(load_mesh(&file, scale)?);
                            mesh_files.push(file.clone());
                            meshes.insert(key, m.clone());
                            m
                        }
                    };
                    (Shape::Mesh(mesh), file.display().to_string())
                }
            };
            shapes.push(PlacedShape {
                shape,
                origin,
                source,
            });
        }
        collision.push(shapes);
    }
    Ok((collision, mesh_files))
}

fn urdf_error(path: &Path, message: String) -> Error {
    Error::Urdf {
        path: path.into(),
        message,
    }
}

/// Resolves a mesh filename: `package://name/rest` (through the package index), `file://abs`,
/// or a path relative to the URDF's directory.
fn resolve_uri(urdf: &Path, base: &Path, uri: &str, packages: &PackageIndex) -> Result<PathBuf> {
    if let Some(abs) = uri.strip_prefix("file://") {
        return Ok(PathBuf::from(abs));
    }
    let Some(rest) = uri.strip_prefix("package://") else {
        return Ok(base.join(uri));
    };
    let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
    match packages.get(package) {
        Some(dir) => Ok(dir.join(inner)),
        None => Err(Error::PackageNotFound {
            urdf: urdf.into(),
            uri: uri.into(),
            message: packages.describe_search(package),
        }),
    }
}
