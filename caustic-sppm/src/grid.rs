//! A hashed uniform grid over photons (Hachisuka & Jensen 2009 use one over visible points;
//! here the photons move every iteration, so the grid is rebuilt over them and queried from
//! each visible point in parallel, which keeps every pixel's sum in a fixed order).

use crate::math::V3;

/// Photons bucketed by cell (cell edge r: a query visits the up to 27 cells that the ball of
/// radius r touches, fewer candidates than 8 cells of edge 2r for photons on surfaces).
/// Cells are a dense array over the photons' bounding box when that is small (photons lie on
/// surfaces, so it usually is), which keeps neighbouring cells adjacent in memory; otherwise
/// a hash table.
pub(crate) struct PhotonGrid {
    inv_cell: f64,
    cells: Cells,
    /// Bucket b holds `items[start[b]..start[b + 1]]`.
    start: Vec<u32>,
    items: Vec<Item>,
    /// Positions are stored in f32, relative to this point and in cell units (so that
    /// neither they nor the squared radius, 1, leave f32's range at any scene scale).
    origin: V3,
    /// Fluxes are stored in f32 multiplied by `1 / flux_unit`, a power of two near the
    /// largest flux: an exact rescaling, so that tiny or huge fluxes neither underflow nor
    /// overflow f32.
    flux_unit: f64,
}

#[derive(Clone, Copy)]
enum Cells {
    /// `[x0, y0, z0]` the first cell, `[nx, ny, nz]` the counts.
    Dense {
        first: [i64; 3],
        n: [i64; 3],
    },
    Hashed {
        mask: u64,
    },
}

impl Cells {
    #[inline(always)]
    fn bucket(&self, x: i64, y: i64, z: i64) -> Option<usize> {
        match *self {
            Cells::Dense { first, n } => {
                let (a, b, c) = (x - first[0], y - first[1], z - first[2]);
                if a < 0 || b < 0 || c < 0 || a >= n[0] || b >= n[1] || c >= n[2] {
                    return None;
                }
                Some(((c * n[1] + b) * n[0] + a) as usize)
            }
            Cells::Hashed { mask } => Some((cell_hash(x, y, z) & mask) as usize),
        }
    }
}

#[derive(Clone, Copy)]
struct Item {
    p: [f32; 3],
    n: [f32; 3],
    flux: [f32; 3],
}

/// Photons count for a visible point only if their normals agree this well.
pub(crate) const NORMAL_COS: f64 = 0.5;

#[inline(always)]
fn cell_hash(x: i64, y: i64, z: i64) -> u64 {
    crate::rng::mix(
        (x as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15)
            ^ (y as u64).wrapping_mul(0xc2b2_ae3d_27d4_eb4f)
            ^ (z as u64).wrapping_mul(0x1656_67b1_9e37_79f9),
    )
}

