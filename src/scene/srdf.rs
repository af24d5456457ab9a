//! SRDF files: only `<disable_collisions link1=".." link2=".."/>` is read.

use crate::{Error, Result};
use std::path::Path;

/// The link pairs an SRDF disables, in file order.
pub fn disabled_pairs(path: &Path) -> Result<Vec<[String; 2]>> {
    let text = crate::files::read_text(path)?;
    let doc = roxmltree::Document::parse(&text).map_err(|e| Error::Srdf {
        path: path.into(),
        message: format!("not well-formed XML: {e}"),
    })?;
    doc.descendants()
        .filter(|n| n.has_tag_name("disable_collisions"))
        .map(|n| {
            let attr = |name: &str| {
                n.attribute(name)
                    .map(str::to_owned)
                    .ok_or_else(|| Error::Srdf {
                        path: path.into(),
                        message: format!(
                            "line {}: <disable_collisions> without `{name}`",
                            doc.text_pos_at(n.range().start).row
                        ),
                    })
            };
            Ok([attr("link1")?, attr("link2")?])
        })
        .collect()
}
