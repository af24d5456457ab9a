//! The values a xacro expression computes with, shaped after Python's: lists and dicts are
//! shared by reference, because real descriptions rely on it (panda_moveit_config's
//! `others.pop(0)` empties a list that a recursive macro call forwards with `^`).

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;
use std::rc::Rc;

/// A Python-like value.
#[derive(Clone, Debug)]
pub enum Value {
    None,
    Bool(bool),
    Int(i64),
    Float(f64),
    Str(Rc<str>),
    List(Rc<RefCell<Vec<Value>>>),
    Tuple(Rc<[Value]>),
    /// Keys in insertion order, as Python keeps them; lookups are linear, which suits the
    /// small dicts of YAML configuration files.
    Dict(Rc<RefCell<Vec<(Value, Value)>>>),
    /// A builtin function, named as a user writes it (`len`, `math.sin`, `xacro.load_yaml`).
    Function(Rc<str>),
    /// A method bound to its receiver (`"a b".split`, `others.pop`).
    Method(Rc<Value>, Rc<str>),
    /// `python`, `math`, `xacro`: builtin namespaces reached by attribute.
    Module(&'static str),
    /// A namespace made by `<xacro:include ns="...">`.
    Namespace(Rc<Table>),
    /// A macro's block parameter or a block property: an XML element.
    Block(Rc<Element>),
}

impl Value {
    pub fn str(s: &str) -> Value {
        Value::Str(Rc::from(s))
    }

    pub fn list(items: Vec<Value>) -> Value {
        Value::List(Rc::new(RefCell::new(items)))
    }

    pub fn dict(items: Vec<(Value, Value)>) -> Value {
        Value::Dict(Rc::new(RefCell::new(items)))
    }

    pub fn type_name(&self) -> &'static str {
        match self {
            Value::None => "NoneType",
            Value::Bool(_) => "bool",
            Value::Int(_) => "int",
            Value::Float(_) => "float",
            Value::Str(_) => "str",
            Value::List(_) => "list",
            Value::Tuple(_) => "tuple",
            Value::Dict(_) => "dict",
            Value::Function(_) | Value::Method(..) => "function",
            Value::Module(_) | Value::Namespace(_) => "namespace",
            Value::Block(_) => "block",
        }
    }

    pub fn truthy(&self) -> bool {
        match self {
            Value::None => false,
            Value::Bool(b) => *b,
            Value::Int(i) => *i != 0,
            Value::Float(f) => *f != 0.0,
            Value::Str(s) => !s.is_empty(),
            Value::List(l) => !l.borrow().is_empty(),
            Value::Tuple(t) => !t.is_empty(),
            Value::Dict(d) => !d.borrow().is_empty(),
            _ => true,
        }
    }

    /// The number, for arithmetic (`bool` counts as an integer, as in Python).
    pub fn number(&self) -> Option<Number> {
        match self {
            Value::Bool(b) => Some(Number::Int(i64::from(*b))),
            Value::Int(i) => Some(Number::Int(*i)),
            Value::Float(f) => Some(Number::Float(*f)),
            _ => None,
        }
    }

    /// The items of a value one can iterate over, copied out (Python iterates a list live;
    /// no description here mutates a list while iterating it).
    pub fn items(&self) -> Result<Vec<Value>, String> {
        match self {
            Value::List(l) => Ok(l.borrow().clone()),
            Value::Tuple(t) => Ok(t.to_vec()),
            Value::Dict(d) => Ok(d.borrow().iter().map(|(k, _)| k.clone()).collect()),
            Value::Str(s) => Ok(s.chars().map(|c| Value::str(&c.to_string())).collect()),
            other => Err(format!("'{}' object is not iterable", other.type_name())),
        }
    }

    /// Python's `str()`.
    pub fn to_text(&self) -> String {
        match self {
            Value::Str(s) => s.to_string(),
            other => other.repr(),
        }
    }

