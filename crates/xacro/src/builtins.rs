//! The Python builtins, math functions and methods that xacro expressions call.

use crate::format::format;
use crate::ops::{dict_insert, eval_binary, order, position, take};
use crate::value::{parse_float, parse_int, Number, Value};
use std::rc::Rc;

const BUILTINS: [&str; 25] = [
    "list",
    "dict",
    "map",
    "len",
    "str",
    "float",
    "int",
    "bool",
    "min",
    "max",
    "round",
    "abs",
    "all",
    "any",
    "enumerate",
    "range",
    "sorted",
    "sum",
    "tuple",
    "zip",
    "repr",
    "reversed",
    "divmod",
    "ord",
    "chr",
];

const MATH: [&str; 31] = [
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sinh", "cosh", "tanh", "asinh", "acosh",
    "atanh", "sqrt", "exp", "log", "log10", "log2", "pow", "fabs", "floor", "ceil", "trunc",
    "fmod", "hypot", "degrees", "radians", "copysign", "isnan", "isinf", "isfinite",
];

pub fn is_builtin(name: &str) -> bool {
    BUILTINS.contains(&name) || MATH.contains(&name)
}

pub fn is_math(name: &str) -> bool {
    MATH.contains(&name)
}

fn methods(value: &Value) -> &'static [&'static str] {
    match value {
        Value::Str(_) => &[
            "split",
            "rsplit",
            "format",
            "join",
            "upper",
            "lower",
            "strip",
            "lstrip",
            "rstrip",
            "replace",
            "startswith",
            "endswith",
            "find",
            "count",
            "isdigit",
            "title",
            "capitalize",
        ],
        Value::List(_) => &[
            "pop", "append", "extend", "insert", "index", "count", "remove", "reverse", "copy",
        ],
        Value::Tuple(_) => &["index", "count"],
        Value::Dict(_) => &["keys", "values", "items", "get", "copy", "pop"],
        _ => &[],
    }
}

pub fn has_method(value: &Value, name: &str) -> bool {
    methods(value).contains(&name)
}

fn float_of(name: &str, v: &Value) -> Result<f64, String> {
    match v.number() {
        Some(n) => Ok(n.as_f64()),
        None => Err(format!("{name}() needs a number, not {}", v.type_name())),
    }
}

fn int_of(name: &str, v: &Value) -> Result<i64, String> {
    match v.number() {
        Some(Number::Int(i)) => Ok(i),
        _ => Err(format!("{name}() needs an integer, not {}", v.type_name())),
    }
}

fn text_of<'v>(name: &str, v: &'v Value) -> Result<&'v str, String> {
    match v {
        Value::Str(s) => Ok(s),
        other => Err(format!(
            "{name}() needs a string, not {}",
            other.type_name()
        )),
    }
}

/// A float result, refused when it is not finite where Python would raise.
fn finite(name: &str, f: f64) -> Result<Value, String> {
    if f.is_nan() {
        return Err(format!("math domain error in {name}()"));
    }
    Ok(Value::Float(f))
}

pub fn call(name: &str, args: Vec<Value>, kwargs: Vec<(String, Value)>) -> Result<Value, String> {
    if !kwargs.is_empty() && !matches!(name, "sorted" | "dict") {
        return Err(format!("{name}() keyword arguments are not supported"));
    }
    if MATH.contains(&name) {
        return math(name, &args);
    }
    match name {
        "len" | "str" | "repr" | "float" | "int" | "bool" | "list" | "tuple" | "dict" => {
            convert(name, args, kwargs)
        }
        "min" | "max" | "abs" | "round" | "sum" | "divmod" => arithmetic(name, args),
        "all" | "any" | "range" | "enumerate" | "zip" | "reversed" | "sorted" => {
            sequence(name, args, kwargs)
        }
        "ord" | "chr" => character(name, args),
        _ => Err(format!("{name}() is not supported")),
    }
}

