//! Farthest closest point assignment, paper §5.2, Alg. 2, exactly.
//!
//! ```text
//! while I ≠ ∅:  i′ ← argmax_{i∈I} ‖i − closest(B, i)‖;  b ← closest(B, i′);
//!               h ← h ∪ (i′, b);  I ← I \ i′;  B ← B \ b
//! ```
//!
//! # Tie-breaking (part of the definition, shared with the brute-force oracles)
//!
//! Distances are compared as squared distances `dx·dx + dy·dy` in f64. `closest(B, i)` is the
//! remaining b with the smallest squared distance, ties to the **smallest index** of B. The
//! argmax takes the remaining i with the largest squared distance to its closest b, ties to
//! the **smallest index** of I. So the result is a function of the two arrays alone, and the
//! fast path equals the brute force on every input, ties included.
//!
//! # Why a plain lazy max-heap is wrong, and what we do instead
//!
//! Let d(i) be the distance from i to its nearest remaining b. B only shrinks, so d(i) only
//! grows. A heap entry computed earlier whose nearest b has since been removed holds a value
//! *below* the true d(i): a stale entry is underrated, and a max-heap that pops a fresh entry
//! over it may pop the wrong i. Re-querying every entry whose nearest b is removed, eagerly,
//! is correct but costs Θ(m) queries per step when many i share one nearest b (all of I far
//! from B), i.e. Θ(m²) overall.
//! (Measured on the blend bench's inputs, 100k photons y(A) onto 100k samples of a letter:
//! the eager scheme makes 18.4M re-queries, 184 per source; the bounds below need 446k
//! queries and 812k tightenings. Its melded groups hold 7.1M entries in all, so re-bounding a
//! whole group when it is melded would cost far more than the tightenings it saves.)
//!
//! We keep *upper* bounds instead. Every live target position v owns a group: the entries
//! whose bound refers to v, in a pairing heap (`heap.rs`). Invariant (U): an entry of group
//! v has `key ≥ ‖i − v‖ / q` (q the quantum below), hence `key ≥ d(i) / q`, since v is still
//! live.
//!
//! * A query answering v inserts an *exact* entry into group v: key = floor(‖i − v‖ / q),
//!   d2 = its squared distance, and exact ⇔ the entry's `bpos` is its group. Its distance is
//!   d(i) itself for as long as v lives, because only removals happen: nothing closer can
//!   appear and v is still there.
//! * When v's last point is matched, v dies. A group of at most `EAGER_MAX` entries is
//!   re-queried at once (exact entries again). A larger group is melded into the group
//!   of a live position s near v (the nearest live one in v's leaf, else the nearest of
//!   all), after adding Δ ≥ ‖v − s‖ / q + 2 to all its keys in
//!   O(1) (a lazy tag). By the triangle inequality ‖i − s‖ ≤ ‖i − v‖ + ‖v − s‖, so (U) holds
//!   in the group of s. Those entries are now *non-exact* (their `bpos` is not their group).
//!   (s always the nearest of all, by a tree search: on the blend inputs 412k → 394k
//!   re-queries and 705k → 668k tightenings, but 416k → 468k tree searches and no faster in
//!   three runs each; 2026-12-21.)
//! * Priority: (key, non-exact first, d2, smaller source index), largest first, in every
//!   group heap and in the heap of groups.
//!
//! Claim: if the entry e with the highest priority is exact, its source position is Alg. 2's
//! argmax. Proof: take any other entry f. (a) If f is non-exact, key_f < key_e: equal keys
//! would rank f first, and melds only add the same tag to a whole group, so a group's root
//! always has its group's largest key, and no exact node sits above a non-exact node of equal
//! key (a meld compares roots by full priority, and exact keys never change). Then
//! d(f) ≤ q·key_f ≤ q·(key_e − 1) ≤ d(e) − q + (rounding), and q (≈ 2⁻⁴⁰ of the coordinate
//! range) dominates every rounding error of the computed distances, so d(f)² < d2_e as computed.
//! (b) If f is exact, its d2 is its true current d(f)²; key = floor(√d2 / q) is monotone in d2,
//! so the order (key, d2, index) is the order (d2, index) of the definition. ∎
//!
//! If the highest entry is non-exact, we pop it, query its nearest live position (exact now)
//! and re-insert it; each pop either matches a pair or turns a bound into an exact value, so
//! the loop terminates, and an entry is re-queried only when its bound would otherwise win.
//! Before the query, a live target we already know (the group's own position, or one of the
//! entry's cached nearest) may give a smaller bound, which is re-inserted instead (a
//! "tightening", cheaper than a tree search). (Blend bench inputs, 100k: with every such
//! bound queried instead, 1.01M tree queries instead of 449k and 769–881 ms against
//! 544–628 ms a run; 2026-12-21, two interleaved pairs of 5 runs.)
//! A tighter bound from the nearest live target in the witness's leaf, when closer than the
//! witness, cut tree queries there from 416k to 393k (same result) but cost 2.3 % more
//! instructions under cachegrind (1 thread, 2026-12-21). On those inputs the loop's work is
//! spread evenly over the run (32–70 ms and 17k–40k tree queries per tenth of the matches),
//! so it is not an end game in a depleted tree that rebuilding the tree over the live
//! targets could shorten. Nor is it the sources far from B: of the 299k re-queries that
//! searched the tree there, 89 % came from the 83k sources within two target spacings of B
//! at the start (3.2 each), 4.4 % from the 9.5k beyond ten spacings (1.3–1.5 each): the
//! work is local competition where I is denser than B.
//! A second thread could only take part of the searches: querying, beside each tree search,
//! the entry then on top (when not answered by its cache) made 154k extra searches and
//! saved the loop 105k of its 416k (a serial simulation), so at best about a
//! quarter of the loop's tree work would move to the other core. And splitting the sets
//! into batches (an approximation of Alg. 2, not done) would not reach the blend's budget
//! either: per point, these inputs cost 2.5–2.9 µs at 7k–14k points against 4.0 µs at 100k.
//! The bounds that reach the top are loose (blend inputs: more than 2 target spacings above
//! the true distance in 66 % of the 1.1M non-exact pops, more than 8 in 27 %), but a cap per
//! group from a ball holding its members' sources (radius + distance from the ball's centre
//! to the group's target) almost never bound (704,893 → 704,888 tightenings): bags melded
//! again and again cover as much ground as their summed tags (2026-12-21).
//!
//! The popped entry is held *in hand* while it is being resolved: the groups' tops then
//! stand for every other entry, so the entry is the highest of all exactly when its new
//! priority ranks above every top (the level-2 queue's maximum). An exact answer that does
//! so is the Claim's winner and is matched at once; a tightened bound that does so would be
//! popped next and then queried (its own target gives it no smaller bound), so it is queried
//! at once. Either way the insert and the pop that would follow are skipped, and the Claim
//! is applied to the same highest entry as before, so the proof stands unchanged.
//!
//! Keys are integers (u64 quanta) so tags and comparisons are exact; Δ carries +2 quanta to
//! absorb the flooring of exact keys and the rounding of the computed distances.
//!
//! Exact entries of a position whose smallest index changed (a duplicate was matched) keep a
//! correct distance but may name the wrong one of several equidistant targets; their `stamp`
//! (the target's tree key, i.e. its smallest unmatched index, when it was queried) detects
//! this and the winner is re-queried for the tie-break before it is matched.

