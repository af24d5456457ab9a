//! The xacro document: parsed into an owned tree with each element's file and line, then
//! expanded the way python xacro (ROS's reference, 2.x) does it, in order: properties (lazy
//! unless `lazy_eval="false"`, `scope="parent"|"global"`, block properties), macros (default,
//! forwarded `^` and block `*`/`**` parameters, dynamic scope), `if`/`unless`, `include`
//! (with `ns` and glob patterns), `arg`, `insert_block`, `element`, `attribute`, `call`, the
//! substitutions `$(find)`, `$(arg)`, `$(env)`, `$(optenv)`, `$(dirname)`, `$(cwd)`,
//! `$(eval)`, and `xacro.load_yaml` with ROS's unit tags (`!degrees`, ...).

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

/// A failure, at the element that caused it: the crate's error.
type Failure = crate::Error;

type Result<T> = std::result::Result<T, Failure>;

/// Expanded nodes, and the attributes `<xacro:attribute>` among them sets on their parent.
type Expanded = (Vec<Node>, Vec<(String, String)>);

struct Macro {
    name: String,
    params: Vec<String>,
    /// Per parameter: whether `^` forwards it from the caller, and its default text.
    defaults: HashMap<String, (bool, Option<String>)>,
    body: Rc<Element>,
}

enum MacroEntry {
    Macro(Rc<Macro>),
    Namespace(Rc<Macros>, Rc<Table>),
}

#[derive(Default)]
struct Macros {
    entries: RefCell<HashMap<String, MacroEntry>>,
    parent: Option<Rc<Macros>>,
}

impl Macros {
    fn child(parent: &Rc<Macros>) -> Rc<Macros> {
        Rc::new(Macros {
            entries: RefCell::default(),
            parent: Some(parent.clone()),
        })
    }

    fn find<R>(&self, name: &str, f: &dyn Fn(&MacroEntry) -> Option<R>) -> Option<R> {
        if let Some(found) = self.entries.borrow().get(name).and_then(f) {
            return Some(found);
        }
        self.parent.as_ref().and_then(|p| p.find(name, f))
    }
}

