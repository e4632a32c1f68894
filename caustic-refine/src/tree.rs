//! A static 2D kd-tree over distinct positions with removal by mask.
//!
//! Why not kiddo's mutable tree (a design card asked for kiddo; we use it as a test oracle
//! instead): Alg. 2 removes points until the tree is empty, and kiddo 6's mutable tree keeps
//! emptied leaves and stale bounds, so late queries crawl through dead regions; its hard bucket
//! limit refuses more than 32 points with one coordinate value on a split axis
//! (`UnsplittableBucket`); and its nearest-one query returns an unspecified item among
//! equidistant ones. This tree keeps, per node, the number of live points, a bounding box refit
//! on every removal, and a lower bound on the live tie-break keys, so a query skips dead
//! subtrees, ties resolve to the smallest key exactly, and coincident points cannot exist (the
//! callers collapse them first, see `positions.rs`).
//!
//! The tree is built on the positions in Morton order (see `positions.rs`): a node splits its
//! range where the highest differing code bit flips, i.e. at the spatial midpoint of its
//! quadtree cell (a PR kd-tree, adaptive to clustered caustic densities), and falls back to a
//! median split when codes coincide. Slots are the Morton order itself, so queries issued in
//! Morton order walk the tree with good locality, and building is O(n log n) binary searches
//! over an already sorted array.
//!
//! Distances are squared Euclidean, computed as `dx * dx + dy * dy` with `dx = p.x − q.x`
//! everywhere (the brute-force oracles use the same expression), so fast and brute-force
//! answers agree bit for bit. Box distances use the same operations on the box's bounds, and
//! IEEE rounding is monotone, so a box's computed distance never exceeds the computed distance
//! of a point inside it: pruning with `box > best` is exact, not approximate.

use rayon::prelude::*;

use crate::Point;

/// Points per leaf (at most, unless more share one Morton code and position run). 16 measured
/// the same (2026-12-21, cachegrind, 1 thread, `fcp_noise` 7,060 × 20 and 100k × 2 runs with
/// input generation: instructions +0.6 / +0.7 %, D1 misses −2.8 / −2.4 %; times within noise).
const LEAF: usize = 8;
/// Batches of fewer queries run on the calling thread.
const PAR_MIN: usize = 2048;
/// Key of a removed slot.
pub(crate) const DEAD: u32 = u32::MAX;
/// A child reference with this bit set is a leaf index, otherwise an inner-node index.
const LEAF_BIT: u32 = 1 << 31;

/// An inner node holds what a query needs about *both* children, so a visit reads one
/// record (88 bytes) and decides the order and pruning of both subtrees; a climb from a
/// leaf reads its parent link there too. (The links in an array of their own, before:
/// cachegrind, 1 thread, 1.8 / 2.0 % more instructions on `noise` at 7,060 × 20 / 100k × 2
/// runs, 1.0 % on one blend-input run, D1 misses within 1 %; 2026-12-21.) Boxes in f32,
/// rounded outward (still exact pruning), in one 64-byte node: on the blend inputs D1 misses
/// −7.8 % and instructions +1.0 % (the conversions), and ten interleaved pairs of 5 runs
/// showed no time difference (2026-12-21): the searches are not bound by these lines.
#[derive(Debug, Clone, Copy)]
struct Inner {
    /// Tight bounds of each child's live points: [min x, min y, max x, max y].
    bb: [[f64; 4]; 2],
    /// A lower bound on each child's smallest live key (exact after a removal below it;
    /// keys only ever grow, so an untouched bound stays a lower bound). DEAD when empty.
    key: [u32; 2],
    /// Child references (`LEAF_BIT | leaf` or an inner index).
    child: [u32; 2],
    /// `(parent inner index << 1) | side`; NIL at the root.
    up: u32,
}

const EMPTY_BB: [f64; 4] = [
    f64::INFINITY,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NEG_INFINITY,
];

