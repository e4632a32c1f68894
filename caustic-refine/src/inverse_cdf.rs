//! Inverse-CDF assignment (paper §8.2), on a grid of configurable size (default 2048 × 2048).
//!
//! # Our reading of the paper
//!
//! The paper estimates the density of the transformed photons I on a grid ("we used a 2k × 2k
//! grid"), computes CDFs for it and for the target, and draws *both* sets with the same
//! uniform variables ξ_k: `b_k = F_B⁻¹(ξ_k)` and `i′_k = F_I⁻¹(ξ_k)`; the bijection is
//! `h(i′_k) = b_k`. The i′_k are new points with I's (estimated) distribution, not the photons
//! of I, so the paper's map is defined on I′ ≠ I.
//!
//! A refinement here must be a bijection from the given I onto the given B, with no access to
//! the ξ that produced B. We therefore run the same construction backwards:
//!
//! 1. One grid of `nx × ny` cells over the joint bounding box of I ∪ B.
//! 2. The piecewise-constant densities p_I and p_B of the two sets on that grid (cell counts;
//!    the target's own histogram stands in for the user's target function, of which B is an
//!    inverse-CDF sample), each factored as in the inverse-CDF method: a marginal over rows
//!    and a conditional over the columns of each row (PBRT's Distribution2D).
//! 3. The forward maps, continuous inside a cell: ξ(p) = (F_row(p.y), F_col|row(p.x)) ∈ [0,1]².
//!    `ξ_B(b)` recovers the uniform variables that would have drawn b; `ξ_I(i)` are the
//!    variables that draw i from p_I (both sets are ~uniform in ξ-space).
//! 4. "The same ξ" pairs i with b when ξ_I(i) = ξ_B(b). With two finite samples no two ξ are
//!    equal, so we pair them by the exact farthest-closest matching *in ξ-space*: each i goes
//!    to the b whose ξ is nearest, bijectively. The composite i ↦ b ≈ F_B⁻¹(F_I(i)) is the
//!    paper's map h(i′) = b evaluated at the photons themselves, and it inherits what the
//!    paper reports of it: structures torn along the row/column factorization, and the grid.
//!
//! [`InverseCdf::resample`] returns the paper's literal I′ (`i′_k = F_I⁻¹(ξ_B(b_k))`).

use crate::{
    Matching, Point, RefineError, RefineInfo, Refinement, Refiner, fcp, validate_bijective,
};

/// Inverse-CDF refinement through a shared ξ (paper §8.2). Bijective.
///
/// ```
/// use caustic_refine::{InverseCdf, Refiner};
/// let from: Vec<[f64; 2]> = (0..50).map(|k| [k as f64 * 0.02, (k * 7 % 50) as f64 * 0.02]).collect();
/// let to: Vec<[f64; 2]> = from.iter().map(|p| [p[0] * 0.5 + 0.2, p[1] * 0.5]).collect();
/// let r = InverseCdf::new().grid(64, 64).refine(&from, &to).unwrap();
/// let mut seen = r.perm().unwrap().to_vec();
/// seen.sort();
/// assert_eq!(seen, (0..50).collect::<Vec<_>>());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct InverseCdf {
    nx: usize,
    ny: usize,
}

/// Default grid size along each axis (the paper's 2k × 2k).
pub const DEFAULT_GRID: usize = 2048;

/// Largest grid size along each axis: cells are indexed with `u32` (to keep the per-point
/// table small), so a larger side would wrap cell indices and silently give wrong results.
pub const MAX_GRID: usize = u32::MAX as usize;

impl Default for InverseCdf {
    fn default() -> Self {
        Self::new()
    }
}

impl InverseCdf {
    /// A 2048 × 2048 grid.
    pub fn new() -> Self {
        InverseCdf {
            nx: DEFAULT_GRID,
            ny: DEFAULT_GRID,
        }
    }

    /// Grid cells along x and y (both in 1 ..= [`MAX_GRID`]; checked when refining).
    /// Default 2048 × 2048.
    pub fn grid(mut self, nx: usize, ny: usize) -> Self {
        self.nx = nx;
        self.ny = ny;
        self
    }

    fn check(&self) -> Result<(), RefineError> {
        let ok = |n: usize| (1..=MAX_GRID).contains(&n);
        if !ok(self.nx) || !ok(self.ny) {
            return Err(RefineError::GridSize {
                nx: self.nx,
                ny: self.ny,
            });
        }
        Ok(())
    }

    /// The ξ-coordinates `(ξ_I(I), ξ_B(B))` of both sets (step 3 above), each in [0, 1]².
    pub fn xi(
        &self,
        from: &[Point],
        to: &[Point],
    ) -> Result<(Vec<Point>, Vec<Point>), RefineError> {
        self.check()?;
        validate_bijective(from, to)?;
        let grid = Grid::new(from, to, self.nx, self.ny);
        Ok((
            GridDistribution::new(&grid, from).forward_own(),
            GridDistribution::new(&grid, to).forward_own(),
        ))
    }

