//! xacro, the macro language of ROS robot descriptions, expanded as ROS's own processor
//! (python xacro 2.x) expands it: properties, macros with block and forwarded parameters,
//! conditionals, includes with namespaces, arguments, `$(find)` and the other
//! substitutions, `xacro.load_yaml` with ROS's unit tags, and the Python subset that real
//! descriptions write in `${}` (list comprehensions, methods, slicing, `%` and `format`).
//!
//! The `xacro-rs` crate was measured first on the descriptions in cspace's `../shared/robots`:
//! it expands ur_description's UR5 and UR10 but stops on franka_description
//! (`xyz.split(' ')[1]`, a method call then an index) and on panda_moveit_config (list
//! comprehensions over `python.range`, `others.pop(0)` on a list a recursive macro forwards
//! with `^`), so this crate was written. Errors name the file and line of the element at
//! fault and the macros being expanded.
//!
//! ```no_run
//! use xacro::{expand, PackageIndex};
//! let packages = PackageIndex::new(&["/opt/ros/humble/share".into()]);
//! let urdf = expand("ur5.urdf.xacro".as_ref(), &[("name".into(), "ur5".into())], &packages)?;
//! # Ok::<(), xacro::Error>(())
//! ```
//!
//! Modules, each using only those before it: `value` (the Python-like values, the XML tree
//! and the property tables) → `format` and `ops` (string formatting, operators) →
//! `builtins` (Python's functions and methods) → `expr` (`${}` expressions) → `doc` (the
//! document's expansion). `packages` finds ROS packages on the file system.

mod builtins;
mod doc;
mod expr;
mod format;
mod nesting;
mod ops;
pub mod packages;
mod value;
pub mod yaml;

pub use nesting::{check_xml_nesting, TooDeep, MAX_XML_NESTING};
pub use packages::PackageIndex;
use std::path::{Path, PathBuf};

/// Why an expansion failed, at the element that caused it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Error {
    /// The file holding the element at fault (an included file, perhaps).
    pub file: PathBuf,
    /// Its line, from 1 (0 when the file itself could not be read).
    pub line: u32,
    /// What is wrong, with the macros being expanded.
    pub message: String,
}

impl std::fmt::Display for Error {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}: {}", self.file.display(), self.line, self.message)
    }
}

impl std::error::Error for Error {}

/// Whether `path` names a xacro file (`.xacro`, as in `ur5.xacro` or `panda.urdf.xacro`).
pub fn is_xacro(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("xacro"))
}

/// The URDF (or SRDF) text that `path` expands to with `args` (`name:=value` pairs), and the
/// messages the expansion printed (`xacro.warning`, includes that matched nothing).
pub fn expand_with_messages(
    path: &Path,
    args: &[(String, String)],
    packages: &PackageIndex,
) -> Result<(String, Vec<String>), Error> {
    let mut processor = doc::Processor::new(packages, args);
    let text = processor.run(path)?;
    Ok((text, processor.warnings))
}

/// The URDF (or SRDF) text that `path` expands to with `args` (`name:=value` pairs).
pub fn expand(
    path: &Path,
    args: &[(String, String)],
    packages: &PackageIndex,
) -> Result<String, Error> {
    expand_with_messages(path, args, packages).map(|(text, _)| text)
}

/// Evaluates `source` as a `${...}` expression with the names `xyz` (a string), `others` (a
/// list) and `d` (a dict) defined, and gives its value's `repr`: the fuzz target of the
/// evaluator and its resource bounds. Not part of the API.
#[doc(hidden)]
pub fn fuzz_expression(source: &str) -> Result<String, String> {
    struct Names;
    impl expr::Host for Names {
        fn lookup(&mut self, name: &str) -> Result<Option<value::Value>, String> {
            use value::Value;
            Ok(match name {
                "xyz" => Some(Value::str("-0.075 0 0.06")),
                "others" => Some(Value::list(vec![Value::Int(1), Value::Float(2.5)])),
                "d" => Some(Value::dict(vec![(Value::str("a"), Value::Int(1))])),
                _ => None,
            })
        }
        fn xacro_call(&mut self, name: &str, _: Vec<value::Value>) -> Result<value::Value, String> {
            Err(format!("xacro.{name} is not available here"))
        }
    }
    expr::eval(source, &mut Names).map(|v| v.repr())
}

