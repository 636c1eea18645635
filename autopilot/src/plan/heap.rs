//! A reusable 4-ary min-heap of packed `u128` keys: the open list of the grid searches.
//!
//! A key packs (priority f as f64 bits, tie-break, node index) so one integer comparison orders
//! entries; f ≥ 0 makes the IEEE bit pattern monotone in the value. Four children per node
//! halve the depth of a binary heap and keep siblings in one cache line.

/// Packs a key: smallest `f` first; among equal `f` the larger `g` first; then the index.
#[inline]
#[must_use]
pub fn key(f: f64, g: f64, idx: u32) -> u128 {
    let f_bits = f.max(0.0).to_bits() as u128;
    // Larger g first: invert its (f32-rounded) bits; rounding only affects the tie-break.
    let g_inv = !((g.max(0.0) as f32).to_bits()) as u128;
    (f_bits << 64) | (g_inv << 32) | idx as u128
}

/// The node index of a key.
#[inline]
#[must_use]
pub fn index(key: u128) -> u32 {
    key as u32
}

/// The 4-ary min-heap.
#[derive(Debug, Clone, Default)]
pub struct QuadHeap {
    items: Vec<u128>,
}

impl QuadHeap {
    /// Empties the heap, keeping its capacity.
    pub fn clear(&mut self) {
        self.items.clear();
    }

    /// Number of entries.
    #[must_use]
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// True when empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// Adds a key.
    #[inline]
    pub fn push(&mut self, k: u128) {
        let mut i = self.items.len();
        self.items.push(k);
        while i > 0 {
            let p = (i - 1) / 4;
            let pk = self.items[p];
            if pk <= k {
                break;
            }
            self.items[i] = pk;
            i = p;
        }
        self.items[i] = k;
    }

    /// Removes and returns the smallest key.
    #[inline]
    pub fn pop(&mut self) -> Option<u128> {
        let top = *self.items.first()?;
        let last = self.items.pop()?;
        let n = self.items.len();
        if n == 0 {
            return Some(top);
        }
        let mut i = 0;
        loop {
            let c0 = 4 * i + 1;
            if c0 >= n {
                break;
            }
            let end = (c0 + 4).min(n);
            let mut best = c0;
            let mut bk = self.items[c0];
            for c in c0 + 1..end {
                let ck = self.items[c];
                if ck < bk {
                    bk = ck;
                    best = c;
                }
            }
            if bk >= last {
                break;
            }
            self.items[i] = bk;
            i = best;
        }
        self.items[i] = last;
        Some(top)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn pops_in_order() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut h = QuadHeap::default();
        let mut all = Vec::new();
        for round in 0..3 {
            h.clear();
            all.clear();
            for i in 0..1000u32 {
                let k = key(rng.random_range(0.0..100.0), rng.random_range(0.0..50.0), i);
                h.push(k);
                all.push(k);
            }
            all.sort_unstable();
            let mut got = Vec::new();
            while let Some(k) = h.pop() {
                got.push(k);
            }
            assert_eq!(got, all, "round {round}");
        }
        // Key order: f first, then larger g, then index.
        assert!(key(1.0, 0.0, 9) < key(1.5, 9.0, 0));
        assert!(key(1.0, 2.0, 9) < key(1.0, 1.0, 0));
        assert_eq!(index(key(3.0, 1.0, 77)), 77);
    }
}