    /// Python's `repr()`, cut short once it passes [`MAX_STRING_BYTES`]: a list holding one
    /// list 2^20 times is within the item bounds and would write 2^40 bytes. A text that long
    /// is refused wherever it becomes a value or the document's text ([`check_size`],
    /// [`check_text`]).
    pub fn repr(&self) -> String {
        let mut out = String::new();
        self.repr_into(&mut out);
        out
    }

    fn repr_into(&self, out: &mut String) {
        if out.len() > MAX_STRING_BYTES {
            return;
        }
        let items = |out: &mut String, values: &mut dyn Iterator<Item = &Value>| {
            for (i, v) in values.enumerate() {
                if out.len() > MAX_STRING_BYTES {
                    return;
                }
                if i > 0 {
                    out.push_str(", ");
                }
                v.repr_into(out);
            }
        };
        match self {
            Value::None => out.push_str("None"),
            Value::Bool(true) => out.push_str("True"),
            Value::Bool(false) => out.push_str("False"),
            Value::Int(i) => out.push_str(&i.to_string()),
            Value::Float(f) => out.push_str(&float_repr(*f)),
            Value::Str(s) => {
                if s.contains('\'') && !s.contains('"') {
                    out.push_str(&format!("\"{s}\""));
                } else {
                    out.push_str(&format!(
                        "'{}'",
                        s.replace('\\', "\\\\").replace('\'', "\\'")
                    ));
                }
            }
            Value::List(l) => {
                out.push('[');
                items(out, &mut l.borrow().iter());
                out.push(']');
            }
            Value::Tuple(t) => {
                out.push('(');
                items(out, &mut t.iter());
                out.push_str(if t.len() == 1 { ",)" } else { ")" });
            }
            Value::Dict(d) => {
                out.push('{');
                for (i, (k, v)) in d.borrow().iter().enumerate() {
                    if out.len() > MAX_STRING_BYTES {
                        break;
                    }
                    if i > 0 {
                        out.push_str(", ");
                    }
                    k.repr_into(out);
                    out.push_str(": ");
                    v.repr_into(out);
                }
                out.push('}');
            }
            Value::Function(name) => out.push_str(&format!("<built-in function {name}>")),
            Value::Method(_, name) => out.push_str(&format!("<built-in method {name}>")),
            Value::Module(name) => out.push_str(&format!("<namespace {name}>")),
            Value::Namespace(_) => out.push_str("<namespace>"),
            Value::Block(e) => out.push_str(&format!("<block {}>", e.name)),
        }
    }

    /// Python's `==`.
    pub fn equals(&self, other: &Value) -> bool {
        if let (Some(a), Some(b)) = (self.number(), other.number()) {
            return a.as_f64() == b.as_f64();
        }
        match (self, other) {
            (Value::None, Value::None) => true,
            (Value::Str(a), Value::Str(b)) => a == b,
            (Value::List(a), Value::List(b)) => seq_equal(&a.borrow(), &b.borrow()),
            (Value::Tuple(a), Value::Tuple(b)) => seq_equal(a, b),
            (Value::Dict(a), Value::Dict(b)) => {
                let (a, b) = (a.borrow(), b.borrow());
                a.len() == b.len()
                    && a.iter().all(|(k, v)| {
                        b.iter()
                            .find(|(k2, _)| k2.equals(k))
                            .is_some_and(|(_, v2)| v2.equals(v))
                    })
            }
            _ => false,
        }
    }
}

fn seq_equal(a: &[Value], b: &[Value]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.equals(y))
}

/// The longest string a value may hold (bytes), and the most items of a list, tuple or
/// dict: Python builds values of any size, and `'a'*(10**10)` or `[0]*(10**10)` would take
/// the machine's memory. Real descriptions' values hold a few hundred.
pub const MAX_STRING_BYTES: usize = 4 << 20;
/// See [`MAX_STRING_BYTES`].
pub const MAX_ITEMS: usize = 1 << 20;

