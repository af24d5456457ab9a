//! `${}` expressions into tokens: names, numbers as Python reads them, string literals with
//! their escapes, and operators.

#[derive(Clone, Debug, PartialEq)]
pub(super) enum Token {
    Int(i64),
    Float(f64),
    Str(String),
    Name(String),
    Op(&'static str),
}

impl Token {
    pub(super) fn describe(&self) -> String {
        match self {
            Token::Int(i) => format!("number {i}"),
            Token::Float(f) => format!("number {f}"),
            Token::Str(s) => format!("string '{s}'"),
            Token::Name(n) => format!("'{n}'"),
            Token::Op(o) => format!("'{o}'"),
        }
    }
}

pub(super) const OPERATORS: [&str; 33] = [
    "**=", "//=", "**", "//", "==", "!=", "<=", ">=", "+=", "-=", "->", ":=", "<<", ">>", "+", "-",
    "*", "/", "%", "<", ">", "(", ")", "[", "]", "{", "}", ",", ":", ".", "=", "~", "@",
];

pub(super) fn lex(source: &str) -> Result<Vec<Token>, String> {
    let chars: Vec<char> = source.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(char::is_ascii_digit))
        {
            let start = i;
            while i < chars.len()
                && (chars[i].is_ascii_alphanumeric()
                    || chars[i] == '.'
                    || chars[i] == '_'
                    || ((chars[i] == '+' || chars[i] == '-')
                        && matches!(chars[i - 1], 'e' | 'E')
                        && !is_hex(&chars[start..i])))
            {
                i += 1;
            }
            let text: String = chars[start..i].iter().filter(|c| **c != '_').collect();
            tokens.push(number_token(&text)?);
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            let name: String = chars[start..i].iter().collect();
            if chars.get(i).is_some_and(|q| *q == '\'' || *q == '"')
                && matches!(
                    name.to_ascii_lowercase().as_str(),
                    "f" | "r" | "b" | "rb" | "br" | "fr" | "rf" | "u"
                )
            {
                if name.eq_ignore_ascii_case("u") {
                    continue;
                }
                return Err(format!("the string prefix {name}'...' is not supported"));
            }
            tokens.push(Token::Name(name));
        } else if c == '\'' || c == '"' {
            let (text, next) = string_literal(&chars, i)?;
            i = next;
            // Adjacent literals join, as in Python.
            if let Some(Token::Str(previous)) = tokens.last_mut() {
                previous.push_str(&text);
            } else {
                tokens.push(Token::Str(text));
            }
        } else {
            let rest: String = chars[i..chars.len().min(i + 3)].iter().collect();
            let op = OPERATORS
                .iter()
                .find(|op| rest.starts_with(**op))
                .ok_or_else(|| format!("unexpected character '{c}' in expression"))?;
            tokens.push(Token::Op(op));
            i += op.chars().count();
        }
    }
    Ok(tokens)
}

pub(super) fn is_hex(chars: &[char]) -> bool {
    chars.len() > 1 && chars[0] == '0' && matches!(chars[1], 'x' | 'X')
}

pub(super) fn number_token(text: &str) -> Result<Token, String> {
    let lower = text.to_ascii_lowercase();
    let radix = [("0x", 16), ("0o", 8), ("0b", 2)]
        .into_iter()
        .find(|(p, _)| lower.starts_with(p));
    if let Some((prefix, radix)) = radix {
        return i64::from_str_radix(&lower[prefix.len()..], radix)
            .map(Token::Int)
            .map_err(|_| format!("invalid number '{text}'"));
    }
    if lower.chars().all(|c| c.is_ascii_digit()) {
        return lower
            .parse()
            .map(Token::Int)
            .map_err(|_| format!("integer '{text}' is too large"));
    }
    lower
        .parse::<f64>()
        .map(Token::Float)
        .map_err(|_| format!("invalid number '{text}'"))
}

pub(super) fn string_literal(chars: &[char], start: usize) -> Result<(String, usize), String> {
    let quote = chars[start];
    let triple = chars.get(start + 1) == Some(&quote) && chars.get(start + 2) == Some(&quote);
    let mut i = start + if triple { 3 } else { 1 };
    let mut text = String::new();
    loop {
        let Some(&c) = chars.get(i) else {
            return Err("unterminated string in expression".into());
        };
        if c == quote
            && (!triple || (chars.get(i + 1) == Some(&quote) && chars.get(i + 2) == Some(&quote)))
        {
            return Ok((text, i + if triple { 3 } else { 1 }));
        }
        if c == '\\' {
            let escaped = chars.get(i + 1).copied().unwrap_or('\\');
            match escaped {
                'n' => text.push('\n'),
                't' => text.push('\t'),
                'r' => text.push('\r'),
                '0' => text.push('\0'),
                '\\' | '\'' | '"' => text.push(escaped),
                '\n' => {}
                other => {
                    text.push('\\');
                    text.push(other);
                }
            }
            i += 2;
        } else {
            text.push(c);
            i += 1;
        }
    }
}
