//! A small PLY reader (ASCII and binary little-endian): vertex `x y z` with optional
//! `nx ny nz`, faces as a list property `vertex_indices` (or `vertex_index`), polygons fanned
//! into triangles; other elements and properties are skipped. Written here because the
//! format subset a renderer needs is ~200 lines and the maintained crates pull in more than
//! they give (no crate in the workspace reads PLY).

use crate::error::SppmError;
use crate::mesh::TriangleMesh;
use std::path::Path;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
    fn read(self, b: &[u8]) -> f64 {
        match self {
            Scalar::I8 => b[0] as i8 as f64,
            Scalar::U8 => b[0] as f64,
            Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes(b[..8].try_into().unwrap_or([0; 8])),
        }
    }
}

#[derive(Debug, Clone)]
struct Property {
    name: String,
    /// `Some(count type)` for a list property.
    list: Option<Scalar>,
    ty: Scalar,
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

/// Loads a PLY file.
pub(crate) fn load_ply(path: &Path) -> Result<TriangleMesh, SppmError> {
    let bytes = std::fs::read(path).map_err(|e| SppmError::Mesh {
        file: path.to_path_buf(),
        line: None,
        message: e.to_string(),
    })?;
    parse_ply(&bytes).map_err(|(line, message)| SppmError::Mesh {
        file: path.to_path_buf(),
        line,
        message,
    })
}

type PlyResult<T> = Result<T, (Option<usize>, String)>;

fn parse_ply(bytes: &[u8]) -> PlyResult<TriangleMesh> {
    // header: lines up to "end_header"
    let mut pos = 0usize;
    let mut line_no = 0usize;
    let mut next_line = |pos: &mut usize| -> Option<String> {
        if *pos >= bytes.len() {
            return None;
        }
        let end = bytes[*pos..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |e| *pos + e);
        let s = String::from_utf8_lossy(&bytes[*pos..end])
            .trim_end_matches('\r')
            .to_string();
        *pos = (end + 1).min(bytes.len());
        line_no += 1;
        Some(s)
    };
    let bad = |l: usize, m: String| (Some(l), m);
    if next_line(&mut pos).as_deref() != Some("ply") {
        return Err(bad(1, "not a PLY file (first line must be \"ply\")".into()));
    }
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut line = 1usize;
    loop {
        let Some(l) = next_line(&mut pos) else {
            return Err(bad(line, "header ends without end_header".into()));
        };
        line += 1;
        let words: Vec<&str> = l.split_whitespace().collect();
        match words.as_slice() {
            ["format", f, _version] => format = Some(f.to_string()),
            ["comment", ..] | ["obj_info", ..] | [] => {}
            ["element", name, count] => elements.push(Element {
                name: name.to_string(),
                count: count
                    .parse()
                    .map_err(|_| bad(line, format!("bad element count \"{count}\"")))?,
                props: Vec::new(),
            }),
            ["property", "list", ct, ty, name] => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| bad(line, "property before any element".into()))?;
                let (Some(c), Some(t)) = (Scalar::parse(ct), Scalar::parse(ty)) else {
                    return Err(bad(line, format!("unknown property type in \"{l}\"")));
                };
                el.props.push(Property {
                    name: name.to_string(),
                    list: Some(c),
                    ty: t,
                });
            }
            ["property", ty, name] => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| bad(line, "property before any element".into()))?;
                let t = Scalar::parse(ty)
                    .ok_or_else(|| bad(line, format!("unknown property type \"{ty}\"")))?;
                el.props.push(Property {
                    name: name.to_string(),
                    list: None,
                    ty: t,
                });
            }
            ["end_header"] => break,
            _ => return Err(bad(line, format!("unexpected header line \"{l}\""))),
        }
    }
    let ascii = match format.as_deref() {
        Some("ascii") => true,
        Some("binary_little_endian") => false,
        Some(f) => {
            return Err(bad(
                2,
                format!("unsupported format \"{f}\" (ascii or binary_little_endian)"),
            ));
        }
        None => return Err(bad(line, "no format line".into())),
    };
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut normals: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let mut has_normals = false;
    let mut ascii_lines = if ascii {
        Some(
            String::from_utf8_lossy(&bytes[pos..])
                .lines()
                .map(|s| s.to_string())
                .collect::<Vec<_>>()
                .into_iter()
                .enumerate(),
        )
    } else {
        None
    };
    let mut bin = pos;
    for el in &elements {
        let find = |n: &str| {
            el.props
                .iter()
                .position(|p| p.name == n && p.list.is_none())
        };
        let xyz = [find("x"), find("y"), find("z")];
        let nxyz = [find("nx"), find("ny"), find("nz")];
        let list = el.props.iter().position(|p| {
            p.list.is_some() && (p.name == "vertex_indices" || p.name == "vertex_index")
        });
        let is_vertex = el.name == "vertex";
        let is_face = el.name == "face";
        if is_vertex {
            if xyz.iter().any(|p| p.is_none()) {
                return Err((None, "vertex element lacks x, y or z".into()));
            }
            has_normals = nxyz.iter().all(|p| p.is_some());
        }
        if is_face && list.is_none() {
            return Err((None, "face element lacks a vertex_indices list".into()));
        }
        if !ascii {
            // an item takes at least one byte per property (a list its count): a count the
            // bytes left cannot hold fails here, and an element without properties takes no
            // bytes at all, so it is skipped (counting 10¹⁴ empty items hung)
            let min: usize = el.props.iter().map(|p| p.list.unwrap_or(p.ty).size()).sum();
            if min == 0 {
                continue;
            }
            let left = bytes.len() - bin;
            if el.count > left / min {
                return Err((
                    None,
                    format!(
                        "file ends inside element {}: {} items, only {left} bytes left",
                        el.name, el.count
                    ),
                ));
            }
        }
        for item in 0..el.count {
            // values of every property of this item (lists flattened into `lst`)
            let mut vals = vec![0.0; el.props.len()];
            let mut lst: Vec<f64> = Vec::new();
            if let Some(lines) = ascii_lines.as_mut() {
                let (k, l) = lines.next().ok_or_else(|| {
                    (
                        None,
                        format!(
                            "file ends inside element {} (item {item} of {})",
                            el.name, el.count
                        ),
                    )
                })?;
                let lno = line + 1 + k;
                let mut w = l.split_whitespace();
                let num = |w: &mut std::str::SplitWhitespace<'_>| -> PlyResult<f64> {
                    let s = w.next().ok_or_else(|| {
                        bad(lno, format!("too few values for {} {item}", el.name))
                    })?;
                    s.parse::<f64>()
                        .map_err(|_| bad(lno, format!("bad number \"{s}\"")))
                };
                for (pi, p) in el.props.iter().enumerate() {
                    if p.list.is_some() {
                        let n = num(&mut w)?;
                        if n < 0.0 || n.fract() != 0.0 {
                            return Err(bad(lno, format!("bad list length {n}")));
                        }
                        for _ in 0..n as usize {
                            let v = num(&mut w)?;
                            if Some(pi) == list {
                                lst.push(v);
                            }
                        }
                    } else {
                        vals[pi] = num(&mut w)?;
                    }
                }
                if is_face && lst.len() < 3 {
                    return Err(bad(lno, format!("face {item} has fewer than 3 vertices")));
                }
            } else {
                let short = || {
                    (
                        None,
                        format!(
                            "file ends inside element {} (item {item} of {})",
                            el.name, el.count
                        ),
                    )
                };
                for (pi, p) in el.props.iter().enumerate() {
                    if let Some(ct) = p.list {
                        let b = bytes.get(bin..bin + ct.size()).ok_or_else(short)?;
                        let n = ct.read(b);
                        bin += ct.size();
                        if n < 0.0 {
                            return Err((
                                None,
                                format!("bad list length {n} in {} {item}", el.name),
                            ));
                        }
                        let n = n as usize;
                        let b = bytes.get(bin..bin + n * p.ty.size()).ok_or_else(short)?;
                        if Some(pi) == list {
                            lst.extend(b.chunks_exact(p.ty.size()).map(|c| p.ty.read(c)));
                        }
                        bin += n * p.ty.size();
                    } else {
                        let b = bytes.get(bin..bin + p.ty.size()).ok_or_else(short)?;
                        vals[pi] = p.ty.read(b);
                        bin += p.ty.size();
                    }
                }
                if is_face && lst.len() < 3 {
                    return Err((None, format!("face {item} has fewer than 3 vertices")));
                }
            }
            if is_vertex {
                positions.push(xyz.map(|p| vals[p.unwrap_or(0)]));
                if has_normals {
                    normals.push(nxyz.map(|p| vals[p.unwrap_or(0)]));
                }
            } else if is_face {
                let idx: Vec<u32> = lst
                    .iter()
                    .map(|&v| {
                        if v >= 0.0 && v.fract() == 0.0 && v < u32::MAX as f64 {
                            Ok(v as u32)
                        } else {
                            Err((None, format!("face {item} has a bad vertex index {v}")))
                        }
                    })
                    .collect::<PlyResult<_>>()?;
                for k in 1..idx.len() - 1 {
                    faces.push([idx[0], idx[k], idx[k + 1]]);
                }
            }
        }
    }
    TriangleMesh::new(positions, faces, has_normals.then_some(normals))
        .map_err(|e| (None, e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    const ASCII: &str = "ply\nformat ascii 1.0\ncomment a unit square\nelement vertex 4\n\
        property float x\nproperty float y\nproperty float z\nelement face 1\n\
        property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";

    #[test]
    fn ascii_quad_fans_into_two_triangles() {
        let m = parse_ply(ASCII.as_bytes()).unwrap();
        assert_eq!(m.indices(), &[[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.positions()[2], [1.0, 1.0, 0.0]);
        assert!(m.normals().is_none());
    }

    #[test]
    fn binary_matches_ascii() {
        let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\n\
            property float y\nproperty float z\nproperty double nx\nproperty double ny\nproperty double nz\n\
            element face 1\nproperty list uchar uint vertex_indices\nproperty uchar flags\nend_header\n"
            .to_vec();
        for p in [[0f32, 0., 0.], [1., 0., 0.], [1., 1., 0.], [0., 1., 0.]] {
            for c in p {
                b.extend(c.to_le_bytes());
            }
            for c in [0f64, 0.0, 2.0] {
                b.extend(c.to_le_bytes());
            }
        }
        b.push(4);
        for i in [0u32, 1, 2, 3] {
            b.extend(i.to_le_bytes());
        }
        b.push(7);
        let m = parse_ply(&b).unwrap();
        let a = parse_ply(ASCII.as_bytes()).unwrap();
        assert_eq!(m.indices(), a.indices());
        assert_eq!(m.positions(), a.positions());
        assert_eq!(m.normals().unwrap()[0], [0.0, 0.0, 1.0]);
        // truncated body
        let e = parse_ply(&b[..b.len() - 3]).unwrap_err();
        assert!(e.1.contains("file ends"), "{e:?}");
    }

    /// Binary elements: one without properties takes no bytes and is skipped however large
    /// its count (10¹⁴ empty items hung), a count the bytes left cannot hold fails at once.
    #[test]
    fn binary_element_counts_are_bounded_by_the_bytes() {
        let head = |junk: &str| {
            format!(
                "ply\nformat binary_little_endian 1.0\n{junk}element vertex 3\nproperty float x\n\
                 property float y\nproperty float z\nelement face 1\n\
                 property list uchar uint vertex_indices\nend_header\n"
            )
            .into_bytes()
        };
        let body = {
            let mut b = Vec::new();
            for p in [[0f32, 0., 0.], [1., 0., 0.], [0., 1., 0.]] {
                for c in p {
                    b.extend(c.to_le_bytes());
                }
            }
            b.push(3);
            for i in [0u32, 1, 2] {
                b.extend(i.to_le_bytes());
            }
            b
        };
        let e = parse_ply(
            &[
                head("element junk 100000000000000\nproperty uchar flag\n"),
                body.clone(),
            ]
            .concat(),
        )
        .unwrap_err();
        assert_eq!(
            e.1,
            "file ends inside element junk: 100000000000000 items, only 49 bytes left"
        );
        let m = parse_ply(&[head("element junk 100000000000000\n"), body].concat()).unwrap();
        assert_eq!(m.indices(), &[[0, 1, 2]]);
    }

    #[test]
    fn malformed_headers_and_bodies() {
        assert_eq!(parse_ply(b"plx\n").unwrap_err().0, Some(1));
        let e = parse_ply(b"ply\nformat binary_big_endian 1.0\nend_header\n").unwrap_err();
        assert!(e.1.contains("unsupported format"));
        let e =
            parse_ply(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n").unwrap_err();
        assert!(e.1.contains("end_header"));
        let bad_num = ASCII.replace("1 1 0\n", "1 one 0\n");
        let e = parse_ply(bad_num.as_bytes()).unwrap_err();
        assert_eq!(e.0, Some(13), "{e:?}");
        assert!(e.1.contains("\"one\""));
        let bad_idx = ASCII.replace("4 0 1 2 3", "3 0 1 9");
        let e = parse_ply(bad_idx.as_bytes()).unwrap_err();
        assert!(e.1.contains("vertex 9"), "{e:?}");
    }
}
