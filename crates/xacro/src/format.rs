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

/// A conversion as `str.format`'s spec and `%` both describe it: fill and alignment, sign,
/// zero padding, width, precision and the type.
#[derive(Default)]
struct Spec {
    fill: char,
    /// `<`, `>`, `^` or `=` (padding after the sign); None for the type's default.
    align: Option<char>,
    /// `+`, `-` or ` `.
    sign: Option<char>,
    width: usize,
    precision: Option<usize>,
    /// `%`'s precision of an integer: the fewest digits, zeros in front.
    min_digits: Option<usize>,
    kind: Option<char>,
}

/// The widest field and the most digits a conversion may ask for: Python would build a
/// string of any size, and a description has no use for one longer than this.
const MAX_FIELD: usize = 1000;

fn bounded(n: usize, spec: &str) -> Result<usize, String> {
    if n > MAX_FIELD {
        Err(format!(
            "format spec '{spec}': widths and precisions above {MAX_FIELD} are refused"
        ))
    } else {
        Ok(n)
    }
}

/// Parses `str.format`'s spec: `[[fill]align][sign][0][width][.precision][type]`.
fn parse_spec(spec: &str) -> Result<Spec, String> {
    let unsupported = || format!("format spec '{spec}' is not supported");
    let chars: Vec<char> = spec.chars().collect();
    let mut i = 0;
    let mut out = Spec {
        fill: ' ',
        ..Spec::default()
    };
    let is_align = |c: char| matches!(c, '<' | '>' | '^' | '=');
    if chars.len() >= 2 && is_align(chars[1]) {
        out.fill = chars[0];
        out.align = Some(chars[1]);
        i = 2;
    } else if !chars.is_empty() && is_align(chars[0]) {
        out.align = Some(chars[0]);
        i = 1;
    }
    if let Some(&c @ ('+' | '-' | ' ')) = chars.get(i) {
        out.sign = Some(c);
        i += 1;
    }
    if chars.get(i) == Some(&'0') {
        if out.align.is_none() {
            out.fill = '0';
            out.align = Some('=');
        }
        i += 1;
    }
    let digits = |i: &mut usize| -> Option<usize> {
        let start = *i;
        while chars.get(*i).is_some_and(char::is_ascii_digit) {
            *i += 1;
        }
        (start < *i).then(|| chars[start..*i].iter().collect::<String>().parse().ok())?
    };
    if let Some(w) = digits(&mut i) {
        out.width = bounded(w, spec)?;
    }
    if chars.get(i) == Some(&'.') {
        i += 1;
        out.precision = Some(bounded(digits(&mut i).ok_or_else(unsupported)?, spec)?);
    }
    if let Some(&k) = chars.get(i) {
        if !"sdifFeEgGxXo%".contains(k) {
            return Err(unsupported());
        }
        out.kind = Some(k);
        i += 1;
    }
    if i != chars.len() {
        return Err(unsupported());
    }
    Ok(out)
}

/// `value` converted by `spec`, padded to its width.
fn convert(value: &Value, spec: &Spec, written: &str) -> Result<String, String> {
    let misapplied = || {
        format!(
            "format spec '{written}' does not apply to {}",
            value.type_name()
        )
    };
    let number = value.number().filter(|_| !matches!(value, Value::Str(_)));
    let (negative, body) = match (spec.kind, number) {
        (Some('s'), _) | (None, None) => {
            let text = value.to_text();
            let text = match spec.precision {
                Some(p) => text.chars().take(p).collect(),
                None => text,
            };
            return Ok(pad(&text, "", spec, '<'));
        }
        (_, None) => return Err(misapplied()),
        (Some('d' | 'i'), Some(Number::Int(i))) => (i < 0, i.unsigned_abs().to_string()),
        (Some('x' | 'X' | 'o'), Some(Number::Int(i))) => {
            let text = match spec.kind {
                Some('x') => format!("{:x}", i.unsigned_abs()),
                Some('X') => format!("{:X}", i.unsigned_abs()),
                _ => format!("{:o}", i.unsigned_abs()),
            };
            (i < 0, text)
        }
        (Some('d' | 'i' | 'x' | 'X' | 'o'), Some(Number::Float(_))) => return Err(misapplied()),
        (None, Some(Number::Int(i))) => (i < 0, i.unsigned_abs().to_string()),
        (kind, Some(n)) => {
            let f = n.as_f64();
            let text = match kind {
                Some('f' | 'F') => fixed(f.abs(), spec.precision.unwrap_or(6)),
                Some('e' | 'E') => exponential(f.abs(), spec.precision.unwrap_or(6)),
                Some('%') => format!("{}%", fixed(100.0 * f.abs(), spec.precision.unwrap_or(6))),
                Some('g' | 'G') => general(f.abs(), spec.precision.unwrap_or(6), false),
                _ => match spec.precision {
                    Some(p) => general(f.abs(), p, true),
                    None => float_repr(f.abs()),
                },
            };
            let text = if matches!(kind, Some('F' | 'E' | 'G')) {
                text.to_uppercase()
            } else {
                text
            };
            (f.is_sign_negative() && !f.is_nan(), text)
        }
    };
    let body = match spec.min_digits {
        Some(n) if body.len() < n => format!("{}{body}", "0".repeat(n - body.len())),
        _ => body,
    };
    let sign = match (negative, spec.sign) {
        (true, _) => "-",
        (false, Some('+')) => "+",
        (false, Some(' ')) => " ",
        _ => "",
    };
    Ok(pad(&body, sign, spec, '>'))
}