/// Expands xacro files.
pub struct Processor<'a> {
    packages: &'a PackageIndex,
    args: HashMap<String, String>,
    /// The file being read (python's `filestack`): relative includes and `$(dirname)` use it.
    files: Vec<Rc<Path>>,
    /// The macros being expanded, innermost last, for error messages.
    macros: Vec<(String, Rc<Path>, u32)>,
    elements: usize,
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
        Ok(self.eval_text(text, symbols, at)?.to_text())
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
        let mut attrs = Vec::new();
        for (name, value) in &element.attrs {
            if !name.starts_with("xacro:") {
                attrs.push((name.clone(), self.text(value, symbols, element)?));
            }
        }
        let (children, added) = self.eval_nodes(&element.children, macros, symbols)?;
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

    fn include(
        &mut self,
        e: &Element,
        macros: &Rc<Macros>,
        symbols: &Rc<Table>,
        out: &mut Vec<Node>,
        attrs: &mut Vec<(String, String)>,
    ) -> Result<()> {
        let spec = self.text(self.required(e, "filename")?, symbols, e)?;
        let optional = match e.attr("optional") {
            Some(o) => {
                let v = self.eval_text(o, symbols, e)?;
                self.boolean(&v, o, e)?
            }
            None => false,
        };
        let (ns_macros, ns_symbols) = match e.attr("ns") {
            Some(ns) => {
                let ns = self.text(ns, symbols, e)?;
                let m = Rc::new(Macros::default());
                let s = Table::new(Some(symbols.clone()), true);
                macros
                    .entries
                    .borrow_mut()
                    .insert(ns.clone(), MacroEntry::Namespace(m.clone(), s.clone()));
                symbols.set(&ns, Value::Namespace(s.clone()), false);
                (m, s)
            }
            None => (macros.clone(), symbols.clone()),
        };
        let spec = self.absolute(&spec);
        let files = if spec.contains(['*', '?', '[']) {
            let mut found: Vec<PathBuf> = glob::glob(&spec)
                .map_err(|err| self.failure(e, format!("bad include pattern \"{spec}\": {err}")))?
                .filter_map(std::result::Result::ok)
                .collect();
            found.sort();
            if found.is_empty() {
                self.warnings.push(format!(
                    "include tag's filename spec \"{spec}\" matched no files"
                ));
            }
            found
        } else {
            vec![PathBuf::from(&spec)]
        };
        if self.files.len() > MAX_INCLUDE_DEPTH {
            return Err(self.failure(e, format!("includes nest deeper than {MAX_INCLUDE_DEPTH} files: does a file include itself?")));
        }
        for file in files {
            if optional && !file.exists() {
                continue;
            }
            if !file.is_file() {
                return Err(self.failure(e, format!("included file {} not found", file.display())));
            }
            let root = self.parse(&file, Some(e))?;
            self.files.push(root.file.clone());
            let result = self.eval_nodes(&root.children, &ns_macros, &ns_symbols);
            self.files.pop();
            let (children, added) = result?;
            out.extend(children);
            attrs.extend(added);
        }
        Ok(())
    }

    /// python xacro's `abs_filename_spec`: a relative name is relative to the file being read.
    fn absolute(&self, spec: &str) -> String {
        let path = Path::new(spec);
        if path.is_absolute() {
            return spec.to_string();
        }
        match self.files.last().and_then(|f| f.parent()) {
            Some(dir) => dir.join(path).to_string_lossy().into_owned(),
            None => spec.to_string(),
        }
    }

    fn property(&mut self, e: &Rc<Element>, symbols: &Rc<Table>) -> Result<()> {
        let name = self.text(self.required(e, "name")?, symbols, e)?;
        if !is_identifier(&name) {
            return Err(self.failure(
                e,
                format!("property names must be valid python identifiers: {name}"),
            ));
        }
        if name.starts_with("__") {
            return Err(self.failure(
                e,
                format!("property names must not start with a double underscore: {name}"),
            ));
        }
        let remove = match e.attr("remove") {
            Some(r) => {
                let v = self.eval_text(r, symbols, e)?;
                self.boolean(&v, r, e)?
            }
            None => false,
        };
        let (value, default) = (e.attr("value"), e.attr("default"));
        if usize::from(value.is_some()) + usize::from(default.is_some()) + usize::from(remove) > 1 {
            return Err(self.failure(
                e,
                format!(
                    "property attributes default, value and remove are mutually exclusive: {name}"
                ),
            ));
        }
        if remove {
            symbols.remove(&name);
            return Ok(());
        }
        let mut value = value.map(str::to_string);
        if let Some(default) = default {
            if symbols.contains(&name) {
                return Ok(());
            }
            value = Some(default.to_string());
        }
        let lazy_text = e.attr("lazy_eval").unwrap_or("true").to_string();
        let lazy_value = self.eval_text(&lazy_text, symbols, e)?;
        let mut lazy = self.boolean(&lazy_value, &lazy_text, e)?;
        let target = match e.attr("scope") {
            Some("global") => {
                lazy = false;
                symbols.top()
            }
            Some("parent") => match &symbols.parent {
                Some(parent) => {
                    lazy = false;
                    let mut target = parent.clone();
                    if !symbols.namespace {
                        while target.namespace {
                            match target.parent.clone() {
                                Some(p) => target = p,
                                None => break,
                            }
                        }
                    }
                    target
                }
                None => {
                    self.warnings
                        .push(format!("{name}: no parent scope at global scope"));
                    return Ok(());
                }
            },
            Some(other) if other != "local" => {
                return Err(self.failure(
                    e,
                    format!("unknown property scope \"{other}\" (local, parent or global)"),
                ));
            }
            _ => symbols.clone(),
        };
        match value {
            Some(text) => {
                let value = if lazy {
                    Value::str(&text)
                } else {
                    self.eval_text(&text, symbols, e)?
                };
                target.set(&name, value, lazy);
            }
            None => target.set(&format!("**{name}"), Value::Block(e.clone()), false),
        }
        Ok(())
    }

    fn define_macro(&mut self, e: &Rc<Element>, macros: &Rc<Macros>) -> Result<()> {
        let mut name = self.required(e, "name")?.to_string();
        if name == "call" {
            return Err(self.failure(e, "invalid use of the macro name 'call'"));
        }
        if name.contains('.') {
            return Err(self.failure(
                e,
                format!("macro names must not contain '.' (reserved for namespaces): {name}"),
            ));
        }
        if let Some(stripped) = name.strip_prefix("xacro:") {
            name = stripped.to_string();
        }
        let mut params = Vec::new();
        let mut defaults = HashMap::new();
        let mut rest = e.attr("params").unwrap_or("").to_string();
        while !rest.trim().is_empty() {
            let (param, default, remaining) = parse_param(&rest).map_err(|m| self.failure(e, m))?;
            if let Some(d) = default {
                defaults.insert(param.clone(), d);
            }
            params.push(param);
            rest = remaining;
        }
        let m = Macro {
            name: name.clone(),
            params,
            defaults,
            body: e.clone(),
        };
        macros
            .entries
            .borrow_mut()
            .insert(name, MacroEntry::Macro(Rc::new(m)));
        Ok(())
    }

    fn resolve(
        &self,
        name: &str,
        macros: &Rc<Macros>,
        symbols: &Rc<Table>,
    ) -> Option<(Rc<Macro>, Rc<Macros>, Rc<Table>)> {
        let direct = macros.find(name, &|entry| match entry {
            MacroEntry::Macro(m) => Some(m.clone()),
            MacroEntry::Namespace(..) => None,
        });
        if let Some(m) = direct {
            return Some((m, macros.clone(), symbols.clone()));
        }
        let mut parts: Vec<&str> = name.split('.').collect();
        let last = parts.pop()?;
        if parts.is_empty() {
            return None;
        }
        let (mut m, mut s) = (macros.clone(), symbols.clone());
        for ns in parts {
            let (next_m, next_s) = m.find(ns, &|entry| match entry {
                MacroEntry::Namespace(m, s) => Some((m.clone(), s.clone())),
                MacroEntry::Macro(_) => None,
            })?;
            m = next_m;
            s = next_s;
        }
        let found = m.find(last, &|entry| match entry {
            MacroEntry::Macro(m) => Some(m.clone()),
            MacroEntry::Namespace(..) => None,
        })?;
        Some((found, m, s))
    }

    fn call(
        &mut self,
        e: &Rc<Element>,
        name: &str,
        macros: &Rc<Macros>,
        symbols: &Rc<Table>,
        out: &mut Vec<Node>,
        attrs: &mut Vec<(String, String)>,
    ) -> Result<()> {
        let mut call = e.clone();
        let mut name = name.to_string();
        if name == "call" {
            let target = self.text(self.required(e, "macro")?, symbols, e)?;
            let mut renamed = (**e).clone();
            renamed.attrs.retain(|(k, _)| k != "macro");
            renamed.name = format!("xacro:{target}");
            call = Rc::new(renamed);
            name = target;
        }
        let Some((m, outer_macros, outer_symbols)) = self.resolve(&name, macros, symbols) else {
            return Err(self.failure(
                e,
                format!("unknown macro name: xacro:{name} (or an unsupported xacro construct)"),
            ));
        };
        if self.macros.len() >= MAX_MACRO_DEPTH {
            return Err(self.failure(e, format!("macros nest deeper than {MAX_MACRO_DEPTH} calls: does `{name}` call itself without end?")));
        }
        let scoped_symbols = Table::new(Some(outer_symbols), false);
        let scoped_macros = Macros::child(&outer_macros);
        let mut params = m.params.clone();
        for (attr, value) in &call.attrs {
            let Some(at) = params.iter().position(|p| p == attr) else {
                return Err(self.failure(
                    e,
                    format!(
                        "invalid parameter \"{attr}\" of macro `{}` (its parameters: {})",
                        m.name,
                        m.params.join(" ")
                    ),
                ));
            };
            params.remove(at);
            let value = self.eval_text(value, symbols, e)?;
            scoped_symbols.set(attr, value, false);
        }
        let (children, _) = self.eval_nodes(&call.children, macros, symbols)?;
        let mut blocks = children.into_iter().filter_map(|n| match n {
            Node::Element(b) => Some(b),
            _ => None,
        });
        for param in params.clone().iter().filter(|p| p.starts_with('*')) {
            let block = blocks.next().ok_or_else(|| {
                self.failure(
                    e,
                    format!(
                        "not enough blocks for macro `{}` (it takes {param})",
                        m.name
                    ),
                )
            })?;
            params.retain(|p| p != param);
            scoped_symbols.set(param, Value::Block(block), false);
        }
        if let Some(unused) = blocks.next() {
            return Err(self.failure(
                e,
                format!(
                    "unused block \"{}\" in the call of macro `{}`",
                    unused.name, m.name
                ),
            ));
        }
        for param in params.clone() {
            let Some((forward, default)) = m.defaults.get(&param) else {
                continue;
            };
            let value = if *forward {
                match lookup_value(self, symbols, &param).map_err(|msg| self.failure(e, msg))? {
                    Some(v) => v,
                    None => match default {
                        Some(d) => self.eval_text(d, symbols, e)?,
                        None => {
                            return Err(
                                self.failure(e, format!("undefined property to forward: {param}"))
                            )
                        }
                    },
                }
            } else {
                let d = default.clone().unwrap_or_default();
                self.eval_text(&d, symbols, e)?
            };
            scoped_symbols.set(&param, value, false);
            params.retain(|p| *p != param);
        }
        if !params.is_empty() {
            return Err(self.failure(
                e,
                format!(
                    "undefined parameters [{}] in the call of macro `{}`",
                    params.join(","),
                    m.name
                ),
            ));
        }
        self.macros
            .push((m.name.clone(), m.body.file.clone(), m.body.line));
        let result = self.eval_nodes(&m.body.children, &scoped_macros, &scoped_symbols);
        self.macros.pop();
        let (body, added) = result?;
        out.extend(body);
        attrs.extend(added);
        Ok(())
    }

    fn extension(&mut self, text: &str) -> std::result::Result<String, String> {
        let words: Vec<&str> = text.split_whitespace().collect();
        match words.as_slice() {
            ["find", package] => self
                .packages
                .get(package)
                .map(|p| std::path::absolute(&p).unwrap_or(p).to_string_lossy().into_owned())
                .ok_or_else(|| format!("$(find {package}): {}", self.packages.describe_search(package))),
            ["arg", name] => self
                .args
                .get(*name)
                .cloned()
                .ok_or_else(|| format!("undefined substitution argument `{name}`: declare it with <xacro:arg name=\"{name}\" default=\"...\"/> or pass --xacro-arg {name}=VALUE")),
            ["env", name] => std::env::var(name).map_err(|_| format!("$(env {name}): the environment variable is not set")),
            ["optenv", name, default @ ..] => Ok(std::env::var(name).unwrap_or_else(|_| default.join(" "))),
            ["dirname"] => {
                let file = self.files.last().ok_or("$(dirname) outside a file")?;
                let dir = file.parent().unwrap_or(Path::new("."));
                Ok(std::path::absolute(dir).unwrap_or_else(|_| dir.to_path_buf()).to_string_lossy().into_owned())
            }
            ["cwd"] => std::env::current_dir()
                .map(|d| d.to_string_lossy().into_owned())
                .map_err(|e| format!("$(cwd): {e}")),
            ["eval", ..] => {
                let source = text.trim_start()["eval".len()..].trim();
                let mut host = ArgHost { args: &self.args };
                expr::eval(source, &mut host).map(|v| v.to_text()).map_err(|m| format!("$(eval {source}): {m}"))
            }
            [command, ..] => Err(format!("the substitution $({command} ...) is not supported")),
            [] => Err("empty substitution $()".into()),
        }
    }

    fn load_yaml(&mut self, filename: &str) -> std::result::Result<Value, String> {
        let path = PathBuf::from(self.absolute(filename));
        let text = crate::read_text(&path).map_err(|e| format!("xacro.load_yaml: {e}"))?;
        let documents = crate::yaml::parse(&text)
            .map_err(|e| format!("xacro.load_yaml: {}: {e}", path.display()))?;
        match documents.into_iter().next() {
            Some(document) => yaml_value(document, &path),
            None => Ok(Value::None),
        }
    }
}

