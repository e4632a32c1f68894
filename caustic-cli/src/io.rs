//! Files the commands read and write (DESIGN.md §3): point sets and permutations as `.npy`
//! (what numpy writes and reads) or `.csv`, plans as `.npy` float64 (k, 3). An array output
//! named `.csv` (or `.txt`) is written as CSV, so every output reads back; any other
//! extension is refused before the command starts ([`check_output`]).
//!
//! Every output is written to a temporary file beside its destination and renamed into
//! place, so a failed command never leaves a partial file.

use std::fs;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};

use npyz::WriterBuilder;

use crate::error::{CliError, CliResult, num};

/// A point set: 2D points and an optional weight (flux) column.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSet {
    /// The points.
    pub points: Vec<[f64; 2]>,
    /// The third column, if the file had one.
    pub weights: Option<Vec<f64>>,
}

fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

fn open(path: &Path) -> CliResult<fs::File> {
    fs::File::open(path).map_err(|e| CliError::file(path, format!("cannot read: {e}")))
}

/// The format of an input file (`what` is "point-set" or "permutation"): a directory, a
/// device or a name without a known extension is refused before anything is read.
fn input_format(path: &Path, what: &str) -> CliResult<&'static str> {
    if let Ok(meta) = fs::metadata(path) {
        if meta.is_dir() {
            return Err(CliError::file(
                path,
                format!("is a directory, not a {what} file (.npy or .csv)"),
            ));
        }
        if !meta.is_file() {
            return Err(CliError::file(
                path,
                format!("is not a regular file (give a {what} file, .npy or .csv)"),
            ));
        }
    }
    match extension(path).as_str() {
        "npy" => Ok("npy"),
        "csv" | "txt" => Ok("csv"),
        "" => Err(CliError::file(
            path,
            format!("has no extension: name the {what} file .npy or .csv"),
        )),
        other => Err(CliError::file(
            path,
            format!("unknown {what} format '.{other}' (use .npy or .csv)"),
        )),
    }
}

/// A plain name for a numpy type code such as `<f16` (`f16` is 16 bytes: longdouble).
fn dtype_name(code: &str) -> String {
    let bare = code.trim_start_matches(['<', '>', '|', '=']);
    let (kind, size) = bare.split_at(
        bare.find(|c: char| c.is_ascii_digit())
            .unwrap_or(bare.len()),
    );
    let bits = size.parse::<u32>().ok().map(|b| b * 8);
    let name = match (kind, bits) {
        ("f", Some(16)) => "float16".to_string(),
        ("f", Some(96 | 128)) => "float128/longdouble".to_string(),
        ("f", Some(b)) => format!("float{b}"),
        ("i", Some(b)) => format!("int{b}"),
        ("u", Some(b)) => format!("uint{b}"),
        ("c", Some(b)) => format!("complex{b}"),
        ("b", _) => "bool".to_string(),
        ("O", _) => "object".to_string(),
        ("U", _) => "unicode string".to_string(),
        ("S" | "a", _) => "byte string".to_string(),
        ("M", _) => "datetime64".to_string(),
        ("m", _) => "timedelta64".to_string(),
        ("V", _) => "void (raw bytes)".to_string(),
        _ => return format!("'{code}'"),
    };
    format!("{name} ('{code}')")
}

/// npyz's message for a header it cannot read, as one plain sentence.
fn npy_header_problem(e: &std::io::Error) -> String {
    let text = e.to_string();
    let lower = text.to_ascii_lowercase();
    if lower.contains("could not parse") || lower.contains("syntax error") {
        "not a valid .npy file: its header is not a readable Python dictionary".to_string()
    } else if lower.contains("magic") || lower.contains("\\x93numpy") {
        "not a .npy file: it does not start with the .npy magic bytes".to_string()
    } else if e.kind() == std::io::ErrorKind::UnexpectedEof {
        "not a valid .npy file: the file ends inside the header".to_string()
    } else {
        let first = text.lines().next().unwrap_or("").trim();
        format!("not a valid .npy file ({first})")
    }
}

