//! VTK XML UnstructuredGrid (`.vtu`) snapshots of the balls for ParaView, and the
//! `.pvd` collection that strings them into a time series.
//!
//! Each particle is a `VTK_VERTEX` cell (type 1) at its ball centre; the caller gives
//! the point-data arrays ([`VtuWriter`]), or [`write_balls_vtu`] writes the usual ones.
//!
//! **Encoding: inline base64 binary** (`format="binary"`, `byte_order="LittleEndian"`,
//! `header_type="UInt64"`, no compression). Each `DataArray` holds the base64 of an
//! 8-byte little-endian byte count followed by the raw little-endian values. It keeps
//! every value bit for bit (NaN and infinities included, which an ASCII VTK reader
//! does not accept), is a third of the size of shortest round-trip decimal text, and
//! is the format ParaView itself writes; the file stays well-formed XML. Bytes are
//! written little-endian explicitly, so a file is the same on every platform.
//!
//! A [`PvdWriter`] rewrites its whole index after every added snapshot (to a
//! temporary file, then renamed over the index), so the `.pvd` is complete and valid
//! whenever a run stops.

use crate::dem::world::World;
use crate::dem::world::ball::NO_ROCK;
use crate::error::{Error, Result};
use base64::Engine as _;
use base64::engine::general_purpose::STANDARD as BASE64;
use glam::DVec3;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// VTK cell type of a single point.
const VTK_VERTEX: u8 = 1;

/// One `DataArray`: VTK type name, components per tuple, raw little-endian bytes.
#[derive(Clone, Debug)]
struct Array {
    name: String,
    vtk_type: &'static str,
    components: usize,
    bytes: Vec<u8>,
}

impl Array {
    fn new<T: Copy, const N: usize>(
        name: &str,
        vtk_type: &'static str,
        components: usize,
        values: &[T],
        le: impl Fn(T) -> [u8; N],
    ) -> Self {
        Array {
            name: name.to_string(),
            vtk_type,
            components,
            bytes: values.iter().flat_map(|&v| le(v)).collect(),
        }
    }

    /// The base64 payload: byte count (UInt64 LE) followed by the data.
    fn encoded(&self) -> String {
        let mut raw = Vec::with_capacity(8 + self.bytes.len());
        raw.extend_from_slice(&(self.bytes.len() as u64).to_le_bytes());
        raw.extend_from_slice(&self.bytes);
        BASE64.encode(raw)
    }

    fn write_xml(&self, out: &mut String, indent: &str, with_name: bool) {
        let _ = write!(out, "{indent}<DataArray type=\"{}\"", self.vtk_type);
        if with_name {
            let _ = write!(out, " Name=\"{}\"", xml_escape(&self.name));
        }
        let _ = writeln!(
            out,
            " NumberOfComponents=\"{}\" format=\"binary\">",
            self.components
        );
        let _ = writeln!(out, "{indent}  {}", self.encoded());
        let _ = writeln!(out, "{indent}</DataArray>");
    }
}

fn flatten(v: &[DVec3]) -> Vec<f64> {
    v.iter().flat_map(|p| p.to_array()).collect()
}

