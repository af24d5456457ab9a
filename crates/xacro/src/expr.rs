//! `${...}` expressions: the subset of Python that robot descriptions use. Literals (numbers,
//! strings, lists, tuples, dicts), names, arithmetic (`+ - * / // % **`), comparisons
//! (chained, `in`, `not in`, `is`), `and`/`or`/`not`, `a if c else b`, calls with keyword
//! arguments, attributes, indexing and slices, and list comprehensions. Anything else (lambda,
//! sets, generators, f-strings) is refused by name, so a user sees which construct is missing.

use crate::ops::{compare, dict_insert, eval_binary, overflow, position, take};
use crate::value::{Number, Table, Value};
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
    let mut parser = Parser { tokens, at: 0 };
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
    }
    .eval(&expr)
}

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Int(i64),
    Float(f64),
    Str(String),
    Name(String),
    Op(&'static str),
}

impl Token {
    fn describe(&self) -> String {
        match self {
            Token::Int(i) => format!("number {i}"),
            Token::Float(f) => format!("number {f}"),
            Token::Str(s) => format!("string '{s}'"),
            Token::Name(n) => format!("'{n}'"),
            Token::Op(o) => format!("'{o}'"),
        }
    }
}

const OPERATORS: [&str; 33] = [
    "**=", "//=", "**", "//", "==", "!=", "<=", ">=", "+=", "-=", "->", ":=", "<<", ">>", "+", "-",
    "*", "/", "%", "<", ">", "(", ")", "[", "]", "{", "}", ",", ":", ".", "=", "~", "@",
];

