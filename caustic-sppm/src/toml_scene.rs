//! The TOML scene format (documented in the crate docs): parsed with span information so
//! every error names the file, the line and the field.

use crate::check;
use crate::error::{FieldError, SppmError};
use crate::light::{Beam, Camera, Light};
use crate::material::{ALUMINIUM, COPPER, GOLD, Material, SILVER};
use crate::math::{V3, v3};
use crate::mesh::TriangleMesh;
use crate::render::RenderOptions;
use crate::scene::{Object, Scene};
use crate::shape::Shape;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

struct Ctx<'a> {
    file: &'a Path,
    src: &'a str,
    base: &'a Path,
}

impl Ctx<'_> {
    fn line(&self, span: &Range<usize>) -> usize {
        let end = span.start.min(self.src.len());
        self.src.as_bytes()[..end]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }
    fn err(&self, span: &Range<usize>, context: &str, message: impl Into<String>) -> SppmError {
        SppmError::Scene {
            file: self.file.to_path_buf(),
            line: self.line(span),
            context: context.to_string(),
            message: message.into(),
        }
    }
}

/// One TOML table being read: remembers which keys were used, to reject unknown ones.
struct Fields<'t, 'i, 'c> {
    ctx: &'c Ctx<'c>,
    tbl: &'t DeTable<'i>,
    span: Range<usize>,
    context: String,
    used: Vec<&'static str>,
}

type R<T> = Result<T, SppmError>;

