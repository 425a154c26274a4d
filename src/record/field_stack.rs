//! A stack of field frames read back for analysis: a `.npy` array of shape `(frames, ny, nx)`
//! or `(frames, nz, ny, nx)` (flowtank writes `<trial>_<field>.npy`, [`super::snapshots`]),
//! with its time step from the `_t.npy` beside it or given, an optional frame range and an
//! optional crop of a region in metres.
//!
//! The times: for `X_<field>.npy` the `X_t.npy` of the longest prefix X that has one (a
//! trial's name may hold underscores, so every split is tried); its frame times must step
//! uniformly (within [`TIME_STEP_JITTER`] of the mean step) and be as many as the stack's
//! frames. A stack a killed writer left is read as its header says (whole frames only).

use super::npy_read::{NpyValues, read_npy};
use std::path::{Path, PathBuf};

/// Largest departure of one frame-time step from the mean step, relative: flowtank's frame
/// times are multiples of the flow model's step, so they step uniformly to rounding; a
/// dropped or repeated frame departs by a whole step.
pub const TIME_STEP_JITTER: f64 = 1e-3;

/// Why a stack could not be read as one.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {detail}")]
pub struct StackError {
    pub file: String,
    pub detail: String,
}

/// A region of the grid in metres, with the grid's placement that turns it into cells.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crop {
    /// `[x_min, x_max, y_min, y_max]` [m].
    pub region_m: [f64; 4],
    /// Side of a cell [m].
    pub dx_m: f64,
    /// Position of the corner of cell (0, 0) [m] (the `origin_x_m`, `origin_y_m` of the
    /// recording's metadata).
    pub origin_m: [f64; 2],
}

/// The frames of a stack, flattened, in f32 as flowtank stores them.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldStack {
    /// The file the values came from.
    pub file: PathBuf,
    /// Frames kept, each of `points()` values (C order of the cropped frame's shape).
    pub values: Vec<f32>,
    /// Shape of one frame after the crop: `[ny, nx]` or `[nz, ny, nx]`.
    pub frame_shape: Vec<usize>,
    /// Frames kept.
    pub frames: usize,
    /// Index in the file of the first frame kept.
    pub first_frame: usize,
    /// Time step [s].
    pub dt_s: f64,
    /// Where the time step came from (a file or "--dt").
    pub dt_source: String,
    /// `[i0, j0]` of the crop's first cell (x index, y index) in the file's grid.
    pub crop_start_cells: [usize; 2],
}

impl FieldStack {
    /// Values in one frame.
    #[must_use]
    pub fn points(&self) -> usize {
        self.frame_shape.iter().product()
    }

    /// The frames as slices.
    #[must_use]
    pub fn frame_slices(&self) -> Vec<&[f32]> {
        self.values.chunks_exact(self.points().max(1)).collect()
    }
}

/// What to read of a stack.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StackRequest {
    /// The time step [s]; None: read it from the `_t.npy` beside.
    pub dt_s: Option<f64>,
    /// Frames `[first, end)`; None: all.
    pub frames: Option<[usize; 2]>,
    /// A region to keep; None: the whole grid.
    pub crop: Option<Crop>,
}

