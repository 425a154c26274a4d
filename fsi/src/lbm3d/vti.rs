//! VTK XML ImageData (`.vti`) and ParaView collection (`.pvd`) writers: scalar and vector
//! point or cell data on a uniform grid, read by ParaView and by the Python `vtk` package
//! (`vtkXMLImageDataReader`).
//!
//! The format (VTK file formats, "XML File Formats", version 1.0 with `header_type="UInt64"`):
//! the image's extent, origin and spacing in the `ImageData` element, one `DataArray` per
//! field, each stored as little-endian IEEE values, either
//!
//! - [`Encoding::AppendedRaw`]: raw bytes in the `AppendedData` block after the XML (each array
//!   a `UInt64` byte count followed by its values; the `offset` attribute counts from the `_`
//!   that opens the block), the compact default; or
//! - [`Encoding::InlineBase64`]: base64 text inside the `DataArray` element (the `UInt64` byte
//!   count and the values encoded as one stream), larger but plain text.
//!
//! Values run `x` fastest, then `y`, then `z`, the order of [`Fields3`]; vectors are
//! interleaved `(x, y, z)` per point. The writers are pure functions on any
//! [`std::io::Write`] (wrap a file in a `BufWriter`): no printing, no file system access here.

use super::Lbm3Error;
use super::boundaries::Walls3;
use super::fields::vorticity_and_q;
use super::moments::Fields3;
use std::io::Write;

/// The stored value type of every array of a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ValueType {
    /// 4-byte IEEE single (half the size; what visualisation needs).
    #[default]
    Float32,
    /// 8-byte IEEE double (exact round trip of the f64 fields).
    Float64,
}

impl ValueType {
    const fn vtk_name(self) -> &'static str {
        match self {
            Self::Float32 => "Float32",
            Self::Float64 => "Float64",
        }
    }

    const fn bytes(self) -> usize {
        match self {
            Self::Float32 => 4,
            Self::Float64 => 8,
        }
    }
}

/// How the arrays are stored in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Encoding {
    /// Raw little-endian bytes in the appended-data block.
    #[default]
    AppendedRaw,
    /// Base64 text inside each `DataArray`.
    InlineBase64,
}

/// The options of [`write_vti`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct VtiOptions {
    /// Stored value type.
    pub value_type: ValueType,
    /// Array encoding.
    pub encoding: Encoding,
}

/// The values of one field.
#[derive(Debug, Clone, Copy)]
pub enum FieldData<'a> {
    /// One value per point (or cell).
    Scalar(&'a [f64]),
    /// Three components per point (or cell), given as three arrays.
    Vector([&'a [f64]; 3]),
}

impl FieldData<'_> {
    const fn components(&self) -> usize {
        match self {
            Self::Scalar(_) => 1,
            Self::Vector(_) => 3,
        }
    }

    fn lengths(&self) -> Vec<usize> {
        match self {
            Self::Scalar(v) => vec![v.len()],
            Self::Vector(c) => c.iter().map(|v| v.len()).collect(),
        }
    }

    /// The `k`-th stored value (components interleaved).
    #[inline]
    fn value(&self, k: usize) -> f64 {
        match self {
            Self::Scalar(v) => v[k],
            Self::Vector(c) => c[k % 3][k / 3],
        }
    }
}

/// A named field.
#[derive(Debug, Clone, Copy)]
pub struct Field<'a> {
    /// Array name (shown by ParaView; XML-escaped on output).
    pub name: &'a str,
    /// Its values.
    pub data: FieldData<'a>,
}

/// The uniform grid of a `.vti` file: points per axis, origin and spacing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImageGeometry {
    /// Points along x, y, z (at least 1 each).
    pub points: [usize; 3],
    /// Position of the first point.
    pub origin: [f64; 3],
    /// Distance between points along each axis.
    pub spacing: [f64; 3],
}