use std::sync::Mutex;

use crate::heap::{Entry, GlobalQueue, Groups, NEAR_K, NIL, Prio};
use crate::positions::{PosBufs, Positions};
use crate::prefetch::Prefetch;
use crate::tree::{Scratch, Tree, TreeBufs, dist2, fmax};
use crate::{Point, RefineError, validate_bijective};

/// Targets found by a re-query (the initial pass finds `NEAR_K`, at most). Re-queried
/// entries sit where targets are being taken, so a longer list rarely survives to answer the
/// next re-query, and the smaller search ball of 2 neighbours is cheaper (cachegrind, 100k
/// bench inputs: 2–3 % fewer instructions than 4). Entries past the list stay NIL, which
/// `cached` reads as "not certified", never as "no other target".
const REQUERY_K: usize = 2;

/// A dead target's group of at most this many entries is re-queried at once instead of
/// melded. Each melded bound must later reach the top, be popped and be queried anyway, so
/// for a small group the meld only adds heap work; a large group (many sources far from B
/// sharing one nearest target) is melded, which is what keeps such inputs from costing
/// Θ(m²). Cachegrind, 100k inputs (1 thread): noise 493 → 462 M instructions; blend bench
/// inputs within 0.1 %.
const EAGER_MAX: usize = 2;

