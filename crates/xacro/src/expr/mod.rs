//! `${...}` expressions: the subset of Python that robot descriptions use. Literals (numbers,
//! strings, lists, tuples, dicts), names, arithmetic (`+ - * / // % **`), comparisons
//! (chained, `in`, `not in`, `is`), `and`/`or`/`not`, `a if c else b`, calls with keyword
//! arguments, attributes, indexing and slices, and list comprehensions. Anything else (lambda,
//! sets, generators, f-strings) is refused by name, so a user sees which construct is missing.

mod lex;
mod parse;
#[cfg(test)]
mod tests;

use crate::ops::{compare, dict_insert, eval_binary, overflow, position, take};
use crate::value::{Number, Table, Value};
use lex::lex;
use parse::{Clause, Expr, Parser};
use std::rc::Rc;

/// What an expression needs from the document it sits in.
pub trait Host {
    /// A property (or namespace) visible at this point, `None` when there is none.
    fn lookup(&mut self, name: &str) -> Result<Option<Value>, String>;
    /// A function of the `xacro` namespace that needs the document (`load_yaml`, `arg`, ...).
    fn xacro_call(&mut self, name: &str, args: Vec<Value>) -> Result<Value, String>;
    /// A property of a namespace made by `<xacro:include ns="...">`.
    fn namespace_get(&mut self, _table: &Rc<Table>, name: &str) -> Result<Value, String> {
        Err(format!("name '{name}' is not defined in the namespace"))
    }
}

/// Evaluates `source` against `host`.
pub fn eval(source: &str, host: &mut dyn Host) -> Result<Value, String> {
    let tokens = lex(source)?;
    if tokens.len() > parse::MAX_TOKENS {
        return Err(format!(
            "the expression has {} tokens, more than the {} read",
            tokens.len(),
            parse::MAX_TOKENS
        ));
    }
    let mut parser = Parser {
        tokens,
        at: 0,
        nesting: 0,
    };
    let expr = parser.test()?;
    if parser.at != parser.tokens.len() {
        return Err(format!(
            "unexpected {} in expression",
            parser.tokens[parser.at].describe()
        ));
    }
    Evaluator {
        host,
        locals: Vec::new(),
        steps: 0,
    }
    .eval(&expr)
}

/// The most steps (subexpressions evaluated) one expression may take: nested comprehensions
/// over long ranges filtered to nothing build no value and would run for hours. A second's
/// work; real expressions take a few hundred.
const MAX_STEPS: u64 = 10_000_000;

struct Evaluator<'h> {
    host: &'h mut dyn Host,
    /// Comprehension variables, innermost last.
    locals: Vec<(String, Value)>,
    /// Subexpressions evaluated so far.
    steps: u64,
}