/// The smallest box holding both (bounds are never NaN: points are finite, empty boxes ±∞).
#[inline]
fn union(a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
    [
        fmin(a[0], b[0]),
        fmin(a[1], b[1]),
        fmax(a[2], b[2]),
        fmax(a[3], b[3]),
    ]
}

/// max of two non-NaN values (one `maxsd`; `f64::max` also handles NaN).
#[inline(always)]
pub(crate) fn fmax(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// min of two non-NaN values (one `minsd`, see [`fmax`]).
#[inline(always)]
pub(crate) fn fmin(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// Squared distance from `q` to the box (0 inside).
#[inline(always)]
fn box_d2(bb: &[f64; 4], qx: f64, qy: f64) -> f64 {
    let dx = fmax(fmax(bb[0] - qx, qx - bb[2]), 0.0);
    let dy = fmax(fmax(bb[1] - qy, qy - bb[3]), 0.0);
    dx * dx + dy * dy
}

/// Squared Euclidean distance, the one expression every path of this crate uses.
#[inline(always)]
pub(crate) fn dist2(a: Point, b: Point) -> f64 {
    let dx = a[0] - b[0];
    let dy = a[1] - b[1];
    dx * dx + dy * dy
}

/// The traversal stack, kept by callers that make many queries (no per-query set-up).
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    stack: Vec<(u32, u32, f64)>,
}

/// The running K best of a query, sorted by (squared distance, key).
struct Knn<const K: usize> {
    q: Point,
    d2: [f64; K],
    key: [u32; K],
    slot: [u32; K],
    cnt: usize,
}

impl<const K: usize> Knn<K> {
    #[inline(always)]
    fn new(q: Point) -> Self {
        Knn {
            q,
            d2: [f64::INFINITY; K],
            key: [DEAD; K],
            slot: [u32::MAX; K],
            cnt: 0,
        }
    }

    /// Whether a subtree at box distance `d` with key bound `k` may hold a better point
    /// than the K-th best. Empty subtrees (distance +∞, key DEAD) never pass.
    #[inline(always)]
    fn admits(&self, d: f64, k: u32) -> bool {
        // `<=` first: most tests fail it, and then on one comparison
        d <= self.d2[K - 1] && (d < self.d2[K - 1] || k < self.key[K - 1])
    }

    #[inline(always)]
    fn offer(&mut self, d: f64, key: u32, slot: u32) {
        if self.admits(d, key) {
            let mut j = K - 1;
            while j > 0 && (d < self.d2[j - 1] || (d == self.d2[j - 1] && key < self.key[j - 1])) {
                self.d2[j] = self.d2[j - 1];
                self.key[j] = self.key[j - 1];
                self.slot[j] = self.slot[j - 1];
                j -= 1;
            }
            self.d2[j] = d;
            self.key[j] = key;
            self.slot[j] = slot;
            self.cnt += 1;
        }
    }

    #[inline(always)]
    fn result(&self) -> ([u32; K], [f64; K], usize) {
        (self.slot, self.d2, self.cnt.min(K))
    }
}

/// What the tree knows of one slot, in one record: matching and removing a slot (random
/// slots, in the order of the farthest-closest loop) then touches one cache line, not one
/// per field.
#[derive(Debug, Clone, Copy)]
struct Slot {
    /// The point (+∞ once removed, so that scans never admit it).
    x: f64,
    y: f64,
    /// Tie-break key (DEAD once removed).
    key: u32,
    /// The leaf holding the slot.
    leaf: u32,
}

/// A leaf: its slot range and its parent link, one record for the same reason as [`Slot`].
#[derive(Debug, Clone, Copy)]
struct Leaf {
    lo: u32,
    hi: u32,
    /// `(parent inner index << 1) | side`; NIL at the root.
    up: u32,
}

/// The kd-tree. Slot k is point k of the input.
#[derive(Debug, Clone)]
pub(crate) struct Tree {
    slots: Vec<Slot>,
    inner: Vec<Inner>,
    leaves: Vec<Leaf>,
    /// The root reference and its key bound.
    root: u32,
    root_key: u32,
}

const NIL: u32 = u32::MAX;

/// The buffers of a [`Tree`], for the next build to reuse (see `PosBufs`).
#[derive(Debug, Default)]
pub(crate) struct TreeBufs {
    slots: Vec<Slot>,
    inner: Vec<Inner>,
    leaves: Vec<Leaf>,
}

impl TreeBufs {
    /// No buffers yet.
    pub const fn new() -> TreeBufs {
        TreeBufs {
            slots: Vec::new(),
            inner: Vec::new(),
            leaves: Vec::new(),
        }
    }

    /// The capacity held, in slots.
    pub fn capacity(&self) -> usize {
        self.slots.capacity()
    }
}

impl Tree {
    /// Build over `points` (distinct, finite, fewer than 2³¹, sorted by their Morton
    /// `codes`); `keys[k]` is the tie-break key of point k (smaller wins among equidistant
    /// points; distinct and < DEAD).
    #[cfg(test)]
    pub fn new(points: &[Point], codes: &[u64], keys: &[u32]) -> Tree {
        Tree::new_in(points, codes, |k| keys[k], TreeBufs::default())
    }

    /// [`new`](Self::new) with the key of point k given by `key(k)`, in the buffers `bufs`
    /// (their contents are discarded).
    fn new_in(points: &[Point], codes: &[u64], key: impl Fn(usize) -> u32, bufs: TreeBufs) -> Tree {
        let n = points.len();
        debug_assert!(n > 0 && codes.len() == n);
        let leaves = n.div_ceil(LEAF) * 2;
        let TreeBufs {
            mut slots,
            inner: mut inner_buf,
            leaves: mut leaf_buf,
        } = bufs;
        slots.clear();
        slots.extend(points.iter().enumerate().map(|(k, p)| Slot {
            x: p[0],
            y: p[1],
            key: key(k),
            leaf: 0,
        }));
        inner_buf.clear();
        inner_buf.reserve(leaves);
        leaf_buf.clear();
        leaf_buf.reserve(leaves);
        let mut t = Tree {
            slots,
            inner: inner_buf,
            leaves: leaf_buf,
            root: NIL,
            root_key: DEAD,
        };
        let (r, _, key) = t.build(codes, 0, n, NIL);
        t.root = r;
        t.root_key = key;
        t
    }

    /// The buffers, for a later [`over_in`](Self::over_in).
    pub fn into_bufs(self) -> TreeBufs {
        TreeBufs {
            slots: self.slots,
            inner: self.inner,
            leaves: self.leaves,
        }
    }

    /// Build the subtree over slots `lo..hi` whose parent link is `up`; returns its
    /// reference, box and key bound.
    fn build(&mut self, codes: &[u64], lo: usize, hi: usize, up: u32) -> (u32, [f64; 4], u32) {
        if hi - lo <= LEAF {
            let id = self.leaves.len() as u32;
            self.leaves.push(Leaf {
                lo: lo as u32,
                hi: hi as u32,
                up,
            });
            let (mut bb, mut mk) = (EMPTY_BB, DEAD);
            for p in &mut self.slots[lo..hi] {
                bb = union(bb, [p.x, p.y, p.x, p.y]);
                mk = mk.min(p.key);
                p.leaf = id;
            }
            return (LEAF_BIT | id, bb, mk);
        }
        let (a, b) = (codes[lo], codes[hi - 1]);
        let mid = if a == b {
            lo + (hi - lo) / 2
        } else {
            // First slot whose code has the highest differing bit set (codes share the bits
            // above it, and are sorted).
            let bit = 63 - (a ^ b).leading_zeros();
            lo + codes[lo..hi].partition_point(|&c| c >> bit & 1 == 0)
        };
        let k = self.inner.len() as u32;
        self.inner.push(Inner {
            bb: [EMPTY_BB; 2],
            key: [DEAD; 2],
            child: [NIL; 2],
            up,
        });
        let l = self.build(codes, lo, mid, k << 1);
        let r = self.build(codes, mid, hi, (k << 1) | 1);
        self.inner[k as usize] = Inner {
            bb: [l.1, r.1],
            key: [l.2, r.2],
            child: [l.0, r.0],
            up,
        };
        (k, union(l.1, r.1), l.2.min(r.2))
    }

    /// Build over the distinct `positions` of a set (slot k = position k), each keyed by its
    /// smallest input index, so that ties resolve to the smallest index of the set.
    pub fn over(positions: &crate::positions::Positions) -> Tree {
        Tree::over_in(positions, TreeBufs::default())
    }

    /// [`over`](Self::over) in the buffers `bufs` (their contents are discarded).
    pub fn over_in(positions: &crate::positions::Positions, bufs: TreeBufs) -> Tree {
        let first = |p: usize| positions.idx[positions.start[p] as usize];
        Tree::new_in(&positions.xy, &positions.code, first, bufs)
    }

    /// Number of slots (live or not).
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// The live point nearest to `q`: `(slot, squared distance)`, ties to the smallest key.
    /// `None` when every point is removed.
    #[inline]
    pub fn nearest(&self, q: Point) -> Option<(u32, f64)> {
        let (slots, d2s, cnt) = self.nearest_k::<1>(q, &mut Scratch::default());
        (cnt > 0).then_some((slots[0], d2s[0]))
    }

    /// [`nearest`](Self::nearest), starting the search at leaf `hint` (see
    /// [`nearest_k_from`](Self::nearest_k_from)).
    #[inline]
    pub fn nearest_from(&self, q: Point, hint: u32, scratch: &mut Scratch) -> Option<(u32, f64)> {
        let (slots, d2s, cnt) = self.nearest_k_from::<1>(q, hint, scratch);
        (cnt > 0).then_some((slots[0], d2s[0]))
    }

    /// The `K` nearest live points to `q` in increasing (squared distance, key) order:
    /// `(slots, distances, count)`; `count < K` when fewer are live.
    #[inline]
    pub fn nearest_k<const K: usize>(
        &self,
        q: Point,
        scratch: &mut Scratch,
    ) -> ([u32; K], [f64; K], usize) {
        let mut s = Knn::<K>::new(q);
        if self.root_key != DEAD {
            self.descend(self.root, &mut s, scratch);
        }
        s.result()
    }

    /// The leaf holding `slot` (a good `hint` for queries near that point, live or not).
    #[inline]
    pub fn leaf(&self, slot: u32) -> u32 {
        self.slots[slot as usize].leaf
    }

    /// [`nearest_k`](Self::nearest_k), searched bottom-up from leaf `hint`: scan it, then
    /// climb to the root, searching each sibling subtree that its box and key bound do not
    /// rule out. Every subtree off the path is pruned or searched, so the answer is exact
    /// for any hint; a hint near `q` makes the early candidates good and the climb cheap
    /// (one box test per level instead of a descent that tests both children).
    ///
    /// The climb could stop early, where the K-th best ball lies inside the box of a
    /// subtree split off at a code bit (no other point can lie in that box, since codes
    /// quantize monotonically). Measured (2026-12-21): climbs per query fell from 15 to 6
    /// on `noise` and to 12 on the blend inputs, but the extra test made 2.4 % fewer
    /// instructions on `noise` and 4 % more on the blend inputs, and no time difference
    /// showed; the levels climbed are in L1 (cachegrind: the same D1 misses).
    pub fn nearest_k_from<const K: usize>(
        &self,
        q: Point,
        hint: u32,
        scratch: &mut Scratch,
    ) -> ([u32; K], [f64; K], usize) {
        let mut s = Knn::<K>::new(q);
        if self.root_key == DEAD {
            return s.result();
        }
        self.scan(hint, &mut s);
        let mut up = self.leaves[hint as usize].up;
        while up != NIL {
            let (k, side) = ((up >> 1) as usize, (up & 1) as usize);
            let n = &self.inner[k];
            let o = 1 - side;
            if s.admits(box_d2(&n.bb[o], q[0], q[1]), n.key[o]) {
                self.descend(n.child[o], &mut s, scratch);
            }
            up = n.up;
        }
        s.result()
    }

    /// The nearest live point to `q` within leaf `leaf` alone (a cheap live witness near
    /// `q`, not the global nearest); `None` when the leaf has no live point.
    #[inline]
    pub fn nearest_in_leaf(&self, q: Point, leaf: u32) -> Option<(u32, f64)> {
        let mut s = Knn::<1>::new(q);
        self.scan(leaf, &mut s);
        (s.cnt > 0).then_some((s.slot[0], s.d2[0]))
    }

    /// Scan leaf `leaf` into `s`.
    #[inline(always)]
    fn scan<const K: usize>(&self, leaf: u32, s: &mut Knn<K>) {
        let Leaf { lo, hi, .. } = self.leaves[leaf as usize];
        let (lo, hi) = (lo as usize, hi as usize);
        for (t, p) in self.slots[lo..hi].iter().enumerate() {
            let dx = p.x - s.q[0];
            let dy = p.y - s.q[1];
            // Removed slots sit at +∞ with key DEAD: never admitted.
            s.offer(dx * dx + dy * dy, p.key, (lo + t) as u32);
        }
    }

    /// Search the subtree `root` (which `s` admits) top-down, nearer child first.
    fn descend<const K: usize>(&self, root: u32, s: &mut Knn<K>, scratch: &mut Scratch) {
        let stack = &mut scratch.stack;
        stack.clear();
        let mut cur = root;
        let (qx, qy) = (s.q[0], s.q[1]);
        loop {
            loop {
                if cur & LEAF_BIT != 0 {
                    self.scan(cur & !LEAF_BIT, s);
                    break;
                }
                let n = &self.inner[cur as usize];
                let d0 = box_d2(&n.bb[0], qx, qy);
                let d1 = box_d2(&n.bb[1], qx, qy);
                let f = usize::from(d0 <= d1); // the farther child
                let (nd, fd) = if f == 1 { (d0, d1) } else { (d1, d0) };
                let (nk, fk) = (n.key[1 - f], n.key[f]);
                if s.admits(fd, fk) {
                    stack.push((n.child[f], fk, fd));
                }
                if s.admits(nd, nk) {
                    cur = n.child[1 - f];
                } else {
                    break;
                }
            }
            loop {
                let Some((c, ck, cd)) = stack.pop() else {
                    return;
                };
                if s.admits(cd, ck) {
                    cur = c;
                    break;
                }
            }
        }
    }

    /// Prefetch what matching and removing `slot` reads first (stage 1: the slot's record).
    #[inline(always)]
    pub fn prefetch_slot(&self, pf: &crate::prefetch::Prefetch, slot: u32) {
        let s = slot as usize;
        pf.at(&self.slots, s);
    }

    /// Stage 2 of [`prefetch_slot`](Self::prefetch_slot): the slot's leaf and its parent.
    #[inline(always)]
    pub fn prefetch_leaf(&self, pf: &crate::prefetch::Prefetch, slot: u32) {
        let Some(leaf) = self.slots.get(slot as usize).map(|p| p.leaf) else {
            return;
        };
        pf.at(&self.leaves, leaf as usize);
        if let Some(&Leaf { up, .. }) = self.leaves.get(leaf as usize)
            && up != NIL
        {
            pf.at(&self.inner, (up >> 1) as usize);
        }
    }

    /// The tie-break key of a slot (DEAD once removed).
    #[inline(always)]
    pub fn key(&self, slot: u32) -> u32 {
        self.slots[slot as usize].key
    }

    /// Whether a slot is still live.
    #[inline(always)]
    pub fn is_live(&self, slot: u32) -> bool {
        self.slots[slot as usize].key != DEAD
    }

    /// Nearest live point for every query, in parallel (each answer is a pure function of
    /// the tree and the query, so the result does not depend on the number of threads).
    pub fn nearest_all(&self, queries: &[Point]) -> Vec<Option<(u32, f64)>> {
        let mut out = Vec::new();
        self.nearest_k_into::<1, _>(
            queries,
            |_, (s, d, c)| (c > 0).then_some((s[0], d[0])),
            &mut out,
        );
        out
    }

    /// `out[k] = f(k, nearest_k(queries[k]))` for every query, in parallel runs of at least
    /// `PAR_MIN / 2` queries, written straight into `out` (cleared first; its allocation is
    /// reused when large enough, no per-run buffers). Within a run each search starts at the
    /// leaf of the previous query's answer, which is cheap when consecutive queries are close
    /// (callers pass them in Morton order); answers do not depend on the hint, so they depend
    /// on neither the runs nor the thread count.
    pub fn nearest_k_into<const K: usize, T: Send>(
        &self,
        queries: &[Point],
        f: impl Fn(usize, ([u32; K], [f64; K], usize)) -> T + Sync,
        out: &mut Vec<T>,
    ) {
        let one = |(hint, scratch): &mut (Option<u32>, Scratch), k: usize, q: Point| {
            let r = match *hint {
                Some(h) => self.nearest_k_from::<K>(q, h, scratch),
                None => self.nearest_k::<K>(q, scratch),
            };
            if r.2 > 0 {
                *hint = Some(self.leaf(r.0[0]));
            }
            f(k, r)
        };
        if queries.len() < PAR_MIN {
            let mut state = (None, Scratch::default());
            out.clear();
            out.extend(
                queries
                    .iter()
                    .enumerate()
                    .map(|(k, &q)| one(&mut state, k, q)),
            );
        } else {
            queries
                .par_iter()
                .enumerate()
                .with_min_len(PAR_MIN / 2)
                .map_init(|| (None, Scratch::default()), |st, (k, &q)| one(st, k, q))
                .collect_into_vec(out);
        }
    }

    /// Raise the tie-break key of a live slot (keys may only grow: node bounds stay valid).
    #[inline]
    pub fn raise_key(&mut self, slot: u32, key: u32) {
        let p = &mut self.slots[slot as usize];
        debug_assert!(key >= p.key && key != DEAD);
        p.key = key;
    }

    /// Remove a live slot and refit the boxes and key bounds on its path, stopping where
    /// nothing changes.
    pub fn remove(&mut self, slot: u32) {
        let s = slot as usize;
        let p = &mut self.slots[s];
        debug_assert!(p.key != DEAD);
        let (x, y, leaf) = (p.x, p.y, p.leaf as usize);
        (p.x, p.y, p.key) = (f64::INFINITY, f64::INFINITY, DEAD);
        let Leaf { lo, hi, mut up } = self.leaves[leaf];
        if up != NIL {
            // A point strictly inside its leaf's tight box is not extreme: the box stays,
            // other points remain, and the key bound (a lower bound) stays valid.
            let b = &self.inner[(up >> 1) as usize].bb[(up & 1) as usize];
            if b[0] < x && x < b[2] && b[1] < y && y < b[3] {
                return;
            }
        }
        let (mut bb, mut mk) = (EMPTY_BB, DEAD);
        for p in &self.slots[lo as usize..hi as usize] {
            if p.key != DEAD {
                bb = union(bb, [p.x, p.y, p.x, p.y]);
                mk = mk.min(p.key);
            }
        }
        while up != NIL {
            let (k, side) = ((up >> 1) as usize, (up & 1) as usize);
            let n = &mut self.inner[k];
            if n.bb[side] == bb && n.key[side] == mk {
                return;
            }
            n.bb[side] = bb;
            n.key[side] = mk;
            bb = union(n.bb[0], n.bb[1]);
            mk = n.key[0].min(n.key[1]);
            up = n.up;
        }
        self.root_key = mk;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::positions::Positions;
    use rand::{RngExt, SeedableRng};

    fn brute(pts: &[Point], keys: &[u32], live: &[bool], q: Point) -> Option<(u32, f64)> {
        let mut best: Option<(u32, f64)> = None;
        for (s, p) in pts.iter().enumerate() {
            if !live[s] {
                continue;
            }
            let d = dist2(*p, q);
            let better = match best {
                None => true,
                Some((b, bd)) => d < bd || (d == bd && keys[s] < keys[b as usize]),
            };
            if better {
                best = Some((s as u32, d));
            }
        }
        best
    }

    fn setup(n: usize, seed: u64, grid: bool) -> (Vec<Point>, Vec<u32>, Tree) {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let raw: Vec<Point> = (0..n)
            .map(|_| {
                if grid {
                    [
                        rng.random_range(-6..=6) as f64 / 4.0,
                        rng.random_range(-6..=6) as f64 / 4.0,
                    ]
                } else {
                    [
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0f64).powi(5),
                    ]
                }
            })
            .collect();
        let pos = Positions::new(&raw);
        // keys: a random permutation, so tie-breaking is not the slot order
        let mut keys: Vec<u32> = (0..pos.len() as u32).collect();
        for i in (1..keys.len()).rev() {
            keys.swap(i, rng.random_range(0..=i));
        }
        let t = Tree::new(&pos.xy, &pos.code, &keys);
        (pos.xy, keys, t)
    }

    #[test]
    fn nearest_and_k_nearest_match_brute_force_while_removing() {
        for (seed, grid) in [(1, false), (2, true), (3, false)] {
            let (pts, mut keys, mut t) = setup(700, seed, grid);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed + 100);
            let mut live = vec![true; pts.len()];
            let mut order: Vec<usize> = (0..pts.len()).collect();
            for i in (1..order.len()).rev() {
                order.swap(i, rng.random_range(0..=i));
            }
            for (step, &victim) in order.iter().enumerate() {
                for _ in 0..3 {
                    let q = if grid {
                        [
                            rng.random_range(-8..=8) as f64 / 8.0,
                            rng.random_range(-8..=8) as f64 / 8.0,
                        ]
                    } else {
                        [rng.random_range(-1.5..1.5), rng.random_range(-1.5..1.5)]
                    };
                    assert_eq!(t.nearest(q), brute(&pts, &keys, &live, q), "step {step}");
                    let (slots, d2s, cnt) = t.nearest_k::<3>(q, &mut Scratch::default());
                    let hinted =
                        t.nearest_k_from::<3>(q, t.leaf(victim as u32), &mut Scratch::default());
                    assert_eq!(hinted, (slots, d2s, cnt));
                    let mut l2 = live.clone();
                    for j in 0..3 {
                        match brute(&pts, &keys, &l2, q) {
                            Some((s, d)) => {
                                assert!(j < cnt);
                                assert_eq!((slots[j], d2s[j]), (s, d));
                                l2[s as usize] = false;
                            }
                            None => {
                                assert_eq!(cnt, j);
                                break;
                            }
                        }
                    }
                }
                // raise a key now and then (only upwards, as the matching does)
                if step % 7 == 0 && live[victim] {
                    let k = keys[victim] + 1_000_000;
                    keys[victim] = k;
                    t.raise_key(victim as u32, k);
                }
                t.remove(victim as u32);
                live[victim] = false;
                assert!(!t.is_live(victim as u32));
            }
            assert_eq!(t.nearest([0.0, 0.0]), None);
        }
    }

    #[test]
    fn equal_codes_fall_back_to_median_splits() {
        // 5000 distinct points inside one Morton cell (plus one far point that sets the scale)
        let mut pts: Vec<Point> = (0..5000)
            .map(|k| [1e-9 * k as f64, -1e-9 * (k % 17) as f64])
            .collect();
        pts.push([1e6, 1e6]);
        let pos = Positions::new(&pts);
        let keys: Vec<u32> = (0..pos.len() as u32).collect();
        let t = Tree::new(&pos.xy, &pos.code, &keys);
        let live = vec![true; pos.len()];
        for q in [[2.5e-7, 0.0], [0.0, 1.0], [1e6, 0.0], [-1.0, -1.0]] {
            assert_eq!(t.nearest(q), brute(&pos.xy, &keys, &live, q));
        }
    }
}
