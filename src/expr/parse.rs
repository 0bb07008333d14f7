//! Text to syntax tree: a recursive-descent parser for the arithmetic used in
//! problem files.
//!
//! Grammar (lowest precedence first):
//! ```text
//! sum     := product (('+' | '-') product)*
//! product := unary (('*' | '/') unary)*
//! unary   := ('-' | '+') unary | power
//! power   := primary ('^' unary)?          (right-associative; -x^2 = -(x^2))
//! primary := number | name | name '(' sum (',' sum)* ')' | '(' sum ')'
//! ```
//! Names are `[A-Za-z_][A-Za-z0-9_.]*` (dots allow names like `ws1.y`).
//! Numbers take any float syntax Rust accepts after a digit or a dot:
//! `2`, `2.`, `.5`, `1e-3`, `6.02E+23`.

use thiserror::Error;

/// A function of one argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Function {
    /// `sqrt`.
    Sqrt,
    /// `exp`.
    Exp,
    /// `ln`, the natural logarithm.
    Ln,
    /// `sin`.
    Sin,
    /// `cos`.
    Cos,
    /// `tan`.
    Tan,
    /// `tanh`.
    Tanh,
    /// `sinh`.
    Sinh,
    /// `cosh`.
    Cosh,
    /// `atan`.
    Atan,
    /// `abs`.
    Abs,
    /// `sign` (-1, 0 or 1).
    Sign,
}

impl Function {
    /// The function called `name` in expressions (`log` is the natural logarithm).
    pub fn from_name(name: &str) -> Option<Function> {
        Some(match name {
            "sqrt" => Function::Sqrt,
            "exp" => Function::Exp,
            "ln" | "log" => Function::Ln,
            "sin" => Function::Sin,
            "cos" => Function::Cos,
            "tan" => Function::Tan,
            "tanh" => Function::Tanh,
            "sinh" => Function::Sinh,
            "cosh" => Function::Cosh,
            "atan" => Function::Atan,
            "abs" => Function::Abs,
            "sign" => Function::Sign,
            _ => return None,
        })
    }

    /// Evaluate the function.
    pub fn apply(self, a: f64) -> f64 {
        match self {
            Function::Sqrt => a.sqrt(),
            Function::Exp => a.exp(),
            Function::Ln => a.ln(),
            Function::Sin => a.sin(),
            Function::Cos => a.cos(),
            Function::Tan => a.tan(),
            Function::Tanh => a.tanh(),
            Function::Sinh => a.sinh(),
            Function::Cosh => a.cosh(),
            Function::Atan => a.atan(),
            Function::Abs => a.abs(),
            Function::Sign => sign(a),
        }
    }
}

/// Sign with `sign(0) = 0` (unlike `f64::signum`, which gives 1 at +0).
pub fn sign(a: f64) -> f64 {
    if a > 0.0 {
        1.0
    } else if a < 0.0 {
        -1.0
    } else {
        a // 0 or NaN
    }
}

/// A binary operation or two-argument function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BinaryOp {
    /// `+`.
    Add,
    /// `-`.
    Sub,
    /// `*`.
    Mul,
    /// `/`.
    Div,
    /// `^`.
    Pow,
    /// `min(a, b)`.
    Min,
    /// `max(a, b)`.
    Max,
}

/// Syntax tree of one expression. `column` is the 1-based character position
/// in the source text, kept for error messages.
#[derive(Clone, Debug, PartialEq)]
pub enum Ast {
    /// A number literal.
    Number(f64),
    /// A name.
    Name {
        /// The name.
        name: String,
        /// The column it starts at (from 1).
        column: usize,
    },
    /// Negation.
    Neg(Box<Ast>),
    /// A function call.
    Unary(Function, Box<Ast>),
    /// A binary operation.
    Binary(BinaryOp, Box<Ast>, Box<Ast>),
}

impl Ast {
    /// Every name used in the expression, with its column, in order of appearance.
    pub fn names(&self) -> Vec<(&str, usize)> {
        let mut out = Vec::new();
        self.collect_names(&mut out);
        out
    }

    fn collect_names<'a>(&'a self, out: &mut Vec<(&'a str, usize)>) {
        match self {
            Ast::Number(_) => {}
            Ast::Name { name, column } => out.push((name, *column)),
            Ast::Neg(a) | Ast::Unary(_, a) => a.collect_names(out),
            Ast::Binary(_, a, b) => {
                a.collect_names(out);
                b.collect_names(out);
            }
        }
    }
}