/// Reads the stack at `path` as `request` says.
///
/// # Errors
/// The file cannot be read or is not a stack of frames; no time step (none given, no `_t.npy`
/// beside) or a non-uniform one; a frame range outside the stack; a crop outside the grid or
/// empty.
pub fn read_field_stack(path: &Path, request: &StackRequest) -> Result<FieldStack, StackError> {
    let file = path.display().to_string();
    let err = |detail: String| StackError {
        file: file.clone(),
        detail,
    };
    let array = read_npy(path).map_err(|e| err(e.detail))?;
    if !(array.shape.len() == 3 || array.shape.len() == 4) {
        return Err(err(format!(
            "shape {:?}: a stack of frames is (frames, ny, nx) or (frames, nz, ny, nx)",
            array.shape
        )));
    }
    let total_frames = array.shape[0];
    let frame_shape_in = array.shape[1..].to_vec();
    let points_in = frame_shape_in
        .iter()
        .try_fold(1usize, |a, &b| a.checked_mul(b))
        .ok_or_else(|| err(format!("shape {:?} overflows a count", array.shape)))?;
    if points_in == 0 {
        return Err(err(format!("shape {:?}: empty frames", array.shape)));
    }
    let [first, end] = request.frames.unwrap_or([0, total_frames]);
    if !(first < end && end <= total_frames) {
        return Err(err(format!(
            "frames {first}..{end}: the stack holds frames 0..{total_frames}"
        )));
    }
    let (dt_s, dt_source) = match request.dt_s {
        Some(dt) if dt.is_finite() && dt > 0.0 => (dt, "--dt".to_owned()),
        Some(dt) => return Err(err(format!("--dt {dt}: a time step must be > 0"))),
        None => time_step_beside(path, total_frames)?,
    };
    let (nx, ny) = (
        frame_shape_in[frame_shape_in.len() - 1],
        frame_shape_in[frame_shape_in.len() - 2],
    );
    let [i0, i1, j0, j1] = match request.crop {
        None => [0, nx, 0, ny],
        Some(c) => crop_cells(&c, nx, ny).map_err(err)?,
    };
    let layers: usize = frame_shape_in[..frame_shape_in.len() - 2].iter().product();
    let mut frame_shape = frame_shape_in[..frame_shape_in.len() - 2].to_vec();
    frame_shape.extend([j1 - j0, i1 - i0]);
    let points: usize = frame_shape.iter().product();
    let frames = end - first;
    let mut values = Vec::new();
    values
        .try_reserve_exact(
            frames
                .checked_mul(points)
                .ok_or_else(|| err("the kept frames overflow a count".into()))?,
        )
        .map_err(|e| err(format!("cannot hold the kept frames: {e}")))?;
    for f in first..end {
        for l in 0..layers {
            for j in j0..j1 {
                let row = (f * layers + l) * nx * ny + j * nx;
                for i in i0..i1 {
                    let v = match &array.values {
                        NpyValues::F32(v) => v[row + i],
                        #[allow(clippy::cast_possible_truncation)]
                        // the analysis runs in f32 as stored
                        NpyValues::F64(v) => v[row + i] as f32,
                    };
                    values.push(v);
                }
            }
        }
    }
    Ok(FieldStack {
        file: path.to_path_buf(),
        values,
        frame_shape,
        frames,
        first_frame: first,
        dt_s,
        dt_source,
        crop_start_cells: [i0, j0],
    })
}

/// The cells `[i0, i1, j0, j1]` (half-open) whose centres lie in the crop's region.
pub(super) fn crop_cells(c: &Crop, nx: usize, ny: usize) -> Result<[usize; 4], String> {
    let [x0, x1, y0, y1] = c.region_m;
    if !(c.dx_m.is_finite() && c.dx_m > 0.0) {
        return Err(format!("--dx-m {}: a cell size must be > 0", c.dx_m));
    }
    if !(c.region_m.iter().chain(&c.origin_m).all(|v| v.is_finite()) && x0 < x1 && y0 < y1) {
        return Err(format!(
            "crop {:?} m: give x_min < x_max and y_min < y_max, finite",
            c.region_m
        ));
    }
    // cell k's centre at origin + (k + 1/2) dx lies in [lo, hi]
    let range = |lo: f64, hi: f64, origin: f64, n: usize| -> (usize, usize) {
        let a = ((lo - origin) / c.dx_m - 0.5).ceil().max(0.0);
        let b = ((hi - origin) / c.dx_m - 0.5).floor() + 1.0;
        let b = b.min(n as f64).max(0.0);
        (a.min(n as f64) as usize, b as usize)
    };
    let (i0, i1) = range(x0, x1, c.origin_m[0], nx);
    let (j0, j1) = range(y0, y1, c.origin_m[1], ny);
    if i0 >= i1 || j0 >= j1 {
        return Err(format!(
            "crop {:?} m holds no cell of the {nx} x {ny} grid of {} m cells from {:?} m",
            c.region_m, c.dx_m, c.origin_m
        ));
    }
    Ok([i0, i1, j0, j1])
}

