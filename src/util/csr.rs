//! Compressed rows: lists of ids per row (a vertex, a grid cell) in two flat arrays,
//! built by a counting sort. Row `r` is `items[start[r]..start[r + 1]]`. And a radix
//! sort, for grouping a view's items by vertex where a table per vertex would be larger
//! than the items.

/// Lists of items (ids, by default) per row, in two flat arrays.
#[derive(Clone, Debug)]
pub struct Csr<T = u32> {
    start: Vec<u32>,
    items: Vec<T>,
}

impl<T> Default for Csr<T> {
    fn default() -> Self {
        Csr {
            start: Vec::new(),
            items: Vec::new(),
        }
    }
}

impl<T: Copy + Default> Csr<T> {
    /// Builds `rows` rows from the entries `each` hands to its callback as
    /// `(row, item)`. `each` is called twice (count, then fill) and must hand the same
    /// entries both times; within a row, items keep the order they were handed in.
    pub fn build(rows: usize, each: impl Fn(&mut dyn FnMut(usize, T))) -> Csr<T> {
        let mut start = vec![0u32; rows + 1];
        each(&mut |r, _| start[r + 1] += 1);
        for i in 1..start.len() {
            start[i] += start[i - 1];
        }
        let mut fill = start.clone();
        let mut items = vec![T::default(); start[rows] as usize];
        each(&mut |r, item| {
            items[fill[r] as usize] = item;
            fill[r] += 1;
        });
        Csr { start, items }
    }

    /// Every row, mutable, in parallel.
    pub fn par_rows_mut(&mut self) -> impl rayon::iter::ParallelIterator<Item = &mut [T]>
    where
        T: Send,
    {
        use rayon::prelude::*;
        // Split the items at the row starts, then hand the rows out in parallel.
        let mut rows = Vec::with_capacity(self.start.len().saturating_sub(1));
        let mut rest = self.items.as_mut_slice();
        for w in self.start.windows(2) {
            let (row, tail) = std::mem::take(&mut rest).split_at_mut((w[1] - w[0]) as usize);
            rows.push(row);
            rest = tail;
        }
        rows.into_par_iter()
    }

    /// Every row's items, row after row.
    pub fn items(&self) -> &[T] {
        &self.items
    }

    /// The items of row `r`.
    #[inline]
    pub fn row(&self, r: usize) -> &[T] {
        &self.items[self.start[r] as usize..self.start[r + 1] as usize]
    }
}

/// Sorts `items` by `key`, stably: a least-significant-digit radix sort, 11 bits a
/// pass, as many passes as the largest key needs (two for a million vertices). Linear,
/// where a comparison sort of the same items costs a few hundred instructions each.
pub fn sort_by_u32_key<T: Copy>(items: &mut Vec<T>, key: impl Fn(&T) -> u32) {
    const BITS: u32 = 11;
    const RADIX: usize = 1 << BITS;
    if items.len() < 256 {
        items.sort_by_key(|t| key(t));
        return;
    }
    let largest = items.iter().map(&key).max().unwrap_or(0);
    let passes = (u32::BITS - largest.leading_zeros()).div_ceil(BITS);
    let mut from = std::mem::take(items);
    let mut to = from.clone();
    let mut at = vec![0u32; RADIX];
    for pass in 0..passes {
        let digit = |t: &T| (key(t) >> (pass * BITS)) as usize & (RADIX - 1);
        at.fill(0);
        for t in &from {
            at[digit(t)] += 1;
        }
        let mut sum = 0;
        for a in &mut at {
            (*a, sum) = (sum, sum + *a);
        }
        for t in &from {
            let d = digit(t);
            to[at[d] as usize] = *t;
            at[d] += 1;
        }
        std::mem::swap(&mut from, &mut to);
    }
    *items = from;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_radix_sort_is_a_stable_sort() {
        let mut lcg = crate::util::test_rng::Lcg(11);
        for (n, bits) in [(10, 32), (300, 4), (5000, 19), (5000, 32), (70_000, 22)] {
            // (key, place in the input): stability shows in the second.
            let items: Vec<(u32, u32)> = (0..n)
                .map(|i| ((lcg.f64() * (1u64 << bits) as f64) as u32, i))
                .collect();
            let mut want = items.clone();
            want.sort_by_key(|t| t.0);
            let mut got = items;
            sort_by_u32_key(&mut got, |t| t.0);
            assert_eq!(got, want, "{n} items of {bits} bits");
        }
    }

    #[test]
    fn rows_hold_their_items_in_order() {
        let entries = [(2, 7), (0, 1), (2, 3), (0, 4)];
        let csr = Csr::build(4, |emit| {
            for &(r, i) in &entries {
                emit(r, i);
            }
        });
        assert_eq!(csr.row(0), [1, 4]);
        assert_eq!(csr.row(1), [] as [u32; 0]);
        assert_eq!(csr.row(2), [7, 3]);
        assert_eq!(csr.row(3), [] as [u32; 0]);
    }
}