/// `$(eval ...)`: names are the xacro arguments, as roslaunch has it.
struct ArgHost<'a> {
    args: &'a HashMap<String, String>,
}

impl Host for ArgHost<'_> {
    fn lookup(&mut self, name: &str) -> std::result::Result<Option<Value>, String> {
        Ok(self.args.get(name).map(|v| literal(Value::str(v))))
    }

    fn xacro_call(&mut self, name: &str, _: Vec<Value>) -> std::result::Result<Value, String> {
        Err(format!("xacro.{name}() is not available in $(eval)"))
    }
}

fn lookup_block(symbols: &Rc<Table>, key: &str) -> Option<Rc<Element>> {
    let mut table = Some(symbols.clone());
    while let Some(t) = table {
        if let Some(Entry::Ready(Value::Block(b))) = t.entries.borrow().get(key) {
            return Some(b.clone());
        }
        table = t.parent.clone();
    }
    None
}

/// A property's value, resolving lazy text on first use as python xacro does.
fn lookup_value(
    processor: &mut Processor,
    symbols: &Rc<Table>,
    name: &str,
) -> std::result::Result<Option<Value>, String> {
    let mut table = Some(symbols.clone());
    while let Some(t) = table {
        let lazy = match t.entries.borrow().get(name) {
            Some(Entry::Ready(v)) => return Ok(Some(v.clone())),
            Some(Entry::Lazy(text)) => Some(text.clone()),
            None => None,
        };
        if let Some(text) = lazy {
            if t.resolving.borrow().iter().any(|n| n == name) {
                let chain = t.resolving.borrow().join(" -> ");
                return Err(format!("circular variable definition: {chain} -> {name} (consider lazy_eval=\"false\")"));
            }
            t.resolving.borrow_mut().push(name.to_string());
            let result = eval_text(processor, &text, &t);
            t.resolving.borrow_mut().retain(|n| n != name);
            let value = literal(result?);
            t.entries
                .borrow_mut()
                .insert(name.to_string(), Entry::Ready(value.clone()));
            return Ok(Some(value));
        }
        table = t.parent.clone();
    }
    Ok(None)
}

