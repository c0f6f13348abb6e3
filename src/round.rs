//! Floor and ceiling straight to integers, for the per-view loops that turn image
//! coordinates into cells (a triangle's cell range, a segment's grid cells). On the
//! baseline x86-64 target `f32::floor` is a call into libm (there is no SSE4.1
//! `roundss`); these are a truncating conversion and one compare.

/// `x.floor()` as an `i32`, saturating at the ends of its range (NaN gives 0).
#[inline(always)]
pub(crate) fn floor_i32(x: f32) -> i32 {
    let i = x as i32;
    // (Exact: `i` and `i as f32` are both `x` truncated toward zero, where it fits.)
    i.saturating_sub(((i as f32) > x) as i32)
}

/// `x.ceil()` as an `i32`, saturating at the ends of its range (NaN gives 0).
#[inline(always)]
pub(crate) fn ceil_i32(x: f32) -> i32 {
    let i = x as i32;
    i.saturating_add(((i as f32) < x) as i32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn they_agree_with_the_float_roundings() {
        let mut rng = crate::test_rng::Lcg(7);
        let special = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.5,
            -1.5,
            2.999_999_8,
            -2.999_999_8,
            16_777_217.0,
            -16_777_217.0,
            2.147_483_6e9,
            -2.147_483_6e9,
            3e9,
            -3e9,
            1e30,
            -1e30,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
        ];
        let random = (0..100_000).map(|_| (rng.f64() as f32 - 0.5) * 4096.0);
        for x in special.into_iter().chain(random) {
            assert_eq!(floor_i32(x), x.floor() as i32, "floor {x}");
            assert_eq!(ceil_i32(x), x.ceil() as i32, "ceil {x}");
        }
        assert_eq!((floor_i32(f32::NAN), ceil_i32(f32::NAN)), (0, 0));
    }
}