impl ImageGeometry {
    /// Lattice values as point data: one point per lattice cell centre, at integer
    /// coordinates (spacing one lattice unit).
    #[must_use]
    pub const fn lattice_points(dims: [usize; 3]) -> Self {
        Self {
            points: dims,
            origin: [0.0; 3],
            spacing: [1.0; 3],
        }
    }

    /// Lattice values as cell data: one image cell per lattice cell, its faces half a cell
    /// from the centres (so the image's bounds are the half-way walls, `-1/2` to `n - 1/2`).
    #[must_use]
    pub const fn lattice_cells(dims: [usize; 3]) -> Self {
        Self {
            points: [dims[0] + 1, dims[1] + 1, dims[2] + 1],
            origin: [-0.5; 3],
            spacing: [1.0; 3],
        }
    }

    /// Number of points.
    #[must_use]
    pub const fn point_count(&self) -> usize {
        self.points[0] * self.points[1] * self.points[2]
    }

    /// Number of cells (an axis with a single point counts as one cell thick, as in VTK).
    #[must_use]
    pub fn cell_count(&self) -> usize {
        self.points
            .iter()
            .map(|p| p.saturating_sub(1).max(1))
            .product()
    }
}

/// Escapes the five XML special characters for an attribute value.
fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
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

/// Sends the stored bytes of `data` (its `UInt64` byte count, then the values) to `sink`,
/// a few thousand values at a time.
fn array_bytes(
    data: &FieldData<'_>,
    count: usize,
    value_type: ValueType,
    mut sink: impl FnMut(&[u8]) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let values = count * data.components();
    let bytes = (values * value_type.bytes()) as u64;
    sink(&bytes.to_le_bytes())?;
    let mut buf = Vec::with_capacity(8192 * value_type.bytes());
    for start in (0..values).step_by(8192) {
        buf.clear();
        for k in start..(start + 8192).min(values) {
            let v = data.value(k);
            match value_type {
                #[allow(clippy::cast_possible_truncation)]
                ValueType::Float32 => buf.extend_from_slice(&(v as f32).to_le_bytes()),
                ValueType::Float64 => buf.extend_from_slice(&v.to_le_bytes()),
            }
        }
        sink(&buf)?;
    }
    Ok(())
}

