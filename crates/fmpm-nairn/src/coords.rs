//! Shape coordinates that may name the grid limits (spec `nairnmpm-behaviour.md` §2.1).
//!
//! A coordinate of a shape or BC shape is a number (scaled by the element's `units`) or a keyword
//! relative to the user grid limits after cell-size rounding (before the one-cell border):
//! `min`, `max`, `min+k`, `max-k` (k a number of smallest cell sides, e.g. `max+2`), and
//! NairnMPM's short forms `max+` / `max-` (±1) and `max0`..`max9`. Keyword values are not scaled
//! by `units`: they are grid positions already.

/// The grid limits of one axis and the smallest cell side, for keyword coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AxisLimits {
    /// User minimum (mm).
    pub min: f64,
    /// User maximum after cell-size rounding (mm).
    pub max: f64,
    /// Smallest cell side of the grid (mm).
    pub cell: f64,
}

/// Parses a plain number: trimmed, finite.
pub(crate) fn parse_number(text: &str) -> Option<f64> {
    text.trim().parse::<f64>().ok().filter(|v| v.is_finite())
}

/// Parses a coordinate; `Err` says what was expected.
pub(crate) fn parse_coordinate(text: &str, limits: AxisLimits, scale: f64) -> Result<f64, String> {
    let t = text.trim();
    let (base, rest) = if let Some(rest) = t.strip_prefix("max") {
        (limits.max, rest)
    } else if let Some(rest) = t.strip_prefix("min") {
        (limits.min, rest)
    } else {
        return parse_number(t).map(|v| v * scale).ok_or_else(|| {
            format!("expected a number or a grid keyword (min, max, min+k, max-k), found '{text}'")
        });
    };
    let cells = match rest {
        "" => 0.0,
        "+" => 1.0,
        "-" => -1.0,
        _ if rest.len() == 1 && rest.as_bytes()[0].is_ascii_digit() => {
            f64::from(rest.as_bytes()[0] - b'0')
        }
        _ if rest.starts_with('+') || rest.starts_with('-') => {
            parse_number(rest).ok_or_else(|| {
                format!("expected a number of cells after the sign in '{text}' (as in max+2)")
            })?
        }
        _ => {
            return Err(format!(
                "expected min or max optionally followed by +k or -k cells (as in max+2), found '{text}'"
            ))
        }
    };
    Ok(base + cells * limits.cell)
}

#[cfg(test)]
mod tests {
    use super::*;

    const X: AxisLimits = AxisLimits {
        min: -4.0,
        max: 104.0,
        cell: 2.0,
    };

    #[test]
    fn plain_numbers_are_scaled_by_units() {
        assert_eq!(parse_coordinate(" 2.5 ", X, 10.0), Ok(25.0));
        assert_eq!(parse_coordinate("-1e1", X, 1.0), Ok(-10.0));
    }

    #[test]
    fn keywords_name_the_grid_limits() {
        assert_eq!(parse_coordinate("max", X, 10.0), Ok(104.0));
        assert_eq!(parse_coordinate("min", X, 10.0), Ok(-4.0));
    }

    #[test]
    fn keyword_offsets_count_smallest_cells() {
        assert_eq!(parse_coordinate("max+2", X, 1.0), Ok(108.0));
        assert_eq!(parse_coordinate("min-1", X, 1.0), Ok(-6.0));
        assert_eq!(parse_coordinate("max-0.5", X, 1.0), Ok(103.0));
        assert_eq!(parse_coordinate("max+", X, 1.0), Ok(106.0));
        assert_eq!(parse_coordinate("min-", X, 1.0), Ok(-6.0));
        assert_eq!(parse_coordinate("max3", X, 1.0), Ok(110.0));
    }

    #[test]
    fn bad_coordinates_say_what_was_expected() {
        assert!(parse_coordinate("maxx", X, 1.0)
            .unwrap_err()
            .contains("max+2"));
        assert!(parse_coordinate("max+q", X, 1.0)
            .unwrap_err()
            .contains("'max+q'"));
        assert!(parse_coordinate("abc", X, 1.0)
            .unwrap_err()
            .contains("found 'abc'"));
        assert!(parse_coordinate("inf", X, 1.0).is_err());
    }
}