/// Escape the five XML special characters for an attribute value.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Write `text` to `path` through a temporary file beside it, so a reader (or a run
/// that stops mid-write) never sees a half-written file.
fn write_atomically(path: &Path, text: &str) -> Result<()> {
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// A `.vtu` file of points (one `VTK_VERTEX` cell each) with named point-data arrays.
///
/// ```no_run
/// # use backfill_creep::io::output::vtu::VtuWriter;
/// # use glam::DVec3;
/// let centres = [DVec3::ZERO, DVec3::X];
/// VtuWriter::new(&centres)
///     .scalar_f64("radius", &[0.5, 0.5])?
///     .vector("velocity", &[DVec3::Z, DVec3::ZERO])?
///     .write("balls.vtu".as_ref())?;
/// # Ok::<(), backfill_creep::Error>(())
/// ```
///
/// Every array must have one value (or vector) per point and a name not used before;
/// otherwise the adding method returns an [`Error::Argument`].
#[derive(Clone, Debug)]
pub struct VtuWriter {
    n: usize,
    points: Array,
    arrays: Vec<Array>,
}

impl VtuWriter {
    /// Points at `points` (ball centres), no point data yet.
    pub fn new(points: &[DVec3]) -> Self {
        VtuWriter {
            n: points.len(),
            points: Array::new("Points", "Float64", 3, &flatten(points), f64::to_le_bytes),
            arrays: Vec::new(),
        }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.n
    }

    /// No points?
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    fn add(mut self, array: Array, tuples: usize) -> Result<Self> {
        if tuples != self.n {
            return Err(Error::argument(
                array.name,
                format!("{tuples} values for {} points: give one per point", self.n),
            ));
        }
        if self.arrays.iter().any(|a| a.name == array.name) {
            return Err(Error::argument(
                array.name,
                "duplicate point-data array name",
            ));
        }
        self.arrays.push(array);
        Ok(self)
    }

    fn scalar<T: Copy, const N: usize>(
        self,
        name: &str,
        vtk_type: &'static str,
        values: &[T],
        le: impl Fn(T) -> [u8; N],
    ) -> Result<Self> {
        let a = Array::new(name, vtk_type, 1, values, le);
        self.add(a, values.len())
    }

    /// A `Float64` scalar array.
    pub fn scalar_f64(self, name: &str, values: &[f64]) -> Result<Self> {
        self.scalar(name, "Float64", values, f64::to_le_bytes)
    }

    /// A `UInt32` scalar array.
    pub fn scalar_u32(self, name: &str, values: &[u32]) -> Result<Self> {
        self.scalar(name, "UInt32", values, u32::to_le_bytes)
    }

    /// An `Int32` scalar array.
    pub fn scalar_i32(self, name: &str, values: &[i32]) -> Result<Self> {
        self.scalar(name, "Int32", values, i32::to_le_bytes)
    }

    /// A `UInt64` scalar array (ball ids).
    pub fn scalar_u64(self, name: &str, values: &[u64]) -> Result<Self> {
        self.scalar(name, "UInt64", values, u64::to_le_bytes)
    }

    /// An `Int64` scalar array.
    pub fn scalar_i64(self, name: &str, values: &[i64]) -> Result<Self> {
        self.scalar(name, "Int64", values, i64::to_le_bytes)
    }

    /// A `Float64` 3-vector array.
    pub fn vector(self, name: &str, values: &[DVec3]) -> Result<Self> {
        let a = Array::new(name, "Float64", 3, &flatten(values), f64::to_le_bytes);
        self.add(a, values.len())
    }

    /// The file's text.
    pub fn to_xml(&self) -> String {
        let n = self.n;
        let mut s = String::new();
        s.push_str("<?xml version=\"1.0\"?>\n");
        s.push_str(
            "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" \
             header_type=\"UInt64\">\n",
        );
        s.push_str("  <UnstructuredGrid>\n");
        let _ = writeln!(
            s,
            "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
        );
        s.push_str("      <PointData>\n");
        for a in &self.arrays {
            a.write_xml(&mut s, "        ", true);
        }
        s.push_str("      </PointData>\n      <Points>\n");
        self.points.write_xml(&mut s, "        ", false);
        s.push_str("      </Points>\n      <Cells>\n");
        let idx: Vec<i64> = (0..n as i64).collect();
        let ends: Vec<i64> = (1..=n as i64).collect();
        let cells = [
            Array::new("connectivity", "Int64", 1, &idx, i64::to_le_bytes),
            Array::new("offsets", "Int64", 1, &ends, i64::to_le_bytes),
            Array::new("types", "UInt8", 1, &vec![VTK_VERTEX; n], |t: u8| [t]),
        ];
        for a in &cells {
            a.write_xml(&mut s, "        ", true);
        }
        s.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        s
    }

    /// Write the file (through a temporary file, renamed into place).
    pub fn write(&self, path: &Path) -> Result<()> {
        write_atomically(path, &self.to_xml())
    }
}

/// Write the balls of `world` as a `.vtu`: points at the centres, point data `id`
/// (UInt64), `radius` (m), `material` (index into the material table, UInt32), `rock`
/// (Int64, only when given: one body id per ball, e.g. -1 for matrix), `velocity`
/// (m/s) and `displacement` (m, since the reference state).
pub fn write_balls_vtu(path: &Path, world: &World, rock: Option<&[i64]>) -> Result<()> {
    let b = &world.balls;
    let mut w = VtuWriter::new(&b.pos)
        .scalar_u64("id", &b.id)?
        .scalar_f64("radius", &b.radius)?
        .scalar_u32("material", &b.material)?;
    if let Some(rock) = rock {
        w = w.scalar_i64("rock", rock)?;
    }
    w.vector("velocity", &b.vel)?
        .vector("displacement", &b.disp)?
        .write(path)
}

/// A ParaView `.pvd` collection: a list of (time, file) rewritten in full after each
/// [`add`](PvdWriter::add), so it is a valid index of what was written so far.
#[derive(Clone, Debug)]
pub struct PvdWriter {
    path: PathBuf,
    entries: Vec<(f64, String)>,
}

impl PvdWriter {
    /// Start a collection at `path` and write it (empty) now.
    pub fn create(path: impl Into<PathBuf>) -> Result<Self> {
        let w = PvdWriter {
            path: path.into(),
            entries: Vec::new(),
        };
        w.write()?;
        Ok(w)
    }

    /// Continue a collection at `path` with the `entries` written so far (a resumed
    /// run), and rewrite the index now.
    pub fn resume(path: impl Into<PathBuf>, entries: Vec<(f64, String)>) -> Result<Self> {
        let w = PvdWriter {
            path: path.into(),
            entries,
        };
        w.write()?;
        Ok(w)
    }

    /// The index's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The (time, file) entries so far, in the order added.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// Add a snapshot at `time` (s, finite) and rewrite the index. `file` is stored as
    /// given with `/` separators; ParaView resolves a relative one against the `.pvd`'s
    /// folder, so give it relative to that (e.g. `balls_000010.vtu`).
    pub fn add(&mut self, time: f64, file: &Path) -> Result<()> {
        if !time.is_finite() {
            return Err(Error::argument("time", format!("{time}: must be finite")));
        }
        let file = file.to_string_lossy().replace('\\', "/");
        self.entries.push((time, file));
        self.write()
    }

    /// The index's text. Times are written in shortest round-trip form.
    pub fn to_xml(&self) -> String {
        let mut s = String::from("<?xml version=\"1.0\"?>\n");
        s.push_str("<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n");
        s.push_str("  <Collection>\n");
        for (t, f) in &self.entries {
            let _ = writeln!(
                s,
                "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{}\"/>",
                xml_escape(f)
            );
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        s
    }

    fn write(&self) -> Result<()> {
        write_atomically(&self.path, &self.to_xml())
    }
}

/// Rock id per ball for VTU output (−1 for matrix balls).
pub fn rock_id_per_ball(w: &World) -> Vec<i64> {
    w.balls
        .rock
        .iter()
        .map(|&r| if r == NO_ROCK { -1 } else { r as i64 })
        .collect()
}
