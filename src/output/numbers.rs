//! Numbers as the outputs write them: image pixels turned into the drawing's unit, with
//! the decimals kept for that unit and no trailing zeros.

use crate::camera::Unit;

/// Formats a number with at most `decimals` decimals and no trailing zeros.
pub(super) fn num_with(out: &mut String, x: f64, decimals: usize) {
    let m = 10f64.powi(decimals as i32);
    let r = (x * m).round() / m;
    let r = if r == 0.0 { 0.0 } else { r };
    let s = format!("{r:.decimals$}");
    let s = if decimals > 0 {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        &s
    };
    out.push_str(s);
}

/// A number as [`num_with`] writes it.
pub(crate) fn fmt_num(x: f64, decimals: usize) -> String {
    let mut s = String::new();
    num_with(&mut s, x, decimals);
    s
}

/// How image pixels become the drawing's unit: a factor and the decimals kept
/// (1/100 px, 1/1000 mm, 1/10000 in).
#[derive(Clone, Copy, Debug)]
pub(crate) struct UnitScale {
    pub per_px: f64,
    pub decimals: usize,
}

impl UnitScale {
    pub fn new(unit: Unit) -> UnitScale {
        UnitScale {
            per_px: 1.0 / unit.px(),
            decimals: match unit {
                Unit::Px => 2,
                Unit::Mm => 3,
                Unit::In => 4,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Formats a pixel coordinate with at most two decimals and no trailing zeros.
    fn num(out: &mut String, x: f32) {
        num_with(out, x as f64, 2);
    }

    #[test]
    fn numbers_have_at_most_two_decimals() {
        let mut s = String::new();
        for x in [1.0f32, 1.5, 1.005, -0.001, 123.456, 7.1] {
            num(&mut s, x);
            s.push(' ');
        }
        assert_eq!(s, "1 1.5 1 0 123.46 7.1 ");
    }
}