/// Python's conversions: `len`, `str`, `repr`, `float`, `int`, `bool`, `list`, `tuple`, `dict`.
fn convert(name: &str, args: Vec<Value>, kwargs: Vec<(String, Value)>) -> Result<Value, String> {
    match name {
        "len" => {
            let [v] = take::<1>(name, args)?;
            let n = match &v {
                Value::Str(s) => s.chars().count(),
                other => other.items()?.len(),
            };
            Ok(Value::Int(n as i64))
        }
        "str" => match args.as_slice() {
            [] => Ok(Value::str("")),
            [v] => Ok(Value::str(&v.to_text())),
            _ => Err("str() takes at most 1 argument".into()),
        },
        "repr" => {
            let [v] = take::<1>(name, args)?;
            Ok(Value::str(&v.repr()))
        }
        "float" => match args.as_slice() {
            [] => Ok(Value::Float(0.0)),
            [Value::Str(s)] => parse_float(s)
                .map(Value::Float)
                .ok_or_else(|| format!("could not convert string to float: '{s}'")),
            [v] => Ok(Value::Float(float_of(name, v)?)),
            _ => Err("float() takes at most 1 argument".into()),
        },
        "int" => match args.as_slice() {
            [] => Ok(Value::Int(0)),
            [Value::Str(s)] => parse_int(s)
                .map(Value::Int)
                .ok_or_else(|| format!("invalid literal for int(): '{s}'")),
            [v] => match v.number() {
                Some(Number::Int(i)) => Ok(Value::Int(i)),
                Some(Number::Float(f)) if f.is_finite() && f.abs() < 9.2e18 => {
                    Ok(Value::Int(f.trunc() as i64))
                }
                _ => Err(format!("int() cannot convert {}", v.repr())),
            },
            _ => Err("int() with a base is not supported".into()),
        },
        "bool" => Ok(Value::Bool(args.first().is_some_and(Value::truthy))),
        "list" => match args.as_slice() {
            [] => Ok(Value::list(Vec::new())),
            [v] => Ok(Value::list(v.items()?)),
            _ => Err("list() takes at most 1 argument".into()),
        },
        "tuple" => match args.as_slice() {
            [] => Ok(Value::Tuple(Rc::from(Vec::new()))),
            [v] => Ok(Value::Tuple(v.items()?.into())),
            _ => Err("tuple() takes at most 1 argument".into()),
        },
        "dict" => {
            let mut items = Vec::new();
            match args.as_slice() {
                [] => {}
                [Value::Dict(d)] => items = d.borrow().clone(),
                [v] => {
                    for pair in v.items()? {
                        let [k, v] = take::<2>("dict item", pair.items()?)?;
                        dict_insert(&mut items, k, v);
                    }
                }
                _ => return Err("dict() takes at most 1 positional argument".into()),
            }
            for (k, v) in kwargs {
                dict_insert(&mut items, Value::str(&k), v);
            }
            Ok(Value::dict(items))
        }
        _ => unreachable!("`{name}` is dispatched by `call`"),
    }
}

