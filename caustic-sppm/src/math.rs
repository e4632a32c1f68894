//! Small vector helpers on top of `glam::DVec3`, and axis-aligned boxes.

pub(crate) use glam::DVec3 as V3;

/// `[f64; 3]` → `DVec3`.
#[inline(always)]
pub(crate) fn v3(a: [f64; 3]) -> V3 {
    V3::from_array(a)
}

/// A right-handed orthonormal basis `(t, b)` completing the unit vector `n`
/// (Duff et al., "Building an orthonormal basis, revisited", JCGT 2017).
#[inline]
pub(crate) fn basis(n: V3) -> (V3, V3) {
    let sign = 1.0_f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (
        V3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x),
        V3::new(b, sign + n.y * n.y * a, -n.y),
    )
}

/// Mirror reflection of the travel direction `d` about the unit normal `n`.
#[inline]
pub(crate) fn reflect(d: V3, n: V3) -> V3 {
    d - 2.0 * d.dot(n) * n
}

/// Axis-aligned bounding box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Aabb {
    pub min: V3,
    pub max: V3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: V3::splat(f64::INFINITY),
        max: V3::splat(f64::NEG_INFINITY),
    };
    #[inline]
    pub fn grow(&mut self, p: V3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
    #[inline]
    pub fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }
    #[inline]
    pub fn is_empty(&self) -> bool {
        !(self.min.x <= self.max.x && self.min.y <= self.max.y && self.min.z <= self.max.z)
    }
    /// Whether `p` lies in the box (its faces included).
    #[inline]
    pub fn contains(&self, p: V3) -> bool {
        p.x >= self.min.x
            && p.y >= self.min.y
            && p.z >= self.min.z
            && p.x <= self.max.x
            && p.y <= self.max.y
            && p.z <= self.max.z
    }
    #[inline]
    pub fn center(&self) -> V3 {
        0.5 * (self.min + self.max)
    }
    /// Half the surface area (enough for SAH ratios).
    #[inline]
    pub fn half_area(&self) -> f64 {
        if self.is_empty() {
            return 0.0;
        }
        let e = self.max - self.min;
        e.x * e.y + e.y * e.z + e.z * e.x
    }
    pub fn corners(&self) -> [V3; 8] {
        std::array::from_fn(|i| {
            V3::new(
                if i & 1 == 0 { self.min.x } else { self.max.x },
                if i & 2 == 0 { self.min.y } else { self.max.y },
                if i & 4 == 0 { self.min.z } else { self.max.z },
            )
        })
    }
    /// Slab test: the entry parameter when the box overlaps `(0, tmax)`.
    #[inline(always)]
    pub fn hit(&self, o: V3, inv_d: V3, tmax: f64) -> Option<f64> {
        let t0 = (self.min - o) * inv_d;
        let t1 = (self.max - o) * inv_d;
        let tn = t0.min(t1);
        let tf = t0.max(t1);
        let enter = tn.x.max(tn.y).max(tn.z).max(0.0);
        let exit = tf.x.min(tf.y).min(tf.z).min(tmax);
        (enter <= exit).then_some(enter)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_orthonormal() {
        for n in [
            V3::Z,
            -V3::Z,
            V3::X,
            V3::new(0.3, -0.5, 0.8).normalize(),
            V3::new(0.0, 0.0, -1.0 + 1e-12).normalize(),
        ] {
            let (t, b) = basis(n);
            assert!((t.length() - 1.0).abs() < 1e-12 && (b.length() - 1.0).abs() < 1e-12);
            assert!(t.dot(n).abs() < 1e-12 && b.dot(n).abs() < 1e-12 && t.dot(b).abs() < 1e-12);
        }
    }

    #[test]
    fn box_slab_test() {
        let b = Aabb {
            min: V3::splat(-1.0),
            max: V3::splat(1.0),
        };
        let d = V3::new(1.0, 0.0, 0.0);
        assert_eq!(b.hit(V3::new(-3.0, 0.0, 0.0), d.recip(), 10.0), Some(2.0));
        assert_eq!(b.hit(V3::new(-3.0, 0.0, 0.0), d.recip(), 1.0), None);
        assert_eq!(b.hit(V3::new(-3.0, 2.0, 0.0), d.recip(), 10.0), None);
        assert!(Aabb::EMPTY.is_empty());
    }
}
