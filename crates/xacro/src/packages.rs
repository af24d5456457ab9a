//! ROS packages, found as ROS finds them: every `package.xml` below the search roots, named
//! by its `<name>` (not by its folder's name). `package://NAME/rest` and xacro's
//! `$(find NAME)` resolve through this index.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Folder levels searched below each root: deep enough for `src/<group>/<repo>/<package>`
/// workspaces, shallow enough that pointing at `/` ends.
const MAX_DEPTH: usize = 8;

/// Packages by name, each the first found in root order (roots given first, then
/// `ROS_PACKAGE_PATH`), with the roots that were searched.
#[derive(Debug, Clone, Default)]
pub struct PackageIndex {
    /// Package name to its folder.
    pub packages: BTreeMap<String, PathBuf>,
    /// Where they were looked for.
    pub roots: Vec<PathBuf>,
}

impl PackageIndex {
    /// Indexes `roots` and then the folders of `ROS_PACKAGE_PATH`.
    pub fn new(roots: &[PathBuf]) -> PackageIndex {
        let mut all: Vec<PathBuf> = roots.to_vec();
        if let Some(v) = std::env::var_os("ROS_PACKAGE_PATH") {
            all.extend(std::env::split_paths(&v).filter(|p| !p.as_os_str().is_empty()));
        }
        let mut index = PackageIndex {
            packages: BTreeMap::new(),
            roots: all.clone(),
        };
        for root in &all {
            index.walk(root, 0);
        }
        index
    }

    fn walk(&mut self, dir: &Path, depth: usize) {
        if let Some(name) = package_name(&dir.join("package.xml")) {
            self.packages
                .entry(name)
                .or_insert_with(|| dir.to_path_buf());
        }
        if depth >= MAX_DEPTH {
            return;
        }
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        let mut subdirs: Vec<PathBuf> = entries
            .flatten()
            // Symbolic links are followed (workspaces link packages in); MAX_DEPTH ends a
            // loop of links.
            .filter(|e| e.path().is_dir())
            .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
            .map(|e| e.path())
            .collect();
        // Sorted, so that which of two packages of one name wins does not depend on the
        // order the file system lists folders in.
        subdirs.sort();
        for sub in subdirs {
            self.walk(&sub, depth + 1);
        }
    }

    /// The folder of package `name`: the one whose `package.xml` declares it, or else (for
    /// mesh folders without a `package.xml`) a root named `name`, or a folder `name` directly
    /// below a root.
    pub fn get(&self, name: &str) -> Option<PathBuf> {
        if let Some(dir) = self.packages.get(name) {
            return Some(dir.clone());
        }
        self.roots.iter().find_map(|root| {
            if root.file_name().and_then(|n| n.to_str()) == Some(name) && root.is_dir() {
                Some(root.clone())
            } else {
                let below = root.join(name);
                below.is_dir().then_some(below)
            }
        })
    }

    /// Where `name` was looked for, for an error message.
    pub fn describe_search(&self, name: &str) -> String {
        if self.roots.is_empty() {
            return format!(
                "no package path given to find `{name}` in: pass --package-path DIR or set \
                 ROS_PACKAGE_PATH"
            );
        }
        let found: Vec<&str> = self.packages.keys().map(String::as_str).collect();
        format!(
            "no package.xml named `{name}`, and no folder `{name}`, below {} (packages found: {})",
            self.roots
                .iter()
                .map(|r| r.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            if found.is_empty() {
                "none".to_string()
            } else {
                found.join(", ")
            }
        )
    }
}

/// The `<name>` of a `package.xml`, if the file is one.
fn package_name(path: &Path) -> Option<String> {
    if !path.is_file() {
        return None;
    }
    let text = crate::read_text(path).ok()?;
    crate::check_xml_nesting(&text).ok()?;
    let doc = roxmltree::Document::parse(&text).ok()?;
    let name = doc
        .root_element()
        .children()
        .find(|n| n.has_tag_name("name"))?
        .text()?
        .trim()
        .to_string();
    (!name.is_empty()).then_some(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packages_are_found_by_their_declared_name_at_any_depth() {
        let dir = tempfile::tempdir().unwrap();
        let deep = dir.path().join("src/group/repo-master");
        std::fs::create_dir_all(&deep).unwrap();
        std::fs::write(
            deep.join("package.xml"),
            "<package format=\"2\"><name> my_robot </name></package>",
        )
        .unwrap();
        std::fs::create_dir_all(dir.path().join("other")).unwrap();
        std::fs::write(dir.path().join("other/package.xml"), "not xml").unwrap();
        let index = PackageIndex::new(&[dir.path().to_path_buf()]);
        assert_eq!(index.get("my_robot"), Some(deep.clone()));
        assert_eq!(index.get("repo-master"), None);
        assert_eq!(index.get("other"), Some(dir.path().join("other")));
        let e = index.describe_search("nope");
        assert!(e.contains("packages found: my_robot"), "{e}");
    }
}