/// Python's arithmetic on values: `min`, `max`, `abs`, `round`, `sum`, `divmod`.
fn arithmetic(name: &str, args: Vec<Value>) -> Result<Value, String> {
    match name {
        "min" | "max" => {
            let items = if args.len() == 1 {
                args[0].items()?
            } else {
                args
            };
            let mut best: Option<Value> = None;
            for item in items {
                best = Some(match best {
                    None => item,
                    Some(b) => {
                        let o = order(&item, &b)?;
                        if (name == "min" && o.is_lt()) || (name == "max" && o.is_gt()) {
                            item
                        } else {
                            b
                        }
                    }
                });
            }
            best.ok_or_else(|| format!("{name}() arg is an empty sequence"))
        }
        "abs" => {
            let [v] = take::<1>(name, args)?;
            match v.number() {
                Some(Number::Int(i)) => i
                    .checked_abs()
                    .map(Value::Int)
                    .ok_or_else(|| "integer overflow".into()),
                Some(Number::Float(f)) => Ok(Value::Float(f.abs())),
                None => Err(format!("bad operand type for abs(): '{}'", v.type_name())),
            }
        }
        "round" => match args.as_slice() {
            [v] => {
                let f = float_of(name, v)?;
                let r = f.round_ties_even();
                if !r.is_finite() || r.abs() > 9.2e18 {
                    return Err(format!("cannot round {f} to an integer"));
                }
                Ok(Value::Int(r as i64))
            }
            [v, digits] => {
                let digits = int_of(name, digits)?;
                let f = float_of(name, v)?;
                if !(0..=17).contains(&digits) {
                    let scale = 10f64.powi(digits as i32);
                    return Ok(Value::Float((f * scale).round_ties_even() / scale));
                }
                // Python rounds the float's exact decimal value; Rust's formatting does the same.
                let text = format!("{f:.*}", digits as usize);
                Ok(Value::Float(
                    text.parse().map_err(|_| format!("cannot round {f}"))?,
                ))
            }
            _ => Err("round() takes 1 or 2 arguments".into()),
        },
        "sum" => {
            let mut items = args.into_iter();
            let iterable = items.next().ok_or("sum() takes at least 1 argument")?;
            let mut total = items.next().unwrap_or(Value::Int(0));
            for item in iterable.items()? {
                total = match (total.number(), item.number()) {
                    (Some(Number::Int(a)), Some(Number::Int(b))) => {
                        Value::Int(a.checked_add(b).ok_or("integer overflow")?)
                    }
                    (Some(a), Some(b)) => Value::Float(a.as_f64() + b.as_f64()),
                    _ => return Err("sum() of something other than numbers".into()),
                };
            }
            Ok(total)
        }
        "divmod" => {
            let [a, b] = take::<2>(name, args)?;
            let q = eval_binary("//", &a, &b)?;
            let r = eval_binary("%", &a, &b)?;
            Ok(Value::Tuple(Rc::from(vec![q, r])))
        }
        _ => unreachable!("`{name}` is dispatched by `call`"),
    }
}

/// Python's functions over sequences: `all`, `any`, `range`, `enumerate`, `zip`, `reversed`, `sorted`.
fn sequence(name: &str, args: Vec<Value>, kwargs: Vec<(String, Value)>) -> Result<Value, String> {
    match name {
        "all" => Ok(Value::Bool(
            take::<1>(name, args)?[0].items()?.iter().all(Value::truthy),
        )),
        "any" => Ok(Value::Bool(
            take::<1>(name, args)?[0].items()?.iter().any(Value::truthy),
        )),
        "range" => {
            let bounds = args
                .iter()
                .map(|a| int_of(name, a))
                .collect::<Result<Vec<_>, _>>()?;
            let (start, stop, step) = match bounds.as_slice() {
                [stop] => (0, *stop, 1),
                [start, stop] => (*start, *stop, 1),
                [start, stop, step] => (*start, *stop, *step),
                _ => return Err("range() takes 1 to 3 arguments".into()),
            };
            if step == 0 {
                return Err("range() arg 3 must not be zero".into());
            }
            // In i128: `range(-2**63, 2**63 - 1)` overflows i64's differences.
            let (start, stop, step) = (i128::from(start), i128::from(stop), i128::from(step));
            let count = if step > 0 {
                (stop - start + step - 1) / step
            } else {
                (start - stop - step - 1) / -step
            }
            .max(0);
            if count > crate::value::MAX_ITEMS as i128 {
                return Err(format!(
                    "range() of {count} items is longer than the {} a list may hold",
                    crate::value::MAX_ITEMS
                ));
            }
            Ok(Value::list(
                (0..count)
                    .map(|k| Value::Int((start + k * step) as i64))
                    .collect(),
            ))
        }
        "enumerate" => {
            let [v] = take::<1>(name, args)?;
            Ok(Value::list(
                v.items()?
                    .into_iter()
                    .enumerate()
                    .map(|(i, x)| Value::Tuple(Rc::from(vec![Value::Int(i as i64), x])))
                    .collect(),
            ))
        }
        "zip" => {
            let lists = args
                .iter()
                .map(Value::items)
                .collect::<Result<Vec<_>, _>>()?;
            let n = lists.iter().map(Vec::len).min().unwrap_or(0);
            Ok(Value::list(
                (0..n)
                    .map(|i| Value::Tuple(lists.iter().map(|l| l[i].clone()).collect()))
                    .collect(),
            ))
        }
        "reversed" => {
            let [v] = take::<1>(name, args)?;
            let mut items = v.items()?;
            items.reverse();
            Ok(Value::list(items))
        }
        "sorted" => {
            let [v] = take::<1>(name, args)?;
            let mut items = v.items()?;
            let mut failure = None;
            items.sort_by(|a, b| {
                order(a, b).unwrap_or_else(|e| {
                    failure = Some(e);
                    std::cmp::Ordering::Equal
                })
            });
            let reverse = kwargs.iter().any(|(k, v)| k == "reverse" && v.truthy());
            if let Some((k, _)) = kwargs.iter().find(|(k, _)| k != "reverse") {
                return Err(format!("sorted() keyword '{k}' is not supported"));
            }
            if reverse {
                items.reverse();
            }
            match failure {
                Some(e) => Err(e),
                None => Ok(Value::list(items)),
            }
        }
        _ => unreachable!("`{name}` is dispatched by `call`"),
    }
}

