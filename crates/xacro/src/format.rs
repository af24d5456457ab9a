//! Python's string formatting as xacro expressions use it: `str.format` with format specs,
//! and `'...' % args`.

use crate::value::{float_repr, Number, Value};

/// `str.format`: `{}`, `{0}`, `{{`/`}}`, and the specs `.Nf`, `.Ne`, `.Ng`, `d`, `s`, `N` (width).
pub(crate) fn format(template: &str, args: &[Value]) -> Result<String, String> {
    let mut out = String::new();
    let mut next = 0;
    let mut chars = template.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '{' if chars.peek() == Some(&'{') => {
                chars.next();
                out.push('{');
            }
            '}' if chars.peek() == Some(&'}') => {
                chars.next();
                out.push('}');
            }
            '{' => {
                let mut field = String::new();
                loop {
                    match chars.next() {
                        Some('}') => break,
                        Some(c) => field.push(c),
                        None => return Err("unmatched '{' in format string".into()),
                    }
                }
                let (index, spec) = field.split_once(':').unwrap_or((&field, ""));
                let i = if index.is_empty() {
                    next += 1;
                    next - 1
                } else {
                    index
                        .parse::<usize>()
                        .map_err(|_| format!("format field '{{{index}}}' is not supported"))?
                };
                let value = args
                    .get(i)
                    .ok_or_else(|| format!("format index {i} out of range"))?;
                out.push_str(&format_spec(value, spec)?);
            }
            '}' => return Err("single '}' in format string".into()),
            c => out.push(c),
        }
    }
    Ok(out)
}

pub(crate) fn format_spec(value: &Value, spec: &str) -> Result<String, String> {
    if spec.is_empty() {
        return Ok(value.to_text());
    }
    let (body, kind) = match spec.chars().last() {
        Some(k @ ('f' | 'e' | 'g' | 'd' | 's')) => (&spec[..spec.len() - 1], Some(k)),
        _ => (spec, None),
    };
    let (width, precision) = match body.split_once('.') {
        Some((w, p)) => (
            w,
            Some(
                p.parse::<usize>()
                    .map_err(|_| format!("format spec '{spec}' is not supported"))?,
            ),
        ),
        None => (body, None),
    };
    let width: usize = if width.is_empty() {
        0
    } else {
        width
            .parse()
            .map_err(|_| format!("format spec '{spec}' is not supported"))?
    };
    let text = match (kind, value.number()) {
        (Some('f'), Some(n)) => format!("{:.*}", precision.unwrap_or(6), n.as_f64()),
        (Some('e'), Some(n)) => {
            let t = format!("{:.*e}", precision.unwrap_or(6), n.as_f64());
            let (m, e) = t.split_once('e').expect("an exponent");
            let e: i32 = e.parse().expect("an integer exponent");
            format!("{m}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
        }
        (Some('g'), Some(n)) => float_repr(n.as_f64()),
        (Some('d'), Some(Number::Int(i))) => i.to_string(),
        (Some('s') | None, _) => value.to_text(),
        _ => {
            return Err(format!(
                "format spec '{spec}' does not apply to {}",
                value.type_name()
            ))
        }
    };
    let pad = width.saturating_sub(text.chars().count());
    Ok(if value.number().is_some() {
        format!("{}{text}", " ".repeat(pad))
    } else {
        format!("{text}{}", " ".repeat(pad))
    })
}

/// `'...' % args`: `%s`, `%d`, `%f`, `%.Nf`, `%r`, `%%`.
pub fn percent_format(template: &str, args: &Value) -> Result<Value, String> {
    let values = match args {
        Value::Tuple(t) => t.to_vec(),
        other => vec![other.clone()],
    };
    let mut values = values.into_iter();
    let mut out = String::new();
    let mut chars = template.chars().peekable();
    while let Some(c) = chars.next() {
        if c != '%' {
            out.push(c);
            continue;
        }
        let mut spec = String::new();
        while let Some(&d) = chars.peek() {
            if d.is_ascii_digit() || d == '.' {
                spec.push(d);
                chars.next();
            } else {
                break;
            }
        }
        let kind = chars.next().ok_or("incomplete format")?;
        if kind == '%' {
            out.push('%');
            continue;
        }
        let value = values
            .next()
            .ok_or("not enough arguments for format string")?;
        let text = match kind {
            's' => value.to_text(),
            'r' => value.repr(),
            'd' | 'i' => match value.number() {
                Some(n) => format!("{}", n.as_f64().trunc() as i64),
                None => return Err("%d format: a number is required".into()),
            },
            'f' | 'e' | 'g' => {
                let precision = spec
                    .split_once('.')
                    .map(|(_, p)| p.to_string())
                    .unwrap_or_default();
                let spec = if precision.is_empty() {
                    kind.to_string()
                } else {
                    format!(".{precision}{kind}")
                };
                format_spec(&value, &spec)?
            }
            other => return Err(format!("format character '%{other}' is not supported")),
        };
        out.push_str(&text);
    }
    if values.next().is_some() {
        return Err("not all arguments converted during string formatting".into());
    }
    Ok(Value::str(&out))
}
