//! The two-level priority structure of the farthest-closest matching.
//!
//! Level 1, one *group* per live target position v: a pairing max-heap (arena-allocated, one
//! node per distinct source position, binary first-child / next-sibling links) of the source
//! entries whose current bound refers to v, with a lazy additive tag so that a whole group can
//! raise all its keys in O(1) when v is removed and the group is melded into another. A tag
//! on a node covers both of its links (its children and its later siblings), so pushing it
//! down touches two nodes, and every link first pushes the tags of the two roots it joins.
//! Insert and meld are one link, O(1); a pop pairs the root's children (two-pass), O(log n)
//! amortized. (A leftist heap, used before, walks the right spines on every insert: about
//! 20% slower on the blend bench's inputs.) Level 2: an indexed binary max-heap over the
//! groups, keyed by each group's top entry.
//!
//! The priority of an entry e in group g is the tuple
//! `(key, !exact, d2, Reverse(irep))`, compared lexicographically, largest first, where
//! `exact` ⇔ `e.bpos == g` (the entry was queried and answered g, and has never been melded).
//! See `fcp.rs` for what the keys mean and why this order certifies the argmax.

/// "No node" / "no slot".
pub(crate) const NIL: u32 = u32::MAX;

/// Nearest targets remembered per source position (found by the initial pass). Since a
/// single target listed last is certified too (`fcp.rs`), 2 answer about as many re-queries
/// as 4 did, and the initial pass's smaller search balls are cheaper: cachegrind, 1 thread,
/// `noise` at 7,060 / 100k: 7 / 6 % fewer instructions a run, the blend bench's inputs
/// 0.5 %; tree queries 8.1k → 8.8k / 118.5k → 129.5k, the same results (2026-12-21). The
/// times of interleaved runs were within this host's noise.
pub(crate) const NEAR_K: usize = 2;

/// One source entry (index = the source position), one cache line: the heap links and the
/// remembered nearest targets are read together.
#[derive(Debug, Clone, Copy)]
#[repr(align(64))]
pub(crate) struct Entry {
    /// Upper bound on the distance to the nearest live target, in quanta (exact entries:
    /// floor(distance / quantum)).
    pub key: u64,
    /// Pending addition for both subtrees below (children and later siblings).
    pub lazy: u64,
    /// Squared distance to `bpos` when it was queried.
    pub d2: f64,
    /// Smallest unmatched source index at this position (the tie-break key).
    pub irep: u32,
    /// The target position (tree slot) the query answered.
    pub bpos: u32,
    /// That target position's smallest unmatched index when it was queried.
    pub stamp: u32,
    /// First child.
    pub left: u32,
    /// Next sibling.
    pub right: u32,
    /// The last query's `NEAR_K` nearest target slots, NIL-padded (see `fcp.rs`).
    pub near: [u32; NEAR_K],
    /// Unmatched sources at this position besides `irep`.
    pub dups: u32,
}

/// A group top's priority, cached in the level-2 heap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Prio {
    pub key: u64,
    pub nonexact: bool,
    pub d2: f64,
    pub irep: u32,
}

impl Prio {
    /// Strictly higher priority (the order is total: `irep` is unique among live entries).
    #[inline(always)]
    pub fn above(&self, o: &Prio) -> bool {
        if self.key != o.key {
            return self.key > o.key;
        }
        if self.nonexact != o.nonexact {
            return self.nonexact;
        }
        if self.d2 != o.d2 {
            return self.d2 > o.d2;
        }
        self.irep < o.irep
    }
}

impl Prio {
    /// Total order, `Greater` = higher priority.
    #[inline]
    pub fn order(&self, o: &Prio) -> std::cmp::Ordering {
        self.key
            .cmp(&o.key)
            .then(self.nonexact.cmp(&o.nonexact))
            .then(self.d2.total_cmp(&o.d2))
            .then(o.irep.cmp(&self.irep))
    }
}

/// The level-2 queue: the groups' initial priorities sorted once, plus an indexed heap for
/// the groups whose top has changed since. Most groups of realistic data are matched with
/// their initial top (a lone exact entry), so most pops are a step along a sorted array
/// instead of a sift through a heap of m elements.
pub(crate) struct GlobalQueue {
    sorted: Vec<(Prio, u32)>,
    head: usize,
    /// Index into `sorted` while group g still has its initial top, else NIL.
    static_at: Vec<u32>,
    dynamic: GroupHeap,
}