/// The shape from an `.npy` header as a string numpy would print, e.g. `(50, 2)`.
fn shape_str(shape: &[u64]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The `'shape'` of an `.npy` header, read from the raw bytes before npyz sees them (npyz
/// multiplies the dimensions without an overflow check), as the text of each dimension.
/// `None` when the header cannot be found; npyz then reports the problem.
fn raw_npy_shape(bytes: &[u8]) -> Option<Vec<&str>> {
    let rest = bytes.strip_prefix(b"\x93NUMPY")?;
    let (&major, rest) = rest.split_first()?;
    let rest = rest.get(1..)?;
    let (len, rest) = match major {
        1 => (
            usize::from(u16::from_le_bytes([*rest.first()?, *rest.get(1)?])),
            &rest[2..],
        ),
        _ => (
            u32::from_le_bytes(rest.get(..4)?.try_into().ok()?) as usize,
            rest.get(4..)?,
        ),
    };
    let header = std::str::from_utf8(rest.get(..len.min(rest.len()))?).ok()?;
    let after = &header[header.find("'shape'")? + "'shape'".len()..];
    let open = after.find('(')?;
    let close = after[open..].find(')')? + open;
    Some(
        after[open + 1..close]
            .split(',')
            .map(str::trim)
            .filter(|d| !d.is_empty())
            .collect(),
    )
}

/// Refuse a header shape whose element count overflows a 64-bit integer: npyz would wrap
/// it (or, in a debug build, panic).
fn check_npy_shape(path: &Path, bytes: &[u8]) -> CliResult<()> {
    let Some(dims) = raw_npy_shape(bytes) else {
        return Ok(());
    };
    let mut total = Some(1u64);
    for d in &dims {
        // a dimension that is not a number is npyz's to report
        let Ok(d) = d.parse::<u128>() else {
            if d.bytes().all(|b| b.is_ascii_digit()) {
                total = None; // too many digits even for u128
                break;
            }
            return Ok(());
        };
        total = total.and_then(|t| t.checked_mul(u64::try_from(d).ok()?));
        if total.is_none() {
            break;
        }
    }
    if total.is_none() {
        return Err(CliError::file(
            path,
            format!(
                "the header's shape ({}) is impossibly large: its element count overflows 64 bits (the file holds {} bytes)",
                dims.join(", "),
                bytes.len()
            ),
        ));
    }
    Ok(())
}

/// A numeric `.npy` array as f64 with its shape.
fn read_npy_f64(path: &Path) -> CliResult<(Vec<u64>, Vec<f64>)> {
    let mut bytes = Vec::new();
    open(path)?
        .read_to_end(&mut bytes)
        .map_err(|e| CliError::file(path, format!("cannot read: {e}")))?;
    check_npy_shape(path, &bytes)?;
    let npy =
        npyz::NpyFile::new(&bytes[..]).map_err(|e| CliError::file(path, npy_header_problem(&e)))?;
    let shape = npy.shape().to_vec();
    let order = npy.order();
    let dtype = npy.dtype();
    let type_str = match &dtype {
        npyz::DType::Plain(t) => t.to_string(),
        _ => {
            return Err(CliError::file(
                path,
                "structured .npy arrays are not supported",
            ));
        }
    };
    // the header's shape must fit the data that follows (a product that overflows would
    // otherwise wrap around to a small number)
    let total = shape.iter().try_fold(1u64, |a, &d| a.checked_mul(d));
    let item = npy.dtype().num_bytes().unwrap_or(0) as u64;
    let held = bytes.len() as u64;
    match total.and_then(|t| t.checked_mul(item)) {
        None => {
            return Err(CliError::file(
                path,
                format!(
                    "the header's shape {} is impossibly large (the file holds {held} bytes)",
                    shape_str(&shape)
                ),
            ));
        }
        Some(need) if need > held => {
            return Err(CliError::file(
                path,
                format!(
                    "the header's shape {} needs {need} bytes of data, but the file holds {held}",
                    shape_str(&shape)
                ),
            ));
        }
        Some(_) => {}
    }
    let data: Vec<f64> = match type_str.trim_start_matches(['<', '>', '|', '=']) {
        "f8" => npy.into_vec::<f64>().map_err(|e| bad_npy(path, e))?,
        "f4" => npy
            .into_vec::<f32>()
            .map_err(|e| bad_npy(path, e))?
            .into_iter()
            .map(f64::from)
            .collect(),
        "i8" => npy
            .into_vec::<i64>()
            .map_err(|e| bad_npy(path, e))?
            .into_iter()
            .map(|x| x as f64)
            .collect(),
        "i4" => npy
            .into_vec::<i32>()
            .map_err(|e| bad_npy(path, e))?
            .into_iter()
            .map(f64::from)
            .collect(),
        _ => {
            return Err(CliError::file(
                path,
                format!(
                    "dtype {} is not supported (use float64, float32, int64 or int32)",
                    dtype_name(&type_str)
                ),
            ));
        }
    };
    // Fortran order: transpose 2D data into row-major
    if order == npyz::Order::Fortran && shape.len() == 2 {
        let (r, c) = (shape[0] as usize, shape[1] as usize);
        let mut t = vec![0.0; r * c];
        for i in 0..r {
            for j in 0..c {
                t[i * c + j] = data[j * r + i];
            }
        }
        return Ok((shape, t));
    }
    Ok((shape, data))
}

fn bad_npy(path: &Path, e: impl std::fmt::Display) -> CliError {
    CliError::file(path, format!("cannot decode .npy data ({e})"))
}

/// One row of a CSV file: its 1-based line number in the file and its numbers.
struct CsvRow {
    line: usize,
    values: Vec<f64>,
}

/// The cells of a CSV line: comma-separated when it has a comma, else whitespace-separated;
/// cells may be wrapped in double quotes (as Excel and pandas write them).
fn csv_cells(t: &str) -> Vec<&str> {
    let cells: Vec<&str> = if t.contains(',') {
        t.split(',').map(str::trim).collect()
    } else {
        t.split_whitespace().collect()
    };
    cells
        .into_iter()
        .map(|c| {
            c.strip_prefix('"')
                .and_then(|c| c.strip_suffix('"'))
                .map_or(c, str::trim)
        })
        .collect()
}

/// The separator a line uses instead of `,` or whitespace, when it has one of the usual
/// others (`;`, `|`) between numbers.
fn foreign_separator(t: &str) -> Option<char> {
    [';', '|'].into_iter().find(|&sep| {
        t.contains(sep)
            && !t.contains(',')
            && t.split(sep).all(|c| {
                let c = c.trim().trim_matches('"');
                c.is_empty() || c.parse::<f64>().is_ok()
            })
    })
}

/// Rows of numbers from a CSV file: comma-separated (or whitespace), cells optionally in
/// double quotes, blank lines and `#` comments skipped, a UTF-8 byte-order mark ignored.
/// Only the first line that is not blank or a comment may be a header (no cell a number);
/// every later line must hold numbers. Messages name 1-based file lines and columns.
fn read_csv_rows(path: &Path) -> CliResult<Vec<CsvRow>> {
    let reader = BufReader::new(open(path)?);
    let mut rows = Vec::new();
    let mut first = true;
    for (k, line) in reader.lines().enumerate() {
        let lineno = k + 1;
        let line = line.map_err(|e| CliError::file(path, format!("cannot read: {e}")))?;
        let line = if k == 0 {
            line.strip_prefix('\u{feff}').unwrap_or(&line).to_string()
        } else {
            line
        };
        if line.trim_end_matches('\r').contains('\r') {
            return Err(CliError::file(
                path,
                format!(
                    "line {lineno}: lines end in a bare carriage return (old Mac style): \
                     convert the line endings to LF or CRLF"
                ),
            ));
        }
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        if let Some(sep) = foreign_separator(t) {
            return Err(CliError::file(
                path,
                format!(
                    "line {lineno}: expected comma- or whitespace-separated numbers, found '{sep}'"
                ),
            ));
        }
        let cells = csv_cells(t);
        let parsed: Result<Vec<f64>, usize> = cells
            .iter()
            .enumerate()
            .map(|(k, c)| c.parse::<f64>().map_err(|_| k))
            .collect();
        let was_first = std::mem::replace(&mut first, false);
        match parsed {
            Ok(values) => rows.push(CsvRow {
                line: lineno,
                values,
            }),
            // the first line may be a header: no cell of it is a number
            Err(_) if was_first && cells.iter().all(|c| c.parse::<f64>().is_err()) => {
                check_header(path, lineno, &cells)?;
            }
            Err(k) => {
                let header = cells.iter().all(|c| c.parse::<f64>().is_err());
                return Err(CliError::file(
                    path,
                    format!(
                        "line {lineno}, column {}: '{}' is not a number{}",
                        k + 1,
                        cells[k].escape_default(),
                        if header {
                            " (only the first line may be a header)"
                        } else if cells[k].contains(';') {
                            " (separate numbers with , or whitespace, and use . as the decimal point)"
                        } else {
                            ""
                        }
                    ),
                ));
            }
        }
    }
    Ok(rows)
}

/// Columns are read by position (x, y, then the weight), so a header that names them in
/// another order, or has an unnamed column (pandas' `to_csv` writes its index as one), is
/// refused rather than misread. Other names (`px,py`) are taken as labels.
fn check_header(path: &Path, lineno: usize, cells: &[&str]) -> CliResult<()> {
    let at = |name: &str| cells.iter().position(|c| c.eq_ignore_ascii_case(name));
    let misplaced = matches!(at("x"), Some(k) if k != 0) || matches!(at("y"), Some(k) if k != 1);
    if cells.iter().any(|c| c.is_empty()) || misplaced {
        let hint = if cells.first().is_some_and(|c| c.is_empty()) {
            " (an index column? pandas: to_csv(index=False))"
        } else {
            ""
        };
        return Err(CliError::file(
            path,
            format!(
                "line {lineno}: the header '{}' does not name the columns x, y[, weight] in \
                 that order, and columns are read by position{hint}",
                cells.join(",").escape_default()
            ),
        ));
    }
    Ok(())
}

/// Read a point set from `.npy` ((m, 2) or (m, 3) float) or `.csv` (x, y[, w]).
pub fn read_points(path: &Path) -> CliResult<PointSet> {
    let cols_err = |cols: usize| {
        CliError::file(
            path,
            format!("expected 2 columns (x, y) or 3 (x, y, weight), got {cols}"),
        )
    };
    let (cols, data) = match input_format(path, "point-set")? {
        "npy" => {
            let (shape, data) = read_npy_f64(path)?;
            if shape.len() != 2 {
                return Err(CliError::file(
                    path,
                    format!(
                        "expected a 2-D array (m, 2) or (m, 3), got shape {}",
                        shape_str(&shape)
                    ),
                ));
            }
            let cols = shape[1] as usize;
            if cols != 2 && cols != 3 {
                return Err(cols_err(cols));
            }
            if let Some(k) = data.iter().position(|v| !v.is_finite()) {
                return Err(CliError::file(
                    path,
                    format!(
                        "element [{}, {}] is {} (coordinates must be finite)",
                        k / cols,
                        k % cols,
                        data[k]
                    ),
                ));
            }
            (cols, data)
        }
        _ => {
            let rows = read_csv_rows(path)?;
            let cols = rows.first().map_or(2, |r| r.values.len());
            if let Some(r) = rows.iter().find(|r| r.values.len() != cols) {
                return Err(CliError::file(
                    path,
                    format!(
                        "line {} has {}, line {} has {cols}",
                        r.line,
                        columns(r.values.len()),
                        rows[0].line
                    ),
                ));
            }
            if cols != 2 && cols != 3 {
                return Err(cols_err(cols));
            }
            for r in &rows {
                if let Some(j) = r.values.iter().position(|v| !v.is_finite()) {
                    return Err(CliError::file(
                        path,
                        format!(
                            "line {}, column {} is {} (coordinates must be finite)",
                            r.line,
                            j + 1,
                            r.values[j]
                        ),
                    ));
                }
            }
            (cols, rows.into_iter().flat_map(|r| r.values).collect())
        }
    };
    if data.is_empty() {
        return Err(CliError::file(path, "the point set is empty"));
    }
    let points = data.chunks(cols).map(|r| [r[0], r[1]]).collect();
    let weights = (cols == 3).then(|| data.chunks(cols).map(|r| r[2]).collect());
    Ok(PointSet { points, weights })
}

/// Read a permutation: `.npy` integer (m,) or `.csv` one index a line.
pub fn read_perm(path: &Path) -> CliResult<Vec<usize>> {
    // each value with how a message names it
    let values: Vec<(String, f64)> = match input_format(path, "permutation")? {
        "npy" => {
            let (shape, data) = read_npy_f64(path)?;
            if shape.len() != 1 {
                return Err(CliError::file(
                    path,
                    format!(
                        "expected a 1-D integer array, got shape {}",
                        shape_str(&shape)
                    ),
                ));
            }
            data.into_iter()
                .enumerate()
                .map(|(i, v)| (format!("entry {i}"), v))
                .collect()
        }
        _ => {
            let rows = read_csv_rows(path)?;
            if let Some(r) = rows.iter().find(|r| r.values.len() != 1) {
                return Err(CliError::file(
                    path,
                    format!(
                        "line {} has {} values: a permutation holds one index a line",
                        r.line,
                        r.values.len()
                    ),
                ));
            }
            rows.into_iter()
                .map(|r| (format!("line {}", r.line), r.values[0]))
                .collect()
        }
    };
    values
        .iter()
        .map(|(at, v)| {
            let v = *v;
            if v >= 0.0 && v.fract() == 0.0 && v < usize::MAX as f64 {
                Ok(v as usize)
            } else {
                Err(CliError::file(
                    path,
                    format!("{at} is {}, not an index", num(v)),
                ))
            }
        })
        .collect()
}

/// A temporary path beside `dest`, renamed onto it once written (see [`write_atomic`]).
fn temp_beside(dest: &Path) -> PathBuf {
    let name = dest.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    dest.with_file_name(format!(".{name}.tmp{}", std::process::id()))
}

/// Write `bytes` to `dest` atomically (temporary file + rename).
pub fn write_atomic(
    dest: &Path,
    write: impl FnOnce(&mut fs::File) -> std::io::Result<()>,
) -> CliResult<()> {
    check_output_dir(dest)?;
    let tmp = temp_beside(dest);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        write(&mut f)?;
        f.flush()?;
        f.sync_all()?;
        fs::rename(&tmp, dest)
    })();
    result.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        CliError::file(dest, format!("cannot write: {e}"))
    })
}