struct Scope<'p, 'a> {
    processor: &'p mut Processor<'a>,
    symbols: Rc<Table>,
}

impl Host for Scope<'_, '_> {
    fn lookup(&mut self, name: &str) -> std::result::Result<Option<Value>, String> {
        lookup_value(self.processor, &self.symbols, name)
    }

    fn namespace_get(
        &mut self,
        table: &Rc<Table>,
        name: &str,
    ) -> std::result::Result<Value, String> {
        lookup_value(self.processor, table, name)?
            .ok_or_else(|| format!("name '{name}' is not defined in the namespace"))
    }

    fn xacro_call(&mut self, name: &str, args: Vec<Value>) -> std::result::Result<Value, String> {
        let text_arg = |args: &[Value]| -> std::result::Result<String, String> {
            match args {
                [Value::Str(s)] => Ok(s.to_string()),
                _ => Err(format!("xacro.{name}() takes one string")),
            }
        };
        match name {
            "load_yaml" => {
                let file = text_arg(&args)?;
                self.processor.load_yaml(&file)
            }
            "arg" => {
                let arg = text_arg(&args)?;
                self.processor
                    .args
                    .get(&arg)
                    .map(|v| Value::str(v))
                    .ok_or_else(|| format!("undefined argument `{arg}`"))
            }
            "abs_filename" => Ok(Value::str(&self.processor.absolute(&text_arg(&args)?))),
            "dotify" => match args.as_slice() {
                [d @ Value::Dict(_)] => Ok(d.clone()),
                _ => Err("xacro.dotify() takes a dict".into()),
            },
            "tokenize" => {
                let text = match args.first() {
                    Some(Value::Str(s)) => s.to_string(),
                    _ => return Err("xacro.tokenize() takes a string".into()),
                };
                let separators = match args.get(1) {
                    Some(Value::Str(s)) => s.to_string(),
                    _ => ",; ".to_string(),
                };
                let skip_empty = args.get(2).is_none_or(Value::truthy);
                Ok(Value::list(
                    text.split(|c| separators.contains(c))
                        .filter(|t| !skip_empty || !t.is_empty())
                        .map(Value::str)
                        .collect(),
                ))
            }
            "message" | "warning" | "error" | "print_location" => {
                let text: Vec<String> = args.iter().map(Value::to_text).collect();
                self.processor
                    .warnings
                    .push(format!("xacro.{name}: {}", text.join(" ")));
                Ok(Value::str(""))
            }
            "fatal" => {
                let text: Vec<String> = args.iter().map(Value::to_text).collect();
                Err(format!("xacro.fatal: {}", text.join(" ")))
            }
            _ => Err(format!("xacro.{name}() is not supported")),
        }
    }
}