/// How many places ahead in the level-2 queue's sorted part the loop prefetches: the slots
/// of the group `PF_FAR` ahead, the entry and leaf of the one `PF_FAR / 2` ahead, the
/// output slot of the one `PF_FAR / 4` ahead (each stage reads what an earlier one asked
/// for). 100k `noise` inputs, in-process A/B, 2 threads: the loop 10–16 % faster; 8 and 32
/// measured the same within the noise. Groups of other inputs leave the sorted part early
/// (blend inputs: nearly every top comes from the dynamic heap), where prefetching its
/// next tops measured nothing.
const PF_FAR: usize = 16;

/// Target positions from which the loop prefetches. Below, its arrays sit in L2 and the
/// hints only cost instructions (7,060 `noise` inputs: +2.4 % under cachegrind, no
/// measurable time either way).
const PF_MIN: usize = 1 << 14;

/// Counters of one farthest-closest run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FcpStats {
    /// Distinct source positions (|I| minus duplicates).
    pub source_positions: usize,
    /// Distinct target positions (|B| minus duplicates).
    pub target_positions: usize,
    /// Nearest-neighbour queries from a source entry (the initial pass included).
    pub queries: usize,
    /// Queries of entries whose bound reached the top non-exact, or whose small group's
    /// target died (a subset of `queries`).
    pub requeries: usize,
    /// Queries that searched the kd-tree (the rest were answered by the cached k nearest);
    /// includes the melds' neighbour searches (those not answered in the dead target's leaf).
    pub tree_queries: usize,
    /// Groups melded into a neighbour when their target position died.
    pub melds: usize,
    /// Bounds that reached the top and were lowered to the distance of a known live target
    /// instead of being queried.
    pub tightened: usize,
}