impl Evaluator<'_> {
    /// The value of `expr`, refused when the expression has taken [`MAX_STEPS`] or the value
    /// is larger than a value may be ([`crate::value::check_size`]).
    fn eval(&mut self, expr: &Expr) -> Result<Value, String> {
        self.steps += 1;
        if self.steps > MAX_STEPS {
            return Err(format!(
                "the expression takes more than {MAX_STEPS} steps (nested loops over long ranges?)"
            ));
        }
        let value = self.eval_unbounded(expr)?;
        crate::value::check_size(&value)?;
        Ok(value)
    }

    /// The value of `expr`. Long because it is a table-like match, one arm per kind of
    /// expression.
    fn eval_unbounded(&mut self, expr: &Expr) -> Result<Value, String> {
        match expr {
            Expr::Const(v) => Ok(v.clone()),
            Expr::Name(n) => self.name(n),
            Expr::Neg(e) => match self.eval(e)?.number() {
                Some(Number::Int(i)) => i.checked_neg().map(Value::Int).ok_or_else(overflow),
                Some(Number::Float(f)) => Ok(Value::Float(-f)),
                None => Err("bad operand type for unary -".into()),
            },
            Expr::Pos(e) => match self.eval(e)?.number() {
                Some(Number::Int(i)) => Ok(Value::Int(i)),
                Some(Number::Float(f)) => Ok(Value::Float(f)),
                None => Err("bad operand type for unary +".into()),
            },
            Expr::Not(e) => Ok(Value::Bool(!self.eval(e)?.truthy())),
            Expr::And(a, b) => {
                let a = self.eval(a)?;
                if a.truthy() {
                    self.eval(b)
                } else {
                    Ok(a)
                }
            }
            Expr::Or(a, b) => {
                let a = self.eval(a)?;
                if a.truthy() {
                    Ok(a)
                } else {
                    self.eval(b)
                }
            }
            Expr::IfElse(c, a, b) => {
                if self.eval(c)?.truthy() {
                    self.eval(a)
                } else {
                    self.eval(b)
                }
            }
            Expr::Binary(op, a, b) => {
                let (a, b) = (self.eval(a)?, self.eval(b)?);
                eval_binary(op, &a, &b)
            }
            Expr::Compare(first, rest) => {
                let mut left = self.eval(first)?;
                for (op, right) in rest {
                    let right = self.eval(right)?;
                    if !compare(op, &left, &right)? {
                        return Ok(Value::Bool(false));
                    }
                    left = right;
                }
                Ok(Value::Bool(true))
            }
            Expr::Call(f, args, kwargs) => {
                let f = self.eval(f)?;
                let args = args
                    .iter()
                    .map(|a| self.eval(a))
                    .collect::<Result<Vec<_>, _>>()?;
                let kwargs = kwargs
                    .iter()
                    .map(|(k, v)| Ok((k.clone(), self.eval(v)?)))
                    .collect::<Result<Vec<_>, String>>()?;
                self.call(&f, args, kwargs)
            }
            Expr::Attr(v, name) => match self.eval(v)? {
                Value::Namespace(table) => self.host.namespace_get(&table, name),
                v => attribute(&v, name),
            },
            Expr::Index(v, i) => {
                let (v, i) = (self.eval(v)?, self.eval(i)?);
                index(&v, &i)
            }
            Expr::Slice(v, parts) => {
                let v = self.eval(v)?;
                let mut bounds = [None, None, None];
                for (bound, part) in bounds.iter_mut().zip(parts) {
                    if let Some(p) = part {
                        match self.eval(p)? {
                            Value::None => {}
                            Value::Int(i) => *bound = Some(i),
                            other => {
                                return Err(format!(
                                    "slice indices must be integers, not {}",
                                    other.type_name()
                                ))
                            }
                        }
                    }
                }
                slice(&v, bounds)
            }
            Expr::List(items) => Ok(Value::list(
                items
                    .iter()
                    .map(|i| self.eval(i))
                    .collect::<Result<_, _>>()?,
            )),
            Expr::Tuple(items) => Ok(Value::Tuple(
                items
                    .iter()
                    .map(|i| self.eval(i))
                    .collect::<Result<Vec<_>, _>>()?
                    .into(),
            )),
            Expr::Dict(items) => {
                let mut out: Vec<(Value, Value)> = Vec::new();
                for (k, v) in items {
                    let (k, v) = (self.eval(k)?, self.eval(v)?);
                    dict_insert(&mut out, k, v);
                }
                Ok(Value::dict(out))
            }
            Expr::ListComp(element, clauses) => {
                let mut out = Vec::new();
                let depth = self.locals.len();
                let result = self.comprehend(element, clauses, &mut out);
                self.locals.truncate(depth);
                result.map(|()| Value::list(out))
            }
        }
    }

    fn comprehend(
        &mut self,
        element: &Expr,
        clauses: &[Clause],
        out: &mut Vec<Value>,
    ) -> Result<(), String> {
        let Some((clause, rest)) = clauses.split_first() else {
            if out.len() >= crate::value::MAX_ITEMS {
                return Err(format!(
                    "the comprehension makes more than the {} items a list may hold",
                    crate::value::MAX_ITEMS
                ));
            }
            out.push(self.eval(element)?);
            return Ok(());
        };
        let depth = self.locals.len();
        'items: for item in self.eval(&clause.iter)?.items()? {
            self.steps += 1;
            if self.steps > MAX_STEPS {
                return Err(format!(
                    "the expression takes more than {MAX_STEPS} steps (nested loops over long ranges?)"
                ));
            }
            self.locals.truncate(depth);
            if clause.targets.len() == 1 {
                self.locals.push((clause.targets[0].clone(), item));
            } else {
                let parts = item.items()?;
                if parts.len() != clause.targets.len() {
                    return Err(format!(
                        "cannot unpack {} values into {} names",
                        parts.len(),
                        clause.targets.len()
                    ));
                }
                self.locals
                    .extend(clause.targets.iter().cloned().zip(parts));
            }
            for condition in &clause.conditions {
                if !self.eval(condition)?.truthy() {
                    continue 'items;
                }
            }
            self.comprehend(element, rest, out)?;
        }
        Ok(())
    }

    fn name(&mut self, name: &str) -> Result<Value, String> {
        if let Some((_, v)) = self.locals.iter().rev().find(|(n, _)| n == name) {
            return Ok(v.clone());
        }
        if let Some(v) = self.host.lookup(name)? {
            return Ok(v);
        }
        global(name).ok_or_else(|| format!("name '{name}' is not defined"))
    }

    fn call(
        &mut self,
        f: &Value,
        args: Vec<Value>,
        kwargs: Vec<(String, Value)>,
    ) -> Result<Value, String> {
        match f {
            Value::Function(name) => {
                if let Some(xacro_name) = name.strip_prefix("xacro.") {
                    if !kwargs.is_empty() && !matches!(xacro_name, "message" | "warning" | "error")
                    {
                        return Err(format!("{name}() takes no keyword arguments"));
                    }
                    return self.host.xacro_call(xacro_name, args);
                }
                if name.as_ref() == "map" {
                    let [function, items] = take::<2>(name, args)?;
                    return Ok(Value::list(
                        items
                            .items()?
                            .into_iter()
                            .map(|item| self.call(&function, vec![item], Vec::new()))
                            .collect::<Result<_, _>>()?,
                    ));
                }
                crate::builtins::call(name, args, kwargs)
            }
            Value::Method(receiver, name) => {
                if !kwargs.is_empty() {
                    return Err(format!("{name}() keyword arguments are not supported"));
                }
                crate::builtins::method(receiver, name, args)
            }
            other => Err(format!("'{}' object is not callable", other.type_name())),
        }
    }
}