/// The largest file read (1 GiB): a description is kilobytes, and a path to a device or a
/// huge file must not exhaust memory.
const MAX_FILE_BYTES: u64 = 1 << 30;

/// A file's text, refused when it is not a regular file of at most [`MAX_FILE_BYTES`] or not
/// UTF-8.
fn read_text(path: &Path) -> Result<String, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if !meta.is_file() {
        return Err(format!("{}: not a regular file", path.display()));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(format!(
            "{}: {} bytes, more than the {MAX_FILE_BYTES} read",
            path.display(),
            meta.len()
        ));
    }
    std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn workspace(files: &[(&str, &str)]) -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        for (name, text) in files {
            let path = dir.path().join(name);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, text).unwrap();
        }
        dir
    }

    /// The elements of an expansion, one per line, without the header and indentation.
    fn expand_lines(dir: &Path, file: &str, args: &[(&str, &str)]) -> Vec<String> {
        let packages = PackageIndex::new(&[dir.to_path_buf()]);
        let args: Vec<(String, String)> = args
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect();
        let text = expand(&dir.join(file), &args, &packages).unwrap();
        text.lines().skip(2).map(|l| l.trim().to_string()).collect()
    }

    const NS: &str = "xmlns:xacro=\"http://www.ros.org/wiki/xacro\"";

    /// `text` as `r.xacro` beside `yaml` as `b.yaml`, expanded on a thread of 2 MiB of stack
    /// (a spawned thread's, where the Python package's calls used to run); a panic fails.
    fn expand_on_a_small_stack(text: &str, yaml: &str) -> Result<String, Error> {
        let dir = workspace(&[("r.xacro", text), ("b.yaml", yaml)]);
        let path = dir.path().join("r.xacro");
        std::thread::Builder::new()
            .stack_size(2 << 20)
            .spawn(move || expand(&path, &[], &PackageIndex::new(&[])))
            .unwrap()
            .join()
            .expect("no panic")
    }

    /// Every runaway found by hand and by fuzzing is an error naming the file and line, not a
    /// hang, a memory runaway, a panic or a stack overflow, and the limits hold on a thread of
    /// 2 MiB of stack (where the Python package's calls run).
    #[test]
    fn runaway_documents_and_expressions_are_refused_with_file_and_line() {
        let doc =
            |body: &str| format!("<robot name=\"r\" {NS}>\n{body}\n<link name=\"l\"/></robot>\n");
        let property = |expr: &str| {
            doc(&format!(
                "<xacro:property name=\"p\" value=\"${{{expr}}}\"/><link name=\"${{len(str(p))}}\"/>"
            ))
        };
        let doubled = doc(&format!(
            "<xacro:property name=\"p0\" value=\"ab\"/>{}<link name=\"${{p40}}\"/>",
            (0..40)
                .map(|i| format!(
                    "<xacro:property name=\"p{}\" value=\"${{p{i}+p{i}}}\"/>",
                    i + 1
                ))
                .collect::<String>()
        ));
        let calls = doc(&format!(
            "<xacro:macro name=\"m0\"><link name=\"x\"/></xacro:macro>{}<xacro:m20/>",
            (0..20)
                .map(|i| format!(
                    "<xacro:macro name=\"m{}\"><xacro:m{i}/><xacro:m{i}/></xacro:macro>",
                    i + 1
                ))
                .collect::<String>()
        ));
        let mut bomb = String::from("a: &a [x, x, x, x, x, x, x, x, x, x]\n");
        for (prev, name) in "abcdefgh".chars().zip("bcdefghi".chars()) {
            bomb += &format!(
                "{name}: &{name} [{}]\n",
                vec![format!("*{prev}"); 10].join(", ")
            );
        }
        let cases: Vec<(String, &str)> = vec![
            (property("'a'*(10**10)"), "would be longer than the 4194304"),
            (property("[0]*(10**10)"), "would be longer than the 1048576"),
            (property("'ab'*(2**62)"), "would be longer than the 4194304"),
            (property("len(str([[0]*(2**20)]*(2**20)))"), "longer than the 4194304 a value may hold"),
            (property("len([]*(2**61)) + 'x'"), "unsupported operand"),
            (
                doc("<xacro:property name=\"p\" value=\"${[[0]*(2**20)]*(2**20)}\"/><link name=\"${p}\"/>"),
                "longer than the 4194304 bytes a value may hold",
            ),
            (property("[0 for x in range(10**6) for y in range(10**6) if 0]"), "more than 10000000 steps"),
            (property("[0 for x in range(1000) for y in range(2000)]"), "more than the 1048576 items"),
            (property("range(-9223372036854775807 - 1, 9223372036854775807)"), "longer than the 1048576"),
            (property(&format!("{}1{}", "(".repeat(101), ")".repeat(101))), "nests deeper than 100"),
            (property(&format!("{}1{}", "(".repeat(100_000), ")".repeat(100_000))), "more than the 1000 read"),
            (property(&format!("{}1", "-".repeat(150))), "nests deeper than 100"),
            (property(&vec!["1"; 600].join("+")), "more than the 1000 read"),
            (doubled, "would be longer than the 4194304"),
            (calls, "more than 200000 macro calls"),
            (
                doc(&format!(
                    "<xacro:macro name=\"m\">{}<xacro:m/>{}</xacro:macro><xacro:m/>",
                    "<a>".repeat(10),
                    "</a>".repeat(10)
                )),
                "deeper than 250",
            ),
            (doc(&format!("{}{}", "<a>".repeat(200_000), "</a>".repeat(200_000))), "nest deeper than 250"),
            (
                doc("<xacro:property name=\"y\" value=\"${xacro.load_yaml('b.yaml')}\"/><link name=\"${len(str(y))}\"/>"),
                "more than 1000000 nodes",
            ),
        ];
        for (k, (text, says)) in cases.into_iter().enumerate() {
            let err = expand_on_a_small_stack(&text, &bomb).expect_err(says);
            assert!(err.message.contains(says), "case {k}: {err}");
            assert!(
                err.file.ends_with("r.xacro") && err.line > 0,
                "case {k}: {err:?}"
            );
        }
        // Within the limits the same shapes expand: a chain of 400 terms, 99 parentheses.
        let fine = property(&format!(
            "{} + {}1{}",
            vec!["1"; 400].join("+"),
            "(".repeat(99),
            ")".repeat(99)
        ));
        let text = expand_on_a_small_stack(&fine, "").unwrap();
        assert!(text.contains("<link name=\"3\"/>"), "{text}");
        // 248 elements under the root, the deepest nesting a file may have, expanded inside a
        // macro called through two others.
        let nested = doc(&format!(
            "<xacro:macro name=\"m\">{}{}</xacro:macro><xacro:macro name=\"n\"><xacro:m/></xacro:macro><xacro:n/>",
            "<a>".repeat(245),
            "</a>".repeat(245)
        ));
        let text = expand_on_a_small_stack(&nested, "").unwrap();
        assert_eq!(text.matches("<a>").count(), 244);
    }

    #[test]
    fn macros_blocks_scopes_and_namespaces_expand_as_python_xacro_does() {
        let main = format!(
            r#"<robot name="r" {NS}>
  <xacro:arg name="side" default="left"/>
  <xacro:property name="width" value="0.5"/>
  <xacro:property name="half" value="${{width / 2}}"/>
  <xacro:property name="shape"><box size="1 2 3"/></xacro:property>
  <xacro:include filename="$(find lib)/parts.xacro" ns="parts"/>
  <xacro:macro name="wheel" params="name r:=0.1 *origin **extra">
    <link name="${{name}}_wheel">
      <xacro:insert_block name="origin"/>
      <xacro:insert_block name="extra"/>
      <xacro:property name="seen" value="${{name}}" scope="parent"/>
    </link>
  </xacro:macro>
  <xacro:wheel name="$(arg side)">
    <origin xyz="0 ${{half}} 0"/>
    <extra><inertial/><visual/></extra>
  </xacro:wheel>
  <link name="after_${{seen}}"><xacro:insert_block name="shape"/></link>
  <xacro:parts.post h="${{[i * 2 for i in python.range(3)][-1]}}"/>
  <xacro:call macro="wheel" name="b" r="0.2"><origin/><e/></xacro:call>
  <xacro:element xacro:name="joint" name="j"><xacro:attribute name="type" value="fixed"/></xacro:element>
  <xacro:if value="${{parts.tall > 1 and 'r' in '$(arg side)'}}"><link name="tall"/></xacro:if>
  <xacro:unless value="false"><link name="kept"/></xacro:unless>
  <link name="$${{literal}}"/>
</robot>"#
        );
        let parts = format!(
            r#"<robot {NS}>
  <xacro:property name="tall" value="3"/>
  <xacro:macro name="post" params="h"><link name="post_${{h}}_${{tall}}"/></xacro:macro>
</robot>"#
        );
        let dir = workspace(&[
            ("main.xacro", &main),
            ("lib/package.xml", "<package><name>lib</name></package>"),
            ("lib/parts.xacro", &parts),
        ]);
        assert_eq!(
            expand_lines(dir.path(), "main.xacro", &[("side", "right_side")]),
            [
                "<robot name=\"r\">",
                "<link name=\"right_side_wheel\">",
                "<origin xyz=\"0 0.25 0\"/>",
                "<inertial/>",
                "<visual/>",
                "</link>",
                "<link name=\"after_right_side\">",
                "<box size=\"1 2 3\"/>",
                "</link>",
                "<link name=\"post_4_3\"/>",
                "<link name=\"b_wheel\">",
                "<origin/>",
                "</link>",
                "<joint name=\"j\" type=\"fixed\"/>",
                "<link name=\"tall\"/>",
                "<link name=\"kept\"/>",
                "<link name=\"${literal}\"/>",
                "</robot>",
            ]
        );
    }

    #[test]
    fn forwarded_lists_are_shared_and_yaml_units_convert() {
        // panda_moveit_config's recursion: `others.pop(0)` on the list forwarded with `^`.
        let main = format!(
            r#"<robot {NS}>
  <xacro:macro name="each" params="link:=^ others:=^">
    <xacro:if value="${{others}}">
      <xacro:property name="other" value="${{others.pop(0)}}"/>
      <pair a="${{link}}" b="${{other}}"/>
      <xacro:each/>
    </xacro:if>
  </xacro:macro>
  <xacro:macro name="all" params="link others">
    <xacro:each/>
  </xacro:macro>
  <xacro:property name="fmt" value="l{{}}"/>
  <xacro:all link="l0" others="${{[fmt.format(i) for i in [1, 2, 3]]}}"/>
  <xacro:property name="limits" value="${{xacro.load_yaml('limits.yaml')}}" lazy_eval="false"/>
  <limit upper="${{limits.j1.max}}" lower="${{limits['j1']['min']}}" n="${{len(limits)}}"/>
</robot>"#
        );
        let dir = workspace(&[
            ("main.xacro", &main),
            ("limits.yaml", "j1:\n  max: !degrees 180\n  min: -1.5\n"),
        ]);
        assert_eq!(
            expand_lines(dir.path(), "main.xacro", &[]),
            [
                "<robot>",
                "<pair a=\"l0\" b=\"l1\"/>",
                "<pair a=\"l0\" b=\"l2\"/>",
                "<pair a=\"l0\" b=\"l3\"/>",
                "<limit upper=\"3.141592653589793\" lower=\"-1.5\" n=\"1\"/>",
                "</robot>",
            ]
        );
    }

    #[test]
    fn an_error_in_an_included_macro_names_its_file_line_and_macro() {
        let dir = workspace(&[
            (
                "main.xacro",
                &format!("<robot {NS}>\n<xacro:include filename=\"inc/m.xacro\"/>\n<xacro:m/>\n</robot>"),
            ),
            (
                "inc/m.xacro",
                &format!("<robot {NS}>\n<xacro:macro name=\"m\" params=\"\">\n\n<link name=\"${{1 +}}\"/>\n</xacro:macro>\n</robot>"),
            ),
        ]);
        let packages = PackageIndex::new(&[]);
        let err = expand(&dir.path().join("main.xacro"), &[], &packages).unwrap_err();
        let Error {
            file,
            line,
            message,
        } = &err;
        assert_eq!(file, &dir.path().join("inc/m.xacro"));
        assert_eq!(*line, 4);
        assert!(
            message.contains("the expression ends where a value was expected"),
            "{message}"
        );
        assert!(
            message.contains("in macro `m`") && message.contains("m.xacro:2"),
            "{message}"
        );
    }
}
