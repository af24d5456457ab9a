//! The built-in examples, generated here as URDF, meshes and task file. The paper's case
//! study: two turrets (hull on a traverse joint about z, gun barrel on an elevation
//! trunnion) among five fixed obstacles. And a narrow passage for the planners: two balls
//! that must swap sides of a wall through slots barely wider than they are.
//!
//! Sizes are chosen so that at `d_m` = 5 mm the clouds have close to the paper's Table II
//! point counts, and placed so that the guns hit the obstacles, the other hull and each other
//! at low elevations, while the paper's start (40, -10, 160, 16) and goal (264, 0, 10, -10)
//! are free and joined by free motions (raise both guns, turn, lower).

use crate::geometry::TriangleMesh;
use crate::scene::write_stl;
use crate::{Error, Result};
use glam::DVec3;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Distance between the two traverse axes (m).
pub const TURRET_SPACING: f64 = 0.6;
/// Hull box: length, width, height (m).
pub const HULL: [f64; 3] = [0.17, 0.145, 0.068];
/// Height of the elevation trunnion above the hull's base (m).
pub const TRUNNION_HEIGHT: f64 = 0.10;
/// Gun barrel radius (m).
pub const GUN_RADIUS: f64 = 0.0175;
/// The barrel runs from this far behind the trunnion...
pub const GUN_REAR: f64 = 0.03;
/// ...to this far in front of it (m).
pub const GUN_REACH: f64 = 0.52;
/// Obstacles: name, centre of the base (x, y), size (x, y, z), all in metres.
pub const OBSTACLES: [(&str, [f64; 2], [f64; 3]); 5] = [
    ("o1", [-0.175, 0.303], [0.095, 0.095, 0.124]),
    ("o2", [-0.329, -0.12], [0.095, 0.095, 0.124]),
    ("o3", [0.775, -0.303], [0.095, 0.095, 0.124]),
    ("o4", [0.30, 0.45], [0.373, 0.08, 0.285]),
    ("o5", [0.775, 0.303], [0.095, 0.095, 0.124]),
];

/// The paper's start configuration (deg): traverse 1, elevation 1, traverse 2, elevation 2.
pub const START: [f64; 4] = [40.0, -10.0, 160.0, 16.0];
/// The paper's goal configuration (deg).
pub const GOAL: [f64; 4] = [264.0, 0.0, 10.0, -10.0];

/// Segments of the barrel's prism: the facets stay within 0.35 mm of the cylinder.
const GUN_SEGMENTS: u32 = 16;

/// The files an example wrote.
#[derive(Debug, Clone)]
pub struct ExampleFiles {
    /// The task file.
    pub task: PathBuf,
    /// The URDF.
    pub urdf: PathBuf,
    /// The meshes.
    pub meshes: Vec<PathBuf>,
}