/// python xacro's `eval_text`: `${expr}` evaluated, `$(ext)` substituted, `$$` escaped; a
/// text of one part keeps that part's type, several are joined as text.
fn eval_text(
    processor: &mut Processor,
    text: &str,
    symbols: &Rc<Table>,
) -> std::result::Result<Value, String> {
    if !text.contains('$') {
        return Ok(Value::str(text));
    }
    let mut parts: Vec<Value> = Vec::new();
    let mut rest = text;
    while !rest.is_empty() {
        let dollars = rest.len() - rest.trim_start_matches('$').len();
        if dollars >= 2 && matches!(rest[dollars..].chars().next(), Some('{' | '(')) {
            // `$${` and `$$(` are escapes: one dollar less, not evaluated.
            parts.push(Value::str(&rest[1..=dollars]));
            rest = &rest[dollars + 1..];
        } else if let Some(body) = rest.strip_prefix("${") {
            let end = body
                .find('}')
                .ok_or_else(|| format!("unterminated expression: {rest}"))?;
            let source = eval_text(processor, &body[..end], symbols)?.to_text();
            let mut scope = Scope {
                processor,
                symbols: symbols.clone(),
            };
            let value = expr::eval(&source, &mut scope)
                .map_err(|m| format!("{m}\n  when evaluating the expression ${{{source}}}"))?;
            parts.push(value);
            rest = &body[end + 1..];
        } else if let Some(body) = rest.strip_prefix("$(") {
            let end = body
                .find(')')
                .ok_or_else(|| format!("unterminated substitution: {rest}"))?;
            let inner = eval_text(processor, &body[..end], symbols)?.to_text();
            parts.push(Value::str(&processor.extension(&inner)?));
            rest = &body[end + 1..];
        } else {
            // Text up to the next `$` that starts something, keeping a lone `$`.
            let skip = usize::from(rest.starts_with('$'));
            let end = rest[skip..].find('$').map_or(rest.len(), |i| i + skip);
            parts.push(Value::str(&rest[..end]));
            rest = &rest[end..];
        }
    }
    Ok(if parts.len() == 1 {
        parts.pop().expect("one part")
    } else {
        Value::str(&parts.iter().map(Value::to_text).collect::<String>())
    })
}