impl<'t, 'i, 'c> Fields<'t, 'i, 'c> {
    fn new(ctx: &'c Ctx<'c>, v: &'t Spanned<DeValue<'i>>, context: String) -> R<Self> {
        match v.get_ref() {
            DeValue::Table(tbl) => Ok(Fields {
                ctx,
                tbl,
                span: v.span(),
                context,
                used: Vec::new(),
            }),
            other => Err(ctx.err(
                &v.span(),
                &context,
                format!("must be a table, not {}", other.type_str()),
            )),
        }
    }
    fn entry(&mut self, key: &'static str) -> Option<(&'t Spanned<DeValue<'i>>, Range<usize>)> {
        self.used.push(key);
        self.tbl
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == key)
            .map(|(k, v)| (v, k.span()))
    }
    /// The line span of a key (or of the table when the key is absent).
    fn key_span(&self, key: &str) -> Range<usize> {
        self.tbl
            .iter()
            .find(|(k, _)| k.get_ref().as_ref() == key)
            .map_or(self.span.clone(), |(k, _)| k.span())
    }
    fn fail(&self, span: &Range<usize>, message: impl Into<String>) -> SppmError {
        self.ctx.err(span, &self.context, message)
    }
    fn field_error(&self, e: FieldError) -> SppmError {
        self.fail(
            &self.key_span(e.field),
            format!("{} {}", e.field, e.message),
        )
    }
    fn missing(&self, key: &str) -> SppmError {
        self.fail(&self.span, format!("missing field {key}"))
    }

    fn num(&self, key: &str, v: &Spanned<DeValue<'_>>) -> R<f64> {
        number(v.get_ref()).ok_or_else(|| match v.get_ref() {
            DeValue::Integer(i) => self.fail(
                &v.span(),
                format!(
                    "{key}: the integer {} is out of range (integers must fit in 64 bits; write a float such as 1e20)",
                    i.as_str()
                ),
            ),
            other => self.fail(
                &v.span(),
                format!("{key} must be a number, not {}", other.type_str()),
            ),
        })
    }
    fn opt_f64(&mut self, key: &'static str) -> R<Option<f64>> {
        match self.entry(key) {
            None => Ok(None),
            Some((v, _)) => self.num(key, v).map(Some),
        }
    }
    fn f64(&mut self, key: &'static str) -> R<f64> {
        self.opt_f64(key)?.ok_or_else(|| self.missing(key))
    }
    fn opt_usize(&mut self, key: &'static str) -> R<Option<usize>> {
        match self.entry(key) {
            None => Ok(None),
            Some((v, _)) => {
                match v.get_ref() {
                    DeValue::Integer(i) => {
                        match i64::from_str_radix(&i.as_str().replace('_', ""), i.radix()) {
                            Ok(x) if x >= 0 => Ok(Some(x as usize)),
                            Ok(_) => Err(self
                                .fail(&v.span(), format!("{key} must be a non-negative integer"))),
                            Err(_) => Err(self.fail(
                                &v.span(),
                                format!(
                                    "{key}: the integer {} is out of range (at most {})",
                                    i.as_str(),
                                    i64::MAX
                                ),
                            )),
                        }
                    }
                    other => Err(self.fail(
                        &v.span(),
                        format!("{key} must be an integer, not {}", other.type_str()),
                    )),
                }
            }
        }
    }
    fn opt_vec3(&mut self, key: &'static str) -> R<Option<[f64; 3]>> {
        let Some((v, _)) = self.entry(key) else {
            return Ok(None);
        };
        match v.get_ref() {
            DeValue::Array(a) if a.len() == 3 => {
                let mut out = [0.0; 3];
                for (k, e) in a.iter().enumerate() {
                    out[k] = self.num(key, e)?;
                }
                Ok(Some(out))
            }
            _ => Err(self.fail(&v.span(), format!("{key} must be an array of 3 numbers"))),
        }
    }
    fn vec3(&mut self, key: &'static str) -> R<[f64; 3]> {
        self.opt_vec3(key)?.ok_or_else(|| self.missing(key))
    }
    /// A colour: three numbers, or one number for grey.
    fn opt_color(&mut self, key: &'static str) -> R<Option<[f64; 3]>> {
        let Some((v, _)) = self.entry(key) else {
            return Ok(None);
        };
        if let Some(x) = number(v.get_ref()) {
            return Ok(Some([x; 3]));
        }
        self.used.pop();
        self.opt_vec3(key).map_err(|_| {
            self.fail(
                &v.span(),
                format!("{key} must be a number or an array of 3 numbers"),
            )
        })
    }
    fn color(&mut self, key: &'static str) -> R<[f64; 3]> {
        self.opt_color(key)?.ok_or_else(|| self.missing(key))
    }
    fn opt_str(&mut self, key: &'static str) -> R<Option<(String, Range<usize>)>> {
        let Some((v, _)) = self.entry(key) else {
            return Ok(None);
        };
        match v.get_ref() {
            DeValue::String(s) => Ok(Some((s.to_string(), v.span()))),
            other => Err(self.fail(
                &v.span(),
                format!("{key} must be a string, not {}", other.type_str()),
            )),
        }
    }
    fn str(&mut self, key: &'static str) -> R<(String, Range<usize>)> {
        self.opt_str(key)?.ok_or_else(|| self.missing(key))
    }
    /// Rejects keys that were never asked for (typos).
    fn finish(self) -> R<()> {
        for (k, _) in self.tbl.iter() {
            if !self.used.contains(&k.get_ref().as_ref()) {
                let mut known = self.used.clone();
                known.sort_unstable();
                known.dedup();
                return Err(self.fail(
                    &k.span(),
                    format!(
                        "unknown field {} (expected one of: {})",
                        k.get_ref(),
                        known.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }
}

fn number(v: &DeValue<'_>) -> Option<f64> {
    match v {
        DeValue::Float(f) => f.as_str().replace('_', "").parse().ok(),
        DeValue::Integer(i) => i64::from_str_radix(&i.as_str().replace('_', ""), i.radix())
            .ok()
            .map(|x| x as f64),
        _ => None,
    }
}

impl Scene {
    /// Loads a scene file (see the crate docs for the format). Mesh paths are relative to
    /// the file's folder.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Scene, SppmError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| SppmError::Unreadable {
            file: path.to_path_buf(),
            message: format!("cannot read the scene: {e}"),
        })?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scene::from_toml_str(&text, path, &base)
    }

    /// Parses a scene from TOML text; `file` names it in error messages, `base` is the
    /// folder mesh paths are relative to.
    pub fn from_toml_str(
        text: &str,
        file: impl AsRef<Path>,
        base: impl AsRef<Path>,
    ) -> Result<Scene, SppmError> {
        let ctx = Ctx {
            file: file.as_ref(),
            src: text,
            base: base.as_ref(),
        };
        let root = DeTable::parse(text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            ctx.err(&span, "", format!("TOML syntax: {}", e.message().trim()))
        })?;
        let root_v = Spanned::new(root.span(), DeValue::Table(root.into_inner()));
        parse_root(&ctx, &root_v)
    }
}