/// Refuses a value beyond [`MAX_STRING_BYTES`] or [`MAX_ITEMS`].
pub fn check_size(value: &Value) -> Result<(), String> {
    let items = match value {
        Value::Str(s) if s.len() > MAX_STRING_BYTES => {
            return Err(format!(
                "a string of {} bytes is longer than the {MAX_STRING_BYTES} a value may hold",
                s.len()
            ))
        }
        Value::List(l) => l.borrow().len(),
        Value::Tuple(t) => t.len(),
        Value::Dict(d) => d.borrow().len(),
        _ => 0,
    };
    if items > MAX_ITEMS {
        return Err(format!(
            "a {} of {items} items is longer than the {MAX_ITEMS} a value may hold",
            value.type_name()
        ));
    }
    Ok(())
}

/// Refuses a text (an attribute's or an element's, once its expressions are substituted)
/// longer than [`MAX_STRING_BYTES`].
pub fn check_text(text: &str) -> Result<(), String> {
    if text.len() > MAX_STRING_BYTES {
        Err(format!(
            "the text is longer than the {MAX_STRING_BYTES} bytes a value may hold"
        ))
    } else {
        Ok(())
    }
}

/// Refuses `count` copies of a value of `length` (bytes or items, under `limit`) before
/// they are made.
pub fn check_repeat(length: usize, count: i64, limit: usize) -> Result<usize, String> {
    let count = usize::try_from(count.max(0)).unwrap_or(usize::MAX);
    match length.checked_mul(count) {
        Some(total) if total <= limit => Ok(count),
        _ => Err(format!(
            "{count} copies of a value of {length} would be longer than the {limit} a value may hold"
        )),
    }
}

/// An integer or a float, for arithmetic.
#[derive(Clone, Copy, Debug)]
pub enum Number {
    Int(i64),
    Float(f64),
}

impl Number {
    pub fn as_f64(self) -> f64 {
        match self {
            Number::Int(i) => i as f64,
            Number::Float(f) => f,
        }
    }
}

/// Python's `repr(float)`: the shortest digits that read back to the same float, positional
/// for exponents from -4 to 15, scientific (`1e-05`, `1.5e+16`) outside. Attributes written
/// into the URDF must carry every digit Python's xacro would write, or the expanded
/// description drifts from the one its authors test with.
pub fn float_repr(f: f64) -> String {
    if f.is_nan() {
        return "nan".into();
    }
    if f.is_infinite() {
        return if f > 0.0 { "inf".into() } else { "-inf".into() };
    }
    if f == 0.0 {
        return if f.is_sign_negative() {
            "-0.0".into()
        } else {
            "0.0".into()
        };
    }
    let scientific = format!("{f:e}");
    let (mantissa, exponent) = scientific
        .split_once('e')
        .expect("Rust's {:e} always writes an exponent");
    let exponent: i32 = exponent.parse().expect("an integer exponent");
    let negative = mantissa.starts_with('-');
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let sign = if negative { "-" } else { "" };
    if (-4..16).contains(&exponent) {
        let point = exponent + 1;
        let body = if point <= 0 {
            format!("0.{}{}", "0".repeat((-point) as usize), digits)
        } else if point as usize >= digits.len() {
            format!("{}{}.0", digits, "0".repeat(point as usize - digits.len()))
        } else {
            let (int, frac) = digits.split_at(point as usize);
            format!("{int}.{frac}")
        };
        format!("{sign}{body}")
    } else {
        let (first, rest) = digits.split_at(1);
        let mantissa = if rest.is_empty() {
            first.to_string()
        } else {
            format!("{first}.{rest}")
        };
        let exp_sign = if exponent < 0 { '-' } else { '+' };
        format!("{sign}{mantissa}e{exp_sign}{:02}", exponent.abs())
    }
}

/// A node of the document.
#[derive(Clone, Debug)]
pub enum Node {
    Element(Rc<Element>),
    Text(String),
    Comment(String),
}

/// An element with where it was written.
#[derive(Clone, Debug)]
pub struct Element {
    /// The qualified name, with `xacro:` for the xacro namespace whatever its prefix.
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub children: Vec<Node>,
    pub file: Rc<Path>,
    pub line: u32,
}