/// The time step from the `X_t.npy` beside `X_<field>.npy` (the longest prefix X that has one).
fn time_step_beside(path: &Path, frames: usize) -> Result<(f64, String), StackError> {
    let file = path.display().to_string();
    let err = |detail: String| StackError {
        file: file.clone(),
        detail,
    };
    let stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or_else(|| err("no file name to find its `_t.npy` by: give --dt".into()))?;
    let dir = path.parent().unwrap_or_else(|| Path::new(""));
    let times_path = stem
        .match_indices('_')
        .map(|(k, _)| dir.join(format!("{}_t.npy", &stem[..k])))
        .rev()
        .find(|p| p.is_file() && p.as_path() != path)
        .ok_or_else(|| {
            err("no `<prefix>_t.npy` beside it holds the frame times: give --dt".into())
        })?;
    let times_file = times_path.display().to_string();
    let times = read_npy(&times_path).map_err(|e| err(format!("{times_file}: {}", e.detail)))?;
    if times.values.len() != frames {
        return Err(err(format!(
            "{times_file} holds {} frame times for {frames} frames",
            times.values.len()
        )));
    }
    let t: Vec<f64> = (0..frames).filter_map(|k| times.values.get(k)).collect();
    let dt = uniform_step(&t).map_err(|e| err(format!("{times_file}: {e}")))?;
    Ok((dt, times_file))
}

/// The mean step of frame times `t`, each step within [`TIME_STEP_JITTER`] of it.
///
/// # Errors
/// Fewer than two frames, times that do not increase, a step off the mean (naming the frame).
pub(super) fn uniform_step(t: &[f64]) -> Result<f64, String> {
    let frames = t.len();
    if frames < 2 {
        return Err(format!("{frames} frame: no time step"));
    }
    let dt = (t[frames - 1] - t[0]) / (frames - 1) as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return Err("the frame times do not increase".into());
    }
    if let Some(k) = (1..frames).find(|&k| ((t[k] - t[k - 1]) - dt).abs() > TIME_STEP_JITTER * dt) {
        return Err(format!(
            "frame {k} comes {:.6e} s after frame {}, the mean step is {dt:.6e} s: the frames \
             are not uniform in time (give --frames to take a uniform part)",
            t[k] - t[k - 1],
            k - 1
        ));
    }
    Ok(dt)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on what they check
