//! Identical points collapsed into one position with a multiplicity.
//!
//! Every fast path works on distinct positions: a kd-tree never holds two equal points (so
//! splits and tie-breaking stay well defined however many duplicates the input has), and the
//! farthest-closest heap holds one entry per distinct source position, so 10k identical photons
//! cost one entry, not a cascade of 10k equal-keyed re-queries.

use crate::Point;
use crate::tree::{fmax, fmin};

/// Distinct positions of a point set in Morton (Z-curve) order, each with its original indices.
#[derive(Debug, Clone)]
pub(crate) struct Positions {
    /// The distinct coordinates (−0.0 folded into 0.0), in Morton order.
    pub xy: Vec<Point>,
    /// The Morton code of each position (21 bits per axis on the set's bounding square);
    /// non-decreasing.
    pub code: Vec<u64>,
    /// `idx[start[p]..start[p + 1]]` are the input indices at position `p`, ascending.
    pub start: Vec<u32>,
    /// Input indices grouped by position.
    pub idx: Vec<u32>,
    /// The sort's two buffers, kept only so that [`Positions::into_bufs`] can hand them on.
    sort: [Vec<(u64, u32)>; 2],
}

/// The buffers of a [`Positions`] (and of the sort that builds it), emptied, for the next
/// build to reuse: fresh ones cost their page faults on every run (see `fcp.rs`).
#[derive(Debug, Default)]
pub(crate) struct PosBufs {
    xy: Vec<Point>,
    code: Vec<u64>,
    start: Vec<u32>,
    idx: Vec<u32>,
    sort: [Vec<(u64, u32)>; 2],
}

impl PosBufs {
    /// No buffers yet.
    pub const fn new() -> PosBufs {
        PosBufs {
            xy: Vec::new(),
            code: Vec::new(),
            start: Vec::new(),
            idx: Vec::new(),
            sort: [Vec::new(), Vec::new()],
        }
    }

    /// The capacity held, in positions (the largest of the buffers').
    pub fn capacity(&self) -> usize {
        self.xy
            .capacity()
            .max(self.sort[0].capacity())
            .max(self.sort[1].capacity())
    }
}

/// An order-preserving map of a finite f64 (with −0.0 already folded into 0.0) to u64.
#[inline]
fn ordered_bits(v: f64) -> u64 {
    let b = v.to_bits();
    if b >> 63 == 1 { !b } else { b | (1 << 63) }
}

/// `d · scale` truncated to an integer, for offsets `d` ≥ 0 from the box's low corner and
/// `scale` = (2²¹ − 1) / box width, so the value is below 2²¹ (NaN, from an infinite width,
/// gives 0). Through u32: its saturating conversion is a shorter instruction sequence
/// than u64's and gives the same value in this range.
#[inline(always)]
fn quantize(d: f64, scale: f64) -> u64 {
    u64::from((d * scale) as u32)
}

/// The bits of a byte spread to the even bits of 16 (bit i → bit 2i).
const SPREAD8: [u16; 256] = {
    let mut t = [0u16; 256];
    let mut b = 0;
    while b < 256 {
        let mut i = 0;
        while i < 8 {
            t[b] |= (((b >> i) & 1) << (2 * i)) as u16;
            i += 1;
        }
        b += 1;
    }
    t
};

/// Interleave the low 21 bits of `x` and `y` (x in the even bits), a byte at a time by
/// [`SPREAD8`] (fewer instructions than the five mask-and-shift steps; the same codes).
#[inline]
fn morton(x: u64, y: u64) -> u64 {
    fn spread(v: u64) -> u64 {
        let t = |s: u32| u64::from(SPREAD8[((v >> s) & 0xff) as usize]) << (2 * s);
        t(0) | t(8) | (u64::from(SPREAD8[((v >> 16) & 0x1f) as usize]) << 32)
    }
    spread(x) | (spread(y) << 1)
}

/// Bits of a Morton code.
pub(crate) const CODE_BITS: u32 = 42;