/// Writes the double-turret example into `dir` (created if missing): `task.toml`,
/// `double_turret.urdf` and `meshes/*.stl`.
pub fn write_double_turret(dir: &Path) -> Result<ExampleFiles> {
    let meshes_dir = dir.join("meshes");
    std::fs::create_dir_all(&meshes_dir).map_err(|e| Error::io(&meshes_dir, e))?;
    let [hl, hw, hh] = HULL;
    let hull = TriangleMesh::cuboid(DVec3::new(hl, hw, hh) / 2.0)
        .transformed(|v| v + DVec3::new(0.0, 0.0, hh / 2.0));
    let half_length = (GUN_REAR + GUN_REACH) / 2.0;
    let centre = (GUN_REACH - GUN_REAR) / 2.0;
    // The prism is built along z; the barrel points along +x from the trunnion.
    let gun = TriangleMesh::cylinder(GUN_RADIUS, half_length, GUN_SEGMENTS)
        .transformed(|v| DVec3::new(v.z + centre, v.y, -v.x));

    let mut meshes = Vec::new();
    let mut write = |name: &str, mesh: &TriangleMesh| -> Result<()> {
        let path = meshes_dir.join(format!("{name}.stl"));
        write_stl(&path, mesh)?;
        meshes.push(path);
        Ok(())
    };
    for name in ["h1", "h2"] {
        write(name, &hull)?;
    }
    for name in ["g1", "g2"] {
        write(name, &gun)?;
    }
    for (name, _, size) in OBSTACLES {
        write(name, &TriangleMesh::cuboid(DVec3::from(size) / 2.0))?;
    }

    let mut urdf = String::from(
        "<?xml version=\"1.0\"?>\n<!-- Written by `cspace example double-turret`: the case study of \
         Yerlikaya & Balkan. -->\n<robot name=\"double_turret\">\n  <link name=\"world\"/>\n",
    );
    let link = |urdf: &mut String, name: &str| {
        let geometry = format!("<geometry><mesh filename=\"meshes/{name}.stl\"/></geometry>");
        let _ = writeln!(
            urdf,
            "  <link name=\"{name}\">\n    <visual>{geometry}</visual>\n    \
             <collision>{geometry}</collision>\n  </link>"
        );
    };
    let (lower, upper) = ((-10f64).to_radians(), 60f64.to_radians());
    for (k, x) in [(1, 0.0), (2, TURRET_SPACING)] {
        link(&mut urdf, &format!("h{k}"));
        link(&mut urdf, &format!("g{k}"));
        let _ = writeln!(
            urdf,
            "  <joint name=\"traverse{k}\" type=\"continuous\">\n    <parent link=\"world\"/>\n    \
             <child link=\"h{k}\"/>\n    <origin xyz=\"{x} 0 0\" rpy=\"0 0 0\"/>\n    \
             <axis xyz=\"0 0 1\"/>\n  </joint>\n  \
             <joint name=\"elevation{k}\" type=\"revolute\">\n    <parent link=\"h{k}\"/>\n    \
             <child link=\"g{k}\"/>\n    <origin xyz=\"0 0 {TRUNNION_HEIGHT}\" rpy=\"0 0 0\"/>\n    \
             <!-- About -y, so that positive angles raise the muzzle. -->\n    \
             <axis xyz=\"0 -1 0\"/>\n    \
             <limit lower=\"{lower:?}\" upper=\"{upper:?}\" effort=\"100\" velocity=\"1\"/>\n  </joint>"
        );
    }
    for (name, [x, y], size) in OBSTACLES {
        link(&mut urdf, name);
        let _ = writeln!(
            urdf,
            "  <joint name=\"{name}_mount\" type=\"fixed\">\n    <parent link=\"world\"/>\n    \
             <child link=\"{name}\"/>\n    <origin xyz=\"{x} {y} {}\" rpy=\"0 0 0\"/>\n  </joint>",
            size[2] / 2.0
        );
    }
    urdf.push_str("</robot>\n");
    let urdf_path = dir.join("double_turret.urdf");
    std::fs::write(&urdf_path, urdf).map_err(|e| Error::io(&urdf_path, e))?;

    let task =
        "# The paper's case study: 180 x 36 x 180 x 36 = 42 million cells at full density.\n\
        robot = \"double_turret.urdf\"\n\
        safe_distance = 0.005   # delta (m)\n\
        point_spacing = 0.005   # d_m (m): delta >= sqrt(3)/2 * d_m\n\
        sampling = \"surface\"\n\n\
        [[axis]]\njoint = \"traverse1\"\nstart = 0\nend = 358\nstep = 2\n\n\
        [[axis]]\njoint = \"elevation1\"\nstart = -10\nend = 60\nstep = 2\n\n\
        [[axis]]\njoint = \"traverse2\"\nstart = 0\nend = 358\nstep = 2\n\n\
        [[axis]]\njoint = \"elevation2\"\nstart = -10\nend = 60\nstep = 2\n";
    let task_path = dir.join("task.toml");
    std::fs::write(&task_path, task).map_err(|e| Error::io(&task_path, e))?;
    Ok(ExampleFiles {
        task: task_path,
        urdf: urdf_path,
        meshes,
    })
}