/// Alg. 2 on validated input. Returns `perm` (`perm[i]` = index into `to`) and counters.
pub(crate) fn farthest_closest(from: &[Point], to: &[Point]) -> (Vec<usize>, FcpStats) {
    let m = from.len();
    // Source positions, and target positions in Morton order as the tree's slots (the two
    // are independent: build them side by side).
    let spare = take_spare();
    // Above the spare cap nothing is kept: the sort's buffers are freed at once, for the
    // rest of the run to reuse.
    let keep = m <= SPARE_POSITIONS_MAX;
    let (ip, (bp, mut tree)) = rayon::join(
        || Positions::new_in(from, spare.from, keep),
        || {
            let bp = Positions::new_in(to, spare.to, keep);
            let tree = Tree::over_in(&bp, spare.tree);
            (bp, tree)
        },
    );
    let nb = tree.len();
    let (b_start, b_idx, b_xy) = (&bp.start[..], &bp.idx[..], &bp.xy[..]);
    // Unmatched sources at each target position; its smallest unmatched index is its tree
    // key (`Tree::key`), which also serves as an exact entry's stamp. (Kept in one record
    // with the group roots, like the tree's slots, it measured no change: 1M `noise` medians
    // about 1.91 s either way, 100k 145 / 141 ms; 2026-12-21, 4–5 interleaved runs a side.)
    let mut b_rest: Vec<u32> = b_start.windows(2).map(|w| w[1] - w[0]).collect();
    // Target positions holding one target (a bit set: read by every cached answer).
    let mut b_single = vec![0u64; nb.div_ceil(64)];
    for (g, &r) in b_rest.iter().enumerate() {
        b_single[g >> 6] |= u64::from(r == 1) << (g & 63);
    }

    // The quantum: a power of two near 2⁻⁴⁰ of the largest coordinate magnitude, so that
    // keys (≤ 2⁴² for distances) leave room for ~2²¹ melds per entry before saturating (a
    // saturated key is still a valid upper bound: it only costs a re-query).
    let scale = from
        .iter()
        .chain(to)
        .fold(0.0f64, |s, p| fmax(fmax(s, p[0].abs()), p[1].abs()))
        .max(1e-280);
    let q = 2f64.powi(scale.log2().ceil() as i32 - 40);
    let inv_q = 1.0 / q;
    let exact_key = |d2: f64| (d2.sqrt() * inv_q) as u64; // truncation = floor (d2 ≥ 0)
    let meld_tag = |d2: f64| (d2.sqrt() * (1.0 + 4e-15) * inv_q).ceil() as u64 + 2;
    // An upper bound on the distance whose computed square is d2, in quanta.
    let bound_key = |d2: f64| (d2.sqrt() * (1.0 + 4e-15) * inv_q).ceil() as u64 + 1;

    let ni = ip.len();
    let mut i_cur = vec![0u32; ni];
    let irep = |p: usize, cur: &[u32]| ip.idx[ip.start[p] as usize + cur[p] as usize];

    let mut stats = FcpStats {
        source_positions: ni,
        target_positions: nb,
        ..FcpStats::default()
    };

    // Initial pass: every source position's K nearest target positions, as its entry.
    let mut e = spare.entries;
    tree.nearest_k_into::<NEAR_K, _>(
        &ip.xy,
        |p, (slots, d2s, _)| Entry {
            key: exact_key(d2s[0]),
            lazy: 0,
            d2: d2s[0],
            irep: irep(p, &i_cur),
            bpos: slots[0],
            stamp: tree.key(slots[0]),
            left: NIL,
            right: NIL,
            near: slots,
            dups: ip.start[p + 1] - ip.start[p] - 1,
        },
        &mut e,
    );
    stats.queries += ni;
    stats.tree_queries += ni;
    let mut groups = Groups {
        e,
        path: Vec::with_capacity(64),
    };
    let mut root = vec![NIL; nb];
    for p in 0..ni as u32 {
        let g = groups.e[p as usize].bpos;
        root[g as usize] = groups.meld(root[g as usize], p, g);
    }
    // sized up front: collecting a filter grows the vector by doubling, copying it each time
    let mut initial = Vec::with_capacity(nb);
    initial.extend(
        (0..nb as u32)
            .filter(|&g| root[g as usize] != NIL)
            .map(|g| (groups.prio(root[g as usize], g), g)),
    );
    let mut gh = GlobalQueue::new(nb, initial);
    let refresh = |gh: &mut GlobalQueue, groups: &Groups, root: &[u32], g: u32| {
        let r = root[g as usize];
        gh.set(g, (r != NIL).then(|| groups.prio(r, g)));
    };

    // The last query's nearest target slots per source position (NEAR_K from the initial
    // pass, REQUERY_K from a re-query), NIL-padded, in the query's (distance, key) order.
    // The first live one is the nearest live target (ties included) if it is strictly
    // closer than the next listed one, or if its position holds a single target: everything
    // listed before it is dead, everything after it, listed or not, ranked after it in the
    // query, and a single target's key never changes (keys are raised only when a duplicate
    // is matched), while the others' keys only grow. The second rule certifies the last
    // listed target too, which the first cannot (blend bench inputs, 100k: tree queries 449k
    // → 414k, tightenings 803k → 705k, the same result). That answers many re-queries
    // without touching the tree; an uncertified live one still gives an upper bound.
    let mut scratch = Scratch::default();
    // (certified nearest, else the nearest live listed target) from the cache.
    let cached = |p: usize, ents: &mut [Entry], tree: &Tree| {
        let list = &mut ents[p].near;
        let q = ip.xy[p];
        let mut witness: Option<(u32, f64)> = None;
        for t in 0..NEAR_K {
            let c = list[t];
            if c == NIL {
                break;
            }
            if tree.is_live(c) {
                let dc = dist2(q, b_xy[c as usize]);
                let n = if t + 1 < NEAR_K { list[t + 1] } else { NIL };
                let single = b_single[c as usize >> 6] >> (c & 63) & 1 != 0;
                if single || (n != NIL && dc < dist2(q, b_xy[n as usize])) {
                    list.copy_within(t.., 0);
                    list[NEAR_K - t..].fill(NIL);
                    return (Some((c, dc)), None);
                }
                witness = Some((c, dc));
                break;
            }
        }
        (None, witness)
    };
    // The exact nearest by a tree search from near q; refills the cache. `start`: a live
    // target near q whose leaf the search begins at (else the farthest remembered one's).
    let tree_requery = |p: usize,
                        start: u32,
                        ents: &mut [Entry],
                        tree: &Tree,
                        stats: &mut FcpStats,
                        scratch: &mut Scratch|
     -> (u32, f64) {
        stats.tree_queries += 1;
        let list = &mut ents[p].near;
        let hint = if start != NIL {
            start
        } else {
            // The farthest remembered target (dead or not): it is near q.
            list.iter()
                .rev()
                .find(|&&c| c != NIL)
                .copied()
                .unwrap_or(list[0])
        };
        let (slots, d2s, _) = tree.nearest_k_from::<REQUERY_K>(ip.xy[p], tree.leaf(hint), scratch);
        *list = [NIL; NEAR_K];
        list[..REQUERY_K].copy_from_slice(&slots);
        (slots[0], d2s[0])
    };
    let requery = |p: usize,
                   ents: &mut [Entry],
                   tree: &Tree,
                   stats: &mut FcpStats,
                   scratch: &mut Scratch|
     -> (u32, f64) {
        stats.queries += 1;
        match cached(p, ents, tree) {
            (Some(hit), _) => hit,
            _ => tree_requery(p, NIL, ents, tree, stats, scratch),
        }
    };

    let mut perm = vec![usize::MAX; m];
    let mut matched = 0;
    let mut small: Vec<u32> = Vec::with_capacity(EAGER_MAX);
    let pf = Prefetch::new();
    let prefetching = nb >= PF_MIN;
    while matched < m {
        // The memory of the next static tops, in stages (a hint only: whether a guess
        // proves right never changes a result).
        if prefetching {
            if let Some(g) = gh.upcoming(PF_FAR) {
                pf.at(&root, g as usize);
                pf.at(gh.static_slots(), g as usize);
                pf.at(&b_rest, g as usize);
                tree.prefetch_slot(&pf, g);
            }
            if let Some(g) = gh.upcoming(PF_FAR / 2) {
                if let Some(&r) = root.get(g as usize) {
                    pf.at(&groups.e, r as usize);
                }
                tree.prefetch_leaf(&pf, g);
            }
            if let Some(g) = gh.upcoming(PF_FAR / 4)
                && let Some(&r) = root.get(g as usize)
                && let Some(x) = groups.e.get(r as usize)
            {
                pf.at(&perm, x.irep as usize);
            }
        }
        let g = gh.top().expect("unmatched sources have entries");
        let e = root[g as usize];
        let ent = groups.e[e as usize];
        root[g as usize] = groups.pop(e, g);
        let p = e as usize;
        refresh(&mut gh, &groups, &root, g);
        // The popped entry is held in hand while the groups' tops stand for the rest: it is
        // the highest entry of all exactly when it ranks above every top, and then it is
        // resolved at once instead of being inserted and popped again.
        let (g, stamp) = if ent.bpos != g {
            // A bound reached the top. If a live target we know of (the group's own, or a
            // remembered one) gives a strictly smaller bound that no longer ranks first,
            // re-insert with that bound; otherwise replace it by the exact value.
            let (hit, witness) = cached(p, &mut groups.e, &tree);
            let q = ip.xy[p];
            let (s, d2) = match hit {
                Some(hit) => hit,
                None => {
                    let dg = dist2(q, b_xy[g as usize]);
                    let (w, dw) = match witness {
                        Some((c, dc)) if dc < dg => (c, dc),
                        _ => (g, dg),
                    };
                    let key = bound_key(dw);
                    let tight = Prio {
                        key,
                        nonexact: true,
                        d2: dw,
                        irep: ent.irep,
                    };
                    // A tightened bound that still ranks first would be popped next and then
                    // queried (its own target gives no smaller bound): query it now.
                    if key < ent.key && !gh.is_above_all(&tight) {
                        // A bound that refers to w (invariant (U)); non-exact: its bpos is
                        // no group.
                        stats.tightened += 1;
                        insert(&mut groups, &mut root, e, w, NIL, dw, key, 0);
                        refresh(&mut gh, &groups, &root, w);
                        continue;
                    }
                    tree_requery(p, w, &mut groups.e, &tree, &mut stats, &mut scratch)
                }
            };
            stats.queries += 1;
            stats.requeries += 1;
            let stamp = tree.key(s);
            let key = exact_key(d2);
            let exact = Prio {
                key,
                nonexact: false,
                d2,
                irep: ent.irep,
            };
            if !gh.is_above_all(&exact) {
                insert(&mut groups, &mut root, e, s, s, d2, key, stamp);
                refresh(&mut gh, &groups, &root, s);
                continue;
            }
            // Exact and above every other entry: Alg. 2's argmax, matched without a detour
            // through the heaps.
            (s, stamp)
        } else {
            (g, ent.stamp)
        };
        // e is Alg. 2's argmax. Its distance is exact; its target is too unless a duplicate
        // at g was matched since (then an equidistant position may now hold a smaller index).
        let w = if stamp == tree.key(g) {
            g
        } else {
            let (w, d2) = requery(p, &mut groups.e, &tree, &mut stats, &mut scratch);
            debug_assert_eq!(d2, ent.d2);
            w
        };
        // The entry's irep and the target's tree key are the two smallest unmatched indices.
        let i = ent.irep as usize;
        let wb = w as usize;
        let j = tree.key(w) as usize;
        perm[i] = j;
        matched += 1;
        b_rest[wb] -= 1;
        let w_dead = b_rest[wb] == 0;
        if w_dead {
            tree.remove(w);
        } else {
            tree.raise_key(w, b_idx[(b_start[wb + 1] - b_rest[wb]) as usize]);
        }
        if matched == m {
            break;
        }
        // More unmatched sources at this position: query again (the target it had may be
        // gone or have a new smallest index).
        if ent.dups > 0 {
            groups.e[p].dups -= 1;
            i_cur[p] += 1;
            let (s, d2) = requery(p, &mut groups.e, &tree, &mut stats, &mut scratch);
            groups.e[p].irep = irep(p, &i_cur);
            let stamp = tree.key(s);
            insert(&mut groups, &mut root, e, s, s, d2, exact_key(d2), stamp);
            refresh(&mut gh, &groups, &root, s);
        }
        if w_dead {
            let rw = root[wb];
            if rw != NIL && groups.collect(rw, EAGER_MAX, &mut small) {
                // A small group: query its entries now (exact at once) rather than meld
                // bounds that would reach the top, be popped and be queried anyway.
                root[wb] = NIL;
                for &n in &small {
                    let p = n as usize;
                    let (s, d2) = requery(p, &mut groups.e, &tree, &mut stats, &mut scratch);
                    stats.requeries += 1;
                    let stamp = tree.key(s);
                    insert(&mut groups, &mut root, n, s, s, d2, exact_key(d2), stamp);
                    refresh(&mut gh, &groups, &root, s);
                }
            } else if rw != NIL {
                // Any live s keeps (U); a near one keeps the bounds tight. The dead
                // position's own leaf usually has one (no tree search), else search.
                let leaf = tree.leaf(w);
                let (s, d2) = match tree.nearest_in_leaf(b_xy[wb], leaf) {
                    Some(hit) => hit,
                    None => {
                        stats.tree_queries += 1;
                        tree.nearest_from(b_xy[wb], leaf, &mut scratch)
                            .expect("sources remain, so targets do")
                    }
                };
                groups.add_all(rw, meld_tag(d2));
                root[wb] = NIL;
                root[s as usize] = groups.meld(root[s as usize], rw, s);
                stats.melds += 1;
                refresh(&mut gh, &groups, &root, s);
            }
            refresh(&mut gh, &groups, &root, w);
        }
        refresh(&mut gh, &groups, &root, g);
        if w != g {
            refresh(&mut gh, &groups, &root, w);
        }
    }
    keep_spare(Spare {
        entries: groups.e,
        from: ip.into_bufs(),
        to: bp.into_bufs(),
        tree: tree.into_bufs(),
    });
    (perm, stats)
}

