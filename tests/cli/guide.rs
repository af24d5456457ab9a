//! The user guide in `docs/src` cannot rot: its runnable shell blocks run, its links and
//! pictures resolve, the task-file reference lists exactly the keys the parser takes, and the
//! CLI reference is the help of every command.
//!
//! A block runs when its info string is `sh,run` (`sh,run,shared` when it needs
//! `../shared`, skipped with a message when that is absent). The blocks of one page run in
//! order in one fresh directory, as a reader types them, with this build's `cspace` first
//! on `PATH` and `SHARED` naming `../shared`.

use crate::fixture::cspace;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

fn guide() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/src")
}

/// Every page of the guide, in a stable order.
fn pages() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for path in entries {
            if path.is_dir() {
                walk(&path, out);
            } else if path.extension().is_some_and(|e| e == "md") {
                out.push(path);
            }
        }
    }
    let mut out = Vec::new();
    walk(&guide(), &mut out);
    out
}

/// The fenced blocks of `text`: (info string, body).
fn blocks(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut open: Option<(String, String)> = None;
    for line in text.lines() {
        match (&mut open, line.strip_prefix("```")) {
            (None, Some(info)) => open = Some((info.trim().to_string(), String::new())),
            (Some(_), Some(_)) => out.push(open.take().unwrap()),
            (Some((_, body)), None) => {
                body.push_str(line);
                body.push('\n');
            }
            (None, None) => {}
        }
    }
    out
}

/// Text outside fenced blocks and inline code, where links are links.
fn prose(text: &str) -> String {
    let mut out = String::new();
    let mut fenced = false;
    for line in text.lines() {
        if line.starts_with("```") {
            fenced = !fenced;
        } else if !fenced {
            let mut inline = false;
            for part in line.split('`') {
                if !inline {
                    out.push_str(part);
                }
                inline = !inline;
            }
            out.push('\n');
        }
    }
    out
}

fn shared() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared");
    dir.join("robots")
        .is_dir()
        .then(|| dir.canonicalize().unwrap())
}

#[test]
fn every_runnable_block_of_the_guide_runs() {
    let bin = PathBuf::from(env!("CARGO_BIN_EXE_cspace"));
    let path = format!(
        "{}:{}",
        bin.parent().unwrap().display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut ran = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let runnable: Vec<(String, String)> = blocks(&text)
            .into_iter()
            .filter(|(info, _)| info.starts_with("sh,run"))
            .collect();
        if runnable.is_empty() {
            continue;
        }
        let shared = shared();
        let dir = tempfile::tempdir().unwrap();
        for (k, (info, body)) in runnable.iter().enumerate() {
            // A block that needs ../shared is skipped without it; the page's others still
            // run (they do not build on it: a test would fail here if one did).
            if info.contains("shared") && shared.is_none() {
                eprintln!(
                    "skipping {} block {}: it needs ../shared, which this clone does not have",
                    page.display(),
                    k + 1
                );
                continue;
            }
            let out = Command::new("bash")
                .args(["-euo", "pipefail", "-c", body])
                .current_dir(dir.path())
                .env("PATH", &path)
                .env("SHARED", shared.clone().unwrap_or_default())
                .env_remove("ROS_PACKAGE_PATH")
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{} block {}:\n{body}\nstdout:\n{}\nstderr:\n{}",
                page.display(),
                k + 1,
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            );
            ran += 1;
        }
    }
    assert!(ran >= 10, "only {ran} runnable blocks in the guide");
}

/// The anchor mdBook gives a heading: lower case, spaces to dashes, punctuation dropped.
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(text: &str) -> BTreeSet<String> {
    prose(text)
        .lines()
        .filter_map(|l| {
            l.trim_start_matches('#')
                .strip_prefix(' ')
                .filter(|_| l.starts_with('#'))
        })
        .map(anchor)
        .collect()
}