impl GlobalQueue {
    pub fn new(groups: usize, mut initial: Vec<(Prio, u32)>) -> GlobalQueue {
        let desc = |a: &(Prio, u32), b: &(Prio, u32)| b.0.order(&a.0);
        if initial.len() >= 1 << 16 {
            use rayon::slice::ParallelSliceMut;
            initial.par_sort_unstable_by(desc);
        } else {
            initial.sort_unstable_by(desc);
        }
        let mut static_at = vec![NIL; groups];
        for (k, &(_, g)) in initial.iter().enumerate() {
            static_at[g as usize] = k as u32;
        }
        GlobalQueue {
            sorted: initial,
            head: 0,
            static_at,
            dynamic: GroupHeap::new(groups),
        }
    }

    /// The group with the highest top.
    #[inline]
    pub fn top(&mut self) -> Option<u32> {
        self.top_item().map(|(_, g)| g)
    }

    /// The highest top and its group.
    #[inline]
    pub fn top_item(&mut self) -> Option<(Prio, u32)> {
        while self.head < self.sorted.len()
            && self.static_at[self.sorted[self.head].1 as usize] != self.head as u32
        {
            self.head += 1;
        }
        let s = self.sorted.get(self.head).copied();
        match (s, self.dynamic.top_item()) {
            (None, None) => None,
            (Some(a), None) => Some(a),
            (None, Some(b)) => Some(b),
            (Some(a), Some(b)) => Some(if a.0.above(&b.0) { a } else { b }),
        }
    }

    /// The group `ahead` places after the head of the sorted part (stale or not): a guess
    /// at an upcoming top, for prefetching.
    #[inline]
    pub fn upcoming(&self, ahead: usize) -> Option<u32> {
        self.sorted.get(self.head + ahead).map(|&(_, g)| g)
    }

    /// `static_at`, for prefetching.
    #[inline]
    pub fn static_slots(&self) -> &[u32] {
        &self.static_at
    }

    /// Whether `p` ranks above every group's top.
    #[inline]
    pub fn is_above_all(&mut self, p: &Prio) -> bool {
        self.top_item().is_none_or(|(t, _)| p.above(&t))
    }

    /// Group `g`'s top is now `p` (`None`: empty).
    #[inline]
    pub fn set(&mut self, g: u32, p: Option<Prio>) {
        let at = self.static_at[g as usize];
        if at != NIL {
            if p == Some(self.sorted[at as usize].0) {
                return;
            }
            self.static_at[g as usize] = NIL;
            if p.is_none() {
                // never was in the dynamic heap
                return;
            }
        }
        self.dynamic.set(g, p);
    }
}

/// The arena of entries with pairing-heap operations (binary child-sibling links).
pub(crate) struct Groups {
    pub e: Vec<Entry>,
    /// Scratch for `pop`'s pairing pass.
    pub path: Vec<u32>,
}

impl Groups {
    #[inline(always)]
    pub fn prio(&self, n: u32, g: u32) -> Prio {
        let x = &self.e[n as usize];
        Prio {
            key: x.key,
            nonexact: x.bpos != g,
            d2: x.d2,
            irep: x.irep,
        }
    }

    /// Apply `n`'s pending tag to its children.
    #[inline(always)]
    pub fn push_down(&mut self, n: u32) {
        let t = self.e[n as usize].lazy;
        if t != 0 {
            let (l, r) = (self.e[n as usize].left, self.e[n as usize].right);
            for c in [l, r] {
                if c != NIL {
                    let c = &mut self.e[c as usize];
                    c.key = c.key.saturating_add(t);
                    c.lazy = c.lazy.saturating_add(t);
                }
            }
            self.e[n as usize].lazy = 0;
        }
    }

    /// Whether the heap rooted at `n` has at most `max` (≥ 1) nodes; if so they are in `out`
    /// (in no particular order). The walk stops at the first node past `max`.
    pub fn collect(&self, n: u32, max: usize, out: &mut Vec<u32>) -> bool {
        out.clear();
        out.push(n);
        let mut k = 0;
        while k < out.len() {
            let x = &self.e[out[k] as usize];
            // A root's sibling link is not part of its heap.
            for c in [x.left, if k == 0 { NIL } else { x.right }] {
                if c != NIL {
                    if out.len() >= max {
                        return false;
                    }
                    out.push(c);
                }
            }
            k += 1;
        }
        true
    }

    /// Add `t` to every key of the heap rooted at `n`.
    #[inline]
    pub fn add_all(&mut self, n: u32, t: u64) {
        let x = &mut self.e[n as usize];
        x.key = x.key.saturating_add(t);
        x.lazy = x.lazy.saturating_add(t);
    }

