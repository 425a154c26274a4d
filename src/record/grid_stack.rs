//! A field stack read from a trial recording's `/flow/grid` channel (`foxglove.Grid`,
//! protobuf, one message per frame) instead of the `.npy` stacks beside it, and the grid's
//! placement (cell size, corner) that a crop in metres needs, from the recording itself.
//!
//! The recording holds every field of a frame interleaved per cell (`cell_stride` bytes a cell,
//! each field at its `offset`); one field is taken. Frame times are the grids' timestamps, so a
//! recording alone is enough: no `_t.npy` and no `--dx-m`/`--origin-m`. The file is read whole
//! (a recording's grids are compressed chunks that the reader inflates one at a time), so the
//! memory is the file's size plus the kept frames.

use super::field_stack::{Crop, FieldStack, StackError, crop_cells, uniform_step};
use super::snapshots::GRID_TOPIC;
use foxglove::messages::Grid;
use foxglove::messages::packed_element_field::NumericType;
use std::path::Path;

/// Metadata record of a recording that holds the grid's placement
/// ([`super::snapshots`] writes it with the first frame).
const GEOMETRY_RECORD: &str = "snapshot_grid";

/// What to read of a recording's grids.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GridRequest<'a> {
    /// The field (`vorticity_1_s`, `ux_m_s`, ...); None: refused, naming the grid's fields.
    pub field: Option<&'a str>,
    /// The time step [s]; None: from the grids' timestamps.
    pub dt_s: Option<f64>,
    /// Frames `[first, end)`; None: all.
    pub frames: Option<[usize; 2]>,
    /// `[x_min, x_max, y_min, y_max]` [m] in the grid's frame; None: the whole grid.
    pub region_m: Option<[f64; 4]>,
}

/// One field of the grids on `/flow/grid` in the recording at `path`, as `request` says.
///
/// # Errors
/// The file cannot be read or is not an MCAP recording (or is damaged); no grids on
/// `/flow/grid`; no field or an unknown one (the message names the grid's fields); grids that
/// change size, placement or layout; a non-uniform time step; a frame range outside the
/// recording; a crop outside the grid.
pub fn read_grid_stack(path: &Path, request: &GridRequest<'_>) -> Result<FieldStack, StackError> {
    let file = path.display().to_string();
    let err = |detail: String| StackError {
        file: file.clone(),
        detail,
    };
    let bytes = std::fs::read(path).map_err(|e| err(format!("cannot read it: {e}")))?;
    let stream =
        mcap::MessageStream::new(&bytes).map_err(|e| err(format!("not an MCAP recording: {e}")))?;
    let mut layout: Option<Layout> = None;
    let mut times = Vec::new();
    let mut values: Vec<f32> = Vec::new();
    let mut total = 0usize;
    for message in stream {
        let message = message.map_err(|e| {
            err(format!(
                "the recording is damaged after {total} grids: {e} (the `.npy` stacks beside it \
                 keep every frame written)"
            ))
        })?;
        if message.channel.topic != GRID_TOPIC {
            continue;
        }
        let grid = <Grid as prost::Message>::decode(message.data.as_ref())
            .map_err(|e| err(format!("grid {total} on {GRID_TOPIC}: {e}")))?;
        let this =
            Layout::of(&grid, request.field).map_err(|e| err(format!("grid {total}: {e}")))?;
        let layout = match &layout {
            None => {
                let cells = this.cells(request.region_m).map_err(&err)?;
                layout.insert(Layout { cells, ..this })
            }
            Some(l) if l.same_as(&this) => l,
            Some(l) => {
                return Err(err(format!(
                    "grid {total} is {} x {} cells of {} m from {:?} m, the first {} x {} of {} m \
                     from {:?} m: the grids of one stack must agree",
                    this.nx, this.ny, this.dx_m, this.origin_m, l.nx, l.ny, l.dx_m, l.origin_m
                )));
            }
        };
        let wanted = request.frames.is_none_or(|[a, b]| (a..b).contains(&total));
        if wanted {
            let ts = grid.timestamp.unwrap_or_default();
            times.push(f64::from(ts.sec()) + 1e-9 * f64::from(ts.nsec()));
            let [i0, i1, j0, j1] = layout.cells;
            let points = (i1 - i0) * (j1 - j0);
            values
                .try_reserve(points)
                .map_err(|e| err(format!("cannot hold the kept frames: {e}")))?;
            for j in j0..j1 {
                for i in i0..i1 {
                    let at = j * layout.row_stride + i * layout.cell_stride + layout.offset;
                    let four = grid
                        .data
                        .get(at..at + 4)
                        .and_then(|b| <[u8; 4]>::try_from(b).ok())
                        .ok_or_else(|| {
                            err(format!(
                                "grid {total}: its data ends before cell ({i}, {j})"
                            ))
                        })?;
                    values.push(f32::from_le_bytes(four));
                }
            }
        }
        total += 1;
    }
    let Some(layout) = layout else {
        return Err(err(format!(
            "no grids on {GRID_TOPIC}: the trial ran in a flow without a field (the reduced-order \
             model), or its snapshot rate was 0"
        )));
    };
    let [first, end] = request.frames.unwrap_or([0, total]);
    if !(first < end && end <= total) {
        return Err(err(format!(
            "frames {first}..{end}: the recording holds grids 0..{total}"
        )));
    }
    let (dt_s, dt_source) = match request.dt_s {
        Some(dt) if dt.is_finite() && dt > 0.0 => (dt, "--dt".to_owned()),
        Some(dt) => return Err(err(format!("--dt {dt}: a time step must be > 0"))),
        None => (
            uniform_step(&times).map_err(|e| err(format!("the grids' timestamps: {e}")))?,
            format!("{file} ({GRID_TOPIC} timestamps)"),
        ),
    };
    let [i0, i1, j0, j1] = layout.cells;
    Ok(FieldStack {
        file: path.to_path_buf(),
        values,
        frame_shape: vec![j1 - j0, i1 - i0],
        frames: end - first,
        first_frame: first,
        dt_s,
        dt_source,
        crop_start_cells: [i0, j0],
    })
}