/// A name no property defines: Python's builtins that xacro exposes, and the math module's
/// names, which python xacro also puts at the top level.
pub fn global(name: &str) -> Option<Value> {
    match name {
        "python" => Some(Value::Module("python")),
        "math" => Some(Value::Module("math")),
        "xacro" => Some(Value::Module("xacro")),
        "inf" => Some(Value::Float(f64::INFINITY)),
        "nan" => Some(Value::Float(f64::NAN)),
        _ => {
            if let Some(c) = math_constant(name) {
                return Some(Value::Float(c));
            }
            crate::builtins::is_builtin(name).then(|| Value::Function(Rc::from(name)))
        }
    }
}

fn math_constant(name: &str) -> Option<f64> {
    match name {
        "pi" => Some(std::f64::consts::PI),
        "e" => Some(std::f64::consts::E),
        "tau" => Some(std::f64::consts::TAU),
        _ => None,
    }
}

fn attribute(value: &Value, name: &str) -> Result<Value, String> {
    match value {
        Value::Module("math") => {
            if let Some(c) = math_constant(name) {
                return Ok(Value::Float(c));
            }
            match name {
                "inf" => Ok(Value::Float(f64::INFINITY)),
                "nan" => Ok(Value::Float(f64::NAN)),
                _ if crate::builtins::is_math(name) => Ok(Value::Function(Rc::from(name))),
                _ => Err(format!("math has no attribute '{name}'")),
            }
        }
        Value::Module("python") => {
            if crate::builtins::is_builtin(name) {
                Ok(Value::Function(Rc::from(name)))
            } else {
                Err(format!("python.{name} is not supported"))
            }
        }
        Value::Module(_) => {
            const XACRO: [&str; 10] = [
                "load_yaml",
                "arg",
                "abs_filename",
                "dotify",
                "message",
                "warning",
                "error",
                "print_location",
                "fatal",
                "tokenize",
            ];
            if XACRO.contains(&name) {
                Ok(Value::Function(Rc::from(format!("xacro.{name}").as_str())))
            } else {
                Err(format!("xacro.{name} is not supported"))
            }
        }
        Value::Dict(d) => {
            if let Some((_, v)) = d
                .borrow()
                .iter()
                .find(|(k, _)| matches!(k, Value::Str(s) if s.as_ref() == name))
            {
                return Ok(v.clone());
            }
            if crate::builtins::has_method(value, name) {
                return Ok(Value::Method(Rc::new(value.clone()), Rc::from(name)));
            }
            Err(format!("the yaml dictionary has no key '{name}'"))
        }
        other => {
            if crate::builtins::has_method(other, name) {
                Ok(Value::Method(Rc::new(other.clone()), Rc::from(name)))
            } else {
                Err(format!(
                    "'{}' object has no attribute '{name}'",
                    other.type_name()
                ))
            }
        }
    }
}