/// Stable LSD radix sort of (code, index) pairs by code, 11 bits a pass; passes whose digit
/// is the same for every item are skipped.
fn radix_sort(mut a: Vec<(u64, u32)>) -> Vec<(u64, u32)> {
    radix_sort_in(&mut a, &mut Vec::new());
    a
}

/// [`radix_sort`] of `a` in place, with `b` as the scratch buffer (its contents are
/// overwritten; callers that sort repeatedly keep it, see [`PosBufs`]).
fn radix_sort_in(a: &mut Vec<(u64, u32)>, b: &mut Vec<(u64, u32)>) {
    const BITS: u32 = 11;
    const BUCKETS: usize = 1 << BITS;
    b.clear();
    b.resize(a.len(), (0, 0));
    let mut count = vec![0usize; BUCKETS];
    let mut shift = 0;
    while shift < CODE_BITS {
        count.fill(0);
        for &(c, _) in a.iter() {
            count[((c >> shift) as usize) & (BUCKETS - 1)] += 1;
        }
        if count.contains(&a.len()) {
            shift += BITS;
            continue;
        }
        let mut sum = 0;
        for n in count.iter_mut() {
            let c = *n;
            *n = sum;
            sum += c;
        }
        for &x in a.iter() {
            let d = ((x.0 >> shift) as usize) & (BUCKETS - 1);
            b[count[d]] = x;
            count[d] += 1;
        }
        std::mem::swap(a, b);
        shift += BITS;
    }
}

/// The (Morton code, index) of every point in `keys` (its contents replaced), codes in the
/// points' own bounding square. One scale for both axes: Morton cells are squares, so
/// splitting at a code bit is a spatial midpoint split (what the kd-tree builder relies on).
fn morton_keys_into(points: &[Point], keys: &mut Vec<(u64, u32)>) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for d in 0..2 {
            lo[d] = fmin(lo[d], p[d]);
            hi[d] = fmax(hi[d], p[d]);
        }
    }
    let w = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let scale = if w > 0.0 {
        ((1u64 << 21) - 1) as f64 / w
    } else {
        0.0
    };
    keys.clear();
    keys.extend(points.iter().enumerate().map(|(k, p)| {
        let (qx, qy) = (quantize(p[0] - lo[0], scale), quantize(p[1] - lo[1], scale));
        (morton(qx, qy), k as u32)
    }));
}

/// The indices of `points` in Morton order of their own bounding square (ties by index).
pub(crate) fn morton_order(points: &[Point]) -> Vec<u32> {
    let mut keys = Vec::with_capacity(points.len());
    morton_keys_into(points, &mut keys);
    radix_sort(keys).into_iter().map(|(_, k)| k).collect()
}

impl Positions {
    /// Group `points` (finite, at most u32::MAX − 1 of them) into distinct positions.
    pub fn new(points: &[Point]) -> Positions {
        Positions::new_in(points, PosBufs::default(), false)
    }

    /// [`new`](Self::new) in the buffers `bufs` (their contents are discarded); the sort's
    /// buffers are kept for [`into_bufs`](Self::into_bufs) when `keep_sort`, else freed
    /// as soon as the positions are built.
    pub fn new_in(points: &[Point], bufs: PosBufs, keep_sort: bool) -> Positions {
        let PosBufs {
            mut xy,
            mut code,
            mut start,
            mut idx,
            sort: [mut keys, mut tmp],
        } = bufs;
        morton_keys_into(points, &mut keys);
        radix_sort_in(&mut keys, &mut tmp);
        // Equal points have equal codes; sort each run of equal codes by (x, y, index) so that
        // equal points are adjacent with ascending indices (runs are short unless points are).
        let key = |k: u32| {
            let p = points[k as usize];
            (ordered_bits(p[0] + 0.0), ordered_bits(p[1] + 0.0), k)
        };
        let mut r = 0;
        while r < keys.len() {
            let mut e = r + 1;
            while e < keys.len() && keys[e].0 == keys[r].0 {
                e += 1;
            }
            if e - r > 1 {
                keys[r..e].sort_unstable_by_key(|&(_, k)| key(k));
            }
            r = e;
        }
        xy.clear();
        code.clear();
        start.clear();
        idx.clear();
        xy.reserve(points.len());
        code.reserve(points.len());
        start.reserve(points.len() + 1);
        idx.reserve(points.len());
        let mut prev: Option<(u64, u64, u64)> = None;
        for &(c, k) in &keys {
            let p = points[k as usize];
            let (x, y) = (p[0] + 0.0, p[1] + 0.0);
            let id = (c, x.to_bits(), y.to_bits());
            if prev != Some(id) {
                start.push(idx.len() as u32);
                xy.push([x, y]);
                code.push(c);
                prev = Some(id);
            }
            idx.push(k);
        }
        start.push(idx.len() as u32);
        let sort = if keep_sort {
            [keys, tmp]
        } else {
            Default::default()
        };
        Positions {
            xy,
            code,
            start,
            idx,
            sort,
        }
    }