/// An XML name (letters, digits, `_ - . :`, not starting with a digit, `-` or `.`), as
/// `xacro:element` and `xacro:attribute` must produce.
fn is_xml_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_' || c == ':')
        && chars.all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | ':'))
}

fn is_identifier(name: &str) -> bool {
    const KEYWORDS: [&str; 35] = [
        "False", "None", "True", "and", "as", "assert", "async", "await", "break", "class",
        "continue", "def", "del", "elif", "else", "except", "finally", "for", "from", "global",
        "if", "import", "in", "is", "lambda", "nonlocal", "not", "or", "pass", "raise", "return",
        "try", "while", "with", "yield",
    ];
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_alphabetic() || c == '_')
        && chars.all(|c| c.is_alphanumeric() || c == '_')
        && !KEYWORDS.contains(&name)
}

/// The first parameter of a macro's `params`: `name`, `name:=default`, `name=default`,
/// `name:=^`, `name:=^|default`, `*block`, `**block`. Defaults may be quoted or hold `${}`
/// and `$()`; a quoted default loses its quotes when it is evaluated, as in python xacro.
type Param = (String, Option<(bool, Option<String>)>, String);

fn parse_param(spec: &str) -> std::result::Result<Param, String> {
    let spec = spec.trim_start();
    let name_end = spec
        .find(|c: char| c.is_whitespace() || c == ':' || c == '=')
        .unwrap_or(spec.len());
    let name = &spec[..name_end];
    let after = spec[name_end..].trim_start();
    let default_text = after.strip_prefix(":=").or_else(|| after.strip_prefix('='));
    let Some(default_text) = default_text else {
        // As python xacro: without a default the parameter is the whole word, which also
        // makes progress through a list like `a:(`.
        let word_end = spec.find(char::is_whitespace).unwrap_or(spec.len());
        return Ok((
            spec[..word_end].to_string(),
            None,
            spec[word_end..].to_string(),
        ));
    };
    if name.is_empty() {
        return Err(format!("bad macro parameter list near `{spec}`"));
    }
    let default_text = default_text.trim_start();
    let (forward, default_text) = match default_text.strip_prefix('^') {
        Some(r) => (true, r.strip_prefix('|').unwrap_or(r)),
        None => (false, default_text),
    };
    let chars: Vec<char> = default_text.chars().collect();
    let mut i = 0;
    while i < chars.len() && !chars[i].is_whitespace() {
        match chars[i] {
            q @ ('\'' | '"') => {
                let close = chars[i + 1..]
                    .iter()
                    .position(|c| *c == q)
                    .ok_or_else(|| format!("unterminated quote in macro parameter `{name}`"))?;
                i += close + 2;
            }
            '$' if matches!(chars.get(i + 1), Some('{' | '(')) => {
                let close = if chars[i + 1] == '{' { '}' } else { ')' };
                let end = chars[i..].iter().position(|c| *c == close).ok_or_else(|| {
                    format!("unterminated expression in macro parameter `{name}`")
                })?;
                i += end + 1;
            }
            _ => i += 1,
        }
    }
    let default: String = chars[..i].iter().collect();
    let rest: String = chars[i..].iter().collect();
    let default = (!default.is_empty()).then(|| unquote(&default));
    Ok((name.to_string(), Some((forward, default)), rest))
}