fn parse_root(ctx: &Ctx<'_>, root: &Spanned<DeValue<'_>>) -> R<Scene> {
    let mut top = Fields::new(ctx, root, String::new())?;
    // camera
    let (cam_v, _) = top
        .entry("camera")
        .ok_or_else(|| ctx.err(&(0..0), "", "missing table [camera]"))?;
    let mut c = Fields::new(ctx, cam_v, "camera".into())?;
    let camera = Camera {
        position: c.vec3("position")?,
        look_at: c.vec3("look_at")?,
        up: c.opt_vec3("up")?.unwrap_or([0.0, 0.0, 1.0]),
        fov_deg: c.f64("fov")?,
    };
    camera.validate().map_err(|e| c.field_error(e))?;
    c.finish()?;

    // render defaults
    let mut options = RenderOptions::new();
    let mut background = [0.0; 3];
    if let Some((rv, _)) = top.entry("render") {
        let mut r = Fields::new(ctx, rv, "render".into())?;
        if let Some(w) = r.opt_usize("width")? {
            options.width = w;
        }
        if let Some(h) = r.opt_usize("height")? {
            options.height = h;
        }
        if let Some(k) = r.opt_usize("iterations")? {
            options.iterations = k;
        }
        if let Some(n) = r.opt_usize("photons")? {
            options.photons = n;
        }
        if let Some(n) = r.opt_usize("indirect_photons")? {
            options.indirect_photons = n;
        }
        if let Some(s) = r.opt_usize("seed")? {
            options.seed = s as u64;
        }
        if let Some(d) = r.opt_usize("max_depth")? {
            options.max_depth = d;
        }
        options.radius = r.opt_f64("radius")?;
        if let Some(a) = r.opt_f64("alpha")? {
            options.alpha = a;
        }
        if let Some(b) = r.opt_color("background")? {
            check::emission("background", &b).map_err(|e| r.field_error(e))?;
            background = b;
        }
        if let Err(SppmError::BadOption { name, reason }) = options.validate() {
            return Err(r.fail(&r.key_span(name), format!("{name} {reason}")));
        }
        if options.photons == 0 {
            return Err(r.fail(
                &r.key_span("photons"),
                "photons must be >= 1 (photons emitted per iteration)",
            ));
        }
        r.finish()?;
    }

    // materials
    let mut materials: BTreeMap<String, Material> = BTreeMap::new();
    if let Some((mv, _)) = top.entry("materials") {
        let DeValue::Table(mt) = mv.get_ref() else {
            return Err(ctx.err(
                &mv.span(),
                "",
                "materials must be a table of named materials",
            ));
        };
        for (name, v) in mt.iter() {
            let name = name.get_ref().to_string();
            let mut f = Fields::new(ctx, v, format!("material \"{name}\""))?;
            let m = parse_material(&mut f)?;
            m.validate().map_err(|e| f.field_error(e))?;
            f.finish()?;
            materials.insert(name, m);
        }
    }

    // objects
    let mut objects = Vec::new();
    if let Some((ov, _)) = top.entry("objects") {
        let DeValue::Array(arr) = ov.get_ref() else {
            return Err(ctx.err(
                &ov.span(),
                "",
                "objects must be an array of tables ([[objects]])",
            ));
        };
        for (i, v) in arr.iter().enumerate() {
            let mut f = Fields::new(ctx, v, format!("object {i}"))?;
            let (kind, _) = f.str("type")?;
            let name = f
                .opt_str("name")?
                .map(|(s, _)| s)
                .unwrap_or_else(|| format!("object {i}"));
            f.context = format!("object {i} ({kind})");
            let shape = parse_shape(&mut f, &kind)?;
            shape.validate().map_err(|e| f.field_error(e))?;
            let (mname, mspan) = f.str("material")?;
            let material = *materials.get(&mname).ok_or_else(|| {
                f.fail(
                    &mspan,
                    format!("material \"{mname}\" is not defined in [materials]"),
                )
            })?;
            f.finish()?;
            objects.push(Object::new(name, shape, material));
        }
    }

    // lights
    let mut lights = Vec::new();
    if let Some((lv, _)) = top.entry("lights") {
        let DeValue::Array(arr) = lv.get_ref() else {
            return Err(ctx.err(
                &lv.span(),
                "",
                "lights must be an array of tables ([[lights]])",
            ));
        };
        for (i, v) in arr.iter().enumerate() {
            let mut f = Fields::new(ctx, v, format!("light {i}"))?;
            let (kind, _) = f.str("type")?;
            f.context = format!("light {i} ({kind})");
            let light = parse_light(&mut f, &kind)?;
            light.validate().map_err(|e| f.field_error(e))?;
            f.finish()?;
            lights.push(light);
        }
    }
    top.finish()?;
    if lights.is_empty() {
        return Err(ctx.err(&(0..0), "", "the scene has no [[lights]]"));
    }
    // the background was checked above, where its line is known
    let scene = Scene::new(camera, objects, lights)?.with_background(background)?;
    Ok(scene.with_render_options(options))
}

