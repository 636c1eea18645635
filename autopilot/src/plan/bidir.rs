//! Bidirectional A* on the prepared weighted grid: the exact search behind the cost-map planner.
//!
//! On the thesis cost map (eq. 5.6) the octile heuristic scaled by the smallest weight is weak
//! (on the bundled harbour it is about 55 % of the true cost), so a one-sided A* towards a far
//! goal closes most of the water. Two searches, one from each end, each close about the cells
//! nearer (in reduced cost) than half the path, which on open water is far fewer.
//!
//! Both searches run on reduced costs with the average potentials of Ikeda et al. (1994), as in
//! Goldberg and Harrelson (2005): with π_t and π_s the consistent heuristics towards the goal and
//! towards the start, the forward search uses p_f = (π_t − π_s)/2 and the reverse search
//! p_r = −p_f. Both are consistent (the edge costs are symmetric), so each side is Dijkstra's
//! algorithm on non-negative reduced costs, and the classical stopping rule holds: with μ the
//! cheapest start–goal connection seen so far (updated whenever a side labels a cell the other
//! side has labelled), once `top_f + top_r ≥ μ` (the two open lists' smallest keys g + p) no
//! cheaper connection exists. The side with the smaller top key expands next.
//!
//! A cell's record keeps its cost when closed (the other side needs it for μ): closed is the
//! top bit of the parent slot.

use super::astar::{push_visit, relax, unpad, GridAstar, SearchStats, Visit, MOVES};
use super::indexed::IndexedHeap;

/// Marks a closed visit (top bit of [`Visit::parent`]).
const CLOSED: u32 = 1 << 31;

/// The bidirectional search's own buffers: both open lists and the reverse side's records
/// (the forward side's records are those of [`GridAstar`]).
#[derive(Debug, Clone, Default)]
pub(super) struct Bidir {
    pub(super) slot: Vec<u32>,
    pub(super) visits: Vec<Visit>,
    pub(super) heap: IndexedHeap,
    pub(super) heap_fwd: IndexedHeap,
    /// Per side, a bit per padded cell: labelled in this query (so asking whether the other
    /// side knows a cell reads one bit, not a record that is usually stale).
    seen: [Vec<u64>; 2],
}

/// One side's buffers, borrowed for a step.
struct Side<'a> {
    slot: &'a mut [u32],
    visits: &'a mut Vec<Visit>,
    heap: &'a mut IndexedHeap,
    seen: &'a mut Vec<u64>,
}

impl Side<'_> {
    /// Whether padded cell `p` has a record in this query.
    #[inline]
    fn seen(&self, p: usize) -> bool {
        self.seen
            .get(p / 64)
            .is_some_and(|w| w & (1 << (p % 64)) != 0)
    }

    /// The slot of padded cell `p`'s record in this query, if it has one.
    #[inline]
    fn record(&self, p: usize) -> Option<usize> {
        if !self.seen(p) {
            return None;
        }
        let s = *self.slot.get(p)? as usize;
        self.visits
            .get(s)
            .filter(|v| v.cell as usize == p)
            .map(|_| s)
    }

    /// The cost this side has recorded for padded cell `p`, if any.
    #[inline]
    fn label(&self, p: usize) -> Option<f64> {
        self.record(p).map(|s| self.visits[s].g)
    }

    /// [`relax`] for this side: a cell not yet labelled in this query gets its record without
    /// reading the (stale) record its slot points at.
    #[inline]
    fn relax(&mut self, nb: usize, g_nb: f64, parent: usize) -> Option<usize> {
        if self.seen(nb) {
            return relax(self.visits, self.slot, nb, g_nb, parent);
        }
        self.mark(nb);
        Some(push_visit(self.visits, self.slot, nb, g_nb, parent))
    }

    /// Notes that padded cell `p` has a record.
    #[inline]
    fn mark(&mut self, p: usize) {
        if let Some(w) = self.seen.get_mut(p / 64) {
            *w |= 1 << (p % 64);
        }
    }

    fn start(&mut self, p: usize, key: f64, cells: usize) {
        self.seen.clear();
        self.seen.resize(cells.div_ceil(64), 0);
        self.mark(p);
        self.heap.clear();
        self.visits.clear();
        let s = push_visit(self.visits, self.slot, p, 0.0, 0);
        self.heap.push_or_decrease(key, s as u32);
    }

    /// The cells from this side's origin to padded cell `p` (origin first, unpadded by `f`).
    fn chain(&self, p: usize, out: &mut Vec<usize>, f: impl Fn(usize) -> usize) {
        let first = out.len();
        let Some(mut s) = self.record(p) else {
            return;
        };
        // Parent links strictly decrease the cost, so the walk ends at slot 0; the bound is a
        // guard against a corrupted record, never reached.
        for _ in 0..self.visits.len() {
            let v = self.visits[s];
            out.push(f(v.cell as usize));
            if s == 0 {
                break;
            }
            s = (v.parent & !CLOSED) as usize;
        }
        out[first..].reverse();
    }
}

