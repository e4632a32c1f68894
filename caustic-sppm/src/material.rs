//! Materials: diffuse, perfect mirror, conductor (complex IOR, exact Fresnel), dielectric.

use crate::error::FieldError;

/// How a surface scatters light.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Material {
    /// Lambertian reflection, BRDF `albedo / π`. Photons end here (the `D` of `L S⁺ D`).
    Diffuse {
        /// Reflectance per RGB channel, each in [0, 1].
        albedo: [f64; 3],
    },
    /// A perfect mirror with constant reflectance.
    Mirror {
        /// Reflectance per RGB channel, each in [0, 1].
        reflectance: [f64; 3],
    },
    /// A smooth metal: complex index of refraction `eta + i·k` per RGB channel, reflectance
    /// from the exact unpolarized conductor Fresnel equations ([`fresnel_conductor`]).
    Conductor {
        /// Real part of the IOR per channel, in [[`MIN_CONDUCTOR_ETA`],
        /// [`MAX_CONDUCTOR_IOR`]].
        eta: [f64; 3],
        /// Extinction coefficient per channel, in [0, [`MAX_CONDUCTOR_IOR`]].
        k: [f64; 3],
    },
    /// Smooth glass: reflection or refraction chosen stochastically with the Fresnel
    /// probability, and Beer–Lambert absorption inside: transmittance `exp(−absorption·d)`
    /// over a path of length `d` in the medium.
    Dielectric {
        /// Index of refraction (> 0; the outside is vacuum, IOR 1).
        ior: f64,
        /// Absorption coefficient per unit length per RGB channel (≥ 0).
        absorption: [f64; 3],
    },
}

/// Largest accepted `eta` or `k` of a [`Material::Conductor`]. Real metals have both below
/// about 100 at visible wavelengths; far beyond 10⁶ the Fresnel terms (fourth powers of the
/// IOR) overflow, and a conductor with `k = 10⁸⁰` rendered NaN pixels.
pub const MAX_CONDUCTOR_IOR: f64 = 1e6;

/// Smallest accepted `eta` of a [`Material::Conductor`] (the real parts of metals lie above
/// 0.01): below it `eta²` underflows and the Fresnel term at normal incidence is 0/0.
pub const MIN_CONDUCTOR_ETA: f64 = 1e-6;

/// Copper's complex IOR at the RGB primaries (≈ 650, 550, 450 nm; pbrt's `Cu` data).
pub const COPPER: ([f64; 3], [f64; 3]) =
    ([0.200438, 0.924033, 1.10221], [3.91295, 2.45285, 2.14219]);
/// Gold's complex IOR at the RGB primaries (pbrt's `Au` data).
pub const GOLD: ([f64; 3], [f64; 3]) = ([0.143119, 0.374957, 1.44248], [3.98316, 2.38572, 1.60322]);
/// Silver's complex IOR at the RGB primaries (pbrt's `Ag` data).
pub const SILVER: ([f64; 3], [f64; 3]) =
    ([0.155265, 0.116723, 0.138342], [4.82835, 3.12225, 2.14696]);
/// Aluminium's complex IOR at the RGB primaries (pbrt's `Al` data).
pub const ALUMINIUM: ([f64; 3], [f64; 3]) =
    ([1.65746, 0.880369, 0.521229], [9.22387, 6.26952, 4.837]);