/// python xacro evaluates `'0 0 0'` as text whose literal value drops the quotes; a default
/// quoted with double quotes loses them the same way here.
fn unquote(text: &str) -> String {
    if text.len() >= 2
        && ((text.starts_with('"') && text.ends_with('"'))
            || (text.starts_with('\'') && text.ends_with('\'')))
    {
        let inner = &text[1..text.len() - 1];
        if !inner.contains(['\'', '"']) {
            return format!("'{inner}'");
        }
    }
    text.to_string()
}

fn yaml_value(yaml: saphyr::Yaml, path: &Path) -> std::result::Result<Value, String> {
    use saphyr::{Scalar, Yaml};
    Ok(match yaml {
        Yaml::Value(Scalar::Null) => Value::None,
        Yaml::Value(Scalar::Boolean(b)) => Value::Bool(b),
        Yaml::Value(Scalar::Integer(i)) => Value::Int(i),
        Yaml::Value(Scalar::FloatingPoint(f)) => Value::Float(*f),
        Yaml::Value(Scalar::String(s)) => Value::str(&s),
        Yaml::Sequence(items) => Value::list(
            items
                .into_iter()
                .map(|y| yaml_value(y, path))
                .collect::<std::result::Result<_, _>>()?,
        ),
        Yaml::Mapping(map) => {
            let mut items = Vec::new();
            for (k, v) in map {
                dict_insert(&mut items, yaml_value(k, path)?, yaml_value(v, path)?);
            }
            Value::dict(items)
        }
        Yaml::Tagged(tag, inner) => {
            let factor = match tag.suffix.as_ref() {
                "radians" | "meters" => 1.0,
                "degrees" => std::f64::consts::PI / 180.0,
                "millimeters" => 0.001,
                "foot" => 0.3048,
                "inches" => 0.0254,
                other => {
                    return Err(format!(
                        "{}: the YAML tag !{other} is not supported",
                        path.display()
                    ))
                }
            };
            let text = match *inner {
                Yaml::Value(Scalar::Integer(i)) => i.to_string(),
                Yaml::Value(Scalar::FloatingPoint(f)) => crate::value::float_repr(*f),
                Yaml::Value(Scalar::String(s)) => s.to_string(),
                Yaml::Representation(s, ..) => s.to_string(),
                _ => {
                    return Err(format!(
                        "{}: the tag !{} applies to a number",
                        path.display(),
                        tag.suffix
                    ))
                }
            };
            let mut host = ArgHost {
                args: &HashMap::new(),
            };
            let value = expr::eval(&text, &mut host)
                .map_err(|m| format!("{}: !{} {text}: {m}", path.display(), tag.suffix))?;
            match value.number() {
                Some(n) => Value::Float(n.as_f64() * factor),
                None => {
                    return Err(format!(
                        "{}: !{} {text} is not a number",
                        path.display(),
                        tag.suffix
                    ))
                }
            }
        }
        Yaml::Representation(text, ..) => yaml_value(Yaml::value_from_str(&text), path)?,
        Yaml::Alias(_) => {
            return Err(format!(
                "{}: YAML aliases are not supported",
                path.display()
            ))
        }
        Yaml::BadValue => {
            return Err(format!(
                "{}: the YAML holds an invalid value",
                path.display()
            ))
        }
    })
}

fn qualified(node: roxmltree::Node, namespace: Option<&str>, local: &str) -> String {
    match namespace {
        Some(XACRO_NS) => format!("xacro:{local}"),
        Some(uri) => match node.lookup_prefix(uri) {
            Some(prefix) => format!("{prefix}:{local}"),
            None => local.to_string(),
        },
        None => local.to_string(),
    }
}