impl Element {
    pub(crate) fn attr(&self, name: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
}

pub(crate) enum Entry {
    Lazy(String),
    Ready(Value),
}

/// A scope of properties, as python xacro's `Table`: lookups fall through to the parent.
pub struct Table {
    pub(crate) entries: RefCell<HashMap<String, Entry>>,
    pub(crate) parent: Option<Rc<Table>>,
    pub(crate) namespace: bool,
    pub(crate) resolving: RefCell<Vec<String>>,
}

impl std::fmt::Debug for Table {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Table({} entries)", self.entries.borrow().len())
    }
}

impl Table {
    pub(crate) fn new(parent: Option<Rc<Table>>, namespace: bool) -> Rc<Table> {
        Rc::new(Table {
            entries: RefCell::new(HashMap::new()),
            parent,
            namespace,
            resolving: RefCell::new(Vec::new()),
        })
    }

    pub(crate) fn contains(&self, name: &str) -> bool {
        self.entries.borrow().contains_key(name)
            || self.parent.as_ref().is_some_and(|p| p.contains(name))
    }

    /// python xacro's `_setitem`: text that reads as a number or boolean becomes one; other
    /// text stays unevaluated when `lazy`.
    pub(crate) fn set(&self, name: &str, value: Value, lazy: bool) {
        let value = literal(value);
        let entry = match value {
            Value::Str(s) if lazy => Entry::Lazy(s.to_string()),
            v => Entry::Ready(v),
        };
        self.entries.borrow_mut().insert(name.to_string(), entry);
    }

    pub(crate) fn remove(&self, name: &str) {
        self.entries.borrow_mut().remove(name);
        if let Some(p) = &self.parent {
            p.remove(name);
        }
    }

    pub(crate) fn top(self: &Rc<Table>) -> Rc<Table> {
        let mut t = self.clone();
        while let Some(p) = t.parent.clone() {
            t = p;
        }
        t
    }
}

/// python xacro's `_eval_literal`.
pub(crate) fn literal(value: Value) -> Value {
    let Value::Str(s) = &value else { return value };
    if s.len() >= 2 && s.starts_with('\'') && s.ends_with('\'') {
        return Value::str(&s[1..s.len() - 1]);
    }
    if s.contains('_') {
        return value;
    }
    if let Some(i) = parse_int(s) {
        return Value::Int(i);
    }
    if let Some(f) = parse_float(s) {
        return Value::Float(f);
    }
    match s.as_ref() {
        "true" | "True" => Value::Bool(true),
        "false" | "False" => Value::Bool(false),
        _ => value,
    }
}

/// Python's `float(text)`.
pub fn parse_float(text: &str) -> Option<f64> {
    let t = text.trim().to_ascii_lowercase();
    match t.as_str() {
        "inf" | "+inf" | "infinity" | "+infinity" => Some(f64::INFINITY),
        "-inf" | "-infinity" => Some(f64::NEG_INFINITY),
        "nan" | "+nan" | "-nan" => Some(f64::NAN),
        _ if t.contains('_') || t.is_empty() => None,
        _ => t.parse().ok(),
    }
}

/// Python's `int(text)`.
pub fn parse_int(text: &str) -> Option<i64> {
    let t = text.trim();
    let digits = t.strip_prefix(['+', '-']).unwrap_or(t);
    if digits.is_empty() || !digits.chars().all(|c| c.is_ascii_digit()) {
        return None;
    }
    t.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_print_as_python_prints_them() {
        for (f, text) in [
            (0.1, "0.1"),
            (2.0, "2.0"),
            (-std::f64::consts::FRAC_PI_4, "-0.7853981633974483"),
            (1e-5, "1e-05"),
            (1.5e-7, "1.5e-07"),
            (0.0001, "0.0001"),
            (1e16, "1e+16"),
            (123456789012345680.0, "1.2345678901234568e+17"),
            (1e15, "1000000000000000.0"),
            (-3.0, "-3.0"),
            (0.0915, "0.0915"),
            (f64::NAN, "nan"),
        ] {
            assert_eq!(float_repr(f), text, "{f:e}");
        }
    }
}
