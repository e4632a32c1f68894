//! # caustic-blend
//!
//! The blending pipeline of Günther et al., "Stylized Caustics: Progressive Rendering of
//! Animated Caustics" (CGF 2016), **§5.2–5.3** (subsets, assignment, spline fitted once,
//! refinement every iteration, paths and flux, Eq. 1–4), the alignment of **§4**, the
//! comparisons of **§8.1–8.4** (LAP, EMD and Sinkhorn baselines; the refinement
//! alternatives; β, w and n), and the structure metrics and 2D frames used to judge them.
//!
//! | step | items |
//! |---|---|
//! | photons (positions, flux, colour, source ids) | [`Photons`], [`luminance`] |
//! | targets: images, point sets, key frames | [`Target`], [`KeyFrame`] |
//! | parameters (β, n, w, methods, seed, …) | [`BlendParams`], [`AssignMethod`], [`SubsetOptimizer`], [`RefineMethod`] |
//! | build once: align, subsets, assign, fit y | [`Blend::new`], [`BuildInfo`] |
//! | every iteration: sample B, I = y(A), refine h | [`Blend::iteration`], [`Iteration`], [`IterationInfo`] |
//! | paths and flux at any t | [`Iteration::at`], [`Frame`], [`Path`], [`Link`] |
//! | several caustics | [`MultiBlend`], [`MultiIteration`] |
//! | 3D photons: project, blend, back-project (Eq. 3) | [`SceneBlend`], [`SceneIteration`], [`SceneFrame`], [`Move`] |
//! | the renderer's photon editor (feature `sppm`) | `BlendEditor` (a `caustic_sppm::PhotonEditor` over [`SceneBlend`]) |
//! | structure metrics | [`Structure`], [`FrameMetrics`], [`metrics`] |
//! | 2D frames, PNG, GIF, `.npy` | [`Splatter`], [`Raster`], [`Tonemap`], [`Animator`], [`Sequence`] |
//! | caustic-like sources | [`sources`] |
//!
//! Points are `[f64; 2]` in the caller's plane coordinates (the *source frame*); the blend
//! normalizes internally so that β means the same on every data set, and returns positions
//! in the source frame. Every random choice is seeded ([`BlendParams::seed`]); the same seed
//! gives the same bits on any number of rayon threads. Bad input is a [`BlendError`].
//!
//! **Flux** (paper Eq. 4): `φ(t) = (1 − t) φ_A + t φ_B`, where φ_B of a target sample is the
//! iteration's total photon flux Φ divided evenly over the m samples (or in proportion to the
//! weights of a weighted point target), so Σ φ(t) = Φ at every t. **Colour**: photons keep
//! their chromaticity while their luminance blends toward the target's ([`Frame::rgb`]).
//!
//! ```
//! use caustic_blend::{Blend, BlendParams, Photons, Target, metrics::Structure, sources};
//! use caustic_target::Canvas;
//! // a C-shaped caustic blended into the letter S
//! let c = sources::c_caustic(3000, 1);
//! let s = Target::luma(&Canvas::new(128, 128).text("S").unwrap());
//! let blend = Blend::new(&c, s, BlendParams::new().subset(100)).unwrap();
//! let it = blend.iteration(&c, 0).unwrap();
//! // t = 0 is the caustic, bit for bit; t = 1 is the target samples, exactly
//! assert_eq!(it.at(0.0).unwrap().positions, c.positions());
//! let end = it.at(1.0).unwrap();
//! let b = it.target_points();
//! assert!(it.perm().unwrap().iter().enumerate().all(|(i, &j)| end.positions[i] == b[j]));
//! // every frame keeps the photon count and the total flux
//! let mid = it.at(0.5).unwrap();
//! assert_eq!(mid.len(), c.len());
//! assert!((mid.total_flux() - c.total_flux()).abs() < 1e-12);
//! // structure metrics of the halfway frame: far more neighbourhoods kept than by a random
//! // map (8/m ≈ 0.003), and most Delaunay edges intact
//! let m = it.metrics(&mid).unwrap();
//! assert!(m.knn_preservation > 0.1 && m.tearing < 0.5 && m.mean_path_length > 0.0);
//! # let _ = Structure::new(c.positions()).unwrap();
//! ```

mod baseline;
mod blend;
#[cfg(feature = "sppm")]
mod editor;
mod error;
mod method;
pub mod metrics;
mod multi;
mod params;
mod path;
mod photons;
mod render;
mod scene;
mod seed;
mod sequence;
pub mod sources;
mod target;

pub use blend::{Blend, BuildInfo, Frame, FrameMetrics, Iteration, IterationInfo, Link};
#[cfg(feature = "sppm")]
pub use editor::{BlendEditor, MIN_PHOTONS};
pub use error::{BlendError, MAX_COORDINATE, MIN_EXTENT, What};
pub use method::{AssignMethod, RefineMethod, SubsetOptimizer};
pub use metrics::Structure;
pub use multi::{MultiBlend, MultiIteration};
pub use params::{
    BlendParams, DEFAULT_BASELINE_CHUNK, DEFAULT_PLAN_PRUNE, DEFAULT_SINKHORN_REG,
    DEFAULT_SMOOTHING, DEFAULT_SUBSET, DEFAULT_W, MIN_SUBSET,
};
pub use path::{COINCIDENT, Path, linear};
pub use photons::{Photons, luminance};
pub use render::{Kernel, MAX_RASTER_SIDE, Raster, Splatter, Tonemap, save_gif, save_png};
pub use scene::{Move, SceneBlend, SceneFrame, SceneIteration};
pub use sequence::{Animator, Sequence, npy_bytes, uniform_times, write_npy};
pub use target::{KeyFrame, Target};

/// A point of the plane.
pub type Point = [f64; 2];
