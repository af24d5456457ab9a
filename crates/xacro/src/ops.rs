//! Python's operators and comparisons on values, and the argument helpers the builtins and
//! the evaluator share: what both need, so that neither imports the other.

use crate::value::{check_repeat, Number, Value, MAX_ITEMS, MAX_STRING_BYTES};
use std::rc::Rc;

pub(crate) fn overflow() -> String {
    "integer overflow (beyond 64 bits)".into()
}

/// Exactly `N` positional arguments.
pub fn take<const N: usize>(name: &str, args: Vec<Value>) -> Result<[Value; N], String> {
    let count = args.len();
    args.try_into()
        .map_err(|_| format!("{name}() takes {N} argument(s) ({count} given)"))
}

/// A sequence index, negative from the end, checked against the length.
pub fn position(i: i64, len: usize) -> Result<usize, String> {
    let resolved = if i < 0 { i + len as i64 } else { i };
    if resolved < 0 || resolved >= len as i64 {
        return Err(format!("index {i} out of range (length {len})"));
    }
    Ok(resolved as usize)
}

/// Inserts or replaces `key`, keeping the first insertion's place, as Python's dict does.
pub fn dict_insert(items: &mut Vec<(Value, Value)>, key: Value, value: Value) {
    if let Some(slot) = items.iter_mut().find(|(k, _)| k.equals(&key)) {
        slot.1 = value;
    } else {
        items.push((key, value));
    }
}

pub fn eval_binary(op: &str, a: &Value, b: &Value) -> Result<Value, String> {
    if let (Some(x), Some(y)) = (a.number(), b.number()) {
        return arithmetic(op, x, y);
    }
    match (op, a, b) {
        ("+", Value::Str(x), Value::Str(y)) => {
            check_repeat(x.len() + y.len(), 1, MAX_STRING_BYTES)?;
            Ok(Value::str(&format!("{x}{y}")))
        }
        ("+", Value::List(x), Value::List(y)) => {
            check_repeat(x.borrow().len() + y.borrow().len(), 1, MAX_ITEMS)?;
            let mut items = x.borrow().clone();
            items.extend(y.borrow().iter().cloned());
            Ok(Value::list(items))
        }
        ("+", Value::Tuple(x), Value::Tuple(y)) => {
            check_repeat(x.len() + y.len(), 1, MAX_ITEMS)?;
            Ok(Value::Tuple(x.iter().chain(y.iter()).cloned().collect()))
        }
        ("*", Value::Str(s), Value::Int(n)) | ("*", Value::Int(n), Value::Str(s)) => {
            let count = check_repeat(s.len(), *n, MAX_STRING_BYTES)?;
            Ok(Value::str(&s.repeat(count)))
        }
        ("*", Value::List(l), Value::Int(n)) | ("*", Value::Int(n), Value::List(l)) => {
            let items = l.borrow();
            let count = check_repeat(items.len(), *n, MAX_ITEMS)?;
            // `[] * 2**61` is empty: looping over the count would run for years (found by
            // fuzzing).
            let count = if items.is_empty() { 0 } else { count };
            let mut out = Vec::with_capacity(items.len() * count);
            for _ in 0..count {
                out.extend(items.iter().cloned());
            }
            Ok(Value::list(out))
        }
        ("%", Value::Str(format), args) => crate::format::percent_format(format, args),
        _ => Err(format!(
            "unsupported operand type(s) for {op}: '{}' and '{}'",
            a.type_name(),
            b.type_name()
        )),
    }
}

