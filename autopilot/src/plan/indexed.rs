//! A reusable 8-ary min-heap with decrease-key: the open lists of the bidirectional search.
//!
//! Each entry is an item id (a visit slot, dense from 0 in a query) with an f64 priority, and
//! the heap knows where every item sits, so a better cost for an open cell moves its one entry
//! up instead of adding a second one. On the thesis cost maps a one-sided lazy heap popped
//! 1.66 entries per expanded cell; here each pop is an expansion, the heap holds only the open
//! cells, and priorities compare as single floats.

/// Children per node.
const ARITY: usize = 8;

/// Position of an item that is not in the heap.
const ABSENT: u32 = u32::MAX;

/// The heap; priorities must not be NaN (the search's are finite sums).
#[derive(Debug, Clone, Default)]
pub struct IndexedHeap {
    items: Vec<(f64, u32)>,
    /// Item id → its index in `items`, or [`ABSENT`].
    pos: Vec<u32>,
}

impl IndexedHeap {
    /// Empties the heap, keeping its capacity (the ids of the next query start afresh).
    pub fn clear(&mut self) {
        for &(_, id) in &self.items {
            if let Some(p) = self.pos.get_mut(id as usize) {
                *p = ABSENT;
            }
        }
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

    /// The smallest priority, ∞ when empty.
    #[inline]
    #[must_use]
    pub fn top(&self) -> f64 {
        self.items.first().map_or(f64::INFINITY, |e| e.0)
    }

    /// Inserts item `id` at priority `f`, or lowers its priority to `f` when it is in the
    /// heap already (a higher `f` for a present item is ignored).
    #[inline]
    pub fn push_or_decrease(&mut self, f: f64, id: u32) {
        let i = id as usize;
        if i >= self.pos.len() {
            self.pos.resize(i + 1, ABSENT);
        }
        let at = self.pos[i];
        if at == ABSENT {
            let n = self.items.len();
            self.items.push((f, id));
            self.sift_up(n, (f, id));
        } else if f < self.items[at as usize].0 {
            self.sift_up(at as usize, (f, id));
        }
    }

    /// Removes an entry of the smallest priority and returns its item id.
    #[inline]
    pub fn pop(&mut self) -> Option<u32> {
        let (_, top) = *self.items.first()?;
        self.pos[top as usize] = ABSENT;
        let last = self.items.pop()?;
        if !self.items.is_empty() {
            self.sift_down(last);
        }
        Some(top)
    }

    /// Places `e` at index `i` or above (its priority is ≤ the one there).
    #[inline]
    fn sift_up(&mut self, mut i: usize, e: (f64, u32)) {
        while i > 0 {
            let p = (i - 1) / ARITY;
            let pe = self.items[p];
            if pe.0 <= e.0 {
                break;
            }
            self.items[i] = pe;
            self.pos[pe.1 as usize] = i as u32;
            i = p;
        }
        self.items[i] = e;
        self.pos[e.1 as usize] = i as u32;
    }

    /// Fills the root's hole with `e`: the hole first moves down along the smallest child to
    /// a leaf (selections without branches on the data, no test against `e`), then `e` rises
    /// from there (rarely more than a level), as in bottom-up heapsort.
    #[inline]
    fn sift_down(&mut self, e: (f64, u32)) {
        let n = self.items.len();
        let mut i = 0;
        loop {
            let c0 = ARITY * i + 1;
            let best = if let Some(ch) = self.items.get(c0..c0 + ARITY) {
                // A tournament over the children: pairs, then pairs of winners.
                let pick = |x: (f64, usize), y: (f64, usize)| if y.0 < x.0 { y } else { x };
                let mut w = [(0.0, 0); ARITY];
                for (k, e) in ch.iter().enumerate() {
                    w[k] = (e.0, k);
                }
                let mut len = ARITY;
                while len > 1 {
                    for k in 0..len / 2 {
                        w[k] = pick(w[2 * k], w[2 * k + 1]);
                    }
                    len /= 2;
                }
                c0 + w[0].1
            } else if c0 < n {
                // A partial last group: its members are leaves.
                (c0 + 1..n).fold(c0, |m, c| {
                    if self.items[c].0 < self.items[m].0 {
                        c
                    } else {
                        m
                    }
                })
            } else {
                break;
            };
            let be = self.items[best];
            self.items[i] = be;
            self.pos[be.1 as usize] = i as u32;
            i = best;
        }
        self.sift_up(i, e);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Random pushes, decreases and pops give the priorities of a brute-force reference: the
    /// smallest current priority of the present items, each item present once.
    #[test]
    fn matches_a_brute_force_priority_map() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut h = IndexedHeap::default();
        for round in 0..4 {
            h.clear();
            let mut present: std::collections::BTreeMap<u32, f64> = Default::default();
            let mut next_id = 0u32;
            for step in 0..6000 {
                match rng.random_range(0..3) {
                    0 => {
                        let f = f64::from(rng.random_range(0..50u8));
                        h.push_or_decrease(f, next_id);
                        present.insert(next_id, f);
                        next_id += 1;
                    }
                    1 if !present.is_empty() => {
                        let ids: Vec<u32> = present.keys().copied().collect();
                        let id = ids[rng.random_range(0..ids.len())];
                        let f = present[&id] - f64::from(rng.random_range(0..5u8));
                        h.push_or_decrease(f, id);
                        present.insert(id, f);
                    }
                    _ => {
                        let want = present.values().copied().fold(f64::INFINITY, f64::min);
                        assert_eq!(h.top(), want, "round {round} step {step}");
                        match h.pop() {
                            Some(id) => {
                                assert_eq!(present.remove(&id), Some(want), "round {round}");
                            }
                            None => assert!(present.is_empty(), "round {round}"),
                        }
                    }
                }
                assert_eq!(h.len(), present.len(), "round {round} step {step}");
            }
        }
    }

    #[test]
    fn a_higher_priority_for_a_present_item_is_ignored_and_a_popped_one_comes_back() {
        let mut h = IndexedHeap::default();
        h.push_or_decrease(2.0, 0);
        h.push_or_decrease(5.0, 0);
        assert_eq!(h.top(), 2.0);
        assert_eq!(h.pop(), Some(0));
        assert!(h.is_empty());
        h.push_or_decrease(7.0, 0);
        assert_eq!((h.len(), h.top()), (1, 7.0));
    }
}