fn check_fields(fields: &[Field<'_>], expected: usize) -> Result<(), Lbm3Error> {
    for f in fields {
        for len in f.data.lengths() {
            if len != expected {
                return Err(Lbm3Error::FieldLength {
                    field: f.name.to_owned(),
                    len,
                    expected,
                });
            }
        }
    }
    Ok(())
}

fn check_geometry(g: &ImageGeometry) -> Result<(), Lbm3Error> {
    for (name, p) in [
        ("points_x", g.points[0]),
        ("points_y", g.points[1]),
        ("points_z", g.points[2]),
    ] {
        if p == 0 {
            return Err(Lbm3Error::InvalidParameter {
                name,
                value: 0.0,
                expected: "at least one point along every axis",
            });
        }
    }
    for (name, v) in [
        ("origin", g.origin[0]),
        ("origin", g.origin[1]),
        ("origin", g.origin[2]),
    ] {
        if !v.is_finite() {
            return Err(Lbm3Error::InvalidParameter {
                name,
                value: v,
                expected: "finite",
            });
        }
    }
    for v in g.spacing {
        if !(v.is_finite() && v > 0.0) {
            return Err(Lbm3Error::InvalidParameter {
                name: "spacing",
                value: v,
                expected: "finite and positive",
            });
        }
    }
    Ok(())
}

/// `Scalars="..." Vectors="..."`: the first scalar and first vector of a section (ParaView's
/// default colouring).
fn active_attributes(fields: &[Field<'_>]) -> String {
    let mut out = String::new();
    if let Some(f) = fields.iter().find(|f| f.data.components() == 1) {
        out.push_str(&format!(" Scalars=\"{}\"", xml_escape(f.name)));
    }
    if let Some(f) = fields.iter().find(|f| f.data.components() == 3) {
        out.push_str(&format!(" Vectors=\"{}\"", xml_escape(f.name)));
    }
    out
}

/// Writes a `.vti` file: `point_data` has one value (or vector) per point of `geometry`,
/// `cell_data` one per cell; either may be empty.
///
/// # Errors
/// [`Lbm3Error::InvalidParameter`] for an empty axis or a non-finite or non-positive
/// origin/spacing; [`Lbm3Error::FieldLength`] for a field of the wrong length (nothing is
/// written then); [`Lbm3Error::Io`] when the writer fails.
pub fn write_vti<W: Write>(
    w: &mut W,
    geometry: &ImageGeometry,
    point_data: &[Field<'_>],
    cell_data: &[Field<'_>],
    options: VtiOptions,
) -> Result<(), Lbm3Error> {
    check_geometry(geometry)?;
    let (n_points, n_cells) = (geometry.point_count(), geometry.cell_count());
    check_fields(point_data, n_points)?;
    check_fields(cell_data, n_cells)?;
    let [px, py, pz] = geometry.points;
    let extent = format!("0 {} 0 {} 0 {}", px - 1, py - 1, pz - 1);
    let vec3 = |v: [f64; 3]| format!("{:?} {:?} {:?}", v[0], v[1], v[2]);
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" \
         header_type=\"UInt64\">"
    )?;
    writeln!(
        w,
        "  <ImageData WholeExtent=\"{extent}\" Origin=\"{}\" Spacing=\"{}\">",
        vec3(geometry.origin),
        vec3(geometry.spacing)
    )?;
    writeln!(w, "    <Piece Extent=\"{extent}\">")?;
    let ty = options.value_type;
    let mut offset: u64 = 0;
    for (section, fields, count) in [
        ("PointData", point_data, n_points),
        ("CellData", cell_data, n_cells),
    ] {
        writeln!(w, "      <{section}{}>", active_attributes(fields))?;
        for f in fields {
            let head = format!(
                "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\"",
                ty.vtk_name(),
                xml_escape(f.name),
                f.data.components()
            );
            match options.encoding {
                Encoding::AppendedRaw => {
                    writeln!(w, "{head} format=\"appended\" offset=\"{offset}\"/>")?;
                    offset += 8 + (count * f.data.components() * ty.bytes()) as u64;
                }
                Encoding::InlineBase64 => {
                    write!(w, "{head} format=\"binary\">\n          ")?;
                    {
                        let mut b64 = base64::write::EncoderWriter::new(
                            &mut *w,
                            &base64::engine::general_purpose::STANDARD,
                        );
                        array_bytes(&f.data, count, ty, |bytes| b64.write_all(bytes))?;
                        b64.finish()?;
                    }
                    writeln!(w, "\n        </DataArray>")?;
                }
            }
        }
        writeln!(w, "      </{section}>")?;
    }
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </ImageData>")?;
    if options.encoding == Encoding::AppendedRaw {
        write!(w, "  <AppendedData encoding=\"raw\">\n   _")?;
        for (fields, count) in [(point_data, n_points), (cell_data, n_cells)] {
            for f in fields {
                array_bytes(&f.data, count, ty, |bytes| w.write_all(bytes))?;
            }
        }
        writeln!(w, "\n  </AppendedData>")?;
    }
    writeln!(w, "</VTKFile>")?;
    Ok(())
}

/// Writes the lattice's flow as point data (one point per cell centre): `density`,
/// `velocity`, `vorticity` (`curl u`) and `q_criterion`, the derivatives by the central
/// differences of [`super::fields`] under the lattice's `walls`.
///
/// # Errors
/// As [`write_vti`].
pub fn write_flow_vti<W: Write>(
    w: &mut W,
    fields: &Fields3,
    walls: Walls3,
    options: VtiOptions,
) -> Result<(), Lbm3Error> {
    let (omega, q) = vorticity_and_q(fields, walls);
    let data = [
        Field {
            name: "density",
            data: FieldData::Scalar(&fields.rho),
        },
        Field {
            name: "velocity",
            data: FieldData::Vector([&fields.ux, &fields.uy, &fields.uz]),
        },
        Field {
            name: "vorticity",
            data: FieldData::Vector([&omega[0], &omega[1], &omega[2]]),
        },
        Field {
            name: "q_criterion",
            data: FieldData::Scalar(&q),
        },
    ];
    write_vti(
        w,
        &ImageGeometry::lattice_points(fields.dims()),
        &data,
        &[],
        options,
    )
}

/// Writes a ParaView collection (`.pvd`) of a time series: one `(time, file)` entry per
/// step, `file` relative to the collection (XML-escaped on output).
///
/// # Errors
/// [`Lbm3Error::InvalidParameter`] for a non-finite time (nothing is written then);
/// [`Lbm3Error::Io`] when the writer fails.
pub fn write_pvd<W: Write>(w: &mut W, entries: &[(f64, &str)]) -> Result<(), Lbm3Error> {
    if let Some((t, _)) = entries.iter().find(|(t, _)| !t.is_finite()) {
        return Err(Lbm3Error::InvalidParameter {
            name: "pvd time",
            value: *t,
            expected: "finite",
        });
    }
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
    )?;
    writeln!(w, "  <Collection>")?;
    for (t, file) in entries {
        writeln!(
            w,
            "    <DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{}\"/>",
            xml_escape(file)
        )?;
    }
    writeln!(w, "  </Collection>")?;
    writeln!(w, "</VTKFile>")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn appended_offsets_count_the_headers() {
        let a = [1.0, 2.0];
        let b = [3.0, 4.0];
        let geometry = ImageGeometry::lattice_points([2, 1, 1]);
        let mut out = Vec::new();
        write_vti(
            &mut out,
            &geometry,
            &[
                Field {
                    name: "a",
                    data: FieldData::Scalar(&a),
                },
                Field {
                    name: "v",
                    data: FieldData::Vector([&a, &b, &a]),
                },
            ],
            &[],
            VtiOptions {
                value_type: ValueType::Float64,
                encoding: Encoding::AppendedRaw,
            },
        )
        .unwrap();
        let text = String::from_utf8_lossy(&out);
        assert!(text.contains("offset=\"0\""));
        assert!(text.contains("offset=\"24\""), "8-byte count + 2 doubles");
        // after the '_': count 16, 1.0, 2.0, count 48, (1, 3, 1), (2, 4, 2)
        let block = out.windows(5).position(|w| w == b"raw\">").unwrap();
        let start = block + out[block..].iter().position(|&c| c == b'_').unwrap() + 1;
        let word = |k: usize| {
            let s = start + 8 * k;
            out[s..s + 8].try_into().unwrap()
        };
        assert_eq!(u64::from_le_bytes(word(0)), 16);
        assert_eq!(f64::from_le_bytes(word(2)), 2.0);
        assert_eq!(u64::from_le_bytes(word(3)), 48);
        assert_eq!(f64::from_le_bytes(word(5)), 3.0);
        assert_eq!(f64::from_le_bytes(word(9)), 2.0);
    }

    #[test]
    fn wrong_field_lengths_are_refused_by_name() {
        let a = [1.0; 5];
        let e = write_vti(
            &mut Vec::new(),
            &ImageGeometry::lattice_cells([2, 2, 2]),
            &[],
            &[Field {
                name: "pressure",
                data: FieldData::Scalar(&a),
            }],
            VtiOptions::default(),
        )
        .unwrap_err();
        let msg = e.to_string();
        assert!(msg.contains("pressure") && msg.contains('8'), "{msg}");
    }

    #[test]
    fn pvd_lists_the_steps_escaped() {
        let mut out = Vec::new();
        write_pvd(&mut out, &[(0.0, "a&b_0.vti"), (0.5, "a&b_1.vti")]).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains("timestep=\"0.5\" group=\"\" part=\"0\" file=\"a&amp;b_1.vti\""));
        assert!(write_pvd(&mut Vec::new(), &[(f64::NAN, "x.vti")]).is_err());
    }
}
