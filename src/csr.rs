//! Compressed rows: lists of ids per row (a vertex, a grid cell) in two flat arrays,
//! built by a counting sort. Row `r` is `items[start[r]..start[r + 1]]`.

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

#[cfg(test)]
mod tests {
    use super::*;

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