/// Narrow-passage example: start (x1, y1, x2, y2) in metres, each ball on the far side of
/// the wall from its goal.
pub const PASSAGE_START: [f64; 4] = [-0.8, 0.8, -0.8, -0.8];
/// Narrow-passage example: goal.
pub const PASSAGE_GOAL: [f64; 4] = [0.8, -0.8, 0.8, 0.8];
/// Narrow-passage example: the two slots' centres (y, m) and half-width (m); a ball of
/// radius [`PASSAGE_BALL`] keeps delta (17.5 mm) with 32.5 mm to spare on either side.
pub const PASSAGE_SLOTS: ([f64; 2], f64) = ([-0.5, 0.5], 0.15);
/// Narrow-passage example: ball radius (m).
pub const PASSAGE_BALL: f64 = 0.1;

/// Writes the narrow-passage example into `dir`: two balls, each on an x-y slide, must cross
/// a wall through slots that leave a ball's centre a free band 65 mm wide, and swap sides. Four prismatic axes of 41 values (2.8 million cells); every planner has to find
/// a slot. Primitive shapes only, so no meshes.
pub fn write_narrow_passage(dir: &Path) -> Result<ExampleFiles> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let ([low, high], half) = PASSAGE_SLOTS;
    let wall_half_thickness = 0.1;
    // Three pieces: below the low slot, between the slots, above the high slot; the outer
    // ones reach past the balls' range so that nothing goes round.
    let pieces = [
        (-1.3, low - half),
        (low + half, high - half),
        (high + half, 1.3),
    ];
    let mut wall = String::new();
    for (y0, y1) in pieces {
        let _ = writeln!(
            wall,
            "    <collision><origin xyz=\"0 {:?} 0\"/><geometry><box size=\"{:?} {:?} 0.4\"/></geometry></collision>",
            (y0 + y1) / 2.0,
            2.0 * wall_half_thickness,
            y1 - y0
        );
    }
    let mut urdf = format!(
        "<?xml version=\"1.0\"?>\n<!-- Written by `cspace example narrow-passage`. -->\n\
         <robot name=\"narrow_passage\">\n  <link name=\"world\"/>\n  <link name=\"wall\">\n{wall}  </link>\n  \
         <joint name=\"wall_mount\" type=\"fixed\"><parent link=\"world\"/><child link=\"wall\"/></joint>\n"
    );
    for k in [1, 2] {
        let _ = writeln!(
            urdf,
            "  <link name=\"slide{k}\"/>\n  <link name=\"ball{k}\">\n    <collision><geometry><sphere radius=\"{PASSAGE_BALL:?}\"/></geometry></collision>\n  </link>\n  \
             <joint name=\"x{k}\" type=\"prismatic\"><parent link=\"world\"/><child link=\"slide{k}\"/>\
             <axis xyz=\"1 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>\n  \
             <joint name=\"y{k}\" type=\"prismatic\"><parent link=\"slide{k}\"/><child link=\"ball{k}\"/>\
             <axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
        );
    }
    urdf.push_str("</robot>\n");
    let urdf_path = dir.join("narrow_passage.urdf");
    std::fs::write(&urdf_path, urdf).map_err(|e| Error::io(&urdf_path, e))?;
    let mut task = String::from(
        "# Two balls swap sides of a wall through narrow slots: 41^4 = 2.8 million cells.\n\
         robot = \"narrow_passage.urdf\"\n\
         safe_distance = 0.0175  # delta (m)\n\
         point_spacing = 0.02    # d_m (m): delta >= sqrt(3)/2 * d_m\n\
         sampling = \"surface\"\n",
    );
    for joint in ["x1", "y1", "x2", "y2"] {
        let _ = write!(
            task,
            "\n[[axis]]\njoint = \"{joint}\"\nstart = -1\nend = 1\nstep = 0.05\n"
        );
    }
    let task_path = dir.join("task.toml");
    std::fs::write(&task_path, task).map_err(|e| Error::io(&task_path, e))?;
    Ok(ExampleFiles {
        task: task_path,
        urdf: urdf_path,
        meshes: Vec::new(),
    })
}

