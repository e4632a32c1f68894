//! Targets drawn with tiny-skia: vector shapes, polygons and text (glyph outlines from
//! ttf-parser), rendered anti-aliased into a [`LumaImage`].

use std::str::FromStr;

use tiny_skia::{Color, FillRule, Paint, Path, PathBuilder, Pixmap, Rect, Transform};

use crate::{LumaImage, TargetError};

/// DejaVu Sans Bold (Bitstream Vera license, see `fonts/LICENSE-DejaVu.txt`), the font
/// [`Canvas::text`] uses.
pub static DEJAVU_SANS_BOLD: &[u8] = include_bytes!("../fonts/DejaVuSans-Bold.ttf");

/// The largest canvas side [`Canvas`] draws on.
pub const MAX_CANVAS_SIDE: usize = 16384;

/// The built-in vector shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// The classic parametric heart `(16 sin³t, 13 cos t − 5 cos 2t − 2 cos 3t − cos 4t)`.
    Heart,
    /// A regular five-pointed star (inner radius 0.382 of the outer: a pentagram's outline).
    Star,
    /// An annulus with inner radius 0.6 of the outer.
    Ring,
    /// A filled disk.
    Disk,
    /// A filled square.
    Square,
}

impl Shape {
    /// Every shape, in the order of their names in [`TargetError::UnknownShape`].
    pub const ALL: [Shape; 5] = [
        Shape::Heart,
        Shape::Star,
        Shape::Ring,
        Shape::Disk,
        Shape::Square,
    ];

    /// The lower-case name [`Shape::from_str`] accepts.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Heart => "heart",
            Shape::Star => "star",
            Shape::Ring => "ring",
            Shape::Disk => "disk",
            Shape::Square => "square",
        }
    }

    /// The outline in y-up shape coordinates (roughly [−1, 1]²) and its fill rule.
    fn path(self) -> Option<(Path, FillRule)> {
        let mut pb = PathBuilder::new();
        match self {
            Shape::Heart => {
                let n = 512;
                for k in 0..n {
                    let t = std::f64::consts::TAU * k as f64 / n as f64;
                    let x = 16.0 * t.sin().powi(3) / 17.0;
                    let y = (13.0 * t.cos()
                        - 5.0 * (2.0 * t).cos()
                        - 2.0 * (3.0 * t).cos()
                        - (4.0 * t).cos())
                        / 17.0;
                    if k == 0 {
                        pb.move_to(x as f32, y as f32);
                    } else {
                        pb.line_to(x as f32, y as f32);
                    }
                }
                pb.close();
            }
            Shape::Star => {
                // Inner radius of a regular pentagram's outline: sin 18° / sin 54°.
                let inner = (18f64.to_radians().sin() / 54f64.to_radians().sin()) as f32;
                for k in 0..10 {
                    let a = std::f32::consts::FRAC_PI_2 + k as f32 * std::f32::consts::PI / 5.0;
                    let r = if k % 2 == 0 { 1.0 } else { inner };
                    if k == 0 {
                        pb.move_to(r * a.cos(), r * a.sin());
                    } else {
                        pb.line_to(r * a.cos(), r * a.sin());
                    }
                }
                pb.close();
            }
            Shape::Ring => {
                pb.push_circle(0.0, 0.0, 1.0);
                pb.push_circle(0.0, 0.0, 0.6);
                return Some((pb.finish()?, FillRule::EvenOdd));
            }
            Shape::Disk => pb.push_circle(0.0, 0.0, 1.0),
            Shape::Square => pb.push_rect(Rect::from_ltrb(-1.0, -1.0, 1.0, 1.0)?),
        }
        Some((pb.finish()?, FillRule::Winding))
    }
}

impl FromStr for Shape {
    type Err = TargetError;

    /// Parses a shape name, ignoring case and surrounding whitespace.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let name = s.trim().to_ascii_lowercase();
        Shape::ALL
            .into_iter()
            .find(|shape| shape.name() == name)
            .ok_or_else(|| TargetError::UnknownShape {
                name: s.to_string(),
            })
    }
}

impl std::fmt::Display for Shape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A canvas to draw one target on: the drawing is scaled uniformly and centered so that its
/// ink bounding box fits inside the canvas less a margin, then rotated about the canvas
/// center and offset.
///
/// Defaults: margin 0.1 (of the shorter side, on every side), rotation 0, offset (0, 0).
/// Pixels hold anti-aliased coverage in [0, 1], which is linear light (white on black).
///
/// ```
/// use caustic_target::{Canvas, Shape};
/// let heart = Canvas::new(64, 48).shape(Shape::Heart).unwrap();
/// assert_eq!((heart.width(), heart.height()), (64, 48));
/// assert_eq!(heart.get(0, 0), Some(0.0)); // the margin stays black
/// assert_eq!(heart.get(32, 24), Some(1.0)); // the center is inside the heart
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Canvas {
    width: usize,
    height: usize,
    margin: f64,
    rotation: f64,
    offset: [f64; 2],
}

