//! Reading and writing the course's notation.
//!
//! Grammar (whitespace is free; `·`, `⋅`, `*` or plain juxtaposition multiply, as the course
//! writes both `Tr(2,3,0)·Rot(z,-90)` and `Trans(2,3,0)Rot(z,-90)`):
//!
//! ```text
//! product := power (('·' | '⋅' | '*')? power)*
//! power   := atom ('⁻¹' | '^-1' | '^(-1)')*
//! atom    := NAME '(' args ')' | '(' product ')' | 'I'
//! NAME    := Tr | Trans | Translate | T | Scale | S | Rot | Rotate | R | Shear | Reflect | Matrix
//! ```
//!
//! Arguments: `Tr(x,y[,z])`, `Scale(s)` / `Scale(a,b[,c])`, `Rot(deg)` (about z) /
//! `Rot(deg, ax,ay,az)` / `Rot(z, deg)` (the course's axis-first form, axis `x|y|z`),
//! `Shear(xy,xz,yx,yz,zx,zy)`, `Reflect(nx,ny[,nz])`, `Matrix(16 numbers, row by row)`.
//! An inverse mark is applied at once with the closed-form inverse, so
//! `"(Scale(2,2,2))⁻¹"` parses to `Scale(0.5,0.5,0.5)`.
//!
//! Printing writes the canonical names (`Tr`, `Scale`, `Rot`, …) joined by `·`, numbers in
//! their shortest round-trip form (scientific outside [1e-5, 1e16)), so `parse(print(t)) == t`
//! for every valid `t` whose products are flat — which is every `t` built by the constructors,
//! `*`, [`Transform::product`] or the parser. A product nested by hand prints its grouping in
//! parentheses and parses back flattened, to the same matrix.

use super::{Shear, Transform};
use glam::{DMat4, DVec3};
use std::fmt;

/// A parse error with the character position it points at.
#[derive(Debug, Clone, PartialEq)]
pub struct ParseError {
    /// The text that was parsed.
    pub input: String,
    /// Index (in characters, from 0) of the offending character.
    pub position: usize,
    /// What was expected or what is wrong.
    pub message: String,
}

impl fmt::Display for ParseError {
    /// `column N: message`, then the input and a caret under the character.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "column {}: {}", self.position + 1, self.message)?;
        writeln!(f, "  {}", self.input)?;
        write!(f, "  {}^", " ".repeat(self.position))
    }
}

impl std::error::Error for ParseError {}

/// Parses the notation into a transform (see the module docs for the grammar).
pub fn parse(input: &str) -> Result<Transform, ParseError> {
    let mut p = Parser {
        chars: input.chars().collect(),
        pos: 0,
        input,
        depth: 0,
    };
    p.skip_ws();
    let t = p.product()?;
    p.skip_ws();
    if p.pos < p.chars.len() {
        return Err(p.error(format!(
            "unexpected '{}' after a complete transform",
            p.chars[p.pos]
        )));
    }
    Ok(t)
}

struct Parser<'a> {
    chars: Vec<char>,
    pos: usize,
    input: &'a str,
    /// Open parentheses around the current position, bounded by [`MAX_NESTING`].
    depth: usize,
}

/// Deepest accepted nesting of parentheses. The parser recurses once per level, and a stack
/// overflow aborts the process (it cannot be caught), so hostile input such as 100 000 `(`
/// must be refused with an error first. No written transform needs more than a few levels.
pub const MAX_NESTING: usize = 64;