/// A syntax error at a 1-based character column.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("column {column}: {message}")]
pub struct ParseError {
    /// Column of the error (from 1).
    pub column: usize,
    /// What is wrong.
    pub message: String,
}

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Number(f64),
    Name(String),
    Plus,
    Minus,
    Star,
    Slash,
    Caret,
    LeftParen,
    RightParen,
    Comma,
    End,
}

fn describe(token: &Token) -> String {
    match token {
        Token::Number(v) => format!("number {v}"),
        Token::Name(n) => format!("name '{n}'"),
        Token::Plus => "'+'".into(),
        Token::Minus => "'-'".into(),
        Token::Star => "'*'".into(),
        Token::Slash => "'/'".into(),
        Token::Caret => "'^'".into(),
        Token::LeftParen => "'('".into(),
        Token::RightParen => "')'".into(),
        Token::Comma => "','".into(),
        Token::End => "end of expression".into(),
    }
}

fn tokenize(text: &str) -> Result<Vec<(Token, usize)>, ParseError> {
    let chars: Vec<char> = text.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < chars.len() {
        let c = chars[i];
        let column = i + 1;
        if c.is_whitespace() {
            i += 1;
            continue;
        }
        let single = match c {
            '+' => Some(Token::Plus),
            '-' => Some(Token::Minus),
            '*' => Some(Token::Star),
            '/' => Some(Token::Slash),
            '^' => Some(Token::Caret),
            '(' => Some(Token::LeftParen),
            ')' => Some(Token::RightParen),
            ',' => Some(Token::Comma),
            _ => None,
        };
        if let Some(token) = single {
            tokens.push((token, column));
            i += 1;
        } else if c.is_ascii_digit() || c == '.' {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                i += 1;
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let mut j = i + 1;
                if j < chars.len() && (chars[j] == '+' || chars[j] == '-') {
                    j += 1;
                }
                if j < chars.len() && chars[j].is_ascii_digit() {
                    i = j;
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let literal: String = chars[start..i].iter().collect();
            let value: f64 = literal.parse().map_err(|_| ParseError {
                column,
                message: format!("'{literal}' is not a number"),
            })?;
            tokens.push((Token::Number(value), column));
        } else if c.is_ascii_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len()
                && (chars[i].is_ascii_alphanumeric() || chars[i] == '_' || chars[i] == '.')
            {
                i += 1;
            }
            tokens.push((Token::Name(chars[start..i].iter().collect()), column));
        } else {
            return Err(ParseError {
                column,
                message: format!("unexpected character '{c}'"),
            });
        }
    }
    tokens.push((Token::End, chars.len() + 1));
    Ok(tokens)
}

/// The deepest expression tree accepted: the passes after parsing (names,
/// graph building, dropping the tree) recurse once per level, and 1000
/// levels stay far inside a 2 MiB thread stack. A sum of n terms is n
/// levels deep.
pub const MAX_DEPTH: usize = 1000;

/// The deepest nesting of parentheses, calls and signs accepted (the
/// parser recurses about five frames per level).
pub const MAX_NESTING: usize = 200;

struct Parser {
    tokens: Vec<(Token, usize)>,
    position: usize,
    /// Current nesting of the recursive descent.
    nesting: usize,
}

/// A subtree and its depth (a leaf has depth 1).
type Tree = (Ast, usize);

impl Parser {
    fn peek(&self) -> &Token {
        &self.tokens[self.position].0
    }

    fn column(&self) -> usize {
        self.tokens[self.position].1
    }

    fn advance(&mut self) -> (Token, usize) {
        let token = self.tokens[self.position].clone();
        if self.position + 1 < self.tokens.len() {
            self.position += 1;
        }
        token
    }

    fn error<T>(&self, message: String) -> Result<T, ParseError> {
        Err(ParseError {
            column: self.column(),
            message,
        })
    }

    /// A node over `children`, refused when the tree gets too deep.
    fn node(&self, ast: Ast, children: &[usize]) -> Result<Tree, ParseError> {
        let depth = 1 + children.iter().copied().max().unwrap_or(0);
        if depth > MAX_DEPTH {
            return self.error(format!(
                "the expression is more than {MAX_DEPTH} operations deep (a sum of more than \
                 {MAX_DEPTH} terms, say); split it into definitions"
            ));
        }
        Ok((ast, depth))
    }

    fn sum(&mut self) -> Result<Tree, ParseError> {
        let (mut left, mut depth) = self.product()?;
        loop {
            let op = match self.peek() {
                Token::Plus => BinaryOp::Add,
                Token::Minus => BinaryOp::Sub,
                _ => return Ok((left, depth)),
            };
            self.advance();
            let (right, right_depth) = self.product()?;
            (left, depth) = self.node(
                Ast::Binary(op, Box::new(left), Box::new(right)),
                &[depth, right_depth],
            )?;
        }
    }