impl Canvas {
    /// A `width × height` canvas with the default margin, no rotation and no offset.
    pub fn new(width: usize, height: usize) -> Self {
        Self {
            width,
            height,
            margin: 0.1,
            rotation: 0.0,
            offset: [0.0, 0.0],
        }
    }

    /// Empty border on every side, as a fraction of the shorter canvas side, in [0, 0.5)
    /// (default 0.1).
    pub fn margin(mut self, margin: f64) -> Self {
        self.margin = margin;
        self
    }

    /// Counter-clockwise rotation (as seen on screen) about the canvas center, in radians,
    /// applied after fitting, so a rotated drawing keeps its size (default 0).
    pub fn rotation(mut self, radians: f64) -> Self {
        self.rotation = radians;
        self
    }

    /// Translation in pixels (x right, y down) applied last (default (0, 0)); handy for
    /// animated targets.
    pub fn offset(mut self, offset: [f64; 2]) -> Self {
        self.offset = offset;
        self
    }

    /// Draws a built-in shape.
    pub fn shape(&self, shape: Shape) -> Result<LumaImage, TargetError> {
        let (path, rule) = shape
            .path()
            .ok_or_else(|| TargetError::BadPolygon(format!("shape {shape} has no outline")))?;
        self.render(&path, rule)
    }

    /// Draws a closed polygon given in y-up coordinates of any scale (filled with the nonzero
    /// winding rule).
    pub fn polygon(&self, vertices: &[[f64; 2]]) -> Result<LumaImage, TargetError> {
        if vertices.len() < 3 {
            return Err(TargetError::BadPolygon(format!(
                "{} vertices: at least 3 are needed",
                vertices.len()
            )));
        }
        if let Some((i, p)) = vertices
            .iter()
            .enumerate()
            .find(|(_, p)| !(p[0] as f32).is_finite() || !(p[1] as f32).is_finite())
        {
            return Err(TargetError::BadPolygon(format!(
                "vertex {i} = ({}, {}) is not finite in f32",
                p[0], p[1]
            )));
        }
        let mut pb = PathBuilder::new();
        pb.move_to(vertices[0][0] as f32, vertices[0][1] as f32);
        for p in &vertices[1..] {
            pb.line_to(p[0] as f32, p[1] as f32);
        }
        pb.close();
        let path = pb
            .finish()
            .ok_or_else(|| TargetError::BadPolygon("the outline is empty".into()))?;
        self.render(&path, FillRule::Winding)
    }

    /// Draws text in DejaVu Sans Bold ([`DEJAVU_SANS_BOLD`]); see [`Canvas::text_with_font`].
    ///
    /// ```
    /// use caustic_target::Canvas;
    /// let s = Canvas::new(64, 64).text("S").unwrap();
    /// assert!(s.sum() > 100.0);
    /// ```
    pub fn text(&self, text: &str) -> Result<LumaImage, TargetError> {
        self.text_with_font(DEJAVU_SANS_BOLD, text)
    }

    /// Draws text with the given TrueType/OpenType font: glyph outlines as paths, lines
    /// split at `\n` and each centered horizontally, advance widths without kerning, the
    /// whole text's ink box centered and scaled to fit. Every character must have a glyph.
    /// Text too long for the canvas, so small once fitted that it covers no pixel, is
    /// [`TargetError::TextTooSmall`].
    pub fn text_with_font(&self, font: &[u8], text: &str) -> Result<LumaImage, TargetError> {
        if text.trim().is_empty() {
            return Err(TargetError::EmptyText);
        }
        let face =
            ttf_parser::Face::parse(font, 0).map_err(|e| TargetError::Font(e.to_string()))?;
        let line_height =
            f32::from(face.ascender()) - f32::from(face.descender()) + f32::from(face.line_gap());
        let mut pb = PathBuilder::new();
        for (k, line) in text.split('\n').enumerate() {
            let line = line.strip_suffix('\r').unwrap_or(line);
            let glyphs = line
                .chars()
                .map(|ch| face.glyph_index(ch).ok_or(TargetError::MissingGlyph { ch }))
                .collect::<Result<Vec<_>, _>>()?;
            let advance =
                |g: ttf_parser::GlyphId| f32::from(face.glyph_hor_advance(g).unwrap_or(0));
            let width: f32 = glyphs.iter().map(|&g| advance(g)).sum();
            let mut pen = Outline {
                pb: &mut pb,
                dx: -width / 2.0,
                dy: -(k as f32) * line_height,
            };
            for &g in &glyphs {
                face.outline_glyph(g, &mut pen);
                pen.dx += advance(g);
            }
        }
        let path = pb.finish().ok_or(TargetError::EmptyText)?;
        // scaled down to fit, a long text can leave every pixel black: say why
        self.render(&path, FillRule::Winding).map_err(|e| match e {
            TargetError::AllZero { .. } => TargetError::TextTooSmall {
                chars: text.chars().count(),
                lines: text.split('\n').count(),
                width: self.width,
                height: self.height,
            },
            other => other,
        })
    }

