//! C `printf` number formats, reproduced exactly: `%g` and `%e` with the default precision 6.
//!
//! NairnMPM writes its global archive with `%g` (time) and `%e` (values). Rust's `{:.N}` and
//! `{:.Ne}` already round the exact binary value half-to-even, as glibc does; what differs is
//! the layout: C writes the exponent with a sign and at least two digits (`e+03`), and `%g`
//! chooses between fixed and exponent notation and drops trailing zeros (C11 §7.21.6.1).

use std::fmt::Write;

/// `printf("%e", x)`: one digit, the point, 6 digits, `e`, sign, at least two exponent digits.
///
/// ```
/// assert_eq!(fmpm_output::format_e(2500.0), "2.500000e+03");
/// assert_eq!(fmpm_output::format_e(-33.40984), "-3.340984e+01");
/// ```
pub fn format_e(x: f64) -> String {
    format_e_prec(x, 6)
}

/// `printf("%g", x)`: 6 significant digits, fixed or exponent notation, trailing zeros removed.
///
/// ```
/// assert_eq!(fmpm_output::format_g(0.031818046), "0.031818");
/// assert_eq!(fmpm_output::format_g(123456789.0), "1.23457e+08");
/// ```
pub fn format_g(x: f64) -> String {
    format_g_prec(x, 6)
}

/// `printf("%.*e", prec, x)`.
pub fn format_e_prec(x: f64, prec: usize) -> String {
    if let Some(s) = non_finite(x) {
        return s;
    }
    let rust = format!("{x:.prec$e}");
    let (mantissa, exp) = split_exponent(&rust);
    let mut out = String::with_capacity(mantissa.len() + 5);
    out.push_str(mantissa);
    push_c_exponent(&mut out, exp);
    out
}

/// `printf("%.*g", prec, x)` (precision 0 counts as 1, as in C).
pub fn format_g_prec(x: f64, prec: usize) -> String {
    if let Some(s) = non_finite(x) {
        return s;
    }
    let p = prec.max(1);
    // The exponent X that %e with precision P − 1 would print (after rounding).
    let e_form = format!("{x:.prec$e}", prec = p - 1);
    let (mantissa, exp) = split_exponent(&e_form);
    if exp >= -4 && exp < p as i32 {
        let decimals = (p as i32 - 1 - exp) as usize;
        let fixed = format!("{x:.decimals$}");
        strip_fraction_zeros(&fixed).to_string()
    } else {
        let mut out = strip_fraction_zeros(mantissa).to_string();
        push_c_exponent(&mut out, exp);
        out
    }
}

/// C prints `inf`, `-inf` and `nan` (glibc: `-nan` for a negative NaN).
fn non_finite(x: f64) -> Option<String> {
    if x.is_nan() {
        Some(if x.is_sign_negative() { "-nan" } else { "nan" }.to_string())
    } else if x.is_infinite() {
        Some(if x < 0.0 { "-inf" } else { "inf" }.to_string())
    } else {
        None
    }
}

/// Splits Rust's `1.5e-3` into `("1.5", -3)`.
fn split_exponent(s: &str) -> (&str, i32) {
    let (m, e) = s
        .split_once('e')
        .expect("Rust's {:e} output always contains an 'e'");
    (m, e.parse().expect("Rust's {:e} exponent is an integer"))
}

fn push_c_exponent(out: &mut String, exp: i32) {
    let sign = if exp < 0 { '-' } else { '+' };
    write!(out, "e{sign}{:02}", exp.unsigned_abs()).expect("writing to a String cannot fail");
}

/// Removes trailing zeros after a decimal point, and the point itself if nothing follows.
fn strip_fraction_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected strings are glibc `printf` output (checked with C and Python's `%` operator).
    #[test]
    fn format_g_matches_c_printf() {
        let cases: &[(f64, &str)] = &[
            (0.031818046, "0.031818"),
            (20.0136, "20.0136"),
            (20.013569, "20.0136"),
            (1e-5, "1e-05"),
            (123456789.0, "1.23457e+08"),
            (0.0, "0"),
            (-0.0, "-0"),
            (1.0, "1"),
            (100000.0, "100000"),
            (999999.5, "1e+06"),
            (1234567.0, "1.23457e+06"),
            (0.0001, "0.0001"),
            (0.00012345678, "0.000123457"),
            (0.000099999996, "0.0001"),
            (-2.5, "-2.5"),
            (0.509089, "0.509089"),
            (1.01818, "1.01818"),
            (1e100, "1e+100"),
            (2.5e-300, "2.5e-300"),
            (0.5, "0.5"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (f64::NAN, "nan"),
        ];
        for &(x, want) in cases {
            assert_eq!(format_g(x), want, "%g of {x:e}");
        }
    }

    #[test]
    fn format_e_matches_c_printf() {
        let cases: &[(f64, &str)] = &[
            (2500.0, "2.500000e+03"),
            (1.013429e-35, "1.013429e-35"),
            (-33.40984, "-3.340984e+01"),
            (0.0067125, "6.712500e-03"),
            (0.0, "0.000000e+00"),
            (-0.0, "-0.000000e+00"),
            (1e100, "1.000000e+100"),
            (9.9999995, "9.999999e+00"),
            (9.99999951, "1.000000e+01"),
            (1.5e-7, "1.500000e-07"),
            (f64::INFINITY, "inf"),
        ];
        for &(x, want) in cases {
            assert_eq!(format_e(x), want, "%e of {x:e}");
        }
    }

    #[test]
    fn precision_variants_match_c_printf() {
        assert_eq!(format_e_prec(0.125, 1), "1.2e-01");
        assert_eq!(format_e_prec(0.375, 1), "3.8e-01");
        assert_eq!(format_e_prec(2.5, 0), "2e+00");
        assert_eq!(format_g_prec(2.5, 1), "2");
        assert_eq!(format_g_prec(0.125, 2), "0.12");
        assert_eq!(format_g_prec(123.0, 0), "1e+02");
        assert_eq!(format_g_prec(1.0 / 3.0, 10), "0.3333333333");
    }
}