fn pad(body: &str, sign: &str, spec: &Spec, default: char) -> String {
    let length = body.chars().count() + sign.chars().count();
    let fill = |n: usize| spec.fill.to_string().repeat(n);
    let missing = spec.width.saturating_sub(length);
    match spec.align.unwrap_or(default) {
        '<' => format!("{sign}{body}{}", fill(missing)),
        '^' => format!(
            "{}{sign}{body}{}",
            fill(missing / 2),
            fill(missing - missing / 2)
        ),
        '=' => format!("{sign}{}{body}", fill(missing)),
        _ => format!("{}{sign}{body}", fill(missing)),
    }
}

fn fixed(f: f64, precision: usize) -> String {
    if !f.is_finite() {
        return float_repr(f);
    }
    format!("{f:.precision$}")
}

fn exponential(f: f64, precision: usize) -> String {
    if !f.is_finite() {
        return float_repr(f);
    }
    let t = format!("{f:.precision$e}");
    let (m, e) = t.split_once('e').expect("an exponent");
    let e: i32 = e.parse().expect("an integer exponent");
    format!("{m}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
}

/// Python's `g` (and, with `keep_point`, the float's conversion with a precision and no
/// type): `precision` significant digits, fixed when the exponent is from -4 below the
/// precision, trailing zeros dropped.
fn general(f: f64, precision: usize, keep_point: bool) -> String {
    if !f.is_finite() {
        return float_repr(f);
    }
    let p = precision.max(1);
    let rounded = format!("{f:.*e}", p - 1);
    let exponent: i32 = rounded
        .split_once('e')
        .expect("an exponent")
        .1
        .parse()
        .expect("an integer exponent");
    let strip = |t: String| -> String {
        if t.contains('.') {
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            t
        }
    };
    if (-4..p as i32).contains(&exponent) {
        let t = strip(fixed(f, (p as i32 - 1 - exponent) as usize));
        if keep_point && !t.contains('.') {
            format!("{t}.0")
        } else {
            t
        }
    } else {
        let t = exponential(f, p - 1);
        let (m, e) = t.split_once('e').expect("an exponent");
        format!("{}e{e}", strip(m.to_string()))
    }
}

pub(crate) fn format_spec(value: &Value, spec: &str) -> Result<String, String> {
    if spec.is_empty() {
        return Ok(value.to_text());
    }
    convert(value, &parse_spec(spec)?, spec)
}

/// `'...' % args`: `%[flags][width][.precision]type` with the flags `-`, `+`, ` ` and `0`
/// and the types `s r d i f F e E g G x X o`, and `%%`.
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
        let mut written = String::from("%");
        let mut spec = Spec {
            fill: ' ',
            ..Spec::default()
        };
        while let Some(&flag @ ('-' | '+' | ' ' | '0')) = chars.peek() {
            written.push(flag);
            chars.next();
            match flag {
                '-' => spec.align = Some('<'),
                '0' => spec.fill = '0',
                sign => spec.sign = Some(if spec.sign == Some('+') { '+' } else { sign }),
            }
        }
        let mut number = |chars: &mut std::iter::Peekable<std::str::Chars>| -> Option<usize> {
            let mut digits = String::new();
            while let Some(&d) = chars.peek().filter(|d| d.is_ascii_digit()) {
                digits.push(d);
                chars.next();
            }
            written.push_str(&digits);
            digits.parse().ok()
        };
        if let Some(w) = number(&mut chars) {
            spec.width = bounded(w, template)?;
        }
        if chars.peek() == Some(&'.') {
            chars.next();
            spec.precision = Some(bounded(number(&mut chars).unwrap_or(0), template)?);
        }
        let kind = chars.next().ok_or("incomplete format")?;
        if kind == '%' {
            out.push('%');
            continue;
        }
        let value = values
            .next()
            .ok_or("not enough arguments for format string")?;
        if spec.align == Some('<') {
            // `%-05d` pads with spaces on the right: `-` overrides `0`.
            spec.fill = ' ';
        } else if spec.fill == '0' {
            spec.align = Some('=');
        } else {
            spec.align = Some('>');
        }
        let is_number = value.number().is_some() && !matches!(value, Value::Str(_));
        let text = match kind {
            's' => {
                spec.kind = Some('s');
                convert(&value, &spec, &written)?
            }
            'r' => pad(&value.repr(), "", &spec, '>'),
            'd' | 'i' | 'x' | 'X' | 'o' if is_number => {
                // `%d` truncates a float, where `{:d}` refuses it; a precision is the fewest
                // digits.
                let whole = match value.number() {
                    Some(Number::Float(f)) if f.is_finite() => Value::Int(f.trunc() as i64),
                    Some(Number::Float(_)) => {
                        return Err(format!("%{kind} format: cannot convert {}", value.repr()))
                    }
                    _ => value.clone(),
                };
                spec.kind = Some(kind);
                spec.min_digits = spec.precision.take();
                convert(&whole, &spec, &written)?
            }
            'f' | 'F' | 'e' | 'E' | 'g' | 'G' if is_number => {
                spec.kind = Some(kind);
                convert(&value, &spec, &written)?
            }
            'd' | 'i' | 'x' | 'X' | 'o' | 'f' | 'F' | 'e' | 'E' | 'g' | 'G' => {
                return Err(format!(
                    "%{kind} format: a number is required, not {}",
                    value.type_name()
                ))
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