/// Python's `ord` and `chr`.
fn character(name: &str, args: Vec<Value>) -> Result<Value, String> {
    match name {
        "ord" => {
            let [v] = take::<1>(name, args)?;
            let s = text_of(name, &v)?;
            let mut chars = s.chars();
            match (chars.next(), chars.next()) {
                (Some(c), None) => Ok(Value::Int(c as i64)),
                _ => Err("ord() expected a character".into()),
            }
        }
        "chr" => {
            let [v] = take::<1>(name, args)?;
            let code = int_of(name, &v)?;
            u32::try_from(code)
                .ok()
                .and_then(char::from_u32)
                .map(|c| Value::str(&c.to_string()))
                .ok_or_else(|| format!("chr() arg {code} not in range"))
        }
        _ => unreachable!("`{name}` is dispatched by `call`"),
    }
}

fn math(name: &str, args: &[Value]) -> Result<Value, String> {
    let x = |i: usize| -> Result<f64, String> {
        args.get(i)
            .ok_or_else(|| format!("{name}() is missing an argument"))
            .and_then(|v| float_of(name, v))
    };
    let unary = |f: fn(f64) -> f64| -> Result<Value, String> {
        if args.len() != 1 {
            return Err(format!(
                "{name}() takes exactly one argument ({} given)",
                args.len()
            ));
        }
        finite(name, f(x(0)?))
    };
    let binary = |f: fn(f64, f64) -> f64| -> Result<Value, String> {
        if args.len() != 2 {
            return Err(format!(
                "{name}() takes exactly 2 arguments ({} given)",
                args.len()
            ));
        }
        finite(name, f(x(0)?, x(1)?))
    };
    match name {
        "sin" => unary(f64::sin),
        "cos" => unary(f64::cos),
        "tan" => unary(f64::tan),
        "asin" => unary(f64::asin),
        "acos" => unary(f64::acos),
        "atan" => unary(f64::atan),
        "sinh" => unary(f64::sinh),
        "cosh" => unary(f64::cosh),
        "tanh" => unary(f64::tanh),
        "asinh" => unary(f64::asinh),
        "acosh" => unary(f64::acosh),
        "atanh" => unary(f64::atanh),
        "sqrt" => unary(f64::sqrt),
        "exp" => unary(f64::exp),
        "log10" => unary(f64::log10),
        "log2" => unary(f64::log2),
        "fabs" => unary(f64::abs),
        "degrees" => unary(f64::to_degrees),
        "radians" => unary(f64::to_radians),
        "atan2" => binary(f64::atan2),
        "pow" => binary(f64::powf),
        "fmod" => binary(|a, b| a % b),
        "hypot" => binary(f64::hypot),
        "copysign" => binary(f64::copysign),
        "log" => match args.len() {
            1 => finite(name, x(0)?.ln()),
            2 => finite(name, x(0)?.ln() / x(1)?.ln()),
            n => Err(format!("log() takes 1 or 2 arguments ({n} given)")),
        },
        "floor" | "ceil" | "trunc" => {
            let f = x(0)?;
            let r = match name {
                "floor" => f.floor(),
                "ceil" => f.ceil(),
                _ => f.trunc(),
            };
            if !r.is_finite() || r.abs() > 9.2e18 {
                return Err(format!("cannot convert {f} to an integer"));
            }
            Ok(Value::Int(r as i64))
        }
        "isnan" => Ok(Value::Bool(x(0)?.is_nan())),
        "isinf" => Ok(Value::Bool(x(0)?.is_infinite())),
        _ => Ok(Value::Bool(x(0)?.is_finite())),
    }
}

