//! Triangle meshes: construction, a BVH per mesh, OBJ (tobj) and PLY loading, and solids of
//! revolution (the tumbler glass).

use crate::bvh::Bvh;
use crate::check::MAX_COORDINATE;
use crate::error::{FieldError, SppmError};
use crate::math::{Aabb, V3, v3};
use std::path::Path;

/// Most steps around the axis of a solid of revolution ([`TriangleMesh::revolve`], the
/// `segments` of `tumbler` and `revolution` objects): 65536 steps leave a chord error of
/// 10⁻⁹ of the radius, invisible at any image size, while `segments = 10¹¹` hung or ran
/// out of memory.
pub const MAX_SEGMENTS: usize = 65536;

/// Most triangles of a solid of revolution (2 per profile segment and step): 2^22, which
/// peak at about 1.6 GB while built (some 400 bytes per triangle: vertices, normals, the
/// BVH, a copy while the mesh moves to its base). A tumbler at [`MAX_SEGMENTS`] has 2.6 M;
/// a long profile revolved that often would exhaust memory (and overflow the u32 vertex
/// indices) long before it added detail.
pub const MAX_REVOLVED_TRIANGLES: usize = 1 << 22;

/// A triangle mesh with an optional per-vertex normal for smooth shading.
///
/// Faces are counter-clockwise seen from outside: `(b − a) × (c − a)` points out of the solid,
/// which is what a dielectric needs to tell entering from leaving.
#[derive(Debug, Clone)]
pub struct TriangleMesh {
    positions: Vec<[f64; 3]>,
    normals: Option<Vec<[f64; 3]>>,
    indices: Vec<[u32; 3]>,
    // BVH-ordered triangle data: vertex 0 and the two edges.
    tri: Vec<[V3; 3]>,
    tri_index: Vec<u32>,
    bvh: Bvh,
    /// What made it, as the scene format names it: `mesh`, `revolution` or `tumbler`.
    kind: &'static str,
}

/// A triangle hit in mesh terms.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TriHit {
    pub t: f64,
    pub ng: V3,
    pub ns: V3,
}

impl TriangleMesh {
    /// A mesh from vertex positions, triangles (indices into `positions`) and optional unit
    /// vertex normals (one per position). Degenerate (zero-area) triangles are kept but never
    /// hit.
    ///
    /// Errors: no triangles, an index out of range, a non-finite coordinate, a normal count
    /// that differs from the position count, a zero normal.
    pub fn new(
        positions: Vec<[f64; 3]>,
        indices: Vec<[u32; 3]>,
        normals: Option<Vec<[f64; 3]>>,
    ) -> Result<Self, FieldError> {
        if indices.is_empty() {
            return Err(FieldError::new("faces", "must not be empty"));
        }
        // The field names the kind of element and the message starts with its index, so
        // that the error reads "vertex 2 has …".
        for (i, p) in positions.iter().enumerate() {
            if p.iter().any(|c| !c.is_finite()) {
                return Err(FieldError::new(
                    "vertex",
                    format!("{i} has a non-finite coordinate"),
                ));
            }
            if p.iter().any(|c| c.abs() > MAX_COORDINATE) {
                return Err(FieldError::new(
                    "vertex",
                    format!("{i} has a coordinate of magnitude above {MAX_COORDINATE:e}"),
                ));
            }
        }
        for (f, t) in indices.iter().enumerate() {
            if let Some(&bad) = t.iter().find(|&&i| i as usize >= positions.len()) {
                return Err(FieldError::new(
                    "face",
                    format!(
                        "{f} refers to vertex {bad}, but there are {} vertices",
                        positions.len()
                    ),
                ));
            }
        }
        let normals = match normals {
            Some(n) if n.len() != positions.len() => {
                return Err(FieldError::new(
                    "normals",
                    format!("has {} entries for {} vertices", n.len(), positions.len()),
                ));
            }
            Some(n) => {
                let mut out = Vec::with_capacity(n.len());
                for (i, v) in n.iter().enumerate() {
                    let v = v3(*v);
                    let l = v.length();
                    if !(l.is_finite() && l > 0.0) {
                        return Err(FieldError::new(
                            "normal",
                            format!("{i} is zero or not finite"),
                        ));
                    }
                    out.push((v / l).to_array());
                }
                Some(out)
            }
            None => None,
        };
        let boxes: Vec<Aabb> = indices
            .iter()
            .map(|t| {
                let mut b = Aabb::EMPTY;
                for &i in t {
                    b.grow(v3(positions[i as usize]));
                }
                b
            })
            .collect();
        let bvh = Bvh::build(&boxes);
        let tri: Vec<[V3; 3]> = bvh
            .order
            .iter()
            .map(|&f| {
                let [a, b, c] = indices[f as usize].map(|i| v3(positions[i as usize]));
                [a, b - a, c - a]
            })
            .collect();
        let tri_index = bvh.order.clone();
        // leaves index BVH-ordered triangles directly
        let mut bvh = bvh;
        bvh.order = (0..tri.len() as u32).collect();
        Ok(TriangleMesh {
            positions,
            normals,
            indices,
            tri,
            tri_index,
            bvh,
            kind: "mesh",
        })
    }