/// The paper's Table II: points per body at its sampling.
pub const PAPER_POINTS: [(&str, usize); 9] = [
    ("h1", 5614),
    ("g1", 3624),
    ("h2", 5614),
    ("g2", 3624),
    ("o1", 4065),
    ("o2", 4065),
    ("o3", 4065),
    ("o4", 18831),
    ("o5", 4065),
];

/// The paper's computing times: the 4-D C-space by the point clouds (hours), and one 3-D
/// C-space (1,166,400 cells) by the point clouds and by the surfaces (minutes).
pub const PAPER_HOURS_4D: f64 = 179.0;
/// See [`PAPER_HOURS_4D`].
pub const PAPER_MINUTES_3D_POINTS: f64 = 298.5;
/// See [`PAPER_HOURS_4D`].
pub const PAPER_MINUTES_3D_SURFACE: f64 = 2414.5;

/// Link lengths of the coordination example's arms (m): shoulder to elbow, elbow to tip.
const ARM_LINKS: [f64; 2] = [0.35, 0.30];

/// How far the coordination example's arm bases stand from the middle of the table (m):
/// less than an arm's reach, so that every arm's path crosses the middle.
const ARM_RING: f64 = 0.55;

/// The coordination example's pick-and-place path of every arm (shoulder, elbow; degrees):
/// from a pick on one side, folded back beside its base, over the middle of the table, to a
/// place on the other side, folded again (so that no arm's ends are in another's way).
const ARM_PATH: [[f64; 2]; 4] = [[-60.0, 110.0], [-15.0, 20.0], [15.0, -20.0], [60.0, -110.0]];

/// The radius of the coordination example's ring of `arms` arms: [`ARM_RING`], or past four
/// arms what keeps neighbours' bases 0.8 m apart, so that each arm meets its neighbours and
/// every arm's own path stays clear of the others' bases.
fn arm_ring(arms: usize) -> f64 {
    ARM_RING.max(0.4 / (std::f64::consts::PI / arms as f64).sin())
}

