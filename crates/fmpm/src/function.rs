//! User-defined functions: expressions of time and position, parsed once and evaluated fast.
//!
//! NairnMPM accepts a function wherever a boundary condition, load or initial value may vary in
//! space or time (DisBC/LoadBC style 6, `vel0X`, ...). The expression is parsed once by
//! [`exmex`] into a flat expression; each evaluation fills the variables it uses from
//! [`FunctionArgs`]. `pi` (and `e`) are constants, as in NairnMPM.

use exmex::prelude::*;
use exmex::FlatEx;
use std::fmt;

/// The variables a user function may use. Units are those of the place the function is used;
/// the reader documents them (NairnMPM passes `t` in ms and positions in mm).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FunctionArgs {
    /// Time (`t`).
    pub t: f64,
    /// Position (`x`, `y`, `z`; `r` and `z` are aliases of `x` and `y` in axisymmetry later).
    pub x: f64,
    /// Position y.
    pub y: f64,
    /// Position z.
    pub z: f64,
    /// Time step (`dt`).
    pub dt: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Slot {
    T,
    X,
    Y,
    Z,
    Dt,
    Constant(f64),
}

/// A parsed user function.
#[derive(Clone)]
pub struct UserFunction {
    text: String,
    /// Boxed: a flat expression keeps its operators inline (about 20 kB), which made every
    /// model type holding a function (bodies, BC styles) that large.
    expr: Box<FlatEx<f64>>,
    slots: Vec<Slot>,
}

/// Why a function could not be parsed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FunctionError {
    /// The expression's syntax is invalid.
    #[error("invalid expression '{text}': {reason}")]
    Syntax {
        /// The expression text.
        text: String,
        /// The parser's message.
        reason: String,
    },
    /// The expression names a variable that is not available.
    #[error("unknown variable '{name}' in expression '{text}' (allowed: {allowed})")]
    UnknownVariable {
        /// The expression text.
        text: String,
        /// The unknown name.
        name: String,
        /// The names allowed here.
        allowed: String,
    },
}

impl UserFunction {
    /// Parses `text`; `allowed` lists the variable names the caller provides (a subset of
    /// `t, x, y, z, dt`).
    pub fn parse(text: &str, allowed: &[&str]) -> Result<Self, FunctionError> {
        let cleaned = text.trim();
        let expr = FlatEx::<f64>::parse(cleaned).map_err(|e| FunctionError::Syntax {
            text: cleaned.to_string(),
            reason: e.to_string(),
        })?;
        let mut slots = Vec::new();
        for name in expr.var_names() {
            let slot = match name.as_str() {
                "pi" => Slot::Constant(std::f64::consts::PI),
                "e" => Slot::Constant(std::f64::consts::E),
                n if !allowed.contains(&n) => {
                    return Err(FunctionError::UnknownVariable {
                        text: cleaned.to_string(),
                        name: name.clone(),
                        allowed: allowed.join(", "),
                    })
                }
                "t" => Slot::T,
                "x" => Slot::X,
                "y" => Slot::Y,
                "z" => Slot::Z,
                "dt" => Slot::Dt,
                other => {
                    return Err(FunctionError::UnknownVariable {
                        text: cleaned.to_string(),
                        name: other.to_string(),
                        allowed: allowed.join(", "),
                    })
                }
            };
            slots.push(slot);
        }
        Ok(UserFunction {
            text: cleaned.to_string(),
            expr: Box::new(expr),
            slots,
        })
    }

    /// The expression as written.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Evaluates the function. Evaluation itself cannot fail for a parsed expression with all
    /// variables bound; a non-finite result is returned as is and caught by the caller.
    pub fn eval(&self, args: &FunctionArgs) -> f64 {
        let mut values = [0.0f64; 8];
        for (v, slot) in values.iter_mut().zip(&self.slots) {
            *v = match *slot {
                Slot::T => args.t,
                Slot::X => args.x,
                Slot::Y => args.y,
                Slot::Z => args.z,
                Slot::Dt => args.dt,
                Slot::Constant(c) => c,
            };
        }
        self.expr
            .eval(&values[..self.slots.len()])
            .unwrap_or(f64::NAN)
    }
}

impl fmt::Debug for UserFunction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "UserFunction({:?})", self.text)
    }
}

impl PartialEq for UserFunction {
    fn eq(&self, other: &Self) -> bool {
        self.text == other.text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn evaluates_trigonometry_with_pi_constant() {
        let f = UserFunction::parse("200*sin(pi*x/200)", &["t", "x", "y", "z"]).unwrap();
        let args = FunctionArgs {
            x: 100.0,
            ..Default::default()
        };
        assert!((f.eval(&args) - 200.0).abs() < 1e-12);
    }

    #[test]
    fn binds_variables_by_name_not_position() {
        let f = UserFunction::parse("20*sin(3*t)+y", &["t", "x", "y", "z"]).unwrap();
        let args = FunctionArgs {
            t: 0.5,
            y: 2.0,
            ..Default::default()
        };
        assert!((f.eval(&args) - (20.0 * (1.5f64).sin() + 2.0)).abs() < 1e-12);
    }

    #[test]
    fn rejects_unknown_variables() {
        let err = UserFunction::parse("q*2", &["t"]).unwrap_err();
        assert!(matches!(err, FunctionError::UnknownVariable { .. }));
    }

    #[test]
    fn rejects_bad_syntax() {
        assert!(UserFunction::parse("sin(", &["t"]).is_err());
    }

    #[test]
    fn powers_and_square_roots() {
        let f = UserFunction::parse("sqrt(x^2+y^2)", &["x", "y"]).unwrap();
        let args = FunctionArgs {
            x: 3.0,
            y: 4.0,
            ..Default::default()
        };
        assert!((f.eval(&args) - 5.0).abs() < 1e-12);
    }
}