impl Material {
    /// Copper ([`COPPER`]).
    pub fn copper() -> Material {
        Material::Conductor {
            eta: COPPER.0,
            k: COPPER.1,
        }
    }
    /// Gold ([`GOLD`]).
    pub fn gold() -> Material {
        Material::Conductor {
            eta: GOLD.0,
            k: GOLD.1,
        }
    }
    /// Clear glass of the given IOR.
    pub fn glass(ior: f64) -> Material {
        Material::Dielectric {
            ior,
            absorption: [0.0; 3],
        }
    }
    /// A grey diffuse surface.
    pub fn diffuse(albedo: f64) -> Material {
        Material::Diffuse {
            albedo: [albedo; 3],
        }
    }
    /// Mirrors, conductors and dielectrics: the `S` of `L S⁺ D`.
    pub fn is_specular(&self) -> bool {
        !matches!(self, Material::Diffuse { .. })
    }
    /// The kind's name as in the scene format.
    pub fn kind(&self) -> &'static str {
        match self {
            Material::Diffuse { .. } => "diffuse",
            Material::Mirror { .. } => "mirror",
            Material::Conductor { .. } => "conductor",
            Material::Dielectric { .. } => "dielectric",
        }
    }

    /// Checks the fields.
    pub fn validate(&self) -> Result<(), FieldError> {
        fn unit(name: &'static str, c: &[f64; 3]) -> Result<(), FieldError> {
            if c.iter().all(|v| v.is_finite() && (0.0..=1.0).contains(v)) {
                Ok(())
            } else {
                Err(FieldError::new(name, "must be in [0, 1] per channel"))
            }
        }
        match self {
            Material::Diffuse { albedo } => unit("albedo", albedo),
            Material::Mirror { reflectance } => unit("reflectance", reflectance),
            Material::Conductor { eta, k } => {
                if !eta.iter().all(|v| v.is_finite() && *v > 0.0) {
                    return Err(FieldError::new("eta", "must be > 0 per channel"));
                }
                if !k.iter().all(|v| v.is_finite() && *v >= 0.0) {
                    return Err(FieldError::new("k", "must be >= 0 per channel"));
                }
                if eta.iter().any(|v| *v < MIN_CONDUCTOR_ETA) {
                    return Err(FieldError::new(
                        "eta",
                        format!("must be at least {MIN_CONDUCTOR_ETA:e} per channel"),
                    ));
                }
                for (name, c) in [("eta", eta), ("k", k)] {
                    if c.iter().any(|v| *v > MAX_CONDUCTOR_IOR) {
                        return Err(FieldError::new(
                            name,
                            format!(
                                "must be at most {MAX_CONDUCTOR_IOR:e} per channel \
                                 (real metals lie below about 100)"
                            ),
                        ));
                    }
                }
                Ok(())
            }
            Material::Dielectric { ior, absorption } => {
                if !(ior.is_finite() && *ior > 0.0) {
                    return Err(FieldError::new("ior", "must be > 0"));
                }
                if !absorption.iter().all(|v| v.is_finite() && *v >= 0.0) {
                    return Err(FieldError::new("absorption", "must be >= 0 per channel"));
                }
                Ok(())
            }
        }
    }
}

/// Unpolarized Fresnel reflectance of a smooth dielectric interface for light arriving from
/// the side of index `eta_i` onto index `eta_t` at `cos_i = cos θᵢ ∈ [0, 1]`; 1 under total
/// internal reflection.
pub fn fresnel_dielectric(cos_i: f64, eta_i: f64, eta_t: f64) -> f64 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t = eta_i / eta_t * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
    let rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    let rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// Exact unpolarized Fresnel reflectance of a conductor with complex IOR `eta + i·k`
