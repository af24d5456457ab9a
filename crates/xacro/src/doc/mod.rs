//! The xacro document: parsed into an owned tree with each element's file and line, then
//! expanded the way python xacro (ROS's reference, 2.x) does it, in order: properties (lazy
//! unless `lazy_eval="false"`, `scope="parent"|"global"`, block properties), macros (default,
//! forwarded `^` and block `*`/`**` parameters, dynamic scope), `if`/`unless`, `include`
//! (with `ns` and glob patterns), `arg`, `insert_block`, `element`, `attribute`, `call`, the
//! substitutions `$(find)`, `$(arg)`, `$(env)`, `$(optenv)`, `$(dirname)`, `$(cwd)`,
//! `$(eval)`, and `xacro.load_yaml` with ROS's unit tags (`!degrees`, ...).

mod include;
mod macros;
mod scope;
#[cfg(test)]
mod tests;
mod xml;

use macros::{MacroEntry, Macros};
use scope::{eval_text, is_identifier, is_xml_name, lookup_block, lookup_value, ArgHost};
use xml::{convert, write_element};

use crate::expr::{self, Host};
use crate::ops::dict_insert;
use crate::packages::PackageIndex;
use crate::value::{literal, parse_int, Element, Entry, Node, Table, Value};
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;

const XACRO_NS: &str = "http://www.ros.org/wiki/xacro";
/// Deeper than any description nests macros; python stops at its recursion limit.
const MAX_MACRO_DEPTH: usize = 200;
/// Includes nested deeper than this are a cycle.
const MAX_INCLUDE_DEPTH: usize = 64;
/// Elements an expansion may produce before it is refused as a runaway (a real arm's
/// description expands to a few thousand).
const MAX_ELEMENTS: usize = 2_000_000;
/// Elements and macro calls nested deeper than this in the expansion are refused before the
/// recursion that expands and writes them runs out of stack: 250 levels fit in the 2 MiB
/// of a spawned thread (a test holds it), python xacro stops at its recursion limit of
/// 1,000 frames, and real descriptions nest a few tens. Files are held to
/// [`crate::MAX_XML_NESTING`] before they are parsed.
const MAX_NESTING: usize = crate::MAX_XML_NESTING;
/// Macro calls an expansion may make: twenty levels of a macro calling the next twice make
/// a million calls without producing an element. Real descriptions make a few thousand.
const MAX_MACRO_CALLS: usize = 200_000;

/// A failure, at the element that caused it: the crate's error.
type Failure = crate::Error;

type Result<T> = std::result::Result<T, Failure>;

/// Expanded nodes, and the attributes `<xacro:attribute>` among them sets on their parent.
type Expanded = (Vec<Node>, Vec<(String, String)>);

/// Expands xacro files.
pub struct Processor<'a> {
    packages: &'a PackageIndex,
    args: HashMap<String, String>,
    /// The file being read (python's `filestack`): relative includes and `$(dirname)` use it.
    files: Vec<Rc<Path>>,
    /// The macros being expanded, innermost last, for error messages.
    macros: Vec<(String, Rc<Path>, u32)>,
    elements: usize,
    /// Elements being expanded, outermost first: the expansion's nesting.
    nesting: usize,
    macro_calls: usize,
    /// Messages from `xacro.warning`/`xacro.message` and from the expansion.
    pub warnings: Vec<String>,
    /// Namespace declarations (other than xacro's) of every file read, for the output root.
    namespaces: Vec<(String, String)>,
}

