//! Scenes of several robots and obstacles written in the task file: `[[robot]]` entries (a
//! description, a prefix for its links and joints, a base pose, its own SRDF and xacro
//! arguments) and `[[obstacle]]` entries (a box, cylinder, sphere, capsule or mesh with a
//! pose). They are composed into one URDF document under a root link `world`: each robot's
//! links and joints prefixed and its root fixed to `world` at its base pose, each obstacle a
//! link fixed to `world`. That is the wrapper URDF a user would otherwise write by hand,
//! and the rest of the pipeline reads it as it reads any URDF.

use super::packages::PackageIndex;
use super::task::{ObstacleSpec, OneOrMany, RobotSpec};
use super::xacro::{expand, is_xacro};
use crate::{Error, Result};
use roxmltree::{Document, Node};
use std::path::{Path, PathBuf};

/// An SRDF of one composed robot: its file, the task field that named it, the prefix of
/// the robot's links, and the xacro arguments it is expanded with.
#[derive(Debug, Clone)]
pub struct PrefixedSrdf {
    /// The SRDF file.
    pub path: PathBuf,
    /// The task field, e.g. `robot[1].srdf`.
    pub field: String,
    /// Prefix of the robot's link names.
    pub prefix: String,
    /// xacro arguments.
    pub xacro_args: Vec<(String, String)>,
}

/// The composed URDF text, the files it was read from, and the robots' SRDFs.
pub struct Composed {
    /// One URDF document.
    pub urdf: String,
    /// The robots' description files.
    pub files: Vec<PathBuf>,
    /// The robots' SRDFs.
    pub srdfs: Vec<PrefixedSrdf>,
}

fn field_error(task: &Path, field: String, message: String) -> Error {
    Error::TaskField {
        path: task.into(),
        field,
        message,
    }
}

/// Composes `robots` and `obstacles` of the task at `task` (whose folder is `dir`).
pub fn compose(
    task: &Path,
    dir: &Path,
    robots: &[RobotSpec],
    obstacles: &[ObstacleSpec],
    packages: &PackageIndex,
    cli_xacro_args: &[(String, String)],
) -> Result<Composed> {
    let mut composer = Composer {
        task,
        dir,
        out: String::new(),
        world_is_a_robots: false,
        names: Vec::new(),
        files: Vec::new(),
        srdfs: Vec::new(),
    };
    for (i, r) in robots.iter().enumerate() {
        composer.robot(i, r, packages, cli_xacro_args)?;
    }
    for (i, o) in obstacles.iter().enumerate() {
        composer.obstacle(i, o)?;
    }
    composer.finish()
}

/// The scene's URDF being written, and what it has claimed so far.
struct Composer<'a> {
    task: &'a Path,
    dir: &'a Path,
    out: String,
    /// A robot's own root link is `world`: the others join it.
    world_is_a_robots: bool,
    /// Every link name taken, with who took it.
    names: Vec<(String, String)>,
    files: Vec<PathBuf>,
    srdfs: Vec<PrefixedSrdf>,
}