    fn check(&self) -> Result<(), TargetError> {
        let ok = |s: usize| (1..=MAX_CANVAS_SIDE).contains(&s);
        if !ok(self.width) || !ok(self.height) {
            return Err(TargetError::BadCanvas {
                width: self.width,
                height: self.height,
                max: MAX_CANVAS_SIDE,
            });
        }
        if !(0.0..0.5).contains(&self.margin) {
            return Err(TargetError::BadParameter {
                name: "margin",
                value: self.margin,
                expected: "a fraction of the shorter side in [0, 0.5)",
            });
        }
        if !self.rotation.is_finite() {
            return Err(TargetError::BadParameter {
                name: "rotation",
                value: self.rotation,
                expected: "a finite angle in radians",
            });
        }
        for (name, v) in [("offset x", self.offset[0]), ("offset y", self.offset[1])] {
            if !v.is_finite() {
                return Err(TargetError::BadParameter {
                    name,
                    value: v,
                    expected: "a finite offset in pixels",
                });
            }
        }
        Ok(())
    }

    /// The map from y-up drawing coordinates with ink box `bounds` to pixels.
    fn fit(&self, bounds: Rect) -> Transform {
        let (w, h) = (self.width as f64, self.height as f64);
        let m = self.margin * w.min(h);
        let (bw, bh) = (
            f64::from(bounds.width()).max(1e-12),
            f64::from(bounds.height()).max(1e-12),
        );
        let s = ((w - 2.0 * m) / bw).min((h - 2.0 * m) / bh);
        let b = [
            f64::from(bounds.left() + bounds.right()) / 2.0,
            f64::from(bounds.top() + bounds.bottom()) / 2.0,
        ];
        let (sin, cos) = self.rotation.sin_cos();
        // M = R · diag(s, −s): flip y up → down, then rotate counter-clockwise on screen.
        let m00 = cos * s;
        let m01 = sin * -s;
        let m10 = -sin * s;
        let m11 = cos * -s;
        let tx = w / 2.0 + self.offset[0] - (m00 * b[0] + m01 * b[1]);
        let ty = h / 2.0 + self.offset[1] - (m10 * b[0] + m11 * b[1]);
        Transform::from_row(
            m00 as f32, m10 as f32, m01 as f32, m11 as f32, tx as f32, ty as f32,
        )
    }

    fn render(&self, path: &Path, rule: FillRule) -> Result<LumaImage, TargetError> {
        self.check()?;
        let bad_canvas = || TargetError::BadCanvas {
            width: self.width,
            height: self.height,
            max: MAX_CANVAS_SIDE,
        };
        let bounds = path.compute_tight_bounds().unwrap_or(path.bounds());
        let mut pixmap =
            Pixmap::new(self.width as u32, self.height as u32).ok_or_else(bad_canvas)?;
        pixmap.fill(Color::BLACK);
        let mut paint = Paint::default();
        paint.set_color(Color::WHITE);
        paint.anti_alias = true;
        pixmap.fill_path(path, &paint, rule, self.fit(bounds), None);
        let data = pixmap
            .pixels()
            .iter()
            .map(|p| f64::from(p.red()) / 255.0)
            .collect();
        LumaImage::new(self.width, self.height, data)
    }
}

/// Feeds ttf-parser's outline callbacks into a tiny-skia path, shifted by the pen position.
struct Outline<'a> {
    pb: &'a mut PathBuilder,
    dx: f32,
    dy: f32,
}

impl ttf_parser::OutlineBuilder for Outline<'_> {
    fn move_to(&mut self, x: f32, y: f32) {
        self.pb.move_to(x + self.dx, y + self.dy);
    }

    fn line_to(&mut self, x: f32, y: f32) {
        self.pb.line_to(x + self.dx, y + self.dy);
    }

    fn quad_to(&mut self, x1: f32, y1: f32, x: f32, y: f32) {
        self.pb
            .quad_to(x1 + self.dx, y1 + self.dy, x + self.dx, y + self.dy);
    }

    fn curve_to(&mut self, x1: f32, y1: f32, x2: f32, y2: f32, x: f32, y: f32) {
        self.pb.cubic_to(
            x1 + self.dx,
            y1 + self.dy,
            x2 + self.dx,
            y2 + self.dy,
            x + self.dx,
            y + self.dy,
        );
    }

    fn close(&mut self) {
        self.pb.close();
    }
}