pub fn method(receiver: &Value, name: &str, args: Vec<Value>) -> Result<Value, String> {
    match receiver {
        Value::Str(s) => string_method(s, name, args),
        Value::List(list) => {
            let mut items = list.borrow_mut();
            match name {
                "pop" => {
                    let i = match args.as_slice() {
                        [] => -1,
                        [i] => int_of(name, i)?,
                        _ => return Err("pop() takes at most 1 argument".into()),
                    };
                    if items.is_empty() {
                        return Err("pop from empty list".into());
                    }
                    let at = position(i, items.len())?;
                    Ok(items.remove(at))
                }
                "append" => {
                    let [v] = take::<1>(name, args)?;
                    items.push(v);
                    Ok(Value::None)
                }
                "extend" => {
                    let [v] = take::<1>(name, args)?;
                    let more = v.items()?;
                    items.extend(more);
                    Ok(Value::None)
                }
                "insert" => {
                    let [i, v] = take::<2>(name, args)?;
                    let i = int_of(name, &i)?;
                    let len = items.len() as i64;
                    let at = if i < 0 { (i + len).max(0) } else { i.min(len) };
                    items.insert(at as usize, v);
                    Ok(Value::None)
                }
                "remove" => {
                    let [v] = take::<1>(name, args)?;
                    let at = items
                        .iter()
                        .position(|x| x.equals(&v))
                        .ok_or("list.remove(x): x not in list")?;
                    items.remove(at);
                    Ok(Value::None)
                }
                "reverse" => {
                    items.reverse();
                    Ok(Value::None)
                }
                "copy" => Ok(Value::list(items.clone())),
                _ => sequence_method(&items, name, args),
            }
        }
        Value::Tuple(items) => sequence_method(items, name, args),
        Value::Dict(dict) => match name {
            "keys" => Ok(Value::list(
                dict.borrow().iter().map(|(k, _)| k.clone()).collect(),
            )),
            "values" => Ok(Value::list(
                dict.borrow().iter().map(|(_, v)| v.clone()).collect(),
            )),
            "items" => Ok(Value::list(
                dict.borrow()
                    .iter()
                    .map(|(k, v)| Value::Tuple(Rc::from(vec![k.clone(), v.clone()])))
                    .collect(),
            )),
            "copy" => Ok(Value::dict(dict.borrow().clone())),
            "get" | "pop" => {
                let mut args = args.into_iter();
                let key = args.next().ok_or_else(|| format!("{name}() takes a key"))?;
                let default = args.next();
                let mut items = dict.borrow_mut();
                let found = items.iter().position(|(k, _)| k.equals(&key));
                match (found, name) {
                    (Some(i), "pop") => Ok(items.remove(i).1),
                    (Some(i), _) => Ok(items[i].1.clone()),
                    (None, "get") => Ok(default.unwrap_or(Value::None)),
                    (None, _) => default.ok_or_else(|| format!("key {} not found", key.repr())),
                }
            }
            _ => Err(format!("dict has no method '{name}'")),
        },
        other => Err(format!(
            "'{}' object has no method '{name}'",
            other.type_name()
        )),
    }
}