impl Composer<'_> {
    /// Takes link `name` for `owner`, refused when another took it (`field` at fault).
    fn claim(&mut self, name: String, owner: String, field: String) -> Result<()> {
        if let Some((_, first)) = self.names.iter().find(|(n, _)| *n == name) {
            return Err(field_error(
                self.task,
                field,
                format!(
                    "`{name}` of {owner} is also a link of {first}: give the robots different \
                     prefixes, or the obstacle another name"
                ),
            ));
        }
        self.names.push((name, owner));
        Ok(())
    }

    /// Robot `i`: its links and joints, prefixed, and its root fixed to the world at its base.
    ///
    /// Long because it reads, checks and writes the robot in order (description expanded
    /// and parsed, links claimed, the one root found, the base joint, its SRDFs), each step
    /// short.
    fn robot(
        &mut self,
        i: usize,
        r: &RobotSpec,
        packages: &PackageIndex,
        cli_xacro_args: &[(String, String)],
    ) -> Result<()> {
        let field = |f: &str| format!("robot[{i}].{f}");
        let path = self.dir.join(&r.description);
        if !path.exists() {
            return Err(field_error(
                self.task,
                field("description"),
                format!("no such file `{}`", path.display()),
            ));
        }
        let args = super::xacro::merge_args(&r.xacro_args, cli_xacro_args);
        let text = if is_xacro(&path) {
            expand(&path, &args, packages)?
        } else {
            crate::files::read_text(&path)?
        };
        super::urdf_check::precheck(&text).map_err(|message| Error::Urdf {
            path: path.clone(),
            message,
        })?;
        let doc = Document::parse(&text).map_err(|e| Error::Urdf {
            path: path.clone(),
            message: format!("not well-formed XML: {e}"),
        })?;
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let prefix = &r.prefix;
        let root = doc.root_element();
        let children: Vec<&str> = root
            .children()
            .filter(|n| n.has_tag_name("joint"))
            .filter_map(|j| j.children().find(|c| c.has_tag_name("child")))
            .filter_map(|c| c.attribute("link"))
            .collect();
        let mut tops = Vec::new();
        for n in root.children().filter(Node::is_element) {
            match n.tag_name().name() {
                "link" => {
                    let name = n.attribute("name").unwrap_or_default();
                    self.claim(
                        format!("{prefix}{name}"),
                        format!("robot[{i}]"),
                        field("prefix"),
                    )?;
                    if !children.contains(&name) {
                        tops.push(name.to_string());
                    }
                    write_element(&mut self.out, n, prefix, &base);
                }
                "joint" => write_element(&mut self.out, n, prefix, &base),
                _ => {}
            }
        }
        let [top] = tops.as_slice() else {
            return Err(Error::Urdf {
                path: path.clone(),
                message: format!("expected exactly one root link, found {tops:?}"),
            });
        };
        check_pose(self.task, &field("base"), r.base.xyz, r.base.rpy)?;
        if format!("{prefix}{top}") == "world" {
            // The robot's own root is the world: the obstacles and other robots join it.
            if r.base.xyz != [0.0; 3] || r.base.rpy != [0.0; 3] {
                return Err(field_error(
                    self.task,
                    field("base"),
                    "the robot's root link is `world`, which cannot be moved: give a prefix".into(),
                ));
            }
            self.world_is_a_robots = true;
        } else {
            self.out += &format!(
                "<joint name=\"{root}__base\" type=\"fixed\"><parent link=\"world\"/><child \
             link=\"{root}\"/>{}</joint>\n",
                origin(r.base.xyz, r.base.rpy),
                root = escape(&format!("{prefix}{top}"))
            );
        }
        for (k, name) in r
            .srdf
            .as_ref()
            .map(OneOrMany::names)
            .unwrap_or_default()
            .into_iter()
            .enumerate()
        {
            self.srdfs.push(PrefixedSrdf {
                path: self.dir.join(name),
                field: format!("robot[{i}].srdf[{k}]"),
                prefix: prefix.clone(),
                xacro_args: args.clone(),
            });
        }
        self.files.push(path);
        Ok(())
    }

    /// Obstacle `i`: a link of its shape fixed to the world at its pose.
    fn obstacle(&mut self, i: usize, o: &ObstacleSpec) -> Result<()> {
        let field = |f: &str| format!("obstacle[{i}].{f}");
        self.claim(o.name.clone(), format!("obstacle[{i}]"), field("name"))?;
        check_pose(self.task, &field("pose"), o.xyz, o.rpy)?;
        let uses: &[&str] = match o.shape.as_str() {
            "box" => &["size"],
            "cylinder" | "capsule" => &["radius", "length"],
            "sphere" => &["radius"],
            "mesh" => &["file", "scale"],
            _ => &["size", "radius", "length", "file", "scale"],
        };
        let given = [
            ("size", o.size.is_some()),
            ("radius", o.radius.is_some()),
            ("length", o.length.is_some()),
            ("file", o.file.is_some()),
            ("scale", o.scale.is_some()),
        ];
        // A field the shape does not use was meant for another shape: the obstacle is not
        // the one the user described, and ignoring it would hide that.
        if let Some((unused, _)) = given.iter().find(|(f, set)| *set && !uses.contains(f)) {
            return Err(field_error(
                self.task,
                field(unused),
                format!(
                    "a {} does not use `{unused}` (it takes {}): remove it or change the shape",
                    o.shape,
                    uses.iter()
                        .map(|u| format!("`{u}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
        let size = |name: &str, v: Option<f64>| -> Result<f64> {
            let v = v.ok_or_else(|| {
                field_error(
                    self.task,
                    field(name),
                    format!("a {} needs `{name}`", o.shape),
                )
            })?;
            super::sane::check(v, super::sane::Quantity::Size)
                .map_err(|e| field_error(self.task, field(name), e))?;
            Ok(v)
        };
        let geometry = |g: String| format!("<collision><geometry>{g}</geometry></collision>");
        let collision = match o.shape.as_str() {
            "box" => {
                let s = o.size.ok_or_else(|| {
                    field_error(
                        self.task,
                        field("size"),
                        "a box needs `size = [x, y, z]`".into(),
                    )
                })?;
                for v in s {
                    size("size", Some(v))?;
                }
                geometry(format!("<box size=\"{} {} {}\"/>", s[0], s[1], s[2]))
            }
            "cylinder" => geometry(format!(
                "<cylinder radius=\"{}\" length=\"{}\"/>",
                size("radius", o.radius)?,
                size("length", o.length)?
            )),
            "sphere" => geometry(format!(
                "<sphere radius=\"{}\"/>",
                size("radius", o.radius)?
            )),
            // A capsule is exactly a cylinder and two spheres on its ends.
            "capsule" => {
                let (r, l) = (size("radius", o.radius)?, size("length", o.length)?);
                format!(
                    "{}<collision><origin xyz=\"0 0 {h}\"/><geometry><sphere radius=\"{r}\"/>\
                     </geometry></collision><collision><origin xyz=\"0 0 -{h}\"/><geometry>\
                     <sphere radius=\"{r}\"/></geometry></collision>",
                    geometry(format!("<cylinder radius=\"{r}\" length=\"{l}\"/>")),
                    h = l / 2.0
                )
            }
            "mesh" => {
                let file = o.file.as_ref().ok_or_else(|| {
                    field_error(self.task, field("file"), "a mesh needs `file`".into())
                })?;
                let path = if file.starts_with("package://") || file.starts_with("file://") {
                    file.clone()
                } else {
                    format!("file://{}", absolute(&self.dir.join(file)).display())
                };
                let scale = o.scale.unwrap_or([1.0; 3]);
                geometry(format!(
                    "<mesh filename=\"{}\" scale=\"{} {} {}\"/>",
                    escape(&path),
                    scale[0],
                    scale[1],
                    scale[2]
                ))
            }
            other => {
                return Err(field_error(
                    self.task,
                    field("shape"),
                    format!("`{other}` is not box, cylinder, sphere, capsule or mesh"),
                ))
            }
        };
        self.out += &format!(
            "<link name=\"{n}\">{collision}</link>\n<joint name=\"{n}__pose\" type=\"fixed\">\
             <parent link=\"world\"/><child link=\"{n}\"/>{}</joint>\n",
            origin(o.xyz, o.rpy),
            n = escape(&o.name)
        );
        Ok(())
    }

    fn finish(mut self) -> Result<Composed> {
        if !self.world_is_a_robots {
            self.claim("world".into(), "the scene's root".into(), "obstacle".into())?;
            self.out.insert_str(0, "<link name=\"world\"/>\n");
        }
        self.out.insert_str(0, "<robot name=\"scene\">\n");
        self.out += "</robot>\n";
        Ok(Composed {
            urdf: self.out,
            files: self.files,
            srdfs: self.srdfs,
        })
    }
}

fn check_pose(task: &Path, field: &str, xyz: [f64; 3], rpy: [f64; 3]) -> Result<()> {
    use super::sane::{check, Quantity};
    for (v, q, what) in xyz
        .iter()
        .map(|v| (v, Quantity::Length, "xyz"))
        .chain(rpy.iter().map(|v| (v, Quantity::Angle, "rpy")))
    {
        check(*v, q).map_err(|e| field_error(task, format!("{field}.{what}"), e))?;
    }
    Ok(())
}

fn origin(xyz: [f64; 3], rpy: [f64; 3]) -> String {
    format!(
        "<origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>",
        xyz[0], xyz[1], xyz[2], rpy[0], rpy[1], rpy[2]
    )
}

fn absolute(p: &Path) -> PathBuf {
    std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf())
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Writes a `<link>` or `<joint>` with its names prefixed (link and joint names, a joint's
/// parent and child links, a mimic's leader) and relative mesh paths made absolute
/// (`file://`), so that the composed document does not depend on where each file was.
fn write_element(out: &mut String, n: Node, prefix: &str, base: &Path) {
    let tag = n.tag_name().name();
    *out += &format!("<{tag}");
    let parent_tag = n
        .parent_element()
        .map(|p| p.tag_name().name())
        .unwrap_or("");
    for a in n.attributes() {
        let value = match (tag, a.name()) {
            ("link" | "joint", "name") if matches!(parent_tag, "robot") => {
                format!("{prefix}{}", a.value())
            }
            ("parent" | "child", "link") | ("mimic", "joint") => format!("{prefix}{}", a.value()),
            ("mesh", "filename")
                if !a.value().starts_with("package://") && !a.value().starts_with("file://") =>
            {
                format!("file://{}", absolute(&base.join(a.value())).display())
            }
            _ => a.value().to_string(),
        };
        *out += &format!(" {}=\"{}\"", a.name(), escape(&value));
    }
    *out += ">";
    for c in n.children() {
        if c.is_element() {
            write_element(out, c, prefix, base);
        } else if let Some(t) = c.text() {
            *out += &escape(t);
        }
    }
    *out += &format!("</{tag}>");
    if matches!(tag, "link" | "joint") && parent_tag == "robot" {
        *out += "\n";
    }
}