#[test]
fn the_guide_s_links_and_pictures_resolve() {
    let mut checked = 0;
    for page in pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        for target in link_targets(&prose(&text)) {
            if target.starts_with("http") || target.starts_with("mailto:") {
                continue;
            }
            let (file, fragment) = match target.split_once('#') {
                Some((f, a)) => (f.to_string(), Some(a.to_string())),
                None => (target.clone(), None),
            };
            let resolved = if file.is_empty() {
                page.clone()
            } else {
                page.parent().unwrap().join(&file)
            };
            assert!(
                resolved.is_file(),
                "{}: the link {target} leads nowhere",
                page.display()
            );
            assert!(
                resolved.starts_with(guide())
                    || resolved
                        .canonicalize()
                        .unwrap()
                        .starts_with(guide().canonicalize().unwrap()),
                "{}: {target} is outside the book, which mdBook does not copy",
                page.display()
            );
            if let Some(fragment) = fragment {
                let there = std::fs::read_to_string(&resolved).unwrap();
                assert!(
                    anchors(&there).contains(&fragment),
                    "{}: no heading for #{fragment} in {}",
                    page.display(),
                    resolved.display()
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 20, "only {checked} links");
    // The README's links into the guide.
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    for target in link_targets(&prose(&readme)) {
        let file = target.split('#').next().unwrap();
        assert!(
            target.starts_with("http") || root.join(file).is_file(),
            "README.md: the link {target} leads nowhere"
        );
    }
    // Every page is in the summary, so that none is built unreachable.
    let summary = std::fs::read_to_string(guide().join("SUMMARY.md")).unwrap();
    for page in pages() {
        let name = page
            .strip_prefix(guide())
            .unwrap()
            .to_str()
            .unwrap()
            .to_string();
        assert!(
            name == "SUMMARY.md" || summary.contains(&format!("({name})")),
            "{name} is not in SUMMARY.md"
        );
    }
}

/// The targets of the markdown links and images in `text`: `[..](target)`.
fn link_targets(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(at) = rest.find("](") {
        rest = &rest[at + 2..];
        if let Some(end) = rest.find(')') {
            out.push(rest[..end].trim().to_string());
            rest = &rest[end..];
        }
    }
    out
}

/// The keys the parser names when refusing an unknown one: the backticked names after
/// "expected" or "takes", on that line (a line after it may name the table: "in `base`").
fn keys_refused_with(command: &str, task: &Path) -> BTreeSet<String> {
    let out = cspace().arg(command).arg(task).output().unwrap();
    let said = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(!out.status.success(), "{said}");
    let at = said
        .find("expected")
        .or_else(|| said.find("takes"))
        .unwrap_or_else(|| panic!("{said}"));
    let line = said[at..].lines().next().unwrap_or_default();
    line.split('`')
        .skip(1)
        .step_by(2)
        .map(str::to_string)
        .collect()
}

/// The keys the reference lists under `## heading`: the first column of its tables.
fn keys_listed(reference: &str, heading: &str) -> BTreeSet<String> {
    let start = reference
        .find(&format!("\n## {heading}\n"))
        .unwrap_or_else(|| panic!("no section {heading}"));
    let section = &reference[start + heading.len() + 5..];
    let section = &section[..section.find("\n## ").unwrap_or(section.len())];
    section
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| l[3..].split('`').next().unwrap().to_string())
        .collect()
}

#[test]
fn the_task_file_reference_lists_every_key_the_parser_accepts() {
    let reference = std::fs::read_to_string(guide().join("reference/task-file.md")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let turret = dir.path().join("turret");
    let arms = dir.path().join("arms");
    for (name, out) in [("double-turret", &turret), ("coordination", &arms)] {
        let made = cspace()
            .args(["example", name, "--out"])
            .arg(out)
            .output()
            .unwrap();
        assert!(made.status.success());
    }
    let base = std::fs::read_to_string(turret.join("task.toml")).unwrap();
    let coordination = std::fs::read_to_string(arms.join("task.toml")).unwrap();
    let without_robot: String = base
        .lines()
        .filter(|l| !l.starts_with("robot ="))
        .collect::<Vec<_>>()
        .join("\n");
    let path_axis = coordination.replacen("path = \"a.csv\"", "path = \"a.csv\"\nzzz = 1", 1);
    let joint_axis = coordination.replacen(
        "[[axis]]\npath = \"a.csv\"",
        "[[axis]]\njoint = \"a_shoulder\"\nstart = 0\nend = 10\nzzz = 1",
        1,
    );
    // (the table, a task with an unknown key in it, its folder, the command that reads it)
    let probes: [(&str, String, &Path, &str); 9] = [
        ("Top level", format!("zzz = 1\n{base}"), &turret, "info"),
        (
            "[[axis]]",
            base.replacen("[[axis]]", "[[axis]]\nzzz = 1", 1),
            &turret, "info",
        ),
        ("[collision]", format!("{base}\n[collision]\nzzz = 1\n"), &turret, "info"),
        (
            "[[robot]]",
            format!("{without_robot}\n[[robot]]\ndescription = \"double_turret.urdf\"\nzzz = 1\n"),
            &turret, "info",
        ),
        (
            "base",
            format!("{without_robot}\n[[robot]]\ndescription = \"double_turret.urdf\"\nbase = {{ zzz = 1 }}\n"),
            &turret, "info",
        ),
        (
            "[[obstacle]]",
            format!("{base}\n[[obstacle]]\nname = \"b\"\nshape = \"box\"\nsize = [1, 1, 1]\nzzz = 1\n"),
            &turret, "info",
        ),
        (
            "[coordination]",
            coordination.replacen("[coordination]", "[coordination]\nzzz = 1", 1),
            &arms, "coordinate",
        ),
        ("[[axis]] of a coordination task", path_axis, &arms, "coordinate"),
        ("[[axis]] of a coordination task", joint_axis, &arms, "coordinate"),
    ];
    let mut coordination_axis = BTreeSet::new();
    for (heading, text, folder, command) in probes {
        let task = folder.join("probe.toml");
        std::fs::write(&task, text).unwrap();
        let accepted = keys_refused_with(command, &task);
        if heading == "[[axis]] of a coordination task" {
            coordination_axis.extend(accepted);
            continue;
        }
        assert_eq!(keys_listed(&reference, heading), accepted, "{heading}");
    }
    assert_eq!(
        keys_listed(&reference, "[[axis]] of a coordination task"),
        coordination_axis
    );
}

/// The commands a help text lists under "Commands:", but `help`.
fn commands_in(help: &str) -> Vec<String> {
    help.split("Commands:\n")
        .nth(1)
        .unwrap()
        .split("\n\n")
        .next()
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_string)
        .collect()
}

/// The help of `cspace` and of each command, as `docs/src/reference/cli.md` holds it.
fn cli_reference() -> String {
    let help = |args: &[&str]| -> String {
        let out = cspace().args(args).arg("--help").output().unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    let top = help(&[]);
    let mut page = String::from(
        "# The command line\n\nThe help of `cspace` and of each of its commands, as `cspace \
         COMMAND --help` prints it (generated: `UPDATE_GUIDE=1 cargo test --test cli \
         the_cli_reference` rewrites this page, and the test fails when it is stale).\n\n",
    );
    page.push_str(&format!("## cspace\n\n```text\n{top}```\n"));
    for command in commands_in(&top) {
        let this = help(&[&command]);
        page.push_str(&format!("\n## cspace {command}\n\n```text\n{this}```\n"));
        if this.contains("Commands:\n") {
            for sub in commands_in(&this) {
                page.push_str(&format!(
                    "\n### cspace {command} {sub}\n\n```text\n{}```\n",
                    help(&[&command, &sub])
                ));
            }
        }
    }
    page
}

#[test]
fn the_cli_reference_is_the_help_of_every_command() {
    let path = guide().join("reference/cli.md");
    let page = cli_reference();
    if std::env::var_os("UPDATE_GUIDE").is_some() {
        std::fs::write(&path, &page).unwrap();
    }
    assert!(
        std::fs::read_to_string(&path).unwrap_or_default() == page,
        "docs/src/reference/cli.md is stale: UPDATE_GUIDE=1 cargo test --test cli \
         the_cli_reference rewrites it"
    );
}