fn sequence_method(items: &[Value], name: &str, args: Vec<Value>) -> Result<Value, String> {
    let [v] = take::<1>(name, args)?;
    match name {
        "index" => items
            .iter()
            .position(|x| x.equals(&v))
            .map(|i| Value::Int(i as i64))
            .ok_or_else(|| format!("{} is not in the list", v.repr())),
        "count" => Ok(Value::Int(
            items.iter().filter(|x| x.equals(&v)).count() as i64
        )),
        _ => Err(format!("no method '{name}'")),
    }
}

fn string_method(s: &str, name: &str, args: Vec<Value>) -> Result<Value, String> {
    let strings = |v: Vec<&str>| Value::list(v.into_iter().map(Value::str).collect());
    match name {
        "split" | "rsplit" => {
            let separator = match args.first() {
                None | Some(Value::None) => None,
                Some(v) => Some(text_of(name, v)?.to_string()),
            };
            let limit = match args.get(1) {
                None => None,
                Some(v) => Some(int_of(name, v)?)
                    .filter(|n| *n >= 0)
                    .map(|n| n as usize),
            };
            if args.len() > 2 {
                return Err("split() takes at most 2 arguments".into());
            }
            match (separator, limit) {
                (Some(sep), _) if sep.is_empty() => Err("empty separator".into()),
                (Some(sep), None) => Ok(strings(s.split(sep.as_str()).collect())),
                (Some(sep), Some(n)) if name == "split" => {
                    Ok(strings(s.splitn(n + 1, sep.as_str()).collect()))
                }
                (Some(sep), Some(n)) => {
                    let mut parts: Vec<&str> = s.rsplitn(n + 1, sep.as_str()).collect();
                    parts.reverse();
                    Ok(strings(parts))
                }
                (None, None) => Ok(strings(s.split_whitespace().collect())),
                (None, Some(_)) => Err("split(None, maxsplit) is not supported".into()),
            }
        }
        "join" => {
            let [v] = take::<1>(name, args)?;
            let parts = v
                .items()?
                .iter()
                .map(|x| text_of("join", x).map(str::to_string))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Value::str(&parts.join(s)))
        }
        "format" => Ok(Value::str(&format(s, &args)?)),
        "upper" => Ok(Value::str(&s.to_uppercase())),
        "lower" => Ok(Value::str(&s.to_lowercase())),
        "title" | "capitalize" => {
            let mut out = String::new();
            let mut start = true;
            for c in s.chars() {
                if start {
                    out.extend(c.to_uppercase());
                } else {
                    out.extend(c.to_lowercase());
                }
                start = name == "title" && !c.is_alphanumeric();
            }
            Ok(Value::str(&out))
        }
        "isdigit" => Ok(Value::Bool(
            !s.is_empty() && s.chars().all(|c| c.is_ascii_digit()),
        )),
        "strip" | "lstrip" | "rstrip" => {
            let chars: Option<Vec<char>> = match args.first() {
                None | Some(Value::None) => None,
                Some(v) => Some(text_of(name, v)?.chars().collect()),
            };
            let matches = |c: char| {
                chars
                    .as_ref()
                    .map_or(c.is_whitespace(), |set| set.contains(&c))
            };
            Ok(Value::str(match name {
                "strip" => s.trim_matches(matches),
                "lstrip" => s.trim_start_matches(matches),
                _ => s.trim_end_matches(matches),
            }))
        }
        "replace" => {
            let [from, to] = take::<2>(name, args)?;
            Ok(Value::str(
                &s.replace(text_of(name, &from)?, text_of(name, &to)?),
            ))
        }
        "startswith" | "endswith" | "find" | "count" => {
            let [v] = take::<1>(name, args)?;
            let needle = text_of(name, &v)?;
            Ok(match name {
                "startswith" => Value::Bool(s.starts_with(needle)),
                "endswith" => Value::Bool(s.ends_with(needle)),
                "find" => Value::Int(s.find(needle).map_or(-1, |b| s[..b].chars().count() as i64)),
                _ => Value::Int(s.matches(needle).count() as i64),
            })
        }
        _ => Err(format!("str has no method '{name}'")),
    }
}
