//! Macros: their definitions (parameters with defaults, forwarded `^` and blocks), lookup
//! through namespaces, and calls with dynamic scope.

use super::*;

pub(super) struct Macro {
    pub(super) name: String,
    pub(super) params: Vec<String>,
    /// Per parameter: whether `^` forwards it from the caller, and its default text.
    pub(super) defaults: HashMap<String, (bool, Option<String>)>,
    pub(super) body: Rc<Element>,
}

pub(super) enum MacroEntry {
    Macro(Rc<Macro>),
    Namespace(Rc<Macros>, Rc<Table>),
}

#[derive(Default)]
pub(super) struct Macros {
    pub(super) entries: RefCell<HashMap<String, MacroEntry>>,
    pub(super) parent: Option<Rc<Macros>>,
}

impl Macros {
    pub(super) fn child(parent: &Rc<Macros>) -> Rc<Macros> {
        Rc::new(Macros {
            entries: RefCell::default(),
            parent: Some(parent.clone()),
        })
    }

    pub(super) fn find<R>(&self, name: &str, f: &dyn Fn(&MacroEntry) -> Option<R>) -> Option<R> {
        if let Some(found) = self.entries.borrow().get(name).and_then(f) {
            return Some(found);
        }
        self.parent.as_ref().and_then(|p| p.find(name, f))
    }
}

/// The first parameter of a macro's `params`: `name`, `name:=default`, `name=default`,
/// `name:=^`, `name:=^|default`, `*block`, `**block`. Defaults may be quoted or hold `${}`
/// and `$()`; a quoted default loses its quotes when it is evaluated, as in python xacro.
pub(super) type Param = (String, Option<(bool, Option<String>)>, String);

pub(super) fn parse_param(spec: &str) -> std::result::Result<Param, String> {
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
pub(super) fn unquote(text: &str) -> String {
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

impl<'a> Processor<'a> {
    pub(super) fn define_macro(&mut self, e: &Rc<Element>, macros: &Rc<Macros>) -> Result<()> {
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

    pub(super) fn resolve(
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

    /// Expands a call of a macro. Long because it follows python xacro's call in order
    /// (the macro found, parameters bound with defaults, forwarded `^` and blocks, the body in
    /// a new scope), each step short with its own message.
    pub(super) fn call(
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
        self.macro_calls += 1;
        if self.macro_calls > MAX_MACRO_CALLS {
            return Err(self.failure(e, format!("the expansion makes more than {MAX_MACRO_CALLS} macro calls: does `{name}` call macros that call it twice?")));
        }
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
        if self.nesting >= MAX_NESTING {
            return Err(self.failure(
                e,
                format!("the expansion nests elements and macro calls deeper than {MAX_NESTING}"),
            ));
        }
        self.macros
            .push((m.name.clone(), m.body.file.clone(), m.body.line));
        self.nesting += 1;
        let result = self.eval_nodes(&m.body.children, &scoped_macros, &scoped_symbols);
        self.nesting -= 1;
        self.macros.pop();
        let (body, added) = result?;
        out.extend(body);
        attrs.extend(added);
        Ok(())
    }
}