fn parse_material(f: &mut Fields<'_, '_, '_>) -> R<Material> {
    let (kind, kspan) = f.str("type")?;
    Ok(match kind.as_str() {
        "diffuse" => Material::Diffuse {
            albedo: f.color("albedo")?,
        },
        "mirror" => Material::Mirror {
            reflectance: f.opt_color("reflectance")?.unwrap_or([1.0; 3]),
        },
        "conductor" => match f.opt_str("preset")? {
            Some((p, pspan)) => {
                let (eta, k) = match p.as_str() {
                    "copper" => COPPER,
                    "gold" => GOLD,
                    "silver" => SILVER,
                    "aluminium" | "aluminum" => ALUMINIUM,
                    _ => {
                        return Err(f.fail(
                            &pspan,
                            format!("preset \"{p}\" is unknown (copper, gold, silver, aluminium)"),
                        ));
                    }
                };
                Material::Conductor { eta, k }
            }
            None => Material::Conductor {
                eta: f.color("eta")?,
                k: f.color("k")?,
            },
        },
        "dielectric" => Material::Dielectric {
            ior: f.f64("ior")?,
            absorption: f.opt_color("absorption")?.unwrap_or([0.0; 3]),
        },
        _ => {
            return Err(f.fail(
                &kspan,
                format!("type \"{kind}\" is unknown (diffuse, mirror, conductor, dielectric)"),
            ));
        }
    })
}