/// The buffers of an earlier run, kept for the next: written afresh, their pages cost page
/// faults (about 3.8 µs each on the development VM), and refinement runs again every
/// blended iteration. Results never depend on them (every value is written before it is
/// read).
///
/// The entry arena is most of the faults at 100k (1,560 pages, about 6 ms a run). The
/// positions and the tree matter at small sizes: at 7,060 they faulted about 140 pages a
/// run, because the tree side is built on a rayon worker, in that thread's malloc arena, and
/// glibc trims (`madvise`) the freed top of such an arena on every run. Timed by phase
/// (2026-12-21, 201 runs, 2 threads), building the positions and the tree took a median of
/// 1.31–1.37 ms with fresh buffers, 0.67–0.81 ms with glibc's trim and mmap thresholds
/// raised (`GLIBC_TUNABLES`), and 0.45–0.68 ms with the buffers kept here, which needs no
/// allocator settings. (The smaller per-run vectors, on the calling thread's arena, fault
/// rarely: about 0 faults a run remain.)
static SPARE: Mutex<Spare> = Mutex::new(Spare {
    entries: Vec::new(),
    from: PosBufs::new(),
    to: PosBufs::new(),
    tree: TreeBufs::new(),
});

/// Buffers kept between runs, see [`SPARE`].
struct Spare {
    entries: Vec<Entry>,
    from: PosBufs,
    to: PosBufs,
    tree: TreeBufs,
}

