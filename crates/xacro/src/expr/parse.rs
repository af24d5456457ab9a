//! Tokens into an expression tree, with Python's precedence: conditionals, `lambda`-free
//! comprehensions, calls with keyword arguments, subscripts and slices.

use super::lex::Token;
use super::*;

#[derive(Clone, Debug)]
pub(super) enum Expr {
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
pub(super) struct Clause {
    pub(super) targets: Vec<String>,
    pub(super) iter: Expr,
    pub(super) conditions: Vec<Expr>,
}

/// A call's positional and keyword arguments.
pub(super) type Arguments = (Vec<Expr>, Vec<(String, Expr)>);

pub(super) struct Parser {
    pub(super) tokens: Vec<Token>,
    pub(super) at: usize,
    /// Parentheses, brackets, conditionals and unary operators open around the token.
    pub(super) nesting: usize,
}

/// The most tokens an expression may have: an expression's tree, which its evaluation
/// recurses over, is at most half as deep (`1+1+...`). Real descriptions' longest have a
/// hundred.
pub(super) const MAX_TOKENS: usize = 1000;

/// The deepest nesting of parentheses, brackets, conditionals and unary operators: 100,000
/// nested parentheses overflowed the stack. Real expressions nest a few.
const MAX_NESTING: usize = 100;

impl Parser {
    /// `parse` one level deeper, refused beyond [`MAX_NESTING`].
    fn nested(
        &mut self,
        parse: impl FnOnce(&mut Self) -> Result<Expr, String>,
    ) -> Result<Expr, String> {
        if self.nesting >= MAX_NESTING {
            return Err(format!(
                "the expression nests deeper than {MAX_NESTING} levels"
            ));
        }
        self.nesting += 1;
        let parsed = parse(self);
        self.nesting -= 1;
        parsed
    }

    pub(super) fn peek(&self) -> Option<&Token> {
        self.tokens.get(self.at)
    }

    pub(super) fn is_op(&self, op: &str) -> bool {
        matches!(self.peek(), Some(Token::Op(o)) if *o == op)
    }

    pub(super) fn is_keyword(&self, word: &str) -> bool {
        matches!(self.peek(), Some(Token::Name(n)) if n == word)
    }

    pub(super) fn eat_op(&mut self, op: &str) -> bool {
        let found = self.is_op(op);
        if found {
            self.at += 1;
        }
        found
    }

    pub(super) fn eat_keyword(&mut self, word: &str) -> bool {
        let found = self.is_keyword(word);
        if found {
            self.at += 1;
        }
        found
    }

    pub(super) fn expect_op(&mut self, op: &str) -> Result<(), String> {
        if self.eat_op(op) {
            Ok(())
        } else {
            Err(match self.peek() {
                Some(t) => format!("expected '{op}', found {}", t.describe()),
                None => format!("expected '{op}' at the end of the expression"),
            })
        }
    }

    pub(super) fn test(&mut self) -> Result<Expr, String> {
        self.nested(Self::conditional)
    }

    fn conditional(&mut self) -> Result<Expr, String> {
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

    pub(super) fn or_test(&mut self) -> Result<Expr, String> {
        let mut left = self.and_test()?;
        while self.eat_keyword("or") {
            left = Expr::Or(Box::new(left), Box::new(self.and_test()?));
        }
        Ok(left)
    }

    pub(super) fn and_test(&mut self) -> Result<Expr, String> {
        let mut left = self.not_test()?;
        while self.eat_keyword("and") {
            left = Expr::And(Box::new(left), Box::new(self.not_test()?));
        }
        Ok(left)
    }

    pub(super) fn not_test(&mut self) -> Result<Expr, String> {
        if self.eat_keyword("not") {
            return Ok(Expr::Not(Box::new(self.nested(Self::not_test)?)));
        }
        self.comparison()
    }

    pub(super) fn comparison(&mut self) -> Result<Expr, String> {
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

    pub(super) fn arith(&mut self) -> Result<Expr, String> {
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

    pub(super) fn term(&mut self) -> Result<Expr, String> {
        let mut left = self.factor()?;
        loop {
            let op = ["*", "/", "//", "%"].into_iter().find(|op| self.is_op(op));
            let Some(op) = op else { break };
            self.at += 1;
            left = Expr::Binary(op, Box::new(left), Box::new(self.factor()?));
        }
        Ok(left)
    }

    pub(super) fn factor(&mut self) -> Result<Expr, String> {
        if self.eat_op("-") {
            return Ok(Expr::Neg(Box::new(self.nested(Self::factor)?)));
        }
        if self.eat_op("+") {
            return Ok(Expr::Pos(Box::new(self.nested(Self::factor)?)));
        }
        if self.is_op("~") {
            return Err("the bitwise operator '~' is not supported".into());
        }
        let base = self.primary()?;
        if self.eat_op("**") {
            return Ok(Expr::Binary(
                "**",
                Box::new(base),
                Box::new(self.nested(Self::factor)?),
            ));
        }
        Ok(base)
    }

    pub(super) fn primary(&mut self) -> Result<Expr, String> {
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

    pub(super) fn arguments(&mut self) -> Result<Arguments, String> {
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

    pub(super) fn subscript(&mut self, value: Expr) -> Result<Expr, String> {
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

    pub(super) fn atom(&mut self) -> Result<Expr, String> {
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

    pub(super) fn comprehension(&mut self) -> Result<Vec<Clause>, String> {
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