fn lex(source: &str) -> Result<Vec<Token>, String> {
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

fn is_hex(chars: &[char]) -> bool {
    chars.len() > 1 && chars[0] == '0' && matches!(chars[1], 'x' | 'X')
}

fn number_token(text: &str) -> Result<Token, String> {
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

fn string_literal(chars: &[char], start: usize) -> Result<(String, usize), String> {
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

#[derive(Clone, Debug)]
enum Expr {
    Const(Value),
    Name(String),
    Neg(Box<Expr>),
    Pos(Box<Expr>),
    Not(Box<Expr>),
    Binary(&'static str, Box<Expr>, Box<Expr>),
    And(Box<Expr>, Box<Expr>),
    Or(Box<Expr>, Box<Expr>),
    Compare(Box<Expr>, Vec<(&'static str, Expr)>),
    IfElse(Box<Expr>, Box<Expr>, Box<Expr>),
    Call(Box<Expr>, Vec<Expr>, Vec<(String, Expr)>),
    Attr(Box<Expr>, String),
    Index(Box<Expr>, Box<Expr>),
    Slice(Box<Expr>, [Option<Box<Expr>>; 3]),
    List(Vec<Expr>),
    Tuple(Vec<Expr>),
    Dict(Vec<(Expr, Expr)>),
    ListComp(Box<Expr>, Vec<Clause>),
}

#[derive(Clone, Debug)]
struct Clause {
    targets: Vec<String>,
    iter: Expr,
    conditions: Vec<Expr>,
}

/// A call's positional and keyword arguments.
type Arguments = (Vec<Expr>, Vec<(String, Expr)>);

struct Parser {
    tokens: Vec<Token>,
    at: usize,
}

impl Parser {
    fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.at)
    }

    fn is_op(&self, op: &str) -> bool {
        matches!(self.peek(), Some(Token::Op(o)) if *o == op)
    }

    fn is_keyword(&self, word: &str) -> bool {
        matches!(self.peek(), Some(Token::Name(n)) if n == word)
    }

    fn eat_op(&mut self, op: &str) -> bool {
        let found = self.is_op(op);
        if found {
            self.at += 1;
        }
        found
    }

    fn eat_keyword(&mut self, word: &str) -> bool {
        let found = self.is_keyword(word);
        if found {
            self.at += 1;
        }
        found
    }

    fn expect_op(&mut self, op: &str) -> Result<(), String> {
        if self.eat_op(op) {
            Ok(())
        } else {
            Err(match self.peek() {
                Some(t) => format!("expected '{op}', found {}", t.describe()),
                None => format!("expected '{op}' at the end of the expression"),
            })
        }
    }

    fn test(&mut self) -> Result<Expr, String> {
        if self.is_keyword("lambda") {
            return Err("lambda expressions are not supported".into());
        }
        let value = self.or_test()?;
        if self.eat_keyword("if") {
            let condition = self.or_test()?;
            if !self.eat_keyword("else") {
                return Err("expected 'else' in a conditional expression".into());
            }
            let otherwise = self.test()?;
            return Ok(Expr::IfElse(
                Box::new(condition),
                Box::new(value),
                Box::new(otherwise),
            ));
        }
        Ok(value)
    }

    fn or_test(&mut self) -> Result<Expr, String> {
        let mut left = self.and_test()?;
        while self.eat_keyword("or") {
            left = Expr::Or(Box::new(left), Box::new(self.and_test()?));
        }
        Ok(left)
    }

    fn and_test(&mut self) -> Result<Expr, String> {
        let mut left = self.not_test()?;
        while self.eat_keyword("and") {
            left = Expr::And(Box::new(left), Box::new(self.not_test()?));
        }
        Ok(left)
    }

    fn not_test(&mut self) -> Result<Expr, String> {
        if self.eat_keyword("not") {
            return Ok(Expr::Not(Box::new(self.not_test()?)));
        }
        self.comparison()
    }

    fn comparison(&mut self) -> Result<Expr, String> {
        let first = self.arith()?;
        let mut rest = Vec::new();
        loop {
            let op = if let Some(Token::Op(o)) = self.peek() {
                match *o {
                    "<" | ">" | "==" | "!=" | "<=" | ">=" => {
                        let o = *o;
                        self.at += 1;
                        o
                    }
                    _ => break,
                }
            } else if self.eat_keyword("in") {
                "in"
            } else if self.is_keyword("not")
                && matches!(self.tokens.get(self.at + 1), Some(Token::Name(n)) if n == "in")
            {
                self.at += 2;
                "not in"
            } else if self.eat_keyword("is") {
                if self.eat_keyword("not") {
                    "is not"
                } else {
                    "is"
                }
            } else {
                break;
            };
            rest.push((op, self.arith()?));
        }
        Ok(if rest.is_empty() {
            first
        } else {
            Expr::Compare(Box::new(first), rest)
        })
    }

    fn arith(&mut self) -> Result<Expr, String> {
        let mut left = self.term()?;
        loop {
            let op = if self.eat_op("+") {
                "+"
            } else if self.eat_op("-") {
                "-"
            } else {
                break;
            };
            left = Expr::Binary(op, Box::new(left), Box::new(self.term()?));
        }
        Ok(left)
    }

    fn term(&mut self) -> Result<Expr, String> {
        let mut left = self.factor()?;
        loop {
            let op = ["*", "/", "//", "%"].into_iter().find(|op| self.is_op(op));
            let Some(op) = op else { break };
            self.at += 1;
            left = Expr::Binary(op, Box::new(left), Box::new(self.factor()?));
        }
        Ok(left)
    }

    fn factor(&mut self) -> Result<Expr, String> {
        if self.eat_op("-") {
            return Ok(Expr::Neg(Box::new(self.factor()?)));
        }
        if self.eat_op("+") {
            return Ok(Expr::Pos(Box::new(self.factor()?)));
        }
        if self.is_op("~") {
            return Err("the bitwise operator '~' is not supported".into());
        }
        let base = self.primary()?;
        if self.eat_op("**") {
            return Ok(Expr::Binary("**", Box::new(base), Box::new(self.factor()?)));
        }
        Ok(base)
    }

    fn primary(&mut self) -> Result<Expr, String> {
        let mut value = self.atom()?;
        loop {
            if self.eat_op("(") {
                let (args, kwargs) = self.arguments()?;
                value = Expr::Call(Box::new(value), args, kwargs);
            } else if self.eat_op("[") {
                value = self.subscript(value)?;
            } else if self.eat_op(".") {
                match self.peek().cloned() {
                    Some(Token::Name(n)) => {
                        self.at += 1;
                        value = Expr::Attr(Box::new(value), n);
                    }
                    _ => return Err("expected a name after '.'".into()),
                }
            } else {
                return Ok(value);
            }
        }
    }

    fn arguments(&mut self) -> Result<Arguments, String> {
        let mut args = Vec::new();
        let mut kwargs = Vec::new();
        while !self.eat_op(")") {
            if self.is_op("*") || self.is_op("**") {
                return Err("argument unpacking (*args, **kwargs) is not supported".into());
            }
            let keyword = match (self.peek(), self.tokens.get(self.at + 1)) {
                (Some(Token::Name(n)), Some(Token::Op("="))) => Some(n.clone()),
                _ => None,
            };
            if let Some(name) = keyword {
                self.at += 2;
                kwargs.push((name, self.test()?));
            } else {
                let arg = self.test()?;
                if self.is_keyword("for") {
                    return Err(
                        "generator expressions are not supported; use a list comprehension [...]"
                            .into(),
                    );
                }
                args.push(arg);
            }
            if !self.eat_op(",") {
                self.expect_op(")")?;
                break;
            }
        }
        Ok((args, kwargs))
    }

    fn subscript(&mut self, value: Expr) -> Result<Expr, String> {
        let mut parts: [Option<Box<Expr>>; 3] = [None, None, None];
        let mut colons = 0;
        loop {
            if self.eat_op("]") {
                break;
            }
            if self.eat_op(":") {
                colons += 1;
                if colons > 2 {
                    return Err("too many ':' in a slice".into());
                }
                continue;
            }
            parts[colons] = Some(Box::new(self.test()?));
            if !self.is_op(":") {
                self.expect_op("]")?;
                break;
            }
        }
        if colons == 0 {
            let index = parts[0].take().ok_or("empty index '[]'")?;
            Ok(Expr::Index(Box::new(value), index))
        } else {
            Ok(Expr::Slice(Box::new(value), parts))
        }
    }

    fn atom(&mut self) -> Result<Expr, String> {
        let token = self
            .peek()
            .cloned()
            .ok_or("the expression ends where a value was expected")?;
        self.at += 1;
        match token {
            Token::Int(i) => Ok(Expr::Const(Value::Int(i))),
            Token::Float(f) => Ok(Expr::Const(Value::Float(f))),
            Token::Str(s) => Ok(Expr::Const(Value::str(&s))),
            Token::Name(n) => match n.as_str() {
                "True" => Ok(Expr::Const(Value::Bool(true))),
                "False" => Ok(Expr::Const(Value::Bool(false))),
                "None" => Ok(Expr::Const(Value::None)),
                "yield" | "await" | "lambda" | "for" | "if" | "else" | "and" | "or" | "in"
                | "is" => Err(format!("unexpected keyword '{n}'")),
                _ => Ok(Expr::Name(n)),
            },
            Token::Op("(") => {
                if self.eat_op(")") {
                    return Ok(Expr::Tuple(Vec::new()));
                }
                let first = self.test()?;
                if self.is_keyword("for") {
                    return Err(
                        "generator expressions are not supported; use a list comprehension [...]"
                            .into(),
                    );
                }
                if self.eat_op(")") {
                    return Ok(first);
                }
                let mut items = vec![first];
                while self.eat_op(",") {
                    if self.is_op(")") {
                        break;
                    }
                    items.push(self.test()?);
                }
                self.expect_op(")")?;
                Ok(Expr::Tuple(items))
            }
            Token::Op("[") => {
                if self.eat_op("]") {
                    return Ok(Expr::List(Vec::new()));
                }
                let first = self.test()?;
                if self.is_keyword("for") {
                    let clauses = self.comprehension()?;
                    self.expect_op("]")?;
                    return Ok(Expr::ListComp(Box::new(first), clauses));
                }
                let mut items = vec![first];
                while self.eat_op(",") {
                    if self.is_op("]") {
                        break;
                    }
                    items.push(self.test()?);
                }
                self.expect_op("]")?;
                Ok(Expr::List(items))
            }
            Token::Op("{") => {
                let mut items = Vec::new();
                while !self.eat_op("}") {
                    let key = self.test()?;
                    if !self.eat_op(":") {
                        return Err("set literals and dict comprehensions are not supported".into());
                    }
                    let value = self.test()?;
                    if self.is_keyword("for") {
                        return Err("dict comprehensions are not supported".into());
                    }
                    items.push((key, value));
                    if !self.eat_op(",") {
                        self.expect_op("}")?;
                        break;
                    }
                }
                Ok(Expr::Dict(items))
            }
            Token::Op(op) => Err(format!("the operator '{op}' is not supported here")),
        }
    }

    fn comprehension(&mut self) -> Result<Vec<Clause>, String> {
        let mut clauses = Vec::new();
        while self.eat_keyword("for") {
            let mut targets = Vec::new();
            loop {
                match self.peek().cloned() {
                    Some(Token::Name(n)) if n != "in" => {
                        self.at += 1;
                        targets.push(n);
                    }
                    _ => return Err("expected a name after 'for'".into()),
                }
                if !self.eat_op(",") {
                    break;
                }
            }
            if !self.eat_keyword("in") {
                return Err("expected 'in' in a list comprehension".into());
            }
            let iter = self.or_test()?;
            let mut conditions = Vec::new();
            while self.eat_keyword("if") {
                conditions.push(self.or_test()?);
            }
            clauses.push(Clause {
                targets,
                iter,
                conditions,
            });
        }
        Ok(clauses)
    }
}

struct Evaluator<'h> {
    host: &'h mut dyn Host,
    /// Comprehension variables, innermost last.
    locals: Vec<(String, Value)>,
}

impl Evaluator<'_> {
    fn eval(&mut self, expr: &Expr) -> Result<Value, String> {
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
            out.push(self.eval(element)?);
            return Ok(());
        };
        let depth = self.locals.len();
        'items: for item in self.eval(&clause.iter)?.items()? {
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

#[cfg(test)]
mod tests {
    use super::*;

    struct Empty;
    impl Host for Empty {
        fn lookup(&mut self, name: &str) -> Result<Option<Value>, String> {
            Ok(match name {
                "xyz" => Some(Value::str("-0.075 0 0.06")),
                "others" => Some(Value::list(vec![Value::Int(1), Value::Int(2)])),
                _ => None,
            })
        }
        fn xacro_call(&mut self, name: &str, _: Vec<Value>) -> Result<Value, String> {
            Err(format!("xacro.{name} unavailable"))
        }
    }

    fn show(source: &str) -> String {
        match eval(source, &mut Empty) {
            Ok(v) => v.repr(),
            Err(e) => format!("error: {e}"),
        }
    }

    #[test]
    fn python_semantics() {
        for (source, expected) in [
            ("1 + 2 * 3", "7"),
            ("7 / 2", "3.5"),
            ("-7 // 2", "-4"),
            ("-7 % 3", "2"),
            ("2 ** 10", "1024"),
            ("2 ** -1", "0.5"),
            ("-pi/2", "-1.5707963267948966"),
            ("pi/2.0 if 'x' in 'z' else 0", "0"),
            ("xyz.split(' ')[1]", "'0'"),
            ("float(xyz.split(' ')[0]) + 0.1", "0.02500000000000001"),
            (
                "['panda_link{}'.format(i) for i in python.range(3)]",
                "['panda_link0', 'panda_link1', 'panda_link2']",
            ),
            (
                "[a * b for a in [1, 2] for b in [10, 20] if a * b != 40]",
                "[10, 20, 20]",
            ),
            ("1 < 2 < 3", "True"),
            ("1 < 3 < 2", "False"),
            ("not []", "True"),
            ("[] or 'x'", "'x'"),
            ("'ab' 'cd'", "'abcd'"),
            ("{'a': 1, 'b': [2]}['b'][0]", "2"),
            ("len('abc') + max(1, 5, 3)", "8"),
            ("round(2.675, 2)", "2.67"),
            ("round(2.5)", "2"),
            ("int('12') + int(3.9)", "15"),
            ("str(0.1) + str(True)", "'0.1True'"),
            ("sqrt(16.0) + cos(0)", "5.0"),
            ("radians(180) == pi", "True"),
            ("'%s-%d' % ('a', 3)", "'a-3'"),
            ("'{0}/{1:.2f}'.format('x', 1.234)", "'x/1.23'"),
            ("[1, 2, 3][::-1]", "[3, 2, 1]"),
            ("'abcdef'[1:4]", "'bcd'"),
            ("list(others) + [3]", "[1, 2, 3]"),
            ("1 if None is None else 2", "1"),
            ("lambda x: x", "error: lambda expressions are not supported"),
            (
                "undefined_name",
                "error: name 'undefined_name' is not defined",
            ),
            ("1 / 0", "error: division by zero"),
            (
                "{1, 2}",
                "error: set literals and dict comprehensions are not supported",
            ),
            (
                "sum(x for x in others)",
                "error: generator expressions are not supported; use a list comprehension [...]",
            ),
        ] {
            assert_eq!(show(source), expected, "{source}");
        }
    }

    #[test]
    fn lists_are_shared_by_reference() {
        struct Shared(Value);
        impl Host for Shared {
            fn lookup(&mut self, name: &str) -> Result<Option<Value>, String> {
                Ok((name == "others").then(|| self.0.clone()))
            }
            fn xacro_call(&mut self, _: &str, _: Vec<Value>) -> Result<Value, String> {
                unreachable!()
            }
        }
        let mut host = Shared(Value::list(vec![Value::Int(1), Value::Int(2)]));
        assert_eq!(eval("others.pop(0)", &mut host).unwrap().repr(), "1");
        assert_eq!(eval("others", &mut host).unwrap().repr(), "[2]");
    }
}