fn parse_shape(f: &mut Fields<'_, '_, '_>, kind: &str) -> R<Shape> {
    Ok(match kind {
        "sphere" => Shape::Sphere {
            center: f.vec3("center")?,
            radius: f.f64("radius")?,
        },
        "plane" => Shape::Plane {
            point: f.vec3("point")?,
            normal: f.vec3("normal")?,
        },
        "quad" => Shape::Quad {
            center: f.vec3("center")?,
            u: f.vec3("u")?,
            v: f.vec3("v")?,
        },
        "disk" => Shape::Disk {
            center: f.vec3("center")?,
            normal: f.vec3("normal")?,
            radius: f.f64("radius")?,
        },
        "cylinder" => Shape::Cylinder {
            base: f.vec3("base")?,
            axis: f.opt_vec3("axis")?.unwrap_or([0.0, 0.0, 1.0]),
            radius: f.f64("radius")?,
            height: f.f64("height")?,
        },
        "ring" => Shape::Ring {
            base: f.vec3("base")?,
            axis: f.opt_vec3("axis")?.unwrap_or([0.0, 0.0, 1.0]),
            inner_radius: f.f64("inner_radius")?,
            outer_radius: f.f64("outer_radius")?,
            height: f.f64("height")?,
        },
        "tumbler" => {
            let base = f.vec3("base")?;
            let (r, h, w, b) = (
                f.f64("radius")?,
                f.f64("height")?,
                f.f64("wall")?,
                f.f64("bottom")?,
            );
            let seg = f.opt_usize("segments")?.unwrap_or(96);
            Shape::tumbler(base, r, h, w, b, seg).map_err(|e| f.field_error(e))?
        }
        "revolution" => {
            let base = f.opt_vec3("base")?.unwrap_or([0.0; 3]);
            check::position("base", &base).map_err(|e| f.field_error(e))?;
            let seg = f.opt_usize("segments")?.unwrap_or(96);
            let (pv, _) = f.entry("profile").ok_or_else(|| f.missing("profile"))?;
            let bad = || f.fail(&pv.span(), "profile must be an array of [r, z] pairs");
            let DeValue::Array(a) = pv.get_ref() else {
                return Err(bad());
            };
            let mut profile = Vec::with_capacity(a.len());
            for e in a.iter() {
                let DeValue::Array(p) = e.get_ref() else {
                    return Err(bad());
                };
                if p.len() != 2 {
                    return Err(bad());
                }
                let (Some(r), Some(z)) = (number(p[0].get_ref()), number(p[1].get_ref())) else {
                    return Err(bad());
                };
                profile.push([r, z]);
            }
            let m = TriangleMesh::revolve(&profile, seg).map_err(|e| f.field_error(e))?;
            let b = v3(base);
            let m = m
                .transformed(|p| p + b, |n| n)
                .map_err(|e| f.field_error(e))?;
            Shape::Mesh(Arc::new(m))
        }
        "mesh" => {
            let (file, fspan) = f.str("file")?;
            let scale = match f.entry("scale") {
                None => [1.0; 3],
                Some(_) => {
                    f.used.pop();
                    f.color("scale")?
                }
            };
            if !scale.iter().all(|s| s.is_finite() && *s != 0.0) {
                return Err(f.fail(&f.key_span("scale"), "scale must be finite and non-zero"));
            }
            if scale
                .iter()
                .any(|s| !(check::MIN_LENGTH..=check::MAX_COORDINATE).contains(&s.abs()))
            {
                return Err(f.fail(
                    &f.key_span("scale"),
                    format!(
                        "scale must have magnitudes in [{:e}, {:e}]",
                        check::MIN_LENGTH,
                        check::MAX_COORDINATE
                    ),
                ));
            }
            let rot = f.opt_vec3("rotate")?.unwrap_or([0.0; 3]);
            if !rot.iter().all(|a| a.is_finite()) {
                return Err(f.fail(&f.key_span("rotate"), "rotate must be finite"));
            }
            let tr = f.opt_vec3("translate")?.unwrap_or([0.0; 3]);
            check::position("translate", &tr).map_err(|e| f.field_error(e))?;
            let path: PathBuf = f.ctx.base.join(&file);
            let mesh = TriangleMesh::load(&path).map_err(|e| {
                let msg = match e {
                    SppmError::Mesh { line, message, .. } => match line {
                        Some(l) => format!("file \"{file}\": line {l}: {message}"),
                        None => format!("file \"{file}\": {message}"),
                    },
                    other => format!("file \"{file}\": {other}"),
                };
                f.fail(&fspan, msg)
            })?;
            let (rx, ry, rz) = (
                rot[0].to_radians(),
                rot[1].to_radians(),
                rot[2].to_radians(),
            );
            let rotate = move |p: V3| {
                let p = V3::new(
                    p.x,
                    p.y * rx.cos() - p.z * rx.sin(),
                    p.y * rx.sin() + p.z * rx.cos(),
                );
                let p = V3::new(
                    p.x * ry.cos() + p.z * ry.sin(),
                    p.y,
                    -p.x * ry.sin() + p.z * ry.cos(),
                );
                V3::new(
                    p.x * rz.cos() - p.y * rz.sin(),
                    p.x * rz.sin() + p.y * rz.cos(),
                    p.z,
                )
            };
            let s = v3(scale);
            let t = v3(tr);
            // normals transform by the inverse transpose: divide by the scale
            let m = mesh
                .transformed(move |p| rotate(p * s) + t, move |n| rotate(n / s))
                .map_err(|e| {
                    f.fail(
                        &fspan,
                        format!("file \"{file}\": after scale, rotate and translate, {e}"),
                    )
                })?;
            Shape::Mesh(Arc::new(m))
        }
        _ => {
            let span = f.key_span("type");
            return Err(f.fail(
                &span,
                format!("type \"{kind}\" is unknown (sphere, plane, quad, disk, cylinder, ring, tumbler, revolution, mesh)"),
            ));
        }
    })
}