/// Writes the coordination example into `dir`: `arms` arms (2 to 12) round a table, each a
/// shoulder and an elbow turning about the vertical, every one on its own pick-and-place
/// path (`<letter>.csv`) across the table's middle, where they would meet if they all moved
/// at once. `arm.urdf`, the paths and `task.toml`, whose axes are the paths.
pub fn write_coordination(dir: &Path, arms: usize) -> Result<ExampleFiles> {
    if !(2..=crate::coordinate::MAX_ROBOTS).contains(&arms) {
        return Err(Error::Config {
            location: "arms".into(),
            message: format!("{arms}: give 2 to {} arms", crate::coordinate::MAX_ROBOTS),
        });
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let [upper, fore] = ARM_LINKS;
    let urdf = format!(
        "<?xml version=\"1.0\"?>\n<!-- Written by `cspace example coordination`. -->\n\
         <robot name=\"arm\">\n  <link name=\"base\">\n    <collision><origin xyz=\"0 0 0.1\"/>\
         <geometry><cylinder radius=\"0.05\" length=\"0.2\"/></geometry></collision>\n  </link>\n  \
         <link name=\"upper\">\n    <collision><origin xyz=\"{:?} 0 0.03\"/><geometry><box size=\"{upper:?} 0.06 0.06\"/></geometry></collision>\n  </link>\n  \
         <link name=\"fore\">\n    <collision><origin xyz=\"{:?} 0 0.03\"/><geometry><box size=\"{fore:?} 0.05 0.05\"/></geometry></collision>\n  </link>\n  \
         <joint name=\"shoulder\" type=\"revolute\"><parent link=\"base\"/><child link=\"upper\"/>\
         <origin xyz=\"0 0 0.2\"/><axis xyz=\"0 0 1\"/><limit lower=\"-2.6\" upper=\"2.6\" effort=\"1\" velocity=\"1.0\"/></joint>\n  \
         <joint name=\"elbow\" type=\"revolute\"><parent link=\"upper\"/><child link=\"fore\"/>\
         <origin xyz=\"{upper:?} 0 0.07\"/><axis xyz=\"0 0 1\"/><limit lower=\"-2.6\" upper=\"2.6\" effort=\"1\" velocity=\"1.5\"/></joint>\n\
         </robot>\n",
        upper / 2.0,
        fore / 2.0
    );
    let urdf_path = dir.join("arm.urdf");
    std::fs::write(&urdf_path, urdf).map_err(|e| Error::io(&urdf_path, e))?;
    let table = 1.6_f64.max(2.0 * (arm_ring(arms) + 0.3));
    // MoveIt's joint_limits.yaml: what each joint may do (rad/s, rad/s^2).
    let mut limits = String::from("joint_limits:\n");
    for k in 0..arms {
        let name = char::from(b'a' + k as u8);
        for (joint, v, a) in [("shoulder", 1.0, 3.0), ("elbow", 1.5, 4.5)] {
            let _ = write!(
                limits,
                "  {name}_{joint}:\n    has_velocity_limits: true\n    max_velocity: {v:?}\n    \
                 has_acceleration_limits: true\n    max_acceleration: {a:?}\n"
            );
        }
    }
    let limits_path = dir.join("joint_limits.yaml");
    std::fs::write(&limits_path, limits).map_err(|e| Error::io(&limits_path, e))?;
    let mut task = format!(
        "# {arms} arms round a table, each on its own pick-and-place path across the middle:\n\
         # `cspace coordinate` finds when each may move so that they never meet.\n\
         joint_limits = \"joint_limits.yaml\"  # velocities and accelerations\n\
         safe_distance = 0.01  # delta (m)\n\
         point_spacing = 0.01\n\
         sampling = \"surface\"\n\n\
         [[obstacle]]\nname = \"table\"\nshape = \"box\"\nsize = [{table:.3}, {table:.3}, 0.04]\nxyz = [0, 0, -0.02]\n"
    );
    for k in 0..arms {
        let name = char::from(b'a' + k as u8);
        let angle = std::f64::consts::TAU * k as f64 / arms as f64;
        let ring = arm_ring(arms);
        let (x, y) = (ring * angle.cos(), ring * angle.sin());
        let yaw = angle + std::f64::consts::PI;
        let _ = write!(
            task,
            "\n[[robot]]\ndescription = \"arm.urdf\"\nprefix = \"{name}_\"\n\
             base = {{ xyz = [{x:.6}, {y:.6}, 0], rpy = [0, 0, {yaw:.6}] }}\n"
        );
        let mut csv = format!("{name}_shoulder,{name}_elbow\n");
        // Every other arm the other way round: neighbours swing toward each other (moving
        // all alike, a ring of arms turns like a wheel and none meets another).
        let mut path = ARM_PATH;
        if k % 2 == 1 {
            path.reverse();
        }
        for [s, e] in path {
            let _ = writeln!(csv, "{s:?},{e:?}");
        }
        let csv_path = dir.join(format!("{name}.csv"));
        std::fs::write(&csv_path, csv).map_err(|e| Error::io(&csv_path, e))?;
    }
    for k in 0..arms {
        let name = char::from(b'a' + k as u8);
        let _ = write!(task, "\n[[axis]]\npath = \"{name}.csv\"\n");
    }
    task.push_str("\n[coordination]\ndt = 0.05  # seconds a slot: each arm moves a slot's way at its top speed, or waits\n");
    let task_path = dir.join("task.toml");
    std::fs::write(&task_path, task).map_err(|e| Error::io(&task_path, e))?;
    Ok(ExampleFiles {
        task: task_path,
        urdf: urdf_path,
        meshes: Vec::new(),
    })
}
