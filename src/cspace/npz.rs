//! Reading `.npz` C-space files without trusting them. ndarray-npy's reader inflates an array
//! before its shape can be compared with anything, so a 9 MB file that inflates to 9 GB is
//! allocated at once; here each array's `.npy` header is read from the zip stream first, its
//! dtype, order and shape compared with the metadata and the memory available, and only then
//! are its bytes read. After reading, the contents are cross-checked: cells are 0 or 1, the
//! counts and content hashes recorded in `meta` hold, and the occupancy is the OR of the
//! factors. Anything else is refused with what is inconsistent.

use super::{first_difference_from_factors, sha256_hex, CSpace, Meta, FORMAT_VERSION};
use crate::files::{available_memory, open_input};
use crate::scene::GridAxis;
use crate::{Error, Result};
use std::io::{Read, Seek};
use std::path::Path;

/// Largest `meta` document read (bytes).
const MAX_META_BYTES: u64 = 64 << 20;

/// Largest `.npy` header read (bytes); NumPy writes a few hundred.
const MAX_HEADER_BYTES: usize = 1 << 16;

/// Reads and checks the `.npz` at `path`.
pub fn read_npz(path: &Path) -> Result<CSpace> {
    let (file, _) = open_input(path, u64::MAX)?;
    read_npz_from(std::io::BufReader::new(file), path)
}

/// Reads and checks a `.npz` held in memory; `path` names it in errors.
pub fn read_npz_bytes(bytes: &[u8], path: &Path) -> Result<CSpace> {
    read_npz_from(std::io::Cursor::new(bytes), path)
}

fn read_npz_from<R: Read + Seek>(reader: R, path: &Path) -> Result<CSpace> {
    let bad = |message: String| Error::CSpaceFile {
        path: path.into(),
        message,
    };
    let mut zip =
        zip::ZipArchive::new(reader).map_err(|e| bad(format!("not an .npz archive: {e}")))?;
    let meta_bytes = read_array(&mut zip, "meta", None, MAX_META_BYTES, &bad)?;
    let meta: Meta = serde_json::from_slice(&meta_bytes)
        .map_err(|e| bad(format!("`meta` is not cspace metadata: {e}")))?;
    if meta.format > FORMAT_VERSION {
        return Err(bad(format!(
            "written in format {} by cspace {}; this version reads format {FORMAT_VERSION}",
            meta.format, meta.cspace_version
        )));
    }
    let shape = check_meta(&meta).map_err(bad)?;
    let cells = cells_of(&shape).ok_or_else(|| bad("the grid has more than 2^64 cells".into()))?;
    let mut total = cells;
    let mut factor_shapes = Vec::with_capacity(meta.factors.len());
    for f in &meta.factors {
        let s: Vec<usize> = f.axes.iter().map(|&k| shape[k]).collect();
        total = total.saturating_add(cells_of(&s).unwrap_or(u64::MAX));
        factor_shapes.push(s);
    }
    let available = available_memory().unwrap_or(u64::MAX);
    if total > available {
        return Err(Error::TooLarge {
            what: format!("reading {}", path.display()),
            estimate: format!("{total} bytes of arrays (the grid and its factors)"),
            limit: format!("{available} bytes of memory available"),
            advice: "read it on a machine with more memory".into(),
        });
    }
    let occupancy = read_array(&mut zip, "occupancy", Some(&shape), cells, &bad)?;
    let mut factors = Vec::with_capacity(meta.factors.len());
    for (f, s) in meta.factors.iter().zip(&factor_shapes) {
        let limit = cells_of(s).unwrap_or(u64::MAX);
        factors.push(read_array(&mut zip, &f.array_name(), Some(s), limit, &bad)?);
    }
    let cspace = CSpace {
        meta,
        occupancy,
        factors,
    };
    check_contents(&cspace).map_err(bad)?;
    Ok(cspace)
}

fn cells_of(shape: &[usize]) -> Option<u64> {
    shape.iter().try_fold(1u64, |n, &k| n.checked_mul(k as u64))
}

