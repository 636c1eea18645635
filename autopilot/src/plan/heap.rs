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

/// The 4-ary min-heap, with its smallest entry held apart when it arrived last.
///
/// An A* expansion usually pushes a successor that is popped right away (on open ground the
/// step towards the goal keeps f and has the larger g). Such an entry, smaller than everything
/// in the heap when pushed, waits in a one-entry slot beside the array, and its pop costs no
/// sifting. The pop order is exactly that of a plain heap.
#[derive(Debug, Clone, Default)]
pub struct QuadHeap {
    items: Vec<u128>,
    /// An entry ≤ every entry of `items`, if any.
    slot: Option<u128>,
}

impl QuadHeap {
    /// Empties the heap, keeping its capacity.
    pub fn clear(&mut self) {
        self.items.clear();
        self.slot = None;
    }

    /// Number of entries.
    #[must_use]
    pub fn len(&self) -> usize {
        self.items.len() + usize::from(self.slot.is_some())
    }

    /// True when empty.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Adds a key.
    #[inline]
    pub fn push(&mut self, k: u128) {
        match self.slot {
            Some(s) if k < s => {
                self.slot = Some(k);
                self.sift_up(s);
            }
            Some(_) => self.sift_up(k),
            None if self.items.first().is_none_or(|&m| k <= m) => self.slot = Some(k),
            None => self.sift_up(k),
        }
    }

    /// Removes and returns the smallest key.
    #[inline]
    pub fn pop(&mut self) -> Option<u128> {
        if let Some(s) = self.slot.take() {
            return Some(s);
        }
        self.pop_items()
    }

    #[inline]
    fn sift_up(&mut self, k: u128) {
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

    /// Pops the array's root: the hole left at the root moves down along the smaller child to
    /// a leaf (three selections per level, no test against the moved entry), then the last
    /// entry fills it and rises (rarely more than a level).
    #[inline]
    fn pop_items(&mut self) -> Option<u128> {
        let top = *self.items.first()?;
        let last = self.items.pop()?;
        let items = &mut self.items[..];
        let n = items.len();
        if n == 0 {
            return Some(top);
        }
        let mut i = 0;
        loop {
            let c0 = 4 * i + 1;
            if let Some(ch) = items.get(c0..c0 + 4) {
                let (ab, iab) = if ch[1] < ch[0] {
                    (ch[1], 1)
                } else {
                    (ch[0], 0)
                };
                let (cd, icd) = if ch[3] < ch[2] {
                    (ch[3], 3)
                } else {
                    (ch[2], 2)
                };
                let (m, im) = if cd < ab { (cd, icd) } else { (ab, iab) };
                items[i] = m;
                i = c0 + im;
            } else {
                // A partial last group (its members are leaves) or none.
                if c0 < n {
                    let mut best = c0;
                    for c in c0 + 1..n {
                        if items[c] < items[best] {
                            best = c;
                        }
                    }
                    items[i] = items[best];
                    i = best;
                }
                break;
            }
        }
        while i > 0 {
            let p = (i - 1) / 4;
            let pk = items[p];
            if pk <= last {
                break;
            }
            items[i] = pk;
            i = p;
        }
        items[i] = last;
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
        // Interleaved pushes and pops (the slot in use) give the order of a reference heap.
        let mut reference = std::collections::BinaryHeap::new();
        h.clear();
        for i in 0..5000u32 {
            if rng.random_bool(0.4) {
                assert_eq!(
                    h.pop(),
                    reference.pop().map(|std::cmp::Reverse(k)| k),
                    "pop {i}"
                );
            } else {
                // Few distinct f values: many ties, and keys below the current minimum.
                let k = key(
                    f64::from(rng.random_range(0..20u8)),
                    rng.random_range(0.0..5.0),
                    i,
                );
                h.push(k);
                reference.push(std::cmp::Reverse(k));
            }
            assert_eq!(h.len(), reference.len());
        }
        // Key order: f first, then larger g, then index.
        assert!(key(1.0, 0.0, 9) < key(1.5, 9.0, 0));
        assert!(key(1.0, 2.0, 9) < key(1.0, 1.0, 0));
        assert_eq!(index(key(3.0, 1.0, 77)), 77);
    }
}