impl PhotonGrid {
    /// Buckets `(position, normal, flux)` triples for queries of radius `r` (stable: photons
    /// keep their input order inside a bucket).
    pub fn build(photons: &[(V3, V3, V3)], r: f64) -> PhotonGrid {
        let n = photons.len();
        let inv_cell = 1.0 / r;
        let mut lo = V3::splat(f64::INFINITY);
        let mut hi = V3::splat(f64::NEG_INFINITY);
        for (p, _, _) in photons {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let origin = if n > 0 { 0.5 * (lo + hi) } else { V3::ZERO };
        let fmax = photons
            .iter()
            .fold(0.0f64, |m, (_, _, f)| m.max(f.max_element()));
        let flux_unit = if fmax > 0.0 && fmax.is_finite() {
            2f64.powi(fmax.log2().floor() as i32)
        } else {
            1.0
        };
        let to_unit = 1.0 / flux_unit;
        let (c0, c1) = ((lo * inv_cell).floor(), (hi * inv_cell).floor());
        let extent = c1 - c0 + V3::ONE;
        let dense_cells = extent.x * extent.y * extent.z;
        let (cells, buckets) =
            if n > 0 && dense_cells.is_finite() && dense_cells <= (4 * n + 4096) as f64 {
                (
                    Cells::Dense {
                        first: [c0.x as i64, c0.y as i64, c0.z as i64],
                        n: [extent.x as i64, extent.y as i64, extent.z as i64],
                    },
                    dense_cells as usize,
                )
            } else {
                let b = (2 * n).next_power_of_two().max(16);
                (Cells::Hashed { mask: b as u64 - 1 }, b)
            };
        let key = |p: V3| -> usize {
            let c = (p * inv_cell).floor();
            cells
                .bucket(c.x as i64, c.y as i64, c.z as i64)
                .unwrap_or(0)
        };
        let keys: Vec<u32> = photons.iter().map(|(p, _, _)| key(*p) as u32).collect();
        let mut start = vec![0u32; buckets + 1];
        for &k in &keys {
            start[k as usize + 1] += 1;
        }
        for b in 0..buckets {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut items = vec![
            Item {
                p: [0.0; 3],
                n: [0.0; 3],
                flux: [0.0; 3],
            };
            n
        ];
        for (i, &(p, nn, f)) in photons.iter().enumerate() {
            let k = keys[i] as usize;
            let q = (p - origin) * inv_cell;
            let f = f * to_unit;
            items[fill[k] as usize] = Item {
                p: [q.x as f32, q.y as f32, q.z as f32],
                n: [nn.x as f32, nn.y as f32, nn.z as f32],
                flux: [f.x as f32, f.y as f32, f.z as f32],
            };
            fill[k] += 1;
        }
        PhotonGrid {
            inv_cell,
            cells,
            start,
            items,
            origin,
            flux_unit,
        }
    }

    /// Sum of the flux of photons within r of `x` whose normal agrees with `n`.
    #[inline]
    pub fn gather(&self, x: V3, n: V3) -> V3 {
        let g = x * self.inv_cell;
        let c = g.floor();
        let f = g - c;
        let (cx, cy, cz) = (c.x as i64, c.y as i64, c.z as i64);
        // squared distance (in cell units) from x to the neighbour slab at offset -1, 0, +1
        let slab = |fr: f64| [fr * fr, 0.0, (1.0 - fr) * (1.0 - fr)];
        let (sx, sy, sz) = (slab(f.x), slab(f.y), slab(f.z));
        let mut seen = [usize::MAX; 27];
        let mut nseen = 0;
        let mut sum = [0f32; 3];
        let q = (x - self.origin) * self.inv_cell;
        let qf = [q.x as f32, q.y as f32, q.z as f32];
        let r2 = 1f32;
        let nf = [n.x as f32, n.y as f32, n.z as f32];
        let ncos = NORMAL_COS as f32;
        for (dz, szv) in sz.iter().enumerate() {
            for (dy, syv) in sy.iter().enumerate() {
                let dyz = szv + syv;
                if dyz > 1.0 {
                    continue;
                }
                for (dx, sxv) in sx.iter().enumerate() {
                    if dyz + sxv > 1.0 {
                        continue;
                    }
                    let Some(b) = self.cells.bucket(
                        cx + dx as i64 - 1,
                        cy + dy as i64 - 1,
                        cz + dz as i64 - 1,
                    ) else {
                        continue;
                    };
                    // two cells may hash to one bucket: visit each bucket once
                    if let Cells::Hashed { .. } = self.cells {
                        if seen[..nseen].contains(&b) {
                            continue;
                        }
                        seen[nseen] = b;
                        nseen += 1;
                    }
                    let (s, e) = (self.start[b] as usize, self.start[b + 1] as usize);
                    for it in &self.items[s..e] {
                        let d = [it.p[0] - qf[0], it.p[1] - qf[1], it.p[2] - qf[2]];
                        let inside = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] <= r2;
                        let agree = it.n[0] * nf[0] + it.n[1] * nf[1] + it.n[2] * nf[2] > ncos;
                        if inside && agree {
                            sum[0] += it.flux[0];
                            sum[1] += it.flux[1];
                            sum[2] += it.flux[2];
                        }
                    }
                }
            }
        }
        V3::new(sum[0] as f64, sum[1] as f64, sum[2] as f64) * self.flux_unit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The grid's sums equal a brute-force scan over all photons (oracle).
    #[test]
    fn gather_equals_brute_force() {
        let mut s = 99u64;
        let mut r = || {
            s = crate::rng::mix(s.wrapping_add(1));
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let photons: Vec<(V3, V3, V3)> = (0..5000)
            .map(|_| {
                let p = V3::new(r() * 2.0 - 1.0, r() * 2.0 - 1.0, r() * 0.1);
                let n = if r() < 0.8 { V3::Z } else { -V3::Z };
                (p, n, V3::new(r(), r(), 1.0))
            })
            .collect();
        // small radii make the dense box too large: the hashed table
        for &rad in &[0.002, 0.01, 0.05, 0.2] {
            let g = PhotonGrid::build(&photons, rad);
            assert_eq!(matches!(g.cells, Cells::Hashed { .. }), rad < 0.04);
            for _ in 0..300 {
                let x = V3::new(r() * 2.2 - 1.1, r() * 2.2 - 1.1, r() * 0.1);
                let got = g.gather(x, V3::Z);
                let mut want = V3::ZERO;
                for (p, n, f) in &photons {
                    if (*p - x).length_squared() <= rad * rad && n.dot(V3::Z) > NORMAL_COS {
                        let f32s = V3::new(f.x as f32 as f64, f.y as f32 as f64, f.z as f32 as f64);
                        want += f32s;
                    }
                }
                assert!(
                    (got - want).length() < 1e-5 * (1.0 + want.length()),
                    "{got} {want}"
                );
            }
        }
    }
}