fn arithmetic(op: &str, x: Number, y: Number) -> Result<Value, String> {
    use Number::Int;
    let float = |f: f64| Ok(Value::Float(f));
    match (op, x, y) {
        ("+", Int(a), Int(b)) => a.checked_add(b).map(Value::Int).ok_or_else(overflow),
        ("-", Int(a), Int(b)) => a.checked_sub(b).map(Value::Int).ok_or_else(overflow),
        ("*", Int(a), Int(b)) => a.checked_mul(b).map(Value::Int).ok_or_else(overflow),
        ("+", a, b) => float(a.as_f64() + b.as_f64()),
        ("-", a, b) => float(a.as_f64() - b.as_f64()),
        ("*", a, b) => float(a.as_f64() * b.as_f64()),
        ("/", _, b) if b.as_f64() == 0.0 => Err("division by zero".into()),
        ("/", a, b) => float(a.as_f64() / b.as_f64()),
        ("//" | "%", _, b) if b.as_f64() == 0.0 => Err("integer division or modulo by zero".into()),
        ("//", Int(a), Int(b)) => Ok(Value::Int(
            a.div_euclid(b) - i64::from(b < 0 && a.rem_euclid(b) != 0),
        )),
        ("%", Int(a), Int(b)) => {
            let r = a % b;
            Ok(Value::Int(if r != 0 && (r < 0) != (b < 0) {
                r + b
            } else {
                r
            }))
        }
        ("//", a, b) => float((a.as_f64() / b.as_f64()).floor()),
        ("%", a, b) => {
            let (a, b) = (a.as_f64(), b.as_f64());
            let r = a % b;
            float(if r != 0.0 && (r < 0.0) != (b < 0.0) {
                r + b
            } else {
                r
            })
        }
        ("**", Int(a), Int(b)) if b >= 0 => u32::try_from(b)
            .ok()
            .and_then(|b| a.checked_pow(b))
            .map(Value::Int)
            .ok_or_else(overflow),
        ("**", a, b) => float(a.as_f64().powf(b.as_f64())),
        _ => Err(format!("the operator '{op}' is not supported")),
    }
}

pub(crate) fn compare(op: &str, a: &Value, b: &Value) -> Result<bool, String> {
    match op {
        "==" => Ok(a.equals(b)),
        "!=" => Ok(!a.equals(b)),
        "is" => Ok(identical(a, b)),
        "is not" => Ok(!identical(a, b)),
        "in" => contains(b, a),
        "not in" => contains(b, a).map(|c| !c),
        _ => {
            let ordering = order(a, b)?;
            Ok(match op {
                "<" => ordering.is_lt(),
                ">" => ordering.is_gt(),
                "<=" => ordering.is_le(),
                _ => ordering.is_ge(),
            })
        }
    }
}

pub(crate) fn identical(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::None, Value::None) => true,
        (Value::Bool(x), Value::Bool(y)) => x == y,
        (Value::List(x), Value::List(y)) => Rc::ptr_eq(x, y),
        (Value::Dict(x), Value::Dict(y)) => Rc::ptr_eq(x, y),
        _ => false,
    }
}

/// Python's ordering of two values (numbers, strings, lists and tuples).
pub fn order(a: &Value, b: &Value) -> Result<std::cmp::Ordering, String> {
    if let (Some(x), Some(y)) = (a.number(), b.number()) {
        return x
            .as_f64()
            .partial_cmp(&y.as_f64())
            .ok_or_else(|| "cannot order nan".to_string());
    }
    match (a, b) {
        (Value::Str(x), Value::Str(y)) => Ok(x.cmp(y)),
        (Value::List(_) | Value::Tuple(_), Value::List(_) | Value::Tuple(_))
            if a.type_name() == b.type_name() =>
        {
            let (x, y) = (a.items()?, b.items()?);
            for (p, q) in x.iter().zip(&y) {
                let o = order(p, q)?;
                if o.is_ne() {
                    return Ok(o);
                }
            }
            Ok(x.len().cmp(&y.len()))
        }
        _ => Err(format!(
            "'<' not supported between instances of '{}' and '{}'",
            a.type_name(),
            b.type_name()
        )),
    }
}

pub(crate) fn contains(container: &Value, item: &Value) -> Result<bool, String> {
    match (container, item) {
        (Value::Str(s), Value::Str(sub)) => Ok(s.contains(sub.as_ref())),
        (Value::Str(_), other) => Err(format!(
            "'in <string>' requires string as left operand, not {}",
            other.type_name()
        )),
        _ => Ok(container.items()?.iter().any(|x| x.equals(item))),
    }
}