    /// What made the mesh, as the scene format names it (for messages).
    pub(crate) fn kind(&self) -> &'static str {
        self.kind
    }
    pub(crate) fn with_kind(mut self, kind: &'static str) -> Self {
        self.kind = kind;
        self
    }

    /// Vertex positions.
    pub fn positions(&self) -> &[[f64; 3]] {
        &self.positions
    }
    /// Triangles as vertex indices.
    pub fn indices(&self) -> &[[u32; 3]] {
        &self.indices
    }
    /// Per-vertex unit normals, when the mesh has them.
    pub fn normals(&self) -> Option<&[[f64; 3]]> {
        self.normals.as_deref()
    }
    /// The mesh's bounding box as (min, max).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let b = self.bvh.bounds();
        (b.min.to_array(), b.max.to_array())
    }
    pub(crate) fn aabb(&self) -> Aabb {
        self.bvh.bounds()
    }

    /// The same mesh with every position mapped by `f` and every normal by `g` (then
    /// renormalized). Used for the scene file's `scale`/`rotate`/`translate`.
    pub(crate) fn transformed(
        &self,
        f: impl Fn(V3) -> V3,
        g: impl Fn(V3) -> V3,
    ) -> Result<Self, FieldError> {
        let m = TriangleMesh::new(
            self.positions
                .iter()
                .map(|p| f(v3(*p)).to_array())
                .collect(),
            self.indices.clone(),
            self.normals
                .as_ref()
                .map(|n| n.iter().map(|v| g(v3(*v)).normalize().to_array()).collect()),
        )?;
        Ok(m.with_kind(self.kind))
    }

    /// Nearest hit with `t_min < t < tmax` (Möller–Trumbore, double precision).
    #[inline]
    pub(crate) fn intersect(&self, o: V3, d: V3, t_min: f64, tmax: f64) -> Option<TriHit> {
        let mut best = tmax;
        let mut found: Option<(u32, f64, f64)> = None;
        let tri = &self.tri;
        self.bvh.traverse(o, d, &mut best, |p, tmax| {
            let [a, e1, e2] = tri[p as usize];
            let pv = d.cross(e2);
            let det = e1.dot(pv);
            if det == 0.0 || !det.is_finite() {
                return;
            }
            let inv = 1.0 / det;
            let tv = o - a;
            let u = tv.dot(pv) * inv;
            if !(0.0..=1.0).contains(&u) {
                return;
            }
            let qv = tv.cross(e1);
            let v = d.dot(qv) * inv;
            if v < 0.0 || u + v > 1.0 {
                return;
            }
            let t = e2.dot(qv) * inv;
            if t > t_min && t < *tmax {
                *tmax = t;
                found = Some((p, u, v));
            }
        });
        let (p, u, v) = found?;
        let [_, e1, e2] = self.tri[p as usize];
        let ng = e1.cross(e2).normalize();
        let ns = match &self.normals {
            Some(n) => {
                let f = self.indices[self.tri_index[p as usize] as usize];
                let s = (1.0 - u - v) * v3(n[f[0] as usize])
                    + u * v3(n[f[1] as usize])
                    + v * v3(n[f[2] as usize]);
                let l = s.length();
                if l > 1e-12 { s / l } else { ng }
            }
            None => ng,
        };
        Some(TriHit { t: best, ng, ns })
    }

    /// Loads an OBJ (all its models merged; vertex normals used when every face has them)
    /// or a PLY file (ASCII or binary little-endian; `x y z` and optional `nx ny nz` vertex
    /// properties, faces as `vertex_indices` or `vertex_index` lists, polygons fanned into
    /// triangles), chosen by the file extension.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, SppmError> {
        let path = path.as_ref();
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        let known = matches!(ext.as_deref(), Some("obj" | "ply"));
        // (tobj reports a missing file as "open file failed" and nothing more)
        if let (true, Err(e)) = (known, std::fs::File::open(path)) {
            return Err(SppmError::Mesh {
                file: path.to_path_buf(),
                line: None,
                message: format!("cannot be opened: {e}"),
            });
        }
        match ext.as_deref() {
            Some("obj") => load_obj(path),
            Some("ply") => crate::ply::load_ply(path),
            _ => Err(SppmError::Mesh {
                file: path.to_path_buf(),
                line: None,
                message: "unknown mesh format (expected .obj or .ply)".into(),
            }),
        }
    }

    /// A closed solid of revolution around the z axis from a 2D profile `[r, z]` (r ≥ 0),
    /// listed so that the solid lies to the right of the walk (e.g. up the outside, down the
    /// inside), with `segments` steps around the axis. Consecutive profile segments meeting
    /// at less than 30° share smooth normals; sharper corners stay sharp. Points on the axis
    /// (r = 0) close the surface there.
    ///
    /// Errors: fewer than 2 profile points, a point not finite, with r < 0 or beyond
    /// [`MAX_COORDINATE`], `segments` outside 3 ..= [`MAX_SEGMENTS`], more than
    /// [`MAX_REVOLVED_TRIANGLES`] triangles.
    pub fn revolve(profile: &[[f64; 2]], segments: usize) -> Result<Self, FieldError> {
        if profile.len() < 2 {
            return Err(FieldError::new("profile", "needs at least 2 points"));
        }
        if !(3..=MAX_SEGMENTS).contains(&segments) {
            return Err(FieldError::new(
                "segments",
                format!("must be in 3..={MAX_SEGMENTS}"),
            ));
        }
        if let Some(i) = profile
            .iter()
            .position(|p| !(p[0].is_finite() && p[1].is_finite() && p[0] >= 0.0))
        {
            return Err(FieldError::new(
                "profile",
                format!("point {i} must be finite with r >= 0"),
            ));
        }
        if let Some(i) = profile
            .iter()
            .position(|p| p.iter().any(|c| c.abs() > MAX_COORDINATE))
        {
            return Err(FieldError::new(
                "profile",
                format!("point {i} must have coordinates of magnitude at most {MAX_COORDINATE:e}"),
            ));
        }
        // 2D outward normal of each profile segment: the walk's right-hand side
        let seg_n: Vec<Option<[f64; 2]>> = profile
            .windows(2)
            .map(|w| {
                let (dr, dz) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
                let l = (dr * dr + dz * dz).sqrt();
                (l > 0.0).then(|| [dz / l, -dr / l])
            })
            .collect();
        // each profile segment has two rings of its own (and up to two triangles per step):
        // checked before anything is allocated
        let rings = 2 * seg_n.iter().flatten().count();
        let too_many = || {
            FieldError::new(
                "profile",
                format!(
                    "has {} points: revolved with {segments} segments that is more than \
                     {MAX_REVOLVED_TRIANGLES} triangles (use fewer points or segments)",
                    profile.len()
                ),
            )
        };
        let vertices = rings
            .checked_mul(segments)
            .filter(|&v| v <= MAX_REVOLVED_TRIANGLES)
            .ok_or_else(too_many)?;
        let mut positions = Vec::with_capacity(vertices);
        let mut normals = Vec::with_capacity(vertices);
        let mut indices = Vec::with_capacity(vertices);
        let cos30 = 30f64.to_radians().cos();
        let seg32 = u32::try_from(segments).map_err(|_| too_many())?;
        let ring = |r: f64,
                    z: f64,
                    n: [f64; 2],
                    pos: &mut Vec<[f64; 3]>,
                    nor: &mut Vec<[f64; 3]>|
         -> Result<u32, FieldError> {
            // the ring's last index must fit as well (never wraps)
            let base = u32::try_from(pos.len())
                .ok()
                .filter(|b| b.checked_add(seg32).is_some())
                .ok_or_else(too_many)?;
            for s in 0..segments {
                let phi = std::f64::consts::TAU * s as f64 / segments as f64;
                let (sn, cs) = phi.sin_cos();
                pos.push([r * cs, r * sn, z]);
                nor.push([n[0] * cs, n[0] * sn, n[1]]);
            }
            Ok(base)
        };
        for (k, w) in profile.windows(2).enumerate() {
            let Some(n) = seg_n[k] else { continue };
            let smooth = |other: Option<[f64; 2]>| -> [f64; 2] {
                match other {
                    Some(m) if n[0] * m[0] + n[1] * m[1] > cos30 => {
                        let s = [n[0] + m[0], n[1] + m[1]];
                        let l = (s[0] * s[0] + s[1] * s[1]).sqrt();
                        [s[0] / l, s[1] / l]
                    }
                    _ => n,
                }
            };
            let n0 = smooth(if k > 0 { seg_n[k - 1] } else { None });
            let n1 = smooth(seg_n.get(k + 1).copied().flatten());
            let a = ring(w[0][0], w[0][1], n0, &mut positions, &mut normals)?;
            let b = ring(w[1][0], w[1][1], n1, &mut positions, &mut normals)?;
            for s in 0..seg32 {
                let s1 = (s + 1) % seg32;
                // outward orientation: with the walk going "up" at r > 0 and φ increasing
                // counter-clockwise, (a_s, a_s1, b_s1) and (a_s, b_s1, b_s) face the right side
                let (p0, p1, p2, p3) = (a + s, a + s1, b + s1, b + s);
                if w[0][0] > 0.0 {
                    indices.push([p0, p1, p2]);
                }
                if w[1][0] > 0.0 {
                    indices.push([p0, p2, p3]);
                }
            }
        }
        Ok(TriangleMesh::new(positions, indices, Some(normals))?.with_kind("revolution"))
    }
}

