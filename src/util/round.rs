//! Floor and ceiling straight to integers, for the per-view loops that turn image
//! coordinates into cells (a triangle's cell range, a segment's grid cells). On the
//! baseline x86-64 target `f32::floor` is a call into libm (there is no SSE4.1
//! `roundss`); these are a truncating conversion and one compare. And `index`: a float
//! to a `usize` in half the instructions of `as usize`.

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

/// `x as usize`, but saturating at `u32::MAX`: truncated toward zero, 0 for negatives
/// and NaN. On x86-64 `as usize` takes 15 instructions (a conversion to `u64` has no
/// instruction of its own); this takes 8, and every cell index fits.
#[inline(always)]
pub(crate) fn index(x: f32) -> usize {
    x as u32 as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn they_agree_with_the_float_roundings() {
        let mut rng = crate::util::test_rng::Lcg(7);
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

    #[test]
    fn index_is_as_usize_below_u32_max() {
        let mut rng = crate::util::test_rng::Lcg(9);
        let special = [
            0.0,
            -0.0,
            0.999_999_9,
            1.0,
            -0.5,
            -3.0,
            4_294_967_040.0,
            4.3e9,
            1e30,
        ];
        let random = (0..100_000).map(|_| (rng.f64() as f32 - 0.25) * 8192.0);
        for x in special
            .into_iter()
            .chain(random)
            .chain([f32::INFINITY, f32::NEG_INFINITY])
        {
            assert_eq!(index(x), (x as usize).min(u32::MAX as usize), "{x}");
        }
        assert_eq!(index(f32::NAN), 0);
    }
}