/// Whether an array output is written as CSV (a `.csv` or `.txt` name, the text formats the
/// readers accept) rather than `.npy`.
fn writes_csv(dest: &Path) -> bool {
    matches!(extension(dest).as_str(), "csv" | "txt")
}

/// A number for a CSV output: the shortest text that reads back to the same f64.
fn csv_num(x: f64) -> String {
    if x == 0.0 || (1e-4..1e15).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Write an int64 (m,) array: `.npy`, or one index a line for a `.csv`/`.txt` name.
pub fn write_npy_i64(dest: &Path, data: &[i64]) -> CliResult<()> {
    if writes_csv(dest) {
        return write_atomic(dest, |f| {
            let mut w = std::io::BufWriter::new(f);
            for v in data {
                writeln!(w, "{v}")?;
            }
            w.flush()
        });
    }
    write_atomic(dest, |f| {
        let mut w = npyz::WriteOptions::new()
            .default_dtype()
            .shape(&[data.len() as u64])
            .writer(std::io::BufWriter::new(f))
            .begin_nd()?;
        w.extend(data.iter().copied())?;
        w.finish()
    })
}

/// Write a float64 (rows, cols) array from row-major data: `.npy`, or comma-separated rows
/// (no header, numbers that read back exactly) for a `.csv`/`.txt` name.
pub fn write_npy_f64(dest: &Path, rows: usize, cols: usize, data: &[f64]) -> CliResult<()> {
    debug_assert_eq!(rows * cols, data.len());
    if writes_csv(dest) {
        return write_atomic(dest, |f| {
            let mut w = std::io::BufWriter::new(f);
            for row in data.chunks(cols.max(1)) {
                let cells: Vec<String> = row.iter().map(|&v| csv_num(v)).collect();
                writeln!(w, "{}", cells.join(","))?;
            }
            w.flush()
        });
    }
    write_atomic(dest, |f| {
        let mut w = npyz::WriteOptions::new()
            .default_dtype()
            .shape(&[rows as u64, cols as u64])
            .writer(std::io::BufWriter::new(f))
            .begin_nd()?;
        w.extend(data.iter().copied())?;
        w.finish()
    })
}

/// Refuse to start an array output (point set, permutation, plan) that could not be read
/// back: its name must end in `.npy` (numpy binary) or `.csv`/`.txt` (text, written as CSV),
/// and its directory must exist. Checked before any work is done.
pub fn check_output(dest: &Path) -> CliResult<()> {
    match extension(dest).as_str() {
        "npy" | "csv" | "txt" => {}
        "" => {
            return Err(CliError::file(
                dest,
                "the output has no extension: name it .npy (or .csv for text)",
            ));
        }
        other => {
            return Err(CliError::file(
                dest,
                format!("cannot write '.{other}' files: name the output .npy (or .csv for text)"),
            ));
        }
    }
    check_output_dir(dest)
}

/// Refuse to start when an output's directory is missing (before any work is done).
pub fn check_output_dir(dest: &Path) -> CliResult<()> {
    match dest.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(dir) if !dir.is_dir() => {
            Err(CliError::file(dest, "the output directory does not exist"))
        }
        _ => Ok(()),
    }
}