fn index(value: &Value, key: &Value) -> Result<Value, String> {
    match value {
        Value::Dict(d) => d
            .borrow()
            .iter()
            .find(|(k, _)| k.equals(key))
            .map(|(_, v)| v.clone())
            .ok_or_else(|| format!("key {} not found", key.repr())),
        _ => {
            let Value::Int(i) = key else {
                return Err(format!(
                    "{} indices must be integers, not {}",
                    value.type_name(),
                    key.type_name()
                ));
            };
            match value {
                Value::List(l) => {
                    let l = l.borrow();
                    Ok(l[position(*i, l.len())?].clone())
                }
                Value::Tuple(t) => Ok(t[position(*i, t.len())?].clone()),
                Value::Str(s) => {
                    let chars: Vec<char> = s.chars().collect();
                    Ok(Value::str(&chars[position(*i, chars.len())?].to_string()))
                }
                other => Err(format!(
                    "'{}' object is not subscriptable",
                    other.type_name()
                )),
            }
        }
    }
}

fn slice(value: &Value, [start, stop, step]: [Option<i64>; 3]) -> Result<Value, String> {
    let step = step.unwrap_or(1);
    if step == 0 {
        return Err("slice step cannot be zero".into());
    }
    let pick = |len: usize| -> Vec<usize> {
        let len = len as i64;
        let clamp = |b: Option<i64>, default: i64, low: i64, high: i64| match b {
            None => default,
            Some(b) if b < 0 => (b + len).clamp(low, high),
            Some(b) => b.clamp(low, high),
        };
        let mut out = Vec::new();
        if step > 0 {
            let (mut i, end) = (clamp(start, 0, 0, len), clamp(stop, len, 0, len));
            while i < end {
                out.push(i as usize);
                i += step;
            }
        } else {
            let (mut i, end) = (
                clamp(start, len - 1, -1, len - 1),
                clamp(stop, -1, -1, len - 1),
            );
            while i > end {
                out.push(i as usize);
                i += step;
            }
        }
        out
    };
    match value {
        Value::List(l) => {
            let l = l.borrow();
            Ok(Value::list(
                pick(l.len()).into_iter().map(|i| l[i].clone()).collect(),
            ))
        }
        Value::Tuple(t) => Ok(Value::Tuple(
            pick(t.len()).into_iter().map(|i| t[i].clone()).collect(),
        )),
        Value::Str(s) => {
            let chars: Vec<char> = s.chars().collect();
            Ok(Value::str(
                &pick(chars.len())
                    .into_iter()
                    .map(|i| chars[i])
                    .collect::<String>(),
            ))
        }
        other => Err(format!("'{}' object cannot be sliced", other.type_name())),
    }
}