/// Entries kept between runs at most (64 MiB; 2²⁰ sources).
const SPARE_ENTRIES_MAX: usize = 1 << 20;

/// Positions (of each set) and tree slots kept between runs at most: about 180 bytes a
/// point, 23 MiB here. Above, glibc's own reuse already spares most faults: at 1M (2026-12-21,
/// `noise`, 7 runs), faults came from the first two runs only, and keeping the buffers
/// up to 2²⁰ points (240 MB with the entries) lowered the system time by about 20 ms a run
/// (1 % of one) while the run times stayed within this host's noise.
const SPARE_POSITIONS_MAX: usize = 1 << 17;

/// The kept buffers (empty ones when another run holds them or none were kept).
fn take_spare() -> Spare {
    let mut spare = SPARE.lock().unwrap_or_else(|e| e.into_inner());
    Spare {
        entries: std::mem::take(&mut spare.entries),
        from: std::mem::take(&mut spare.from),
        to: std::mem::take(&mut spare.to),
        tree: std::mem::take(&mut spare.tree),
    }
}

/// Keep a run's buffers for the next, each unless it is over its cap or smaller than the
/// one already kept.
fn keep_spare(mut run: Spare) {
    run.entries.clear();
    let mut guard = SPARE.lock().unwrap_or_else(|e| e.into_inner());
    let spare = &mut *guard;
    let cap = run.entries.capacity();
    if cap <= SPARE_ENTRIES_MAX && cap > spare.entries.capacity() {
        spare.entries = run.entries;
    }
    for (mine, kept) in [(run.from, &mut spare.from), (run.to, &mut spare.to)] {
        let cap = mine.capacity();
        if cap <= SPARE_POSITIONS_MAX && cap > kept.capacity() {
            *kept = mine;
        }
    }
    let cap = run.tree.capacity();
    if cap <= SPARE_POSITIONS_MAX && cap > spare.tree.capacity() {
        spare.tree = run.tree;
    }
}

