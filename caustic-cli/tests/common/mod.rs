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