/// Read a point set that must have exactly two columns (x, y): spline centers and values.
pub fn read_xy(path: &Path) -> CliResult<Vec<[f64; 2]>> {
    let set = read_points(path)?;
    if set.weights.is_some() {
        return Err(CliError::file(
            path,
            "expected 2 columns (x, y), got 3 (this input takes no weight column)",
        ));
    }
    Ok(set.points)
}

/// Write a 16-bit gray PNG (`width × height` row-major values), atomically.
pub fn write_png_gray16(dest: &Path, width: u32, height: u32, pixels: &[u16]) -> CliResult<()> {
    use image::ImageEncoder;
    debug_assert_eq!(pixels.len(), width as usize * height as usize);
    // the encoder takes native-endian samples and swaps them into PNG's big-endian order
    let bytes: Vec<u8> = pixels.iter().flat_map(|v| v.to_ne_bytes()).collect();
    write_atomic(dest, |f| {
        image::codecs::png::PngEncoder::new(std::io::BufWriter::new(f))
            .write_image(&bytes, width, height, image::ExtendedColorType::L16)
            .map_err(std::io::Error::other)
    })
}

/// "1 column", "3 columns".
fn columns(n: usize) -> String {
    if n == 1 {
        "1 column".to_string()
    } else {
        format!("{n} columns")
    }
}