    /// Link two heap roots of group `g` (pending tags pushed first): the lower becomes
    /// the first child of the higher. O(1).
    #[inline(always)]
    fn link(&mut self, a: u32, b: u32, g: u32) -> u32 {
        let (w, l) = if self.prio(b, g).above(&self.prio(a, g)) {
            (b, a)
        } else {
            (a, b)
        };
        self.push_down(w);
        self.push_down(l);
        self.e[l as usize].right = self.e[w as usize].left;
        self.e[w as usize].left = l;
        w
    }

    /// Meld two heaps of group `g`. O(1).
    #[inline]
    pub fn meld(&mut self, a: u32, b: u32, g: u32) -> u32 {
        if a == NIL {
            return b;
        }
        if b == NIL {
            return a;
        }
        self.link(a, b, g)
    }

    /// Remove the root `n` of a heap of group `g`; returns the new root. Two-pass pairing of
    /// its children: link them in pairs left to right, then fold the pairs right to left.
    pub fn pop(&mut self, n: u32, g: u32) -> u32 {
        self.push_down(n);
        let mut c = self.e[n as usize].left;
        self.e[n as usize].left = NIL;
        if c == NIL {
            return NIL;
        }
        let mut path = std::mem::take(&mut self.path);
        path.clear();
        while c != NIL {
            // A child's tag also covers its next sibling: push it before following the link.
            self.push_down(c);
            let d = self.e[c as usize].right;
            self.e[c as usize].right = NIL;
            if d == NIL {
                path.push(c);
                break;
            }
            self.push_down(d);
            let next = self.e[d as usize].right;
            self.e[d as usize].right = NIL;
            path.push(self.link(c, d, g));
            c = next;
        }
        let mut r = path.pop().expect("one child at least");
        while let Some(x) = path.pop() {
            r = self.link(x, r, g);
        }
        self.path = path;
        r
    }
}

/// Indexed binary max-heap of groups by their top's priority. (4-ary instead: on the blend
/// inputs 4.2 % more instructions, D1 misses the same, and six interleaved pairs of 5 runs no
/// faster; 2026-12-21.)
pub(crate) struct GroupHeap {
    heap: Vec<(Prio, u32)>,
    at: Vec<u32>,
}

impl GroupHeap {
    pub fn new(groups: usize) -> GroupHeap {
        GroupHeap {
            heap: Vec::with_capacity(groups),
            at: vec![NIL; groups],
        }
    }

    #[inline]
    pub fn top_item(&self) -> Option<(Prio, u32)> {
        self.heap.first().copied()
    }

    /// Insert, re-key or (with `None`) remove group `g`.
    pub fn set(&mut self, g: u32, p: Option<Prio>) {
        let at = self.at[g as usize];
        match (at, p) {
            (NIL, None) => {}
            (NIL, Some(p)) => {
                let k = self.heap.len();
                self.heap.push((p, g));
                self.at[g as usize] = k as u32;
                self.up(k);
            }
            (k, Some(p)) => {
                let k = k as usize;
                let old = self.heap[k].0;
                self.heap[k].0 = p;
                if p.above(&old) {
                    self.up(k);
                } else {
                    self.down(k);
                }
            }
            (k, None) => {
                let k = k as usize;
                self.at[g as usize] = NIL;
                let last = self.heap.pop().expect("non-empty");
                if k < self.heap.len() {
                    let old = self.heap[k].0;
                    self.heap[k] = last;
                    self.at[last.1 as usize] = k as u32;
                    if last.0.above(&old) {
                        self.up(k);
                    } else {
                        self.down(k);
                    }
                }
            }
        }
    }

    fn up(&mut self, mut k: usize) {
        let item = self.heap[k];
        while k > 0 {
            let p = (k - 1) / 2;
            if !item.0.above(&self.heap[p].0) {
                break;
            }
            self.heap[k] = self.heap[p];
            self.at[self.heap[k].1 as usize] = k as u32;
            k = p;
        }
        self.heap[k] = item;
        self.at[item.1 as usize] = k as u32;
    }

