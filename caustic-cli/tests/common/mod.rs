//! Helpers shared by the end-to-end tests of the `caustic` binary.
#![allow(dead_code)] // each test file uses a different subset

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the `caustic` binary with `args` in `dir`.
pub fn caustic(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_caustic"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run caustic")
}

/// A fresh, empty directory for one test (`suite` names the test file, `name` the test).
pub fn tempdir(suite: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("caustic-{suite}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Shape and values of a C-ordered float64 `.npy` file.
pub fn read_f64(path: &Path) -> (Vec<u64>, Vec<f64>) {
    let bytes = std::fs::read(path).unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    assert_eq!(npy.order(), npyz::Order::C);
    let shape = npy.shape().to_vec();
    (shape, npy.into_vec::<f64>().unwrap())
}

/// Shape and values of an int64 `.npy` file.
pub fn read_i64(path: &Path) -> (Vec<u64>, Vec<i64>) {
    let bytes = std::fs::read(path).unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    let shape = npy.shape().to_vec();
    (shape, npy.into_vec::<i64>().unwrap())
}

/// The one JSON object a `--json` run prints on stdout.
pub fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).expect("one JSON object on stdout")
}

/// Write a float64 `.npy` of the given shape.
pub fn write_f64(path: &Path, shape: &[u64], data: &[f64]) {
    use npyz::WriterBuilder;
    let f = std::fs::File::create(path).unwrap();
    let mut w = npyz::WriteOptions::new()
        .default_dtype()
        .shape(shape)
        .writer(f)
        .begin_nd()
        .unwrap();
    w.extend(data.iter().copied()).unwrap();
    w.finish().unwrap();
}

/// Write points as a float64 (m, 2) `.npy`.
pub fn write_points(path: &Path, points: &[[f64; 2]]) {
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    write_f64(path, &[points.len() as u64, 2], &flat);
}

/// Write points as a float64 (m, 2) `.npy`, or (m, 3) with a flux column.
pub fn write_points_with(path: &Path, points: &[[f64; 2]], flux: Option<&[f64]>) {
    match flux {
        None => write_points(path, points),
        Some(f) => {
            let flat: Vec<f64> = points
                .iter()
                .zip(f)
                .flat_map(|(p, w)| [p[0], p[1], *w])
                .collect();
            write_f64(path, &[points.len() as u64, 3], &flat);
        }
    }
}

/// A run's stderr as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A C-shaped arc of photons, thicker in the middle.
pub fn c_shape(m: usize) -> Vec<[f64; 2]> {
    (0..m)
        .map(|i| {
            let u = (i as f64 + 0.5) / m as f64;
            let a = 0.6 + 5.0 * u;
            let r = 1.0 + 0.08 * ((i * 7919 % 101) as f64 / 100.0 - 0.5);
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

/// Distinct, well-spread points in [0, 1)² (Halton bases 2 and 3, from index offset + 1).
pub fn halton_unit(n: usize, offset: usize) -> Vec<[f64; 2]> {
    fn radical(mut i: usize, b: usize) -> f64 {
        let (mut f, mut r) = (1.0, 0.0);
        while i > 0 {
            f /= b as f64;
            r += f * (i % b) as f64;
            i /= b;
        }
        r
    }
    (1..=n)
        .map(|i| [radical(i + offset, 2), radical(i + offset, 3)])
        .collect()
}