/// The metadata's own consistency: axes that are grids, factors over existing axes. Returns
/// the grid's shape. Every reader applies it, of `.npz` files and of stores alike.
pub(crate) fn check_meta(meta: &Meta) -> Result<Vec<usize>, String> {
    if meta.axes.is_empty() {
        return Err("`meta.axes` is empty".into());
    }
    for (name, v) in [
        ("safe_distance", meta.safe_distance),
        ("point_spacing", meta.point_spacing),
    ] {
        if let Err(e) = crate::scene::sane::check(v, crate::scene::sane::Quantity::Size) {
            return Err(format!("`meta.{name}`: {e}"));
        }
    }
    for (k, a) in meta.axes.iter().enumerate() {
        let at = |m: String| format!("`meta.axes[{k}]` ({}): {m}", a.joint);
        for (name, v) in [("start", a.start), ("end", a.end), ("step", a.step)] {
            if !v.is_finite() {
                return Err(at(format!("{name} {v} is not a finite number")));
            }
        }
        if a.step <= 0.0 {
            return Err(at(format!("step {} is not positive", a.step)));
        }
        if a.count == 0 || a.end < a.start {
            return Err(at(format!(
                "count {} over {}..{} is not a grid",
                a.count, a.start, a.end
            )));
        }
        // `wraps` may be false on a full turn (a revolute joint whose limits are the turn),
        // never true on less.
        let expected = GridAxis::new(&a.joint, a.unit, a.start, a.end, a.step);
        if expected.count != a.count || (a.wraps && !expected.wraps) {
            return Err(at(format!(
                "count {} and wraps {} do not follow from {}:{}:{} (count {}, wraps {})",
                a.count, a.wraps, a.start, a.step, a.end, expected.count, expected.wraps
            )));
        }
        if meta.axes[..k].iter().any(|b| b.joint == a.joint) {
            return Err(at("the joint is an axis twice".into()));
        }
    }
    let n = meta.axes.len();
    for (i, f) in meta.factors.iter().enumerate() {
        let at = |m: String| format!("`meta.factors[{i}]` ({}--{}): {m}", f.a, f.b);
        if f.axes.is_empty() || f.axes.iter().any(|&k| k >= n) {
            return Err(at(format!(
                "axes {:?} are not axes of the grid (0..{n})",
                f.axes
            )));
        }
        if f.axes.windows(2).any(|w| w[0] >= w[1]) {
            return Err(at(format!("axes {:?} are not ascending", f.axes)));
        }
        if meta.factors[..i]
            .iter()
            .any(|g| g.array_name() == f.array_name())
        {
            return Err(at("the pair has two factors".into()));
        }
    }
    Ok(meta.axes.iter().map(|a| a.count).collect())
}

/// What the arrays must agree on with each other and with `meta`.
fn check_contents(c: &CSpace) -> Result<(), String> {
    let meta = &c.meta;
    let count = |cells: &[u8], name: &str| -> Result<u64, String> {
        match cells.iter().position(|&v| v > 1) {
            Some(i) => Err(format!(
                "`{name}` holds {} at flat index {i}: cells are 0 (free) or 1 (collision)",
                cells[i]
            )),
            None => Ok(cells.iter().map(|&v| u64::from(v)).sum()),
        }
    };
    let occupied = count(&c.occupancy, "occupancy")?;
    if occupied != meta.occupied_cells {
        return Err(format!(
            "`occupancy` has {occupied} occupied cells, `meta.occupied_cells` says {}",
            meta.occupied_cells
        ));
    }
    let hashed = meta.format >= 2;
    let check_hash = |recorded: &Option<String>, cells: &[u8], name: &str| match recorded {
        Some(h) if *h != sha256_hex(cells) => Err(format!(
            "`{name}` does not match its recorded SHA-256: the array was changed after it was \
             written"
        )),
        None if hashed => Err(format!("`{name}` has no recorded SHA-256 in `meta`")),
        _ => Ok(()),
    };
    check_hash(&meta.occupancy_sha256, &c.occupancy, "occupancy")?;
    for (f, cells) in meta.factors.iter().zip(&c.factors) {
        let name = f.array_name();
        let occupied = count(cells, &name)?;
        if occupied != f.occupied_cells {
            return Err(format!(
                "`{name}` has {occupied} occupied cells, its entry in `meta.factors` says {}",
                f.occupied_cells
            ));
        }
        check_hash(&f.sha256, cells, &name)?;
    }
    if !meta.factors.is_empty() {
        let factors: Vec<(&[usize], &[u8])> = meta
            .factors
            .iter()
            .zip(&c.factors)
            .map(|(f, cells)| (f.axes.as_slice(), cells.as_slice()))
            .collect();
        if let Some(i) = first_difference_from_factors(&c.shape(), &factors, &c.occupancy) {
            return Err(format!(
                "`occupancy` is not the OR of the pair factors (first at flat index {i}: {} in \
                 occupancy, {} in the factors)",
                c.occupancy[i],
                1 - c.occupancy[i]
            ));
        }
    }
    Ok(())
}