    fn product(&mut self) -> Result<Tree, ParseError> {
        let (mut left, mut depth) = self.unary()?;
        loop {
            let op = match self.peek() {
                Token::Star => BinaryOp::Mul,
                Token::Slash => BinaryOp::Div,
                _ => return Ok((left, depth)),
            };
            self.advance();
            let (right, right_depth) = self.unary()?;
            (left, depth) = self.node(
                Ast::Binary(op, Box::new(left), Box::new(right)),
                &[depth, right_depth],
            )?;
        }
    }

    /// Every nested subexpression passes here: the recursion is bounded.
    fn unary(&mut self) -> Result<Tree, ParseError> {
        if self.nesting >= MAX_NESTING {
            return self.error(format!(
                "the expression nests parentheses, calls or signs more than {MAX_NESTING} deep"
            ));
        }
        self.nesting += 1;
        let tree = self.signed();
        self.nesting -= 1;
        tree
    }

    fn signed(&mut self) -> Result<Tree, ParseError> {
        match self.peek() {
            Token::Minus => {
                self.advance();
                match self.unary()? {
                    (Ast::Number(v), depth) => Ok((Ast::Number(-v), depth)),
                    (other, depth) => self.node(Ast::Neg(Box::new(other)), &[depth]),
                }
            }
            Token::Plus => {
                self.advance();
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Tree, ParseError> {
        let (base, base_depth) = self.primary()?;
        if *self.peek() == Token::Caret {
            self.advance();
            let (exponent, exponent_depth) = self.unary()?;
            return self.node(
                Ast::Binary(BinaryOp::Pow, Box::new(base), Box::new(exponent)),
                &[base_depth, exponent_depth],
            );
        }
        Ok((base, base_depth))
    }

    fn expect_right_paren(&mut self, opened_at: usize) -> Result<(), ParseError> {
        if *self.peek() == Token::RightParen {
            self.advance();
            Ok(())
        } else {
            self.error(format!(
                "expected ')' to close the '(' at column {opened_at}, found {}",
                describe(self.peek())
            ))
        }
    }

    fn primary(&mut self) -> Result<Tree, ParseError> {
        let (token, column) = self.advance();
        match token {
            Token::Number(v) => Ok((Ast::Number(v), 1)),
            Token::LeftParen => {
                let inner = self.sum()?;
                self.expect_right_paren(column)?;
                Ok(inner)
            }
            Token::Name(name) => {
                if *self.peek() != Token::LeftParen {
                    if name == "pi" {
                        return Ok((Ast::Number(std::f64::consts::PI), 1));
                    }
                    return Ok((Ast::Name { name, column }, 1));
                }
                let open = self.column();
                self.advance();
                let mut args = vec![self.sum()?];
                while *self.peek() == Token::Comma {
                    self.advance();
                    args.push(self.sum()?);
                }
                self.expect_right_paren(open)?;
                let depths: Vec<usize> = args.iter().map(|(_, depth)| *depth).collect();
                let call = self.call(&name, column, args.into_iter().map(|(a, _)| a).collect())?;
                self.node(call, &depths)
            }
            other => Err(ParseError {
                column,
                message: format!(
                    "expected a number, a name or '(', found {}",
                    describe(&other)
                ),
            }),
        }
    }

    fn call(&self, name: &str, column: usize, mut args: Vec<Ast>) -> Result<Ast, ParseError> {
        let arity_error = |expected: usize, found: usize| ParseError {
            column,
            message: format!("function '{name}' takes {expected} argument(s), found {found}"),
        };
        if let Some(function) = Function::from_name(name) {
            if args.len() != 1 {
                return Err(arity_error(1, args.len()));
            }
            return Ok(Ast::Unary(function, Box::new(args.remove(0))));
        }
        let op = match name {
            "min" => BinaryOp::Min,
            "max" => BinaryOp::Max,
            _ => {
                return Err(ParseError {
                    column,
                    message: format!(
                        "unknown function '{name}' (known: sqrt, exp, ln, log, sin, cos, tan, \
                         tanh, sinh, cosh, atan, abs, sign, min, max)"
                    ),
                })
            }
        };
        if args.len() != 2 {
            return Err(arity_error(2, args.len()));
        }
        let b = args.pop().expect("two arguments");
        let a = args.pop().expect("two arguments");
        Ok(Ast::Binary(op, Box::new(a), Box::new(b)))
    }
}

/// Parse one expression.
pub fn parse(text: &str) -> Result<Ast, ParseError> {
    let tokens = tokenize(text)?;
    let mut parser = Parser {
        tokens,
        position: 0,
        nesting: 0,
    };
    if *parser.peek() == Token::End {
        return parser.error("the expression is empty".into());
    }
    let (ast, _) = parser.sum()?;
    if *parser.peek() != Token::End {
        return parser.error(format!(
            "unexpected {} after a complete expression",
            describe(parser.peek())
        ));
    }
    Ok(ast)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(ast: &Ast) -> f64 {
        match ast {
            Ast::Number(v) => *v,
            Ast::Name { .. } => panic!("no names here"),
            Ast::Neg(a) => -eval(a),
            Ast::Unary(f, a) => f.apply(eval(a)),
            Ast::Binary(op, a, b) => {
                let (a, b) = (eval(a), eval(b));
                match op {
                    BinaryOp::Add => a + b,
                    BinaryOp::Sub => a - b,
                    BinaryOp::Mul => a * b,
                    BinaryOp::Div => a / b,
                    BinaryOp::Pow => a.powf(b),
                    BinaryOp::Min => a.min(b),
                    BinaryOp::Max => a.max(b),
                }
            }
        }
    }

    #[test]
    fn precedence_and_associativity() {
        let cases = [
            ("1 + 2 * 3", 7.0),
            ("(1 + 2) * 3", 9.0),
            ("-2^2", -4.0),
            ("2^3^2", 512.0),
            ("2^-1", 0.5),
            ("8 / 4 / 2", 1.0),
            ("1 - 2 - 3", -4.0),
            ("--3", 3.0),
            ("+3", 3.0),
            (".5 + 2. + 1e-1 + 1.5E+1", 17.6),
            ("min(3, max(1, 2))", 2.0),
            ("sign(-0.3) + sign(0) + abs(-2)", 1.0),
            ("sqrt(16) + ln(exp(2)) + log(1)", 6.0),
            ("2*pi", 2.0 * std::f64::consts::PI),
        ];
        for (text, expected) in cases {
            let value = eval(&parse(text).unwrap());
            assert!((value - expected).abs() < 1e-12, "{text}: {value}");
        }
    }

    #[test]
    fn errors_name_the_column() {
        let cases = [
            ("1 +", 4, "expected a number"),
            ("(1 + 2", 7, "expected ')'"),
            ("2 $ 3", 3, "unexpected character '$'"),
            ("foo(1)", 1, "unknown function 'foo'"),
            ("min(1)", 1, "takes 2 argument"),
            ("1 2", 3, "unexpected number"),
            ("", 1, "empty"),
            ("1.2.3", 1, "not a number"),
        ];
        for (text, column, fragment) in cases {
            let error = parse(text).unwrap_err();
            assert_eq!(error.column, column, "{text}: {error}");
            assert!(error.message.contains(fragment), "{text}: {error}");
        }
    }

    #[test]
    fn names_with_dots() {
        let ast = parse("ws1.y * k_y").unwrap();
        let names: Vec<_> = ast.names().into_iter().map(|(n, _)| n).collect();
        assert_eq!(names, vec!["ws1.y", "k_y"]);
    }

    #[test]
    fn deep_and_long_expressions_are_refused_not_overflowed() {
        // Each runs on a test thread (2 MiB stack): an unbounded recursion
        // would abort the whole test binary.
        let parentheses = format!("{}x{}", "(".repeat(5000), ")".repeat(5000));
        let calls = format!("{}x{}", "sin(".repeat(3000), ")".repeat(3000));
        let signs = format!("{}x", "-".repeat(100_000));
        let sum = vec!["x"; 50_000].join(" + ");
        let powers = vec!["x"; 5000].join("^");
        for (text, expected) in [
            (&parentheses, "more than 200 deep"),
            (&calls, "more than 200 deep"),
            (&signs, "more than 200 deep"),
            (&sum, "more than 1000 operations deep"),
            (&powers, "more than 200 deep"),
        ] {
            let error = parse(text).unwrap_err();
            assert!(error.message.contains(expected), "{}", error.message);
        }
        // Just inside the limits: accepted, and evaluated right.
        let sum = vec!["1"; 1000].join(" + ");
        assert_eq!(eval(&parse(&sum).unwrap()), 1000.0);
        let nested = format!("{}2{}", "(".repeat(150), ")".repeat(150));
        assert_eq!(eval(&parse(&nested).unwrap()), 2.0);
    }
}