fn parse_light(f: &mut Fields<'_, '_, '_>, kind: &str) -> R<Light> {
    Ok(match kind {
        "point" => Light::Point {
            position: f.vec3("position")?,
            intensity: f.color("intensity")?,
        },
        "spot" => {
            let position = f.vec3("position")?;
            let direction = match (f.opt_vec3("direction")?, f.opt_vec3("look_at")?) {
                (Some(d), None) => d,
                (None, Some(t)) => {
                    // position first: a NaN one would make the difference look like zero
                    check::position("position", &position).map_err(|e| f.field_error(e))?;
                    check::position("look_at", &t).map_err(|e| f.field_error(e))?;
                    if t == position {
                        return Err(
                            f.fail(&f.key_span("look_at"), "look_at must differ from position")
                        );
                    }
                    // only the direction matters: scaled so that its largest component is
                    // ±1 (positions in range may lie up to 2e30 apart)
                    let d: [f64; 3] = std::array::from_fn(|k| t[k] - position[k]);
                    let big = d.iter().fold(0.0f64, |m, c| m.max(c.abs()));
                    if big > 0.0 && big.is_finite() {
                        d.map(|c| c / big)
                    } else {
                        d
                    }
                }
                (Some(_), Some(_)) => {
                    return Err(f.fail(
                        &f.key_span("look_at"),
                        "give direction or look_at, not both",
                    ));
                }
                (None, None) => return Err(f.missing("direction (or look_at)")),
            };
            let cone = f.f64("cone")?;
            Light::Spot {
                position,
                direction,
                cone_deg: cone,
                falloff_deg: f.opt_f64("falloff")?.unwrap_or(0.0),
                intensity: f.color("intensity")?,
            }
        }
        "directional" => {
            let direction = f.vec3("direction")?;
            let irradiance = f.color("irradiance")?;
            let beam = match (f.opt_vec3("beam_center")?, f.opt_f64("beam_radius")?) {
                (Some(center), Some(radius)) => Some(Beam { center, radius }),
                (None, None) => None,
                (Some(_), None) => return Err(f.missing("beam_radius")),
                (None, Some(_)) => return Err(f.missing("beam_center")),
            };
            Light::Directional {
                direction,
                irradiance,
                beam,
            }
        }
        "quad" => Light::Quad {
            center: f.vec3("center")?,
            u: f.vec3("u")?,
            v: f.vec3("v")?,
            radiance: f.color("radiance")?,
        },
        _ => {
            let span = f.key_span("type");
            return Err(f.fail(
                &span,
                format!("type \"{kind}\" is unknown (point, spot, directional, quad)"),
            ));
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const CAMERA: &str = "[camera]\nposition = [0, -4, 2]\nlook_at = [0, 0, 0]\nfov = 40\n";
    const LIGHT: &str =
        "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, -1]\nirradiance = 1.0\n";

    fn parse(text: &str) -> Result<Scene, SppmError> {
        Scene::from_toml_str(text, "s.toml", ".")
    }

    #[test]
    fn integers_beyond_i64_are_out_of_range_not_a_wrong_type() {
        let text =
            "[camera]\nposition = [0, -4, 99999999999999999999]\nlook_at = [0, 0, 0]\nfov = 40\n";
        let e = parse(&format!("{text}{LIGHT}")).unwrap_err().to_string();
        assert!(e.starts_with("s.toml:2: camera: position"), "{e}");
        assert!(e.contains("99999999999999999999 is out of range"), "{e}");
        assert!(!e.contains("not integer"), "{e}");
        let e = parse(&format!(
            "{CAMERA}[render]\niterations = 99999999999999999999\n{LIGHT}"
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("s.toml:6:") && e.contains("out of range"), "{e}");
        let e = parse(&format!("{CAMERA}[render]\niterations = -3\n{LIGHT}"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("iterations must be a non-negative integer"),
            "{e}"
        );
        // underscores are TOML digit separators
        let s = parse(&format!("{CAMERA}[render]\nphotons = 1_000\n{LIGHT}")).unwrap();
        assert_eq!(s.render_options().photons, 1000);
    }

    /// `[render]` options out of range are one line naming the file, the key's line and the
    /// key itself (indirect_photons was reported as photons).
    #[test]
    fn render_limits_name_their_key() {
        for (row, want) in [
            (
                "photons = 33554433",
                "photons must be at most 33554432 (2^25) per iteration",
            ),
            (
                "indirect_photons = 4294967296",
                "indirect_photons must be at most 33554432 (2^25) per iteration",
            ),
            ("radius = 1e-200", "radius must be at least 1e-30"),
            ("radius = inf", "radius must be finite"),
            ("radius = 1e200", "radius must be at most 1e30"),
            ("max_depth = 1000000000", "max_depth must be in 1..=1024"),
        ] {
            let e = parse(&format!("{CAMERA}[render]\nwidth = 8\n{row}\n{LIGHT}"))
                .unwrap_err()
                .to_string();
            assert_eq!(e, format!("s.toml:7: render: {want}"), "{row}");
        }
    }

    /// `segments` is bounded (10¹¹ hung or ran out of memory), for both solids of revolution.
    #[test]
    fn segments_are_bounded() {
        let mats = "[materials.g]\ntype = \"dielectric\"\nior = 1.5\n";
        for obj in [
            "type = \"tumbler\"\nbase = [0, 0, 0]\nradius = 0.35\nheight = 0.9\nwall = 0.03\nbottom = 0.12",
            "type = \"revolution\"\nprofile = [[0.0, 0.0], [0.3, 0.0], [0.2, 0.4], [0.0, 0.4]]",
        ] {
            let kind = if obj.contains("tumbler") {
                "tumbler"
            } else {
                "revolution"
            };
            // just past the limit first (accepted before, it only took a second)
            for n in ["65537", "100000000000"] {
                let text = format!(
                    "{CAMERA}{LIGHT}{mats}[[objects]]\n{obj}\nsegments = {n}\nmaterial = \"g\"\n"
                );
                let line = text
                    .lines()
                    .position(|l| l.starts_with("segments"))
                    .unwrap()
                    + 1;
                let e = parse(&text).unwrap_err().to_string();
                assert_eq!(
                    e,
                    format!("s.toml:{line}: object 0 ({kind}): segments must be in 3..=65536")
                );
            }
        }
    }

    /// A spot light looking at its own position names look_at, not direction.
    #[test]
    fn a_spot_light_looking_at_itself_names_look_at() {
        let text = format!(
            "{CAMERA}[[lights]]\ntype = \"spot\"\nposition = [0, 0, 3]\nlook_at = [0, 0, 3]\ncone = 20\nintensity = 5\n"
        );
        let e = parse(&text).unwrap_err().to_string();
        assert_eq!(
            e,
            "s.toml:8: light 0 (spot): look_at must differ from position"
        );
        let e = parse(&text.replace("position = [0, 0, 3]", "position = [0, nan, 3]"))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "s.toml:7: light 0 (spot): position must be finite");
    }

    #[test]
    fn zero_photons_per_iteration_is_rejected() {
        let e = parse(&format!(
            "{CAMERA}[render]\nwidth = 8\nphotons = 0\n{LIGHT}"
        ))
        .unwrap_err()
        .to_string();
        assert!(
            e.starts_with("s.toml:7: render: photons must be >= 1"),
            "{e}"
        );
    }
}