/// Reads array `name` (`name.npy` in the zip) of bytes: its header first, checked to be
/// `uint8` in C order of `shape` (any shape when `None`, within `limit` bytes), then its data.
fn read_array<R: Read + Seek>(
    zip: &mut zip::ZipArchive<R>,
    name: &str,
    shape: Option<&[usize]>,
    limit: u64,
    bad: &dyn Fn(String) -> Error,
) -> Result<Vec<u8>> {
    let mut entry = zip
        .by_name(&format!("{name}.npy"))
        .map_err(|e| bad(format!("no `{name}` array: {e}")))?;
    let header = read_header(&mut entry).map_err(|m| bad(format!("`{name}`: {m}")))?;
    if !matches!(header.descr.as_str(), "|u1" | "<u1" | ">u1" | "u1") {
        return Err(bad(format!(
            "`{name}` must be uint8 ('|u1'), found '{}'",
            header.descr
        )));
    }
    if header.fortran_order {
        return Err(bad(format!(
            "`{name}` is stored in Fortran order; cspace writes and reads C order"
        )));
    }
    if let Some(expected) = shape {
        if header.shape != expected {
            return Err(bad(format!(
                "`{name}` has shape {:?}, the axes in `meta` say {expected:?}",
                header.shape
            )));
        }
    }
    let len = cells_of(&header.shape)
        .filter(|&n| n <= limit)
        .ok_or_else(|| {
            bad(format!(
                "`{name}` of shape {:?} is larger than the {limit} bytes allowed for it",
                header.shape
            ))
        })?;
    let mut data = vec![0u8; len as usize];
    entry
        .read_exact(&mut data)
        .map_err(|e| bad(format!("`{name}` ends early: {e}")))?;
    let mut rest = [0u8; 1];
    if entry
        .read(&mut rest)
        .map_err(|e| bad(format!("`{name}`: {e}")))?
        != 0
    {
        return Err(bad(format!(
            "`{name}` has more bytes than its shape {:?} holds",
            header.shape
        )));
    }
    Ok(data)
}

struct NpyHeader {
    descr: String,
    fortran_order: bool,
    shape: Vec<usize>,
}

fn read_header(r: &mut impl Read) -> Result<NpyHeader, String> {
    let mut magic = [0u8; 8];
    r.read_exact(&mut magic)
        .map_err(|e| format!("no .npy header: {e}"))?;
    if &magic[..6] != b"\x93NUMPY" {
        return Err("not a .npy array (bad magic)".into());
    }
    let len = match magic[6] {
        1 => {
            let mut b = [0u8; 2];
            r.read_exact(&mut b).map_err(|e| e.to_string())?;
            usize::from(u16::from_le_bytes(b))
        }
        2 | 3 => {
            let mut b = [0u8; 4];
            r.read_exact(&mut b).map_err(|e| e.to_string())?;
            u32::from_le_bytes(b) as usize
        }
        v => return Err(format!(".npy version {v} is not one NumPy writes")),
    };
    if len > MAX_HEADER_BYTES {
        return Err(format!("a .npy header of {len} bytes"));
    }
    let mut text = vec![0u8; len];
    r.read_exact(&mut text).map_err(|e| e.to_string())?;
    let text = String::from_utf8(text).map_err(|_| "the .npy header is not text".to_string())?;
    let value_after = |key: &str| -> Result<&str, String> {
        let at = text
            .find(&format!("'{key}'"))
            .ok_or_else(|| format!("the .npy header has no '{key}'"))?;
        let rest = &text[at + key.len() + 2..];
        Ok(rest.trim_start().trim_start_matches(':').trim_start())
    };
    let descr = value_after("descr")?;
    let descr = descr
        .strip_prefix('\'')
        .and_then(|d| d.split_once('\''))
        .map(|(d, _)| d.to_string())
        .ok_or("the .npy header's 'descr' is not a string")?;
    let fortran_order = value_after("fortran_order")?.starts_with("True");
    let shape = value_after("shape")?;
    let shape = shape
        .strip_prefix('(')
        .and_then(|s| s.split_once(')'))
        .map(|(s, _)| s)
        .ok_or("the .npy header's 'shape' is not a tuple")?;
    let shape = shape
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<usize>()
                .map_err(|_| format!("the .npy shape holds `{s}`"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(NpyHeader {
        descr,
        fortran_order,
        shape,
    })
}