    /// The paper's I′: `i′_k = F_I⁻¹(ξ_B(b_k))`, a point set with I's grid density drawn with
    /// the uniform variables of B (so `h(i′_k) = b_k` is the paper's bijection).
    pub fn resample(&self, from: &[Point], to: &[Point]) -> Result<Vec<Point>, RefineError> {
        self.check()?;
        validate_bijective(from, to)?;
        let grid = Grid::new(from, to, self.nx, self.ny);
        let di = GridDistribution::new(&grid, from);
        let xi_b = GridDistribution::new(&grid, to).forward_own();
        Ok(xi_b.iter().map(|&x| di.inverse(x)).collect())
    }
}

impl Refiner for InverseCdf {
    fn name(&self) -> &'static str {
        "inverse-cdf"
    }

    fn is_bijective(&self) -> bool {
        true
    }

    fn refine(&self, from: &[Point], to: &[Point]) -> Result<Refinement, RefineError> {
        let t = std::time::Instant::now();
        let (xi_i, xi_b) = self.xi(from, to)?;
        let (perm, stats) = fcp::farthest_closest(&xi_i, &xi_b);
        Ok(Refinement::finish(
            Matching::Bijection(perm),
            from,
            to,
            RefineInfo::new("inverse-cdf", from.len(), to.len()).with_queries(stats.queries),
            t,
        ))
    }
}

/// The shared grid over the joint bounding box.
#[derive(Debug, Clone, Copy)]
struct Grid {
    lo: [f64; 2],
    extent: [f64; 2],
    n: [usize; 2],
}

impl Grid {
    fn new(a: &[Point], b: &[Point], nx: usize, ny: usize) -> Grid {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in a.iter().chain(b) {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        Grid {
            lo,
            extent: [hi[0] - lo[0], hi[1] - lo[1]],
            n: [nx, ny],
        }
    }

    /// Cell and in-cell fraction (∈ [0, 1]) along axis d. A zero extent puts everything in
    /// the middle of cell 0.
    #[inline]
    fn locate(&self, v: f64, d: usize) -> (u32, f64) {
        if self.extent[d] <= 0.0 {
            return (0, 0.5);
        }
        let t = (v - self.lo[d]) / self.extent[d] * self.n[d] as f64;
        let c = (t.floor().max(0.0) as usize).min(self.n[d] - 1);
        // c < n ≤ MAX_GRID (checked in `InverseCdf::check`), so the cast is lossless.
        (c as u32, (t - c as f64).clamp(0.0, 1.0))
    }

    #[inline]
    fn coord(&self, cell: u32, frac: f64, d: usize) -> f64 {
        if self.extent[d] <= 0.0 {
            return self.lo[d];
        }
        self.lo[d] + (cell as f64 + frac) / self.n[d] as f64 * self.extent[d]
    }
}

/// The piecewise-constant density of one point set on the grid, stored sparsely (only the
/// occupied cells), as a marginal over rows and conditionals over columns.
struct GridDistribution<'a> {
    grid: &'a Grid,
    points: &'a [Point],
    /// Per point: (row, col, fy, fx).
    cell: Vec<(u32, u32, f64, f64)>,
    /// Occupied rows, ascending; `row_cum[r]` = points in rows before `rows[r]`.
    rows: Vec<u32>,
    row_cum: Vec<u64>,
    /// Cells of row r are `row_cells[r]..row_cells[r + 1]`; `cell_cum[c]` = points before
    /// cell c in row-major order.
    row_cells: Vec<usize>,
    cols: Vec<u32>,
    cell_cum: Vec<u64>,
}

impl<'a> GridDistribution<'a> {
    fn new(grid: &'a Grid, points: &'a [Point]) -> Self {
        let cell: Vec<(u32, u32, f64, f64)> = points
            .iter()
            .map(|p| {
                let (c, fx) = grid.locate(p[0], 0);
                let (r, fy) = grid.locate(p[1], 1);
                (r, c, fy, fx)
            })
            .collect();
        let mut keys: Vec<(u32, u32)> = cell.iter().map(|c| (c.0, c.1)).collect();
        keys.sort_unstable();
        let (mut rows, mut row_cum, mut row_cells) = (Vec::new(), Vec::new(), Vec::new());
        let (mut cols, mut cell_cum) = (Vec::new(), Vec::new());
        for (k, &(r, c)) in keys.iter().enumerate() {
            if rows.last() != Some(&r) {
                rows.push(r);
                row_cum.push(k as u64);
                row_cells.push(cols.len());
            }
            if k == 0 || keys[k - 1] != (r, c) {
                cols.push(c);
                cell_cum.push(k as u64);
            }
        }
        row_cum.push(keys.len() as u64);
        row_cells.push(cols.len());
        cell_cum.push(keys.len() as u64);
        GridDistribution {
            grid,
            points,
            cell,
            rows,
            row_cum,
            row_cells,
            cols,
            cell_cum,
        }
    }