impl GridAstar {
    /// The search on the prepared weights from padded `ps` to padded `pg` (both passable);
    /// on success the path is in `self.path`.
    pub(super) fn run_bidir(&mut self, ps: usize, pg: usize) -> Option<SearchStats> {
        let h_scale = self.h_scale;
        let stride = self.stride;
        let offsets = Self::offsets(stride);
        let steps: [f64; 8] = MOVES.map(|(_, _, s)| s);
        let deltas: [(isize, isize); 8] = MOVES.map(|(dr, dc, _)| (dr, dc));
        let rc = |p: usize| ((p / stride) as isize, (p % stride) as isize);
        let (s_rc, g_rc) = (rc(ps), rc(pg));
        // p_f(v) = (π_t(v) − π_s(v)) / 2 and p_r = −p_f, π the octile distance × h_scale.
        let p_f = |(r, c): (isize, isize)| {
            0.5 * h_scale
                * (Self::octile(r, c, g_rc.0, g_rc.1) - Self::octile(r, c, s_rc.0, s_rc.1))
        };
        let Self {
            w,
            moves,
            slot,
            visits,
            bidir,
            path,
            ..
        } = self;
        let cells = w.len();
        let [seen_fwd, seen_rev] = &mut bidir.seen;
        let mut fwd = Side {
            slot,
            visits,
            heap: &mut bidir.heap_fwd,
            seen: seen_fwd,
        };
        let mut rev = Side {
            slot: &mut bidir.slot,
            visits: &mut bidir.visits,
            heap: &mut bidir.heap,
            seen: seen_rev,
        };
        fwd.start(ps, p_f(s_rc), cells);
        rev.start(pg, -p_f(g_rc), cells);
        let mut mu = if ps == pg { 0.0 } else { f64::INFINITY };
        let mut meet = ps;
        let mut expanded = 0usize;
        loop {
            let (tf, tr) = (fwd.heap.top(), rev.heap.top());
            if tf + tr >= mu {
                break;
            }
            let forward = tf <= tr;
            let (own, other, sign) = if forward {
                (&mut fwd, &rev, 1.0)
            } else {
                (&mut rev, &fwd, -1.0)
            };
            let Some(cur_slot) = own.heap.pop() else {
                break;
            };
            let cur_slot = cur_slot as usize;
            let Visit { g, cell, parent } = own.visits[cur_slot];
            if parent & CLOSED != 0 {
                continue;
            }
            own.visits[cur_slot].parent |= CLOSED;
            expanded += 1;
            let cur = cell as usize;
            let (r, c) = rc(cur);
            let half_w = 0.5 * w[cur];
            let mut m = moves[cur];
            while m != 0 {
                let k = m.trailing_zeros() as usize;
                m &= m - 1;
                let nb = cur.wrapping_add_signed(offsets[k]);
                let g_nb = g + steps[k] * (half_w + 0.5 * w[nb]);
                let Some(target) = own.relax(nb, g_nb, cur_slot) else {
                    continue;
                };
                own.heap.push_or_decrease(
                    g_nb + sign * p_f((r + deltas[k].0, c + deltas[k].1)),
                    target as u32,
                );
                if let Some(g_other) = other.label(nb) {
                    if g_nb + g_other < mu {
                        mu = g_nb + g_other;
                        meet = nb;
                    }
                }
            }
        }
        if !mu.is_finite() {
            return None;
        }
        path.clear();
        fwd.chain(meet, path, |p| unpad(p, stride));
        let split = path.len();
        rev.chain(meet, path, |p| unpad(p, stride));
        // The reverse chain runs goal → meet: reverse it and drop its copy of the meeting cell.
        path[split..].reverse();
        if split < path.len() {
            path.remove(split);
        }
        Some(SearchStats { cost: mu, expanded })
    }
}