    /// The buffers, for a later [`new_in`](Self::new_in).
    pub fn into_bufs(self) -> PosBufs {
        PosBufs {
            xy: self.xy,
            code: self.code,
            start: self.start,
            idx: self.idx,
            sort: self.sort,
        }
    }

    /// Number of distinct positions.
    pub fn len(&self) -> usize {
        self.xy.len()
    }

    /// The input indices at position `p`.
    pub fn indices(&self, p: usize) -> &[u32] {
        &self.idx[self.start[p] as usize..self.start[p + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_duplicates_and_signed_zero() {
        let pts = [
            [1.0, 2.0],
            [0.0, 0.0],
            [1.0, 2.0],
            [-0.0, 0.0],
            [3.0, -1.0],
            [1.0, 2.0],
        ];
        let p = Positions::new(&pts);
        assert_eq!(p.len(), 3);
        let mut groups: Vec<Vec<u32>> = (0..p.len()).map(|k| p.indices(k).to_vec()).collect();
        groups.sort();
        assert_eq!(groups, vec![vec![0, 2, 5], vec![1, 3], vec![4]]);
        for k in 0..p.len() {
            for &i in p.indices(k) {
                let q = pts[i as usize];
                assert_eq!([q[0] + 0.0, q[1] + 0.0], p.xy[k]);
            }
        }
    }

    #[test]
    fn morton_order_and_radix_sort() {
        // codes interleave x in the even bits
        assert_eq!(morton(0b11, 0), 0b101);
        assert_eq!(morton(0, 0b11), 0b1010);
        assert_eq!(morton((1 << 21) - 1, (1 << 21) - 1), (1 << 42) - 1);
        // the table equals bit-by-bit interleaving
        let slow = |x: u64, y: u64| {
            (0..21).fold(0u64, |c, i| {
                c | ((x >> i) & 1) << (2 * i) | ((y >> i) & 1) << (2 * i + 1)
            })
        };
        let mut r = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..10_000 {
            r ^= r << 13;
            r ^= r >> 7;
            r ^= r << 17;
            let (x, y) = (r & 0x1f_ffff, (r >> 21) & 0x1f_ffff);
            assert_eq!(morton(x, y), slow(x, y), "{x} {y}");
        }
        let a: Vec<(u64, u32)> = (0..5000u32)
            .map(|k| ((k as u64 * 2_654_435_761) % (1 << 42), k))
            .collect();
        let mut expect = a.clone();
        expect.sort();
        assert_eq!(radix_sort(a), expect);
        // positions come out in code order
        let pts: Vec<Point> = (0..300)
            .map(|k| [((k * 37) % 101) as f64, ((k * 53) % 97) as f64])
            .collect();
        let p = Positions::new(&pts);
        assert!(p.code.windows(2).all(|w| w[0] <= w[1]));
        assert_eq!(p.len(), 300);
    }

    #[test]
    fn ordered_bits_is_monotone() {
        let v = [-1e300, -2.5, -1e-300, 0.0, 1e-300, 2.5, 1e300];
        for w in v.windows(2) {
            assert!(ordered_bits(w[0]) < ordered_bits(w[1]));
        }
    }
}