impl caustic_project::RayCast for TriangleMesh {
    fn cast(
        &self,
        origin: [f64; 3],
        direction: [f64; 3],
        t_min: f64,
    ) -> Option<caustic_project::RayHit> {
        let (o, d) = (v3(origin), v3(direction));
        let h = self.intersect(o, d, t_min, f64::INFINITY)?;
        Some(caustic_project::RayHit {
            t: h.t,
            point: (o + h.t * d).to_array(),
            normal: h.ns.to_array(),
        })
    }
}

fn load_obj(path: &Path) -> Result<TriangleMesh, SppmError> {
    let err = |message: String| SppmError::Mesh {
        file: path.to_path_buf(),
        line: None,
        message,
    };
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) = tobj::load_obj(path, &opts).map_err(|e| err(e.to_string()))?;
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut indices = Vec::new();
    let mut all_normals = true;
    for m in &models {
        let mesh = &m.mesh;
        let base = (positions.len()) as u32;
        for p in mesh.positions.chunks_exact(3) {
            positions.push([p[0] as f64, p[1] as f64, p[2] as f64]);
        }
        if mesh.normals.len() == mesh.positions.len() {
            for n in mesh.normals.chunks_exact(3) {
                normals.push([n[0] as f64, n[1] as f64, n[2] as f64]);
            }
        } else {
            all_normals = false;
        }
        for t in mesh.indices.chunks_exact(3) {
            indices.push([base + t[0], base + t[1], base + t[2]]);
        }
    }
    if indices.is_empty() {
        return Err(err("contains no faces".into()));
    }
    let normals = (all_normals && !normals.is_empty()).then_some(normals);
    TriangleMesh::new(positions, indices, normals).map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use caustic_project::RayCast;

    /// An icosphere-like UV sphere mesh hit like the analytic sphere (oracle).
    #[test]
    fn revolved_sphere_matches_analytic_sphere() {
        let n = 64;
        let profile: Vec<[f64; 2]> = (0..=n)
            .map(|i| {
                let th = std::f64::consts::PI * i as f64 / n as f64;
                [th.sin(), -th.cos()]
            })
            .collect();
        let mesh = TriangleMesh::revolve(&profile, 128).unwrap();
        let ball = caustic_project::Sphere::new([0.0; 3], 1.0).unwrap();
        let mut agree = 0;
        for k in 0..400 {
            let a = k as f64 * 0.618;
            let o = [3.0 * a.cos(), 3.0 * a.sin(), 0.7 * (2.0 * a).sin()];
            let tgt = [0.5 * (3.0 * a).cos(), 0.5 * (5.0 * a).sin(), 0.6 * a.cos()];
            let d = (v3(tgt) - v3(o)).normalize().to_array();
            let (hm, hs) = (mesh.cast(o, d, 0.0).unwrap(), ball.cast(o, d, 0.0).unwrap());
            // chord error of a 128×64 tessellation is ~1e-3
            assert!((hm.t - hs.t).abs() < 3e-3, "{} {}", hm.t, hs.t);
            // outward normals, smooth shading close to the true normal
            assert!(v3(hm.normal).dot(v3(hs.normal)) > 0.999);
            agree += 1;
        }
        assert_eq!(agree, 400);
        // from inside: the far wall, normal still outward
        let h = mesh.cast([0.0; 3], [1.0, 0.0, 0.0], 0.0).unwrap();
        assert!((h.t - 1.0).abs() < 1e-3 && h.normal[0] > 0.99);
    }

    #[test]
    fn bad_meshes() {
        assert_eq!(
            TriangleMesh::new(vec![[0.0; 3]; 3], vec![], None)
                .unwrap_err()
                .field,
            "faces"
        );
        let e = TriangleMesh::new(vec![[0.0; 3]; 3], vec![[0, 1, 3]], None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "face 0 refers to vertex 3, but there are 3 vertices"
        );
        let e = TriangleMesh::new(
            vec![[0.0, 0.0, f64::NAN], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
            None,
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "vertex 0 has a non-finite coordinate");
        let e = TriangleMesh::new(
            vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, -2e30, 0.0]],
            vec![[0, 1, 2]],
            None,
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "vertex 2 has a coordinate of magnitude above 1e30"
        );
        let e = TriangleMesh::new(
            vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            vec![[0, 1, 2]],
            Some(vec![[0.0, 0.0, 1.0], [0.0; 3], [0.0, 0.0, 1.0]]),
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "normal 1 is zero or not finite");
        let e = TriangleMesh::new(vec![[0.0; 3]; 3], vec![[0, 1, 2]], Some(vec![[0.0; 3]; 2]))
            .unwrap_err();
        assert_eq!(e.field, "normals");
        assert_eq!(
            TriangleMesh::revolve(&[[1.0, 0.0]], 8).unwrap_err().field,
            "profile"
        );
        assert_eq!(
            TriangleMesh::revolve(&[[1.0, 0.0], [1.0, 1.0]], 2)
                .unwrap_err()
                .field,
            "segments"
        );
        assert_eq!(
            TriangleMesh::revolve(&[[-1.0, 0.0], [1.0, 1.0]], 8)
                .unwrap_err()
                .field,
            "profile"
        );
    }

    /// `segments` and the mesh size are bounded before anything is allocated (10¹¹ segments
    /// hung; a long profile times many segments overflowed the u32 indices).
    #[test]
    fn revolve_limits() {
        let line = [[1.0, 0.0], [1.0, 1.0]];
        let e = TriangleMesh::revolve(&line, MAX_SEGMENTS + 1).unwrap_err();
        assert_eq!(e.to_string(), "segments must be in 3..=65536");
        let e = TriangleMesh::revolve(&line, 100_000_000_000).unwrap_err();
        assert_eq!(e.field, "segments");
        // 2 rings of 65536 vertices per profile segment: 32768 segments make 2^32 vertices
        let long: Vec<[f64; 2]> = (0..=32_768).map(|i| [1.0, i as f64]).collect();
        let e = TriangleMesh::revolve(&long, MAX_SEGMENTS).unwrap_err();
        assert_eq!(e.field, "profile");
        assert!(e.message.contains("32769 points"), "{e}");
        assert!(e.message.contains("more than 4194304 triangles"), "{e}");
        // one profile segment past the limit (32 × 2 rings × 65536 steps make 2^22)
        let over: Vec<[f64; 2]> = (0..=33).map(|i| [1.0, i as f64]).collect();
        let e = TriangleMesh::revolve(&over, MAX_SEGMENTS).unwrap_err();
        assert_eq!(e.field, "profile");
        let m = TriangleMesh::revolve(&line, 3).unwrap();
        assert_eq!((m.indices().len(), m.kind()), (6, "revolution"));
    }
}
