//! Scenes written by code into temporary directories, and helpers to run the binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub struct Fixture {
    pub dir: tempfile::TempDir,
}

impl Fixture {
    pub fn new() -> Self {
        Fixture {
            dir: tempfile::tempdir().expect("temporary directory"),
        }
    }

    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }

    pub fn write(&self, name: &str, contents: &str) -> PathBuf {
        let path = self.path(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(&path, contents).unwrap();
        path
    }

    /// Writes the built-in double turret with `cspace example` and returns its task file.
    pub fn double_turret(&self) -> PathBuf {
        let dir = self.path("dt");
        run_ok(&["example", "double-turret", "--out", s(&dir)]);
        dir.join("task.toml")
    }

    /// The built-in double turret with its traverses at `traverse` degrees (ending at
    /// `360 - traverse`, so that they wrap) and its elevations at `elevation` degrees.
    pub fn double_turret_at(&self, traverse: u32, elevation: u32) -> PathBuf {
        let task = self.double_turret();
        let text = std::fs::read_to_string(&task)
            .unwrap()
            .replace(
                "end = 358\nstep = 2",
                &format!("end = {}\nstep = {traverse}", 360 - traverse),
            )
            .replace(
                "end = 60\nstep = 2",
                &format!("end = 60\nstep = {elevation}"),
            );
        std::fs::write(&task, text).unwrap();
        task
    }

    /// A copy of the double turret's `task` beside it (as `other.toml`) with a wider safe
    /// distance: another task over the same robot and grid, whose C-spaces must be refused.
    pub fn wider_task(&self, task: &Path) -> PathBuf {
        let text = std::fs::read_to_string(task).unwrap();
        let wider = text.replace("safe_distance = 0.005", "safe_distance = 0.006");
        assert_ne!(
            wider,
            text,
            "{} has the example's safe distance",
            task.display()
        );
        let path = task.with_file_name("other.toml");
        std::fs::write(&path, wider).unwrap();
        path
    }

    /// Writes the built-in narrow passage with `cspace example` and returns its task file.
    pub fn narrow_passage(&self) -> PathBuf {
        let dir = self.path("np");
        run_ok(&["example", "narrow-passage", "--out", s(&dir)]);
        dir.join("task.toml")
    }

    /// The closed-form scene: a sphere (radius 0.05) carried in x and y by two prismatic
    /// joints, and a fixed 0.2 m cube centred at (0.3, 0, 0). `task_extra` holds top-level
    /// task keys.
    pub fn ball_and_box(&self, task_extra: &str) -> PathBuf {
        self.write("ball.urdf", BALL_URDF);
        self.write(
            "task.toml",
            &format!("robot = \"ball.urdf\"\n{task_extra}{BALL_AXES}"),
        )
    }
}

pub const BALL_URDF: &str = r#"<?xml version="1.0"?>
<robot name="ball_and_box">
  <link name="world"/>
  <link name="carriage"/>
  <link name="ball">
    <collision><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <link name="block">
    <collision><geometry><box size="0.2 0.2 0.2"/></geometry></collision>
  </link>
  <joint name="x" type="prismatic">
    <parent link="world"/><child link="carriage"/>
    <axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="y" type="prismatic">
    <parent link="carriage"/><child link="ball"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="mount" type="fixed">
    <parent link="world"/><child link="block"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"#;

pub const BALL_AXES: &str = "safe_distance = 0.02\npoint_spacing = 0.01\n\
    [[axis]]\njoint = \"x\"\nstart = -0.2\nend = 0.4\nstep = 0.01\n\
    [[axis]]\njoint = \"y\"\nstart = -0.25\nend = 0.25\nstep = 0.01\n";

pub fn cspace() -> Command {
    Command::new(env!("CARGO_BIN_EXE_cspace"))
}

fn show(args: &[&str], out: &Output) -> String {
    format!(
        "cspace {}\nstatus {:?}\nstdout:\n{}\nstderr:\n{}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// Runs `cspace args` and returns stdout; fails the test unless it succeeded.
pub fn run_ok(args: &[&str]) -> String {
    let out = cspace().args(args).output().expect("the binary runs");
    assert!(out.status.success(), "{}", show(args, &out));
    String::from_utf8(out.stdout).unwrap()
}

/// Runs `cspace args` and returns stdout and stderr; fails the test unless it succeeded.
pub fn run_ok_stderr(args: &[&str]) -> (String, String) {
    let out = cspace().args(args).output().expect("the binary runs");
    assert!(out.status.success(), "{}", show(args, &out));
    (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `cspace args` and returns stderr; fails the test unless it failed cleanly (non-zero
/// exit, an `error:` line, no panic).
pub fn run_err(args: &[&str]) -> String {
    let out = cspace().args(args).output().expect("the binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "{}", show(args, &out));
    assert!(!stderr.contains("panicked"), "{}", show(args, &out));
    assert!(stderr.starts_with("error:"), "{}", show(args, &out));
    stderr
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Loads an .npz with NumPy and returns what the script prints. Without NumPy the test is
/// skipped with a message, except in CI (CI=true), where NumPy must be there.
pub fn numpy(script: &str) -> Option<String> {
    let out = Command::new("python3")
        .args(["-c", script])
        .output()
        .ok()
        .filter(|o| {
            o.status.success()
                || !String::from_utf8_lossy(&o.stderr).contains("No module named 'numpy'")
        });
    match out {
        Some(o) => {
            assert!(
                o.status.success(),
                "python: {}",
                String::from_utf8_lossy(&o.stderr)
            );
            Some(String::from_utf8(o.stdout).unwrap())
        }
        None if std::env::var("CI").is_ok_and(|v| v == "true") => {
            panic!("CI needs python3 with numpy (pip install numpy)")
        }
        None => {
            eprintln!("skipping the NumPy check: python3 with numpy is not installed");
            None
        }
    }
}