/// Reset entry `e` and insert it into group `s`: an exact answer when `bpos == s` (the
/// nearest target, at squared distance `d2`), else a bound `key` that refers to `s`.
#[inline]
#[allow(clippy::too_many_arguments)]
fn insert(
    groups: &mut Groups,
    root: &mut [u32],
    e: u32,
    s: u32,
    bpos: u32,
    d2: f64,
    key: u64,
    stamp: u32,
) {
    let x = &mut groups.e[e as usize];
    x.key = key;
    x.lazy = 0;
    x.d2 = d2;
    x.bpos = bpos;
    x.stamp = stamp;
    x.left = NIL;
    x.right = NIL;
    root[s as usize] = groups.meld(root[s as usize], e, s);
}

/// Alg. 2 by direct search, the oracle of the fast path: the nearest remaining b of every i
/// is cached and recomputed by a full scan only when that b is taken (exact, because the
/// others' nearest points are still there and nothing is ever added). O(m²) time on typical
/// inputs (O(m³) when every i shares its nearest b), O(m) memory. Same tie-breaking as
/// [`FarthestClosest`](crate::FarthestClosest).
///
/// ```
/// use caustic_refine::farthest_closest_brute_force;
/// let from = [[0.0, 0.0], [1.0, 0.0], [5.0, 0.0]];
/// let to = [[1.1, 0.0], [0.1, 0.0], [2.0, 0.0]];
/// // 5.0 is farthest from its closest point (2.0) and takes it first.
/// assert_eq!(farthest_closest_brute_force(&from, &to).unwrap(), vec![1, 0, 2]);
/// ```
pub fn farthest_closest_brute_force(
    from: &[Point],
    to: &[Point],
) -> Result<Vec<usize>, RefineError> {
    validate_bijective(from, to)?;
    let m = from.len();
    let mut b_alive = vec![true; m];
    let nearest_of = |i: usize, alive: &[bool]| {
        let mut best = (f64::INFINITY, usize::MAX);
        for (j, b) in to.iter().enumerate() {
            if alive[j] {
                let d = dist2(from[i], *b);
                if d < best.0 || (d == best.0 && j < best.1) {
                    best = (d, j);
                }
            }
        }
        best
    };
    let mut near: Vec<(f64, usize)> = (0..m).map(|i| nearest_of(i, &b_alive)).collect();
    let mut i_alive = vec![true; m];
    let mut perm = vec![usize::MAX; m];
    for _ in 0..m {
        let mut arg = usize::MAX;
        for i in 0..m {
            if i_alive[i] && (arg == usize::MAX || near[i].0 > near[arg].0) {
                arg = i;
            }
        }
        let j = near[arg].1;
        perm[arg] = j;
        i_alive[arg] = false;
        b_alive[j] = false;
        for i in 0..m {
            if i_alive[i] && near[i].1 == j {
                near[i] = nearest_of(i, &b_alive);
            }
        }
    }
    Ok(perm)
}