fn convert(document: &roxmltree::Document, node: roxmltree::Node, file: &Rc<Path>) -> Element {
    let name = qualified(node, node.tag_name().namespace(), node.tag_name().name());
    let attrs = node
        .attributes()
        .map(|a| {
            (
                qualified(node, a.namespace(), a.name()),
                a.value().to_string(),
            )
        })
        .collect();
    let children = node
        .children()
        .filter_map(|child| match child.node_type() {
            roxmltree::NodeType::Element => {
                Some(Node::Element(Rc::new(convert(document, child, file))))
            }
            roxmltree::NodeType::Text => Some(Node::Text(child.text().unwrap_or("").to_string())),
            roxmltree::NodeType::Comment => {
                Some(Node::Comment(child.text().unwrap_or("").to_string()))
            }
            _ => None,
        })
        .collect();
    let line = document.text_pos_at(node.range().start).row;
    Element {
        name,
        attrs,
        children,
        file: file.clone(),
        line,
    }
}

fn escape(text: &str, attribute: bool) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' if attribute => out.push_str("&quot;"),
            '\n' if attribute => out.push_str("&#10;"),
            c => out.push(c),
        }
    }
    out
}

/// Writes `element` indented by two spaces a level; text that is only white space is
/// dropped (the indentation replaces it), other text is kept as written.
fn write_element(
    element: &Element,
    namespaces: &[(String, String)],
    depth: usize,
    out: &mut String,
) {
    let indent = "  ".repeat(depth);
    out.push_str(&format!("{indent}<{}", element.name));
    let declarations = if depth == 0 { namespaces } else { &[] };
    for (k, v) in element.attrs.iter().chain(declarations) {
        out.push_str(&format!(" {k}=\"{}\"", escape(v, true)));
    }
    let meaningful: Vec<&Node> = element
        .children
        .iter()
        .filter(|n| !matches!(n, Node::Text(t) if t.trim().is_empty()))
        .collect();
    if meaningful.is_empty() {
        out.push_str("/>\n");
        return;
    }
    if meaningful.iter().all(|n| matches!(n, Node::Text(_))) {
        let text: String = meaningful
            .iter()
            .map(|n| {
                if let Node::Text(t) = n {
                    t.as_str()
                } else {
                    ""
                }
            })
            .collect();
        out.push_str(&format!(">{}</{}>\n", escape(&text, false), element.name));
        return;
    }
    out.push_str(">\n");
    for child in meaningful {
        match child {
            Node::Element(e) => write_element(e, namespaces, depth + 1, out),
            Node::Text(t) => out.push_str(&format!("{indent}  {}\n", escape(t.trim(), false))),
            Node::Comment(c) => {
                out.push_str(&format!("{indent}  <!--{}-->\n", c.replace("--", "- -")))
            }
        }
    }
    out.push_str(&format!("{indent}</{}>\n", element.name));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn macro_parameters_parse_as_python_xacro_does() {
        let (name, default, rest) =
            parse_param("prefix=${arm_id}_ rpy:='0 0 0' **blocks gazebo:=false").unwrap();
        assert_eq!(
            (name.as_str(), default),
            ("prefix", Some((false, Some("${arm_id}_".into()))))
        );
        let (name, default, rest) = parse_param(&rest).unwrap();
        assert_eq!(
            (name.as_str(), default),
            ("rpy", Some((false, Some("'0 0 0'".into()))))
        );
        let (name, default, rest) = parse_param(&rest).unwrap();
        assert_eq!((name.as_str(), default), ("**blocks", None));
        let (name, default, rest) = parse_param(&rest).unwrap();
        assert_eq!(
            (name.as_str(), default),
            ("gazebo", Some((false, Some("false".into()))))
        );
        assert!(rest.trim().is_empty());
        let (name, default, _) = parse_param("link:=^ others:=^|${[]}").unwrap();
        assert_eq!((name.as_str(), default), ("link", Some((true, None))));
        let (_, default, _) = parse_param("others:=^|${[]}").unwrap();
        assert_eq!(parse_param("others:( x").unwrap().0, "others:(");
        assert_eq!(default, Some((true, Some("${[]}".into()))));
    }

    #[test]
    fn literals_become_numbers_and_booleans() {
        assert!(matches!(literal(Value::str("0.03")), Value::Float(f) if f == 0.03));
        assert!(matches!(literal(Value::str("7")), Value::Int(7)));
        assert!(matches!(literal(Value::str("false")), Value::Bool(false)));
        assert!(matches!(literal(Value::str("'0 0 0'")), Value::Str(s) if s.as_ref() == "0 0 0"));
        assert!(matches!(literal(Value::str("1_000")), Value::Str(_)));
        assert!(matches!(literal(Value::str("panda")), Value::Str(_)));
    }
}