    fn down(&mut self, mut k: usize) {
        let n = self.heap.len();
        let item = self.heap[k];
        loop {
            let l = 2 * k + 1;
            if l >= n {
                break;
            }
            let r = l + 1;
            let c = if r < n && self.heap[r].0.above(&self.heap[l].0) {
                r
            } else {
                l
            };
            if !self.heap[c].0.above(&item.0) {
                break;
            }
            self.heap[k] = self.heap[c];
            self.at[self.heap[k].1 as usize] = k as u32;
            k = c;
        }
        self.heap[k] = item;
        self.at[item.1 as usize] = k as u32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn entry(key: u64, bpos: u32, d2: f64, irep: u32) -> Entry {
        Entry {
            key,
            lazy: 0,
            d2,
            irep,
            bpos,
            stamp: 0,
            left: NIL,
            right: NIL,
            near: [NIL; NEAR_K],
            dups: 0,
        }
    }

    /// Random inserts, melds, whole-group tags and pops against a plain list model: every
    /// pop returns the model's maximum priority, with tags applied.
    #[test]
    fn pairing_heaps_with_tags_match_a_model() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        const G: usize = 400;
        let n = 3000;
        let mut groups = Groups {
            e: Vec::new(),
            path: Vec::new(),
        };
        let mut root = [NIL; G];
        // model: per group, (node, true key)
        let mut model: Vec<Vec<(u32, u64)>> = vec![Vec::new(); G];
        // groups that no meld has touched since they were last empty
        let mut pure = [true; G];
        // as in the matching, a group melded away is dead for good
        let mut alive: Vec<usize> = (0..G).collect();
        let (mut pops, mut melds, mut impure_pops) = (0, 0, 0);
        let mut next = 0u32;
        for step in 0..20_000 {
            if alive.len() < 2 {
                break;
            }
            let g = alive[rng.random_range(0..alive.len())];
            match rng.random_range(0..10) {
                0..=4 if (next as usize) < n => {
                    // few distinct keys, so ties fall to exactness, d2 and irep
                    let key = rng.random_range(0..40u64);
                    let bpos = if rng.random_bool(0.5) { g as u32 } else { NIL };
                    let d2 = rng.random_range(0..3) as f64;
                    groups.e.push(entry(key, bpos, d2, next));
                    root[g] = groups.meld(root[g], next, g as u32);
                    model[g].push((next, key));
                    next += 1;
                }
                5 if rng.random_bool(0.2) => {
                    // tag group g and meld it into h (its entries become non-exact there:
                    // bpos ∈ {g, NIL})
                    let h = loop {
                        let h = alive[rng.random_range(0..alive.len())];
                        if h != g {
                            break h;
                        }
                    };
                    alive.retain(|&x| x != g);
                    if root[g] != NIL {
                        let t = rng.random_range(0..30u64);
                        groups.add_all(root[g], t);
                        for x in model[g].iter_mut() {
                            x.1 += t;
                        }
                        pure[h] = false;
                        melds += 1;
                        root[h] = groups.meld(root[h], root[g], h as u32);
                        root[g] = NIL;
                        let moved = std::mem::take(&mut model[g]);
                        model[h].extend(moved);
                    }
                }
                _ => {
                    if root[g] == NIL {
                        assert!(model[g].is_empty());
                        pure[g] = true;
                        continue;
                    }
                    let r = root[g];
                    // `collect` lists exactly the group's nodes when there are few enough
                    let mut few = Vec::new();
                    let max = rng.random_range(1..6);
                    let listed = groups.collect(r, max, &mut few);
                    assert_eq!(listed, model[g].len() <= max, "step {step}");
                    if listed {
                        few.sort_unstable();
                        let mut want: Vec<u32> = model[g].iter().map(|x| x.0).collect();
                        want.sort_unstable();
                        assert_eq!(few, want, "step {step}");
                    }
                    let prio_of = |&(node, key): &(u32, u64)| {
                        let x = &groups.e[node as usize];
                        Prio {
                            key,
                            nonexact: x.bpos != g as u32,
                            d2: x.d2,
                            irep: x.irep,
                        }
                    };
                    let best = model[g]
                        .iter()
                        .max_by(|a, b| prio_of(a).order(&prio_of(b)))
                        .copied()
                        .unwrap();
                    // What fcp.rs relies on: the root holds the largest key, and an exact
                    // root has no non-exact entry of equal key. Untouched by melds, the
                    // heap order is the full priority order.
                    let top = prio_of(&(r, groups.e[r as usize].key));
                    assert_eq!(top.key, best.1, "step {step}");
                    if !top.nonexact {
                        assert!(!prio_of(&best).nonexact || best.1 != top.key, "step {step}");
                    }
                    if pure[g] {
                        assert_eq!(r, best.0, "step {step}");
                    } else {
                        impure_pops += 1;
                    }
                    pops += 1;
                    root[g] = groups.pop(r, g as u32);
                    model[g].retain(|x| x.0 != r);
                }
            }
        }
        assert!(
            pops > 2000 && melds > 100 && impure_pops > 300,
            "{pops} {melds} {impure_pops}"
        );
    }
}