impl<'a> Processor<'a> {
    pub fn new(packages: &'a PackageIndex, args: &[(String, String)]) -> Processor<'a> {
        Processor {
            packages,
            args: args.iter().cloned().collect(),
            files: Vec::new(),
            macros: Vec::new(),
            elements: 0,
            nesting: 0,
            macro_calls: 0,
            warnings: Vec::new(),
            namespaces: Vec::new(),
        }
    }

    /// The expanded document of `path`, as XML text.
    pub fn run(&mut self, path: &Path) -> Result<String> {
        let root = self.parse(path, None)?;
        self.files.push(root.file.clone());
        let macros = Rc::new(Macros::default());
        let symbols = Table::new(None, false);
        let (root, _) = self.eval_element(&root, &macros, &symbols)?;
        let mut out = String::from("<?xml version=\"1.0\" ?>\n");
        out.push_str(&format!(
            "<!-- expanded by cspace xacro from {} -->\n",
            path.display().to_string().replace("--", "-")
        ));
        write_element(&root, &self.namespaces, 0, &mut out);
        // An expression can produce text XML cannot carry (a control character from a YAML
        // string, say): refused, not written as a document no parser reads.
        if let Some(c) = out.chars().find(|c| {
            (*c < ' ' && !matches!(c, '\t' | '\n' | '\r')) || matches!(c, '\u{FFFE}' | '\u{FFFF}')
        }) {
            return Err(self.failure(
                &root,
                format!(
                    "the expansion holds the character U+{:04X}, which XML cannot carry",
                    c as u32
                ),
            ));
        }
        Ok(out)
    }

    fn failure(&self, element: &Element, message: impl Into<String>) -> Failure {
        let mut message = message.into();
        for (name, file, line) in self.macros.iter().rev() {
            message.push_str(&format!(
                "\n  in macro `{name}` ({}:{line})",
                file.display()
            ));
        }
        Failure {
            file: element.file.to_path_buf(),
            line: element.line,
            message,
        }
    }

    fn parse(&mut self, path: &Path, at: Option<&Element>) -> Result<Element> {
        let fail = |message: String| match at {
            Some(e) => Failure {
                file: e.file.to_path_buf(),
                line: e.line,
                message,
            },
            None => Failure {
                file: path.to_path_buf(),
                line: 0,
                message,
            },
        };
        let text = crate::read_text(path).map_err(fail)?;
        crate::check_xml_nesting(&text).map_err(|e| Failure {
            file: path.to_path_buf(),
            line: e.line,
            message: format!("elements nest deeper than {}", crate::MAX_XML_NESTING),
        })?;
        let document = roxmltree::Document::parse_with_options(
            &text,
            roxmltree::ParsingOptions {
                allow_dtd: true,
                ..Default::default()
            },
        )
        .map_err(|e| Failure {
            file: path.to_path_buf(),
            line: e.pos().row,
            message: format!("not well-formed XML: {e}"),
        })?;
        let file: Rc<Path> = Rc::from(path);
        for ns in document.root_element().namespaces() {
            if ns.uri() != XACRO_NS {
                if let Some(prefix) = ns.name() {
                    let declaration = (format!("xmlns:{prefix}"), ns.uri().to_string());
                    if !self.namespaces.contains(&declaration) {
                        self.namespaces.push(declaration);
                    }
                }
            }
        }
        Ok(convert(&document, document.root_element(), &file))
    }

    fn eval_text(&mut self, text: &str, symbols: &Rc<Table>, at: &Element) -> Result<Value> {
        eval_text(self, text, symbols).map_err(|m| self.failure(at, m))
    }

    fn text(&mut self, text: &str, symbols: &Rc<Table>, at: &Element) -> Result<String> {
        let text = self.eval_text(text, symbols, at)?.to_text();
        crate::value::check_text(&text).map_err(|m| self.failure(at, m))?;
        Ok(text)
    }

    /// An element whose attributes and children are expanded; also the attributes that
    /// `<xacro:attribute>` children add to it.
    fn eval_element(
        &mut self,
        element: &Element,
        macros: &Rc<Macros>,
        symbols: &Rc<Table>,
    ) -> Result<(Element, Vec<(String, String)>)> {
        self.elements += 1;
        if self.elements > MAX_ELEMENTS {
            return Err(self.failure(element, format!("the expansion exceeds {MAX_ELEMENTS} elements; is a macro recursing without end?")));
        }
        if self.nesting >= MAX_NESTING {
            return Err(self.failure(
                element,
                format!("the expansion nests elements and macro calls deeper than {MAX_NESTING}"),
            ));
        }
        let mut attrs = Vec::new();
        for (name, value) in &element.attrs {
            if !name.starts_with("xacro:") {
                attrs.push((name.clone(), self.text(value, symbols, element)?));
            }
        }
        self.nesting += 1;
        let expanded = self.eval_nodes(&element.children, macros, symbols);
        self.nesting -= 1;
        let (children, added) = expanded?;
        for (name, value) in added {
            match attrs.iter_mut().find(|(k, _)| *k == name) {
                Some(slot) => slot.1 = value,
                None => attrs.push((name, value)),
            }
        }
        Ok((
            Element {
                name: element.name.clone(),
                attrs,
                children,
                file: element.file.clone(),
                line: element.line,
            },
            Vec::new(),
        ))
    }

    fn eval_nodes(
        &mut self,
        nodes: &[Node],
        macros: &Rc<Macros>,
        symbols: &Rc<Table>,
    ) -> Result<Expanded> {
        let mut out = Vec::new();
        let mut attrs = Vec::new();
        let mut eval_comments = false;
        for node in nodes {
            match node {
                Node::Text(t) => {
                    let at = self.placeholder(nodes);
                    let text = self.text(t, symbols, &at)?;
                    if !text.trim().is_empty() {
                        eval_comments = false;
                    }
                    out.push(Node::Text(text));
                }
                Node::Comment(c) => {
                    if c.contains("xacro:eval-comments") {
                        eval_comments = !c.contains("xacro:eval-comments:off");
                    } else if eval_comments {
                        let at = self.placeholder(nodes);
                        out.push(Node::Comment(self.text(c, symbols, &at)?));
                    } else {
                        out.push(node.clone());
                    }
                }
                Node::Element(e) => {
                    eval_comments = false;
                    self.eval_xacro(e, macros, symbols, &mut out, &mut attrs)?;
                }
            }
        }
        Ok((out, attrs))
    }

    /// Where a text or comment node sits, for errors: the first element beside it, or the
    /// file being read.
    fn placeholder(&self, siblings: &[Node]) -> Element {
        siblings
            .iter()
            .find_map(|n| match n {
                Node::Element(e) => Some(Element {
                    name: String::new(),
                    attrs: Vec::new(),
                    children: Vec::new(),
                    file: e.file.clone(),
                    line: e.line,
                }),
                _ => None,
            })
            .unwrap_or_else(|| Element {
                name: String::new(),
                attrs: Vec::new(),
                children: Vec::new(),
                file: self
                    .files
                    .last()
                    .cloned()
                    .unwrap_or_else(|| Rc::from(Path::new("?"))),
                line: 0,
            })
    }

    fn required<'e>(&self, e: &'e Element, name: &str) -> Result<&'e str> {
        e.attr(name)
            .ok_or_else(|| self.failure(e, format!("<{}> needs the attribute `{name}`", e.name)))
    }

    fn boolean(&self, value: &Value, condition: &str, at: &Element) -> Result<bool> {
        let parsed = match value {
            Value::Str(s) => match s.as_ref() {
                "true" | "True" => Some(true),
                "false" | "False" => Some(false),
                other => parse_int(other).map(|i| i != 0),
            },
            other => Some(other.truthy()),
        };
        parsed.ok_or_else(|| {
            self.failure(at, format!("xacro conditional \"{condition}\" evaluated to \"{}\", which is not a boolean expression", value.to_text()))
        })
    }

    fn eval_xacro(
        &mut self,
        e: &Rc<Element>,
        macros: &Rc<Macros>,
        symbols: &Rc<Table>,
        out: &mut Vec<Node>,
        attrs: &mut Vec<(String, String)>,
    ) -> Result<()> {
        let Some(directive) = e.name.strip_prefix("xacro:") else {
            let (element, _) = self.eval_element(e, macros, symbols)?;
            out.push(Node::Element(Rc::new(element)));
            return Ok(());
        };
        match directive {
            "insert_block" => {
                let name = self.required(e, "name")?;
                let (block, content_only) = match (
                    lookup_block(symbols, &format!("**{name}")),
                    lookup_block(symbols, &format!("*{name}")),
                ) {
                    (Some(b), _) => (b, true),
                    (None, Some(b)) => (b, false),
                    (None, None) => {
                        return Err(self.failure(e, format!("undefined block \"{name}\"")))
                    }
                };
                let (evaluated, _) = self.eval_element(&block, macros, symbols)?;
                if content_only {
                    out.extend(evaluated.children);
                } else {
                    out.push(Node::Element(Rc::new(evaluated)));
                }
            }
            "include" => self.include(e, macros, symbols, out, attrs)?,
            "property" => self.property(e, symbols)?,
            "macro" => self.define_macro(e, macros)?,
            "arg" => {
                let name = self.required(e, "name")?.to_string();
                if !self.args.contains_key(&name) {
                    let default = self.required(e, "default")?.to_string();
                    let value = self.text(&default, symbols, e)?;
                    self.args.insert(name, value);
                }
            }
            "element" => {
                let name = self.text(self.required(e, "xacro:name")?, symbols, e)?;
                if !is_xml_name(&name) {
                    return Err(self.failure(
                        e,
                        format!("xacro:element: \"{name}\" is not an XML element name"),
                    ));
                }
                let mut renamed = (**e).clone();
                renamed.name = name;
                renamed.attrs.retain(|(k, _)| k != "xacro:name");
                self.eval_xacro(&Rc::new(renamed), macros, symbols, out, attrs)?;
            }
            "attribute" => {
                let name = self.text(self.required(e, "name")?, symbols, e)?;
                let value = self.text(self.required(e, "value")?, symbols, e)?;
                if !is_xml_name(&name) {
                    return Err(self.failure(
                        e,
                        format!("xacro:attribute: \"{name}\" is not an XML attribute name"),
                    ));
                }
                attrs.push((name, value));
            }
            "if" | "unless" => {
                let condition = self.required(e, "value")?;
                let value = self.eval_text(condition, symbols, e)?;
                let keep = self.boolean(&value, condition, e)? == (directive == "if");
                if keep {
                    let (children, added) = self.eval_nodes(&e.children, macros, symbols)?;
                    out.extend(children);
                    attrs.extend(added);
                }
            }
            _ => self.call(e, directive, macros, symbols, out, attrs)?,
        }
        Ok(())
    }
}