/// (relative to the outside medium) at `cos_i = cos θᵢ` (the closed form of pbrt-v3's
/// `FrConductor`, checked in the tests against complex arithmetic). Finite and in [0, 1]
/// for `eta` and `k` in the range [`Material::validate`] accepts; far outside it (e.g.
/// `k = 10⁸⁰`) the squares overflow and it is NaN.
pub fn fresnel_conductor(cos_i: f64, eta: f64, k: f64) -> f64 {
    let c = cos_i.clamp(0.0, 1.0);
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let (e2, k2) = (eta * eta, k * k);
    let t0 = e2 - k2 - s2;
    let a2b2 = (t0 * t0 + 4.0 * e2 * k2).sqrt();
    let t1 = a2b2 + c2;
    let a = (0.5 * (a2b2 + t0)).max(0.0).sqrt();
    let t2 = 2.0 * c * a;
    if t1 + t2 <= 0.0 {
        // eta = 1, k = 0 at grazing incidence: 0/0; the limit of every other IOR there is 1
        return 1.0;
    }
    let rs = (t1 - t2) / (t1 + t2);
    let t3 = c2 * a2b2 + s2 * s2;
    let t4 = t2 * s2;
    let rp = rs * (t3 - t4) / (t3 + t4);
    0.5 * (rp + rs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy)]
    struct C(f64, f64);
    impl C {
        fn mul(self, o: C) -> C {
            C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
        }
        fn add(self, o: C) -> C {
            C(self.0 + o.0, self.1 + o.1)
        }
        fn sub(self, o: C) -> C {
            C(self.0 - o.0, self.1 - o.1)
        }
        fn div(self, o: C) -> C {
            let d = o.0 * o.0 + o.1 * o.1;
            C(
                (self.0 * o.0 + self.1 * o.1) / d,
                (self.1 * o.0 - self.0 * o.1) / d,
            )
        }
        fn norm2(self) -> f64 {
            self.0 * self.0 + self.1 * self.1
        }
        fn sqrt(self) -> C {
            let r = self.norm2().sqrt();
            let re = (0.5 * (r + self.0)).max(0.0).sqrt();
            let im = (0.5 * (r - self.0)).max(0.0).sqrt().copysign(self.1);
            C(re, im)
        }
    }

    /// Oracle: the Fresnel equations evaluated with complex arithmetic,
    /// r_s = (cos i − n cos t)/(cos i + n cos t), r_p = (n cos i − cos t)/(n cos i + cos t),
    /// n cos t = sqrt(n² − sin² i).
    fn complex_fresnel(cos_i: f64, eta: f64, k: f64) -> f64 {
        let n = C(eta, k);
        let n2 = n.mul(n);
        let s2 = 1.0 - cos_i * cos_i;
        let nct = n2.sub(C(s2, 0.0)).sqrt(); // n cos t
        let ci = C(cos_i, 0.0);
        let rs = ci.sub(nct).div(ci.add(nct));
        // r_p = (n² cos i − n cos t)/(n² cos i + n cos t)
        let n2ci = n2.mul(ci);
        let rp = n2ci.sub(nct).div(n2ci.add(nct));
        0.5 * (rs.norm2() + rp.norm2())
    }

    #[test]
    fn conductor_fresnel_matches_complex_arithmetic() {
        for (eta, k) in [COPPER, GOLD, SILVER, ALUMINIUM] {
            for ch in 0..3 {
                for i in 0..=50 {
                    let c = i as f64 / 50.0;
                    let (a, b) = (
                        fresnel_conductor(c, eta[ch], k[ch]),
                        complex_fresnel(c, eta[ch], k[ch]),
                    );
                    assert!((a - b).abs() < 1e-10, "cos {c}: {a} vs {b}");
                }
            }
        }
        // normal incidence: ((n−1)² + k²)/((n+1)² + k²)
        let (n, k) = (COPPER.0[0], COPPER.1[0]);
        let r0 = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
        assert!((fresnel_conductor(1.0, n, k) - r0).abs() < 1e-12);
        // grazing: total reflection
        assert!((fresnel_conductor(0.0, n, k) - 1.0).abs() < 1e-12);
        // copper is red: it reflects red more than blue at normal incidence
        assert!(
            fresnel_conductor(1.0, COPPER.0[0], COPPER.1[0])
                > fresnel_conductor(1.0, COPPER.0[2], COPPER.1[2]) + 0.2
        );
    }

    #[test]
    fn dielectric_fresnel_limits() {
        // k = 0 conductor formula is the dielectric one
        for i in 0..=20 {
            let c = i as f64 / 20.0;
            assert!(
                (fresnel_dielectric(c, 1.0, 1.5) - fresnel_conductor(c, 1.5, 0.0)).abs() < 1e-12
            );
        }
        assert!((fresnel_dielectric(1.0, 1.0, 1.5) - 0.04).abs() < 1e-12);
        // total internal reflection beyond the critical angle
        let crit = (1.0f64 / 1.5).asin();
        assert_eq!(fresnel_dielectric((crit + 0.01).cos(), 1.5, 1.0), 1.0);
        assert!(fresnel_dielectric((crit - 0.01).cos(), 1.5, 1.0) < 1.0);
    }

    #[test]
    fn invalid_fields_are_named() {
        let cases = [
            (
                Material::Diffuse {
                    albedo: [1.2, 0.0, 0.0],
                },
                "albedo",
            ),
            (
                Material::Mirror {
                    reflectance: [-0.1, 0.0, 0.0],
                },
                "reflectance",
            ),
            (
                Material::Conductor {
                    eta: [0.0, 1.0, 1.0],
                    k: [1.0; 3],
                },
                "eta",
            ),
            (
                Material::Conductor {
                    eta: [1.0; 3],
                    k: [-1.0, 1.0, 1.0],
                },
                "k",
            ),
            (
                Material::Dielectric {
                    ior: 0.0,
                    absorption: [0.0; 3],
                },
                "ior",
            ),
            (
                Material::Dielectric {
                    ior: 1.5,
                    absorption: [f64::NAN, 0.0, 0.0],
                },
                "absorption",
            ),
        ];
        for (m, f) in cases {
            assert_eq!(m.validate().unwrap_err().field, f);
        }
        assert!(Material::copper().validate().is_ok() && Material::gold().is_specular());
    }

    /// A conductor's `eta` and `k` are bounded: `k = 10⁸⁰` overflowed `t0²` in the Fresnel
    /// term and rendered NaN pixels. Inside the accepted range the term is finite and in
    /// [0, 1] at every angle, even at the range's corners.
    #[test]
    fn conductor_ior_is_bounded_and_fresnel_finite_inside() {
        let cond = |eta: f64, k: f64| Material::Conductor {
            eta: [1.0, eta, 1.0],
            k: [0.5, 0.5, k],
        };
        for (m, field, msg) in [
            (cond(1.0, 1e80), "k", "must be at most 1e6 per channel"),
            (cond(1e80, 0.5), "eta", "must be at most 1e6 per channel"),
            (
                cond(1e-300, 0.5),
                "eta",
                "must be at least 1e-6 per channel",
            ),
        ] {
            let e = m.validate().unwrap_err();
            assert_eq!(e.field, field);
            assert!(e.message.starts_with(msg), "{e}");
        }
        assert!(
            cond(MAX_CONDUCTOR_IOR, MAX_CONDUCTOR_IOR)
                .validate()
                .is_ok()
        );
        assert!(cond(MIN_CONDUCTOR_ETA, 0.0).validate().is_ok());
        // an IOR matching the outside was 0/0 at grazing incidence, which the renderer
        // reaches when the shading normal faces away from the ray
        assert_eq!(fresnel_conductor(0.0, 1.0, 0.0), 1.0);
        assert_eq!(fresnel_conductor(0.5, 1.0, 0.0), 0.0);
        for eta in [MIN_CONDUCTOR_ETA, 1e-3, 1.0, 1e3, MAX_CONDUCTOR_IOR] {
            for k in [0.0, MIN_CONDUCTOR_ETA, 1e-3, 1.0, 1e3, MAX_CONDUCTOR_IOR] {
                for i in 0..=64 {
                    let c = i as f64 / 64.0;
                    let r = fresnel_conductor(c, eta, k);
                    assert!((0.0..=1.0).contains(&r), "eta {eta} k {k} cos {c}: {r}");
                }
            }
        }
    }
}
