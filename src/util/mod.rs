//! Small leaves every stage may use and that use no other module of the crate:
//! compressed rows and a radix sort ([`csr`]), float-to-integer rounding for the per-view
//! raster loops (`round`), a union–find (`union_find`), milliseconds for the timings ([`ms`]), and the unit tests'
//! number generator.

pub mod csr;
pub(crate) mod round;
#[cfg(test)]
pub(crate) mod test_rng;
pub(crate) mod union_find;

use std::time::Duration;

/// A duration in milliseconds, rounded to the microsecond (the unit of every timing in
/// [`Timings`](crate::Timings) and `--timings`).
pub fn ms(d: Duration) -> f64 {
    (d.as_secs_f64() * 1e6).round() / 1e3
}
