//! A small VTK XML UnstructuredGrid (`.vtu`) writer with raw binary appended data, and the
//! ParaView collection (`.pvd`) index that makes a time series of them.
//!
//! Particles are written as `VTK_VERTEX` cells. Binary appended data with a `UInt64` header is
//! about four times smaller than ASCII and is read by ParaView 5.x and VisIt.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// One point-data array: a name, the number of components and the values (length
/// `components × points`).
pub struct DataArray<'a> {
    /// Array name as shown in ParaView.
    pub name: &'a str,
    /// Components per point (1 for scalars, 3 for vectors).
    pub components: usize,
    /// Values, point-major.
    pub values: Values,
}

/// Array storage.
pub enum Values {
    /// 64-bit floats.
    F64(Vec<f64>),
    /// 32-bit signed integers.
    I32(Vec<i32>),
}

impl Values {
    fn type_name(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::I32(_) => "Int32",
        }
    }

    fn byte_len(&self) -> usize {
        match self {
            Values::F64(v) => v.len() * 8,
            Values::I32(v) => v.len() * 4,
        }
    }

    fn write(&self, w: &mut impl Write) -> io::Result<()> {
        match self {
            Values::F64(v) => v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes())),
            Values::I32(v) => v.iter().try_for_each(|x| w.write_all(&x.to_le_bytes())),
        }
    }
}

/// Writes a point cloud with its point data to `path`.
pub fn write_vtu(path: &Path, points: &[[f64; 3]], arrays: &[DataArray<'_>]) -> io::Result<()> {
    let n = points.len();
    let coords = Values::F64(points.iter().flat_map(|p| p.iter().copied()).collect());
    let connectivity = Values::I32((0..n as i32).collect());
    let offsets = Values::I32((1..=n as i32).collect());
    let types: Vec<u8> = vec![1; n]; // VTK_VERTEX
    let mut xml = String::new();
    let mut offset = 0usize;
    let mut header = |xml: &mut String, name: &str, ty: &str, comps: usize, bytes: usize| {
        xml.push_str(&format!(
            "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"appended\" offset=\"{offset}\"/>\n"
        ));
        offset += 8 + bytes;
    };
    xml.push_str("<?xml version=\"1.0\"?>\n");
    xml.push_str("<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
    xml.push_str("  <UnstructuredGrid>\n");
    xml.push_str(&format!(
        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n"
    ));
    xml.push_str("      <PointData>\n");
    for a in arrays {
        debug_assert_eq!(a.values.byte_len() % n.max(1), 0);
        header(
            &mut xml,
            a.name,
            a.values.type_name(),
            a.components,
            a.values.byte_len(),
        );
    }
    xml.push_str("      </PointData>\n      <Points>\n");
    header(&mut xml, "Points", "Float64", 3, coords.byte_len());
    xml.push_str("      </Points>\n      <Cells>\n");
    header(
        &mut xml,
        "connectivity",
        "Int32",
        1,
        connectivity.byte_len(),
    );
    header(&mut xml, "offsets", "Int32", 1, offsets.byte_len());
    header(&mut xml, "types", "UInt8", 1, types.len());
    xml.push_str("      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n");
    xml.push_str("  <AppendedData encoding=\"raw\">\n   _");
    let file = std::fs::File::create(path)?;
    let mut w = io::BufWriter::new(file);
    w.write_all(xml.as_bytes())?;
    for a in arrays {
        w.write_all(&(a.values.byte_len() as u64).to_le_bytes())?;
        a.values.write(&mut w)?;
    }
    for v in [&coords, &connectivity, &offsets] {
        w.write_all(&(v.byte_len() as u64).to_le_bytes())?;
        v.write(&mut w)?;
    }
    w.write_all(&(types.len() as u64).to_le_bytes())?;
    w.write_all(&types)?;
    w.write_all(b"\n  </AppendedData>\n</VTKFile>\n")?;
    w.flush()?;
    Ok(())
}

/// A ParaView collection: the list of `(time, file)` entries of a series.
#[derive(Debug, Clone, Default)]
pub struct Pvd {
    entries: Vec<(f64, String)>,
}

impl Pvd {
    /// Adds a snapshot (its path relative to the `.pvd`).
    pub fn push(&mut self, time: f64, file: String) {
        self.entries.push((time, file));
    }

    /// Number of snapshots.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// The snapshots: time and file.
    pub fn entries(&self) -> &[(f64, String)] {
        &self.entries
    }

    /// A collection holding `entries`.
    pub fn from_entries(entries: Vec<(f64, String)>) -> Self {
        Pvd { entries }
    }

    /// True when there is no snapshot.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Writes the collection atomically (temporary file, then rename), so a reader never sees
    /// a half-written index.
    pub fn write(&self, path: &Path) -> io::Result<()> {
        let mut s = String::from(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
        );
        for (t, f) in &self.entries {
            s.push_str(&format!(
                "    <DataSet timestep=\"{t:.9e}\" group=\"\" part=\"0\" file=\"{f}\"/>\n"
            ));
        }
        s.push_str("  </Collection>\n</VTKFile>\n");
        write_atomic(path, s.as_bytes())
    }
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut tmp = PathBuf::from(path);
    let name = format!(
        ".{}.tmp",
        path.file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default()
    );
    tmp.set_file_name(name);
    {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
    }
    std::fs::rename(&tmp, path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appended_offsets_point_at_each_block() {
        let dir = std::env::temp_dir().join(format!("geosph-vtu-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("a.vtu");
        let points = [[0.0, 0.0, 0.0], [1.0, 2.0, 0.0]];
        let arrays = [DataArray {
            name: "s",
            components: 1,
            values: Values::F64(vec![3.5, -1.0]),
        }];
        write_vtu(&path, &points, &arrays).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        let marker = b"<AppendedData encoding=\"raw\">\n   _";
        let start = bytes
            .windows(marker.len())
            .position(|w| w == marker)
            .unwrap()
            + marker.len();
        // First block: 8-byte length 16, then 3.5 and -1.0.
        let block = &bytes[start..start + 24];
        assert_eq!(u64::from_le_bytes(block[..8].try_into().unwrap()), 16);
        assert_eq!(f64::from_le_bytes(block[8..16].try_into().unwrap()), 3.5);
        // Second block (the points) starts at offset 24 as declared.
        let text = String::from_utf8_lossy(&bytes[..start]);
        assert!(text.contains(
            "Name=\"Points\" NumberOfComponents=\"3\" format=\"appended\" offset=\"24\""
        ));
        std::fs::remove_dir_all(&dir).ok();
    }
}