#[cfg(test)]
mod tests {
    use super::{csv_num, dtype_name, raw_npy_shape};

    #[test]
    fn csv_numbers_read_back_exactly_and_stay_short() {
        for x in [
            0.0,
            -0.0,
            0.1,
            -0.3,
            1.0 / 3.0,
            1e-5,
            123456.789,
            1e15,
            -2.5e-300,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
        ] {
            let s = csv_num(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
            assert!(s.len() <= 24, "{s}");
        }
    }

    #[test]
    fn dtype_names_say_what_numpy_calls_them() {
        assert_eq!(dtype_name("<f16"), "float128/longdouble ('<f16')");
        assert_eq!(dtype_name("<f2"), "float16 ('<f2')");
        assert_eq!(dtype_name("|u1"), "uint8 ('|u1')");
        assert_eq!(dtype_name(">c16"), "complex128 ('>c16')");
        assert_eq!(dtype_name("|b1"), "bool ('|b1')");
        assert_eq!(dtype_name("|O"), "object ('|O')");
    }

    #[test]
    fn raw_shapes_are_found_in_npy_headers() {
        let h =
            b"\x93NUMPY\x01\x00\x40\x00{'descr': '<f8', 'fortran_order': False, 'shape': (3, 2), }";
        assert_eq!(raw_npy_shape(h), Some(vec!["3", "2"]));
        let h =
            b"\x93NUMPY\x01\x00\x40\x00{'descr': '<f8', 'fortran_order': False, 'shape': (7,), }";
        assert_eq!(raw_npy_shape(h), Some(vec!["7"]));
        assert_eq!(raw_npy_shape(b"not numpy"), None);
    }
}