/// The cell size and the corner of cell (0, 0) of the grids beside the stack `X_<field>.npy`:
/// from the `snapshot_grid` metadata of the recording `X.mcap` (the longest prefix X that has
/// one, as the `_t.npy` is found). None where no recording beside has it.
///
/// # Errors
/// A recording beside whose metadata is unreadable or malformed.
pub fn grid_geometry_beside(stack: &Path) -> Result<Option<(f64, [f64; 2])>, StackError> {
    let Some(stem) = stack.file_stem().and_then(|s| s.to_str()) else {
        return Ok(None);
    };
    let dir = stack.parent().unwrap_or_else(|| Path::new(""));
    let Some(recording) = stem
        .match_indices('_')
        .map(|(k, _)| dir.join(format!("{}.mcap", &stem[..k])))
        .rev()
        .find(|p| p.is_file())
    else {
        return Ok(None);
    };
    let file = recording.display().to_string();
    let err = |detail: String| StackError {
        file: file.clone(),
        detail,
    };
    let bytes = std::fs::read(&recording).map_err(|e| err(format!("cannot read it: {e}")))?;
    let reader = mcap::read::LinearReader::new(&bytes)
        .map_err(|e| err(format!("not an MCAP recording: {e}")))?;
    for record in reader {
        // a recording a killed writer left may end mid-record: the metadata comes first
        let Ok(mcap::records::Record::Metadata(m)) = record else {
            continue;
        };
        if m.name != GEOMETRY_RECORD {
            continue;
        }
        let number = |key: &str| -> Result<f64, StackError> {
            m.metadata
                .get(key)
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    err(format!(
                        "its `{GEOMETRY_RECORD}` metadata has no number `{key}`"
                    ))
                })
        };
        return Ok(Some((
            number("dx_m")?,
            [number("origin_x_m")?, number("origin_y_m")?],
        )));
    }
    Ok(None)
}

/// Where one field of a grid's cells lies in its data, and the grid's placement.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Layout {
    nx: usize,
    ny: usize,
    dx_m: f64,
    origin_m: [f64; 2],
    row_stride: usize,
    cell_stride: usize,
    offset: usize,
    /// The kept cells `[i0, i1, j0, j1]` (half-open).
    cells: [usize; 4],
}

impl Layout {
    fn of(grid: &Grid, field: Option<&str>) -> Result<Self, String> {
        let names = || {
            grid.fields
                .iter()
                .map(|f| f.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let Some(name) = field else {
            return Err(format!("give --field: the grid holds {}", names()));
        };
        let f = grid
            .fields
            .iter()
            .find(|f| f.name == name)
            .ok_or_else(|| format!("no field `{name}`: the grid holds {}", names()))?;
        if f.r#type != NumericType::Float32 as i32 {
            return Err(format!(
                "field `{name}` is of numeric type {}, not FLOAT32",
                f.r#type
            ));
        }
        let size = grid.cell_size.unwrap_or_default();
        if !(size.x.is_finite() && size.x > 0.0 && (size.y - size.x).abs() <= 1e-9 * size.x) {
            return Err(format!(
                "cells of {} x {} m: the stack's crop needs square cells",
                size.x, size.y
            ));
        }
        let (row_stride, cell_stride, offset) = (
            grid.row_stride as usize,
            grid.cell_stride as usize,
            f.offset as usize,
        );
        let nx = grid.column_count as usize;
        if nx == 0 || row_stride == 0 || offset + 4 > cell_stride || nx * cell_stride > row_stride {
            return Err(format!(
                "a layout of {nx} columns, row stride {row_stride}, cell stride {cell_stride}, \
                 field offset {offset} does not hold float32 cells"
            ));
        }
        let ny = grid.data.len() / row_stride;
        if ny == 0 {
            return Err("no rows of cells".into());
        }
        let origin = grid
            .pose
            .as_ref()
            .and_then(|p| p.position.as_ref())
            .map_or([0.0; 2], |p| [p.x, p.y]);
        Ok(Self {
            nx,
            ny,
            dx_m: size.x,
            origin_m: origin,
            row_stride,
            cell_stride,
            offset,
            cells: [0, nx, 0, ny],
        })
    }

    /// The cells `region_m` keeps (the whole grid for None).
    fn cells(&self, region_m: Option<[f64; 4]>) -> Result<[usize; 4], String> {
        match region_m {
            None => Ok([0, self.nx, 0, self.ny]),
            Some(region_m) => crop_cells(
                &Crop {
                    region_m,
                    dx_m: self.dx_m,
                    origin_m: self.origin_m,
                },
                self.nx,
                self.ny,
            ),
        }
    }

    fn same_as(&self, other: &Self) -> bool {
        (
            self.nx,
            self.ny,
            self.row_stride,
            self.cell_stride,
            self.offset,
        ) == (
            other.nx,
            other.ny,
            other.row_stride,
            other.cell_stride,
            other.offset,
        ) && self.dx_m == other.dx_m
            && self.origin_m == other.origin_m
    }
}