impl Parser<'_> {
    fn error(&self, message: impl Into<String>) -> ParseError {
        self.error_at(self.pos, message)
    }

    fn error_at(&self, position: usize, message: impl Into<String>) -> ParseError {
        ParseError {
            input: self.input.to_string(),
            position,
            message: message.into(),
        }
    }

    fn peek(&self) -> Option<char> {
        self.chars.get(self.pos).copied()
    }

    fn skip_ws(&mut self) {
        while self.peek().is_some_and(char::is_whitespace) {
            self.pos += 1;
        }
    }

    fn eat(&mut self, c: char) -> bool {
        self.skip_ws();
        if self.peek() == Some(c) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn expect(&mut self, c: char, what: &str) -> Result<(), ParseError> {
        if self.eat(c) {
            Ok(())
        } else {
            let found = self
                .peek()
                .map_or("the end of the text".to_string(), |c| format!("'{c}'"));
            Err(self.error(format!("expected {what}, found {found}")))
        }
    }

    fn product(&mut self) -> Result<Transform, ParseError> {
        let mut factors = vec![self.power()?];
        loop {
            self.skip_ws();
            match self.peek() {
                Some('·' | '⋅' | '*') => {
                    self.pos += 1;
                    factors.push(self.power()?);
                }
                // Juxtaposition: another atom starts right here.
                Some(c) if c.is_alphabetic() || c == '(' => factors.push(self.power()?),
                _ => break,
            }
        }
        Ok(Transform::product(factors))
    }

    fn power(&mut self) -> Result<Transform, ParseError> {
        let mut t = self.atom()?;
        loop {
            self.skip_ws();
            let start = self.pos;
            if self.rest_starts_with("⁻¹") {
                self.pos += 2;
            } else if self.rest_starts_with("^-1") {
                self.pos += 3;
            } else if self.rest_starts_with("^(-1)") {
                self.pos += 5;
            } else {
                return Ok(t);
            }
            t = t
                .inverse()
                .map_err(|e| self.error_at(start, format!("cannot invert: {e}")))?;
        }
    }

    fn rest_starts_with(&self, s: &str) -> bool {
        let n = s.chars().count();
        self.chars.len() >= self.pos + n
            && self.chars[self.pos..self.pos + n]
                .iter()
                .copied()
                .eq(s.chars())
    }

    fn atom(&mut self) -> Result<Transform, ParseError> {
        self.skip_ws();
        if self.eat('(') {
            if self.depth == MAX_NESTING {
                return Err(self.error_at(
                    self.pos - 1,
                    format!("parentheses nested deeper than {MAX_NESTING} levels"),
                ));
            }
            self.depth += 1;
            let t = self.product()?;
            self.depth -= 1;
            self.expect(')', "')' closing the group")?;
            return Ok(t);
        }
        let start = self.pos;
        while self.peek().is_some_and(char::is_alphanumeric) {
            self.pos += 1;
        }
        let name: String = self.chars[start..self.pos].iter().collect();
        if name.is_empty() {
            let found = self
                .peek()
                .map_or("the end of the text".to_string(), |c| format!("'{c}'"));
            return Err(self.error(format!(
                "expected a transform (Tr, Scale, Rot, …), found {found}"
            )));
        }
        if matches!(name.as_str(), "I" | "Id" | "Identity") {
            return Ok(Transform::Identity);
        }
        let kind = match name.as_str() {
            "Tr" | "Trans" | "Translate" | "T" => Kind::Tr,
            "Scale" | "S" => Kind::Scale,
            "Rot" | "Rotate" | "R" => Kind::Rot,
            "Shear" => Kind::Shear,
            "Reflect" => Kind::Reflect,
            "Matrix" => Kind::Matrix,
            _ => {
                return Err(self.error_at(
                    start,
                    format!("unknown transform '{name}' (expected Tr, Scale, Rot, Shear, Reflect, Matrix or I)"),
                ));
            }
        };
        self.expect('(', &format!("'(' after {name}"))?;
        let args = self.args(kind == Kind::Rot)?;
        self.build(kind, &name, start, args)
    }

    /// Reads `a, b, …)` — numbers, and for `Rot` an axis letter in first place.
    fn args(&mut self, axis_letter_allowed: bool) -> Result<Vec<Arg>, ParseError> {
        let mut args = Vec::new();
        loop {
            self.skip_ws();
            let at = self.pos;
            let value = match self.peek() {
                Some(c @ ('x' | 'y' | 'z')) if axis_letter_allowed => {
                    self.pos += 1;
                    ArgValue::Axis(c)
                }
                _ => ArgValue::Number(self.number()?),
            };
            args.push(Arg { value, at });
            if self.eat(')') {
                return Ok(args);
            }
            self.expect(',', "',' or ')' in the argument list")?;
        }
    }

    fn number(&mut self) -> Result<f64, ParseError> {
        self.skip_ws();
        let start = self.pos;
        if matches!(self.peek(), Some('+' | '-' | '−')) {
            self.pos += 1;
        }
        while self.peek().is_some_and(|c| c.is_ascii_digit() || c == '.') {
            self.pos += 1;
        }
        // An exponent only if digits follow it, so that `2e` is an error at the `e`.
        if matches!(self.peek(), Some('e' | 'E')) {
            let save = self.pos;
            self.pos += 1;
            if matches!(self.peek(), Some('+' | '-')) {
                self.pos += 1;
            }
            if self.peek().is_some_and(|c| c.is_ascii_digit()) {
                while self.peek().is_some_and(|c| c.is_ascii_digit()) {
                    self.pos += 1;
                }
            } else {
                self.pos = save;
            }
        }
        let text: String = self.chars[start..self.pos]
            .iter()
            .map(|&c| if c == '−' { '-' } else { c })
            .collect();
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            Ok(_) => Err(self.error_at(
                start,
                format!("'{text}' is too large to be a finite number"),
            )),
            Err(_) => {
                self.pos = start;
                let found = self
                    .peek()
                    .map_or("the end of the text".to_string(), |c| format!("'{c}'"));
                Err(self.error(format!("expected a number, found {found}")))
            }
        }
    }

    fn build(
        &self,
        kind: Kind,
        name: &str,
        start: usize,
        args: Vec<Arg>,
    ) -> Result<Transform, ParseError> {
        let at = |i: usize| args.get(i).map_or(start, |a| a.at);
        let mut nums = Vec::with_capacity(args.len());
        let mut axis_letter = None;
        for (i, a) in args.iter().enumerate() {
            match a.value {
                ArgValue::Number(v) => nums.push(v),
                ArgValue::Axis(c) if i == 0 => axis_letter = Some(c),
                ArgValue::Axis(_) => {
                    return Err(self.error_at(a.at, "an axis letter may only come first"));
                }
            }
        }
        let arity_error = |expected: &str| {
            self.error_at(
                start,
                format!("{name} takes {expected}, found {} argument(s)", args.len()),
            )
        };
        let t = match kind {
            Kind::Tr => match nums[..] {
                [x, y] => Transform::tr(x, y, 0.0),
                [x, y, z] => Transform::tr(x, y, z),
                _ => return Err(arity_error("2 or 3 numbers (x,y[,z])")),
            },
            Kind::Scale => match nums[..] {
                [s] => Transform::uniform_scale(s),
                [a, b] => Transform::scale(a, b, 1.0),
                [a, b, c] => Transform::scale(a, b, c),
                _ => return Err(arity_error("1, 2 or 3 numbers")),
            },
            Kind::Rot => {
                let (deg, axis) = match (axis_letter, &nums[..]) {
                    (Some(c), [deg]) => (*deg, letter_axis(c)),
                    (None, [deg]) => (*deg, DVec3::Z),
                    (None, [deg, ax, ay, az]) => (*deg, DVec3::new(*ax, *ay, *az)),
                    _ => return Err(arity_error("(deg), (deg, ax,ay,az) or (x|y|z, deg)")),
                };
                Transform::rot(deg, axis.x, axis.y, axis.z)
                    .map_err(|e| self.error_at(at(1), e.to_string()))?
            }
            Kind::Shear => match nums[..] {
                [a, b, c, d, e, f] => {
                    Transform::shear(Shear::from_coefficients([a, b, c, d, e, f]))
                }
                _ => return Err(arity_error("6 numbers (xy,xz,yx,yz,zx,zy)")),
            },
            Kind::Reflect => {
                let n = match nums[..] {
                    [x, y] => DVec3::new(x, y, 0.0),
                    [x, y, z] => DVec3::new(x, y, z),
                    _ => return Err(arity_error("2 or 3 numbers (a normal)")),
                };
                Transform::reflect(n.x, n.y, n.z)
                    .map_err(|e| self.error_at(at(0), e.to_string()))?
            }
            Kind::Matrix => {
                let rows: [f64; 16] = nums
                    .as_slice()
                    .try_into()
                    .map_err(|_| arity_error("16 numbers, row by row"))?;
                Transform::Matrix(DMat4::from_cols_array(&rows).transpose())
            }
        };
        Ok(t)
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Kind {
    Tr,
    Scale,
    Rot,
    Shear,
    Reflect,
    Matrix,
}

enum ArgValue {
    Number(f64),
    Axis(char),
}

struct Arg {
    value: ArgValue,
    at: usize,
}

fn letter_axis(c: char) -> DVec3 {
    match c {
        'x' => DVec3::X,
        'y' => DVec3::Y,
        _ => DVec3::Z,
    }
}

/// Shortest round-trip decimal, with `-0` printed as `0`.
/// Shortest round-trip decimal, with `-0` printed as `0`, and scientific notation outside
/// [1e-5, 1e16) so that `1e300` does not print as 301 digits. Non-finite values (which only
/// unvalidated constructors can hold) print as `NaN`/`inf` and do not parse back.
pub(crate) fn number(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 {
        "0".to_string()
    } else if a.is_finite() && !(1e-5..1e16).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn list(values: &[f64]) -> String {
    values
        .iter()
        .map(|&v| number(v))
        .collect::<Vec<_>>()
        .join(",")
}

impl fmt::Display for Transform {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Transform::Identity => write!(f, "I"),
            Transform::Tr(t) => write!(f, "Tr({})", list(&t.to_array())),
            Transform::Scale(s) => write!(f, "Scale({})", list(&s.to_array())),
            Transform::Rot { deg, axis } => {
                write!(f, "Rot({},{})", number(*deg), list(&axis.to_array()))
            }
            Transform::Shear(s) => write!(f, "Shear({})", list(&s.coefficients())),
            Transform::Reflect(n) => write!(f, "Reflect({})", list(&n.to_array())),
            Transform::Matrix(m) => write!(f, "Matrix({})", list(&m.transpose().to_cols_array())),
            // Products built by hand may be empty or hold one factor: print what they mean.
            Transform::Product(fs) if fs.is_empty() => write!(f, "I"),
            Transform::Product(fs) if fs.len() == 1 => write!(f, "{}", fs[0]),
            Transform::Product(fs) => {
                for (i, factor) in fs.iter().enumerate() {
                    if i > 0 {
                        write!(f, "·")?;
                    }
                    match factor {
                        // A nested product keeps its grouping visible.
                        Transform::Product(_) => write!(f, "({factor})")?,
                        _ => write!(f, "{factor}")?,
                    }
                }
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One helper for the data-driven checks: parse, print, compare.
    fn check(input: &str, printed: &str) {
        let t = parse(input).unwrap_or_else(|e| panic!("{input}: {e}"));
        assert_eq!(t.to_string(), printed, "printing {input}");
        assert_eq!(parse(printed).unwrap(), t, "round trip of {printed}");
    }

    fn check_error(input: &str, column: usize, fragment: &str) {
        let e = parse(input).expect_err(input);
        assert_eq!(e.position + 1, column, "{input}: {e}");
        assert!(e.message.contains(fragment), "{input}: {e}");
    }

    #[test]
    fn notation_parses_and_prints() {
        check(
            "Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)",
            "Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)",
        );
        check(
            "Tr(1, 2, 3) * Rot(45, 0, 0, 1) * Scale(2, 2, 2)",
            "Tr(1,2,3)·Rot(45,0,0,1)·Scale(2,2,2)",
        );
        check("Trans(2,3,0)Rot(z, -90)", "Tr(2,3,0)·Rot(-90,0,0,1)");
        check("Rotate(x,30)", "Rot(30,1,0,0)");
        check("Rot(30)", "Rot(30,0,0,1)");
        check("Scale(0.5)", "Scale(0.5,0.5,0.5)");
        check("T(1,2)·S(2,3)", "Tr(1,2,0)·Scale(2,3,1)");
        check("Shear(1,0,0,0,0,0)", "Shear(1,0,0,0,0,0)");
        check("Reflect(1,-1)", "Reflect(1,-1,0)");
        check("I", "I");
        check("Tr(1e-3,-2.5E2,−1)", "Tr(0.001,-250,-1)");
        check(
            "Matrix(1,2,3,4, 0,1,0,0, 0,0,1,0, 0,0,0,1)",
            "Matrix(1,2,3,4,0,1,0,0,0,0,1,0,0,0,0,1)",
        );
    }

    #[test]
    fn notation_matrix_is_row_major_as_written() {
        let t = parse("Matrix(1,0,0,5, 0,1,0,6, 0,0,1,7, 0,0,0,1)").unwrap();
        assert_eq!(t.to_dmat4(), Transform::tr(5.0, 6.0, 7.0).to_dmat4());
    }

    #[test]
    fn notation_inverse_marks_apply_the_closed_form() {
        check("(Scale(2,2,2))⁻¹", "Scale(0.5,0.5,0.5)");
        check("Tr(1,2,3)^-1", "Tr(-1,-2,-3)");
        check(
            "(Tr(1,2,3)·Rot(45,0,0,1))^(-1)",
            "Rot(-45,0,0,1)·Tr(-1,-2,-3)",
        );
    }

    #[test]
    fn notation_errors_point_at_the_character() {
        check_error("Tr(1,2 3)", 8, "expected ',' or ')'");
        check_error("Tr(1,2,3", 9, "expected ',' or ')'");
        check_error("Tru(1,2,3)", 1, "unknown transform 'Tru'");
        check_error("Tr(1,,3)", 6, "expected a number");
        check_error("Rot(45,0,0,0)", 8, "zero vector");
        check_error("Scale(0,1,1)⁻¹", 13, "zero factor on the x axis");
        check_error("Tr(1,2,3) )", 11, "unexpected ')'");
        check_error("Tr(1e999,0,0)", 4, "finite");
        check_error("Tr(nan,0,0)", 4, "expected a number");
        check_error("Scale(1,2,3,4)", 1, "Scale takes 1, 2 or 3 numbers");
        check_error("", 1, "expected a transform");
        check_error("Rot(45, y)", 9, "axis letter may only come first");
    }

    #[test]
    fn notation_error_display_has_a_caret() {
        let e = parse("Tr(1,2 3)").unwrap_err();
        assert_eq!(
            e.to_string(),
            "column 8: expected ',' or ')' in the argument list, found '3'\n  Tr(1,2 3)\n         ^"
        );
    }

    #[test]
    fn notation_refuses_deep_nesting_instead_of_overflowing_the_stack() {
        let deep = format!("{}Tr(1,2,3){}", "(".repeat(100_000), ")".repeat(100_000));
        let e = parse(&deep).unwrap_err();
        assert_eq!(e.position, MAX_NESTING);
        assert!(e.message.contains("nested deeper"), "{e}");
        let ok = format!(
            "{}Tr(1,2,3){}",
            "(".repeat(MAX_NESTING),
            ")".repeat(MAX_NESTING)
        );
        assert_eq!(parse(&ok).unwrap(), Transform::tr(1.0, 2.0, 3.0));
    }

    #[test]
    fn notation_round_trips_extreme_values_and_hand_built_products() {
        check("Tr(1e300,-2.5e-300,5e-324)", "Tr(1e300,-2.5e-300,5e-324)");
        check(
            "Scale(1e16,0.00001,123456789012345)",
            "Scale(1e16,0.00001,123456789012345)",
        );
        assert_eq!(Transform::Product(vec![]).to_string(), "I");
        assert_eq!(
            Transform::Product(vec![Transform::tr(1.0, 0.0, 0.0)]).to_string(),
            "Tr(1,0,0)"
        );
        // A nested product prints its group and parses back flat, to the same matrix.
        let nested = Transform::Product(vec![
            Transform::Product(vec![Transform::rot_z(30.0), Transform::tr(1.0, 0.0, 0.0)]),
            Transform::uniform_scale(2.0),
        ]);
        assert_eq!(nested.to_string(), "(Rot(30,0,0,1)·Tr(1,0,0))·Scale(2,2,2)");
        assert_eq!(
            parse(&nested.to_string()).unwrap().to_dmat4(),
            nested.to_dmat4()
        );
    }

    #[test]
    fn notation_prints_negative_zero_as_zero() {
        assert_eq!(Transform::tr(-0.0, 1.0, 0.0).to_string(), "Tr(0,1,0)");
    }
}