    /// ξ of each point of the set itself.
    fn forward_own(&self) -> Vec<Point> {
        let n = self.points.len() as f64;
        self.cell
            .iter()
            .map(|&(r, c, fy, fx)| {
                let ri = self.rows.binary_search(&r).expect("own row");
                let (rc0, rc1) = (self.row_cum[ri], self.row_cum[ri + 1]);
                let row_n = (rc1 - rc0) as f64;
                let cells = &self.cols[self.row_cells[ri]..self.row_cells[ri + 1]];
                let ci = self.row_cells[ri] + cells.binary_search(&c).expect("own cell");
                let (cc0, cc1) = (self.cell_cum[ci], self.cell_cum[ci + 1]);
                let xi_y = (rc0 as f64 + fy * row_n) / n;
                let xi_x = ((cc0 - rc0) as f64 + fx * (cc1 - cc0) as f64) / row_n;
                [xi_x.clamp(0.0, 1.0), xi_y.clamp(0.0, 1.0)]
            })
            .collect()
    }

    /// F⁻¹(ξ): the point drawn by the uniform variables ξ (ξ = [ξ_x, ξ_y] as `forward_own`).
    fn inverse(&self, xi: Point) -> Point {
        let n = self.points.len() as f64;
        let t = (xi[1].clamp(0.0, 1.0) * n).min(n);
        // Last occupied row whose cumulative count is ≤ t.
        let ri = (self.row_cum[..self.rows.len()].partition_point(|&c| c as f64 <= t)).max(1) - 1;
        let (rc0, rc1) = (self.row_cum[ri], self.row_cum[ri + 1]);
        let row_n = (rc1 - rc0) as f64;
        let fy = ((t - rc0 as f64) / row_n).clamp(0.0, 1.0);
        let (c0, c1) = (self.row_cells[ri], self.row_cells[ri + 1]);
        let u = xi[0].clamp(0.0, 1.0) * row_n;
        let ci =
            c0 + (self.cell_cum[c0..c1].partition_point(|&c| (c - rc0) as f64 <= u)).max(1) - 1;
        let (cc0, cc1) = (self.cell_cum[ci], self.cell_cum[ci + 1]);
        let fx = ((u - (cc0 - rc0) as f64) / (cc1 - cc0) as f64).clamp(0.0, 1.0);
        [
            self.grid.coord(self.cols[ci], fx, 0),
            self.grid.coord(self.rows[ri], fy, 1),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud(n: usize, seed: u64) -> Vec<Point> {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                [
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-0.5..0.5f64).powi(3),
                ]
            })
            .collect()
    }

    #[test]
    fn inverse_undoes_forward() {
        let pts = cloud(500, 3);
        for n in [1, 7, 64, 2048] {
            let grid = Grid::new(&pts, &pts, n, n);
            let d = GridDistribution::new(&grid, &pts);
            for (p, xi) in pts.iter().zip(d.forward_own()) {
                let back = d.inverse(xi);
                assert!(
                    (back[0] - p[0]).abs() < 1e-9 && (back[1] - p[1]).abs() < 1e-9,
                    "{n}: {p:?} -> {xi:?} -> {back:?}"
                );
            }
        }
    }

    #[test]
    fn one_cell_grid_is_the_affine_map_of_the_box() {
        let pts = vec![[0.0, 0.0], [1.0, 2.0], [0.25, 1.0]];
        let grid = Grid::new(&pts, &pts, 1, 1);
        let xi = GridDistribution::new(&grid, &pts).forward_own();
        assert_eq!(xi, vec![[0.0, 0.0], [1.0, 1.0], [0.25, 0.5]]);
    }

    #[test]
    fn marginal_cdf_counts_rows() {
        // Two rows of a 2×2 grid: 3 points low, 1 high; ξ_y of the high point starts at 3/4.
        let pts = vec![[0.1, 0.0], [0.9, 0.1], [0.4, 0.2], [0.5, 1.0]];
        let grid = Grid::new(&pts, &pts, 2, 2);
        let xi = GridDistribution::new(&grid, &pts).forward_own();
        assert!((xi[3][1] - 1.0).abs() < 1e-12); // top edge of the top row
        assert!(xi[0][1] < 0.75 && xi[1][1] < 0.75 && xi[2][1] < 0.75);
        // within the bottom row, columns split 2 (left) : 1 (right)
        assert!(xi[1][0] >= 2.0 / 3.0 && xi[0][0] < 2.0 / 3.0 && xi[2][0] < 2.0 / 3.0);
    }
}