mod tests {
    use super::*;
    use crate::record::npy::write_npy;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("flowtank-stack-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// 4 frames of a 3 x 5 grid, value = 100 f + 10 j + i.
    fn write_stack(d: &Path, times: &[f64]) -> PathBuf {
        let data: Vec<f32> = (0..4)
            .flat_map(|f| {
                (0..3).flat_map(move |j| (0..5).map(move |i| (100 * f + 10 * j + i) as f32))
            })
            .collect();
        let p = d.join("trial_one_vorticity_1_s.npy");
        write_npy(&p, &[4, 3, 5], &data).unwrap();
        let t: Vec<f32> = times.iter().map(|&t| t as f32).collect();
        write_npy(&d.join("trial_one_t.npy"), &[times.len()], &t).unwrap();
        p
    }

    #[test]
    fn the_time_step_comes_from_the_longest_prefix_with_a_times_file() {
        let d = dir("times");
        let p = write_stack(&d, &[0.0, 0.02, 0.04, 0.06]);
        // a shorter prefix's times file must not be taken
        write_npy(&d.join("trial_t.npy"), &[4], &[0.0, 1.0, 2.0, 3.0]).unwrap();
        let s = read_field_stack(&p, &StackRequest::default()).unwrap();
        assert!((s.dt_s - 0.02).abs() < 1e-7, "{s:?}");
        assert!(s.dt_source.ends_with("trial_one_t.npy"));
        assert_eq!(
            (s.frames, s.points(), s.frame_shape.clone()),
            (4, 15, vec![3, 5])
        );
        assert_eq!(s.frame_slices()[2][7], 212.0);
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_crop_in_metres_keeps_the_cells_whose_centres_it_holds_and_a_frame_range_the_frames() {
        let d = dir("crop");
        let p = write_stack(&d, &[0.0, 0.02, 0.04, 0.06]);
        // 1 cm cells from (-0.01, 0): centres at x = -0.005, 0.005, ..., y = 0.005, ...
        let crop = Crop {
            region_m: [0.0, 0.02, 0.01, 0.03],
            dx_m: 0.01,
            origin_m: [-0.01, 0.0],
        };
        let s = read_field_stack(
            &p,
            &StackRequest {
                dt_s: Some(0.5),
                frames: Some([1, 3]),
                crop: Some(crop),
            },
        )
        .unwrap();
        // x centres 0.005, 0.015 -> i = 1, 2; y centres 0.015, 0.025 -> j = 1, 2
        assert_eq!(s.crop_start_cells, [1, 1]);
        assert_eq!(s.frame_shape, vec![2, 2]);
        assert_eq!(
            s.values,
            vec![111.0, 112.0, 121.0, 122.0, 211.0, 212.0, 221.0, 222.0]
        );
        assert_eq!((s.first_frame, s.dt_s), (1, 0.5));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn bad_stacks_are_refused_naming_the_file_and_the_cause() {
        let d = dir("bad");
        let p = write_stack(&d, &[0.0, 0.02, 0.05, 0.06]);
        let e = read_field_stack(&p, &StackRequest::default()).unwrap_err();
        assert!(
            e.detail.contains("frame 2") && e.detail.contains("not uniform"),
            "{e}"
        );
        let e = read_field_stack(
            &p,
            &StackRequest {
                dt_s: Some(0.0),
                ..StackRequest::default()
            },
        )
        .unwrap_err();
        assert!(e.detail.contains("--dt 0"), "{e}");
        let e = read_field_stack(
            &p,
            &StackRequest {
                dt_s: Some(0.1),
                frames: Some([2, 9]),
                crop: None,
            },
        )
        .unwrap_err();
        assert!(e.detail.contains("0..4"), "{e}");
        let crop = Crop {
            region_m: [1.0, 2.0, 0.0, 0.01],
            dx_m: 0.01,
            origin_m: [0.0, 0.0],
        };
        let e = read_field_stack(
            &p,
            &StackRequest {
                dt_s: Some(0.1),
                frames: None,
                crop: Some(crop),
            },
        )
        .unwrap_err();
        assert!(e.detail.contains("holds no cell"), "{e}");
        // a 2D array is no stack; times beside that do not match the frames
        let flat = d.join("flat_x.npy");
        write_npy(&flat, &[4, 15], &[0.0; 60]).unwrap();
        let e = read_field_stack(&flat, &StackRequest::default()).unwrap_err();
        assert!(
            e.to_string().contains("flat_x.npy") && e.detail.contains("shape [4, 15]"),
            "{e}"
        );
        write_npy(&d.join("trial_one_t.npy"), &[3], &[0.0, 0.1, 0.2]).unwrap();
        let e = read_field_stack(&p, &StackRequest::default()).unwrap_err();
        assert!(e.detail.contains("3 frame times for 4 frames"), "{e}");
        let lone = dir("lone").join("alone.npy");
        write_npy(&lone, &[4, 3, 5], &[0.0; 60]).unwrap();
        let e = read_field_stack(&lone, &StackRequest::default()).unwrap_err();
        assert!(e.detail.contains("give --dt"), "{e}");
        let _ = std::fs::remove_dir_all(&d);
    }
}
