//! Where expressions find names: the property tables and blocks of a scope, the arguments,
//! and text with `${}` and `$()` evaluated in it.

use super::*;

/// `$(eval ...)`: names are the xacro arguments, as roslaunch has it.
pub(super) struct ArgHost<'a> {
    pub(super) args: &'a HashMap<String, String>,
}

impl Host for ArgHost<'_> {
    fn lookup(&mut self, name: &str) -> std::result::Result<Option<Value>, String> {
        Ok(self.args.get(name).map(|v| literal(Value::str(v))))
    }

    fn xacro_call(&mut self, name: &str, _: Vec<Value>) -> std::result::Result<Value, String> {
        Err(format!("xacro.{name}() is not available in $(eval)"))
    }
}

pub(super) fn lookup_block(symbols: &Rc<Table>, key: &str) -> Option<Rc<Element>> {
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
pub(super) fn lookup_value(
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

pub(super) struct Scope<'p, 'a> {
    pub(super) processor: &'p mut Processor<'a>,
    pub(super) symbols: Rc<Table>,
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
pub(super) fn eval_text(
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
    if parts.len() == 1 {
        return Ok(parts.pop().expect("one part"));
    }
    let mut text = String::new();
    for part in &parts {
        text.push_str(&part.to_text());
        crate::value::check_text(&text)?;
    }
    Ok(Value::str(&text))
}

/// An XML name (letters, digits, `_ - . :`, not starting with a digit, `-` or `.`), as
/// `xacro:element` and `xacro:attribute` must produce.
pub(super) fn is_xml_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_' || c == ':')
        && chars.all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | ':'))
}

pub(super) fn is_identifier(name: &str) -> bool {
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
