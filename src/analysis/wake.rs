//! The wake of one lattice trial (issue 17): its dominant frequencies by exact DMD and a
//! wake-weighted amplitude, from the vorticity behind the tail over the RMSE window.
//!
//! - Frames: the vorticity on the cells from the tail to [`CROP_BODY_LENGTHS`] body lengths
//!   behind it (every cell across the channel), sampled at [`PROBE_RATE_HZ`] over the window
//!   ([`WakeProbe`], fed by the trial's observer).
//! - Frequencies: exact DMD (Tu et al. 2014) of those frames, the mean kept (the mode at
//!   lambda = 1, `dmd` module doc), rank by Gavish & Donoho's hard threshold; the positive
//!   frequencies of the modes by their energy over the window, the mean's (|f| below one
//!   bin, 1 / window) left out.
//! - Amplitude: at the station [`STATION_BODY_LENGTHS`] body length behind the tail, the
//!   time-RMS of the vorticity's fluctuation across the channel less its median across the
//!   section (the inflow's turbulence is everywhere, the wake is not), w(y); the wake's
//!   cross-stream extent A_wake = 2 sqrt(sum w (y - y_w)^2 / sum w), twice the w-weighted
//!   standard deviation of y (a steady wall boundary layer has no fluctuation and no weight).
//!   St_wake = f_wake A_wake / U.
//! - Harmonics: at each of the flapping frequency's first [`HARMONICS_KEPT`] multiples
//!   k f_flap, the DMD mode nearest it within the window's resolution (1 / window), its
//!   frequency and its amplitude as the RMS over the cropped plane of the vorticity's
//!   oscillation at that frequency (twice the mode's `amplitude_rms`: a real oscillation
//!   splits into a conjugate pair), the quantity the paper's programme expects to redistribute
//!   across fin shapes (its section "Shape-driven Strouhal-number modulation").

use serde::{Deserialize, Serialize};

use super::dmd::{DmdOptions, dmd};
use flowtank_seam::{FieldFrame, Vec3};

/// Frames per second taken for the wake (flapping at about 1 Hz: its 2nd harmonic below
/// Nyquist with room).
pub const PROBE_RATE_HZ: f64 = 10.0;
/// The crop: from the tail this many body lengths downstream.
pub const CROP_BODY_LENGTHS: f64 = 1.5;
/// The amplitude's station: this many body lengths behind the tail.
pub const STATION_BODY_LENGTHS: f64 = 1.0;
/// Multiples k f_flap (k = 1, 2, 3) whose DMD modes are reported: the third at 1.2 Hz
/// flapping (3.6 Hz) is below the probe's Nyquist frequency.
pub const HARMONICS_KEPT: usize = 3;
/// Fewer frames than this give no DMD (a pair of modes needs a few periods' worth).
pub const MIN_FRAMES: usize = 10;
/// Frequencies reported, strongest first.
pub const FREQUENCIES_KEPT: usize = 3;

/// The per-trial wake metrics; `None` where the trial had no resolved flow or too few frames.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct WakeMetrics {
    pub wake_frames: Option<usize>,
    /// The strongest DMD frequencies [Hz], positive, strongest first.
    pub wake_frequencies_hz: Option<Vec<f64>>,
    /// The first of them.
    pub wake_dominant_hz: Option<f64>,
    /// Where the amplitude is taken (body frame, x downstream from the clamp) [m].
    pub wake_station_x_m: Option<f64>,
    /// A_wake [m].
    pub wake_width_m: Option<f64>,
    /// f_wake A_wake / U (U > 0).
    pub wake_strouhal: Option<f64>,
    /// At k f_flap (k = 1..[`HARMONICS_KEPT`]): the frequency of the DMD mode within the
    /// window's resolution of it [Hz] (None: no mode there).
    pub wake_harmonic_frequencies_hz: Option<Vec<Option<f64>>>,
    /// Its amplitude: the RMS over the cropped plane of the vorticity's oscillation at that
    /// frequency [1/s] (None: no mode there).
    pub wake_harmonic_amplitudes_1_s: Option<Vec<Option<f64>>>,
    pub wake_note: Option<String>,
}

/// Collects the wake's frames during a trial.
#[derive(Debug, Clone)]
pub struct WakeProbe {
    window_s: [f64; 2],
    /// The last tick's closed-loop time (None: warm-up).
    trial_time_s: Option<f64>,
    /// Tail x and body length from the latest tick [m].
    tail_x_m: f64,
    body_length_m: f64,
    next_due_s: f64,
    /// Column range [i0, i1) of the crop and the station's column, fixed at the first frame.
    crop: Option<Crop>,
    frames: Vec<Vec<f32>>,
    times_s: Vec<f64>,
    note: Option<String>,
}

#[derive(Debug, Clone, Copy)]
struct Crop {
    i0: usize,
    i1: usize,
    ny: usize,
    station: usize,
    station_x_m: f64,
    spacing_m: f64,
}

impl WakeProbe {
    /// A probe over the trial-time window `window_s` (the RMSE's).
    #[must_use]
    pub fn new(window_s: [f64; 2]) -> Self {
        Self {
            window_s,
            trial_time_s: None,
            tail_x_m: f64::NAN,
            body_length_m: f64::NAN,
            next_due_s: window_s[0],
            crop: None,
            frames: Vec::new(),
            times_s: Vec::new(),
            note: None,
        }
    }

    /// The tick's closed-loop time (None in the warm-up) and the rod's midline.
    pub fn tick(&mut self, trial_time_s: Option<f64>, midline_m: &[Vec3]) {
        self.trial_time_s = trial_time_s;
        if let (Some(first), Some(last)) = (midline_m.first(), midline_m.last()) {
            self.tail_x_m = last[0].max(first[0]);
            self.body_length_m = midline_m
                .windows(2)
                .map(|w| {
                    let d = [w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2]];
                    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
                })
                .sum();
        }
    }

    /// Whether the frame after this tick is wanted.
    #[must_use]
    pub fn wants(&self) -> bool {
        self.trial_time_s.is_some_and(|t| {
            t + 1e-9 >= self.next_due_s && t <= self.window_s[1] && self.note.is_none()
        })
    }

    /// Takes the frame (when [`Self::wants`] said so).
    pub fn frame(&mut self, field: &FieldFrame) {
        let Some(t) = self.trial_time_s else { return };
        let Some(vorticity) = field.channel("vorticity_1_s") else {
            self.note = Some("the flow field has no vorticity channel".into());
            return;
        };
        let [nx, ny, nz] = field.grid.cells;
        if nz != 1 || vorticity.len() != nx * ny {
            self.note = Some(format!(
                "a {nx} x {ny} x {nz} field: the wake probe reads a plane"
            ));
            return;
        }
        let crop = match self.crop {
            Some(c) => c,
            None => match self.crop_of(field) {
                Ok(c) => {
                    self.crop = Some(c);
                    c
                }
                Err(e) => {
                    self.note = Some(e);
                    return;
                }
            },
        };
        let mut frame = Vec::with_capacity((crop.i1 - crop.i0) * ny);
        for j in 0..ny {
            frame.extend_from_slice(&vorticity[j * nx + crop.i0..j * nx + crop.i1]);
        }
        self.frames.push(frame);
        self.times_s.push(t);
        self.next_due_s += 1.0 / PROBE_RATE_HZ;
        while self.next_due_s <= t {
            self.next_due_s += 1.0 / PROBE_RATE_HZ;
        }
    }

    fn crop_of(&self, field: &FieldFrame) -> Result<Crop, String> {
        let g = field.grid;
        if !(self.tail_x_m.is_finite() && self.body_length_m > 0.0) {
            return Err("no body seen before the first frame".into());
        }
        let column = |x_m: f64| ((x_m - g.origin_m[0]) / g.spacing_m - 0.5).round();
        let nx = g.cells[0] as f64;
        let i0 = column(self.tail_x_m).max(0.0);
        let station_x_m = self.tail_x_m + STATION_BODY_LENGTHS * self.body_length_m;
        let station = column(station_x_m);
        let i1 = (column(self.tail_x_m + CROP_BODY_LENGTHS * self.body_length_m) + 1.0).min(nx);
        if !(station >= i0 && station < i1 && i1 - i0 >= 2.0) {
            return Err(format!(
                "the station {station_x_m:.3} m ({STATION_BODY_LENGTHS} body length behind the tail) lies outside the lattice"
            ));
        }
        Ok(Crop {
            i0: i0 as usize,
            i1: i1 as usize,
            ny: g.cells[1],
            station: station as usize - i0 as usize,
            station_x_m,
            spacing_m: g.spacing_m,
        })
    }

    /// The metrics at free stream `flow_speed_m_s`, the DMD modes at the harmonics of
    /// `flapping_frequency_hz` (none without it).
    #[must_use]
    pub fn metrics(&self, flow_speed_m_s: f64, flapping_frequency_hz: Option<f64>) -> WakeMetrics {
        let missing = |why: String| WakeMetrics {
            wake_frames: Some(self.frames.len()),
            wake_note: Some(why),
            ..WakeMetrics::default()
        };
        if let Some(note) = &self.note {
            return missing(note.clone());
        }
        let Some(crop) = self.crop else {
            return missing("no flow field in the window".into());
        };
        if self.frames.len() < MIN_FRAMES {
            return missing(format!(
                "{} frames in the window, at least {MIN_FRAMES} needed",
                self.frames.len()
            ));
        }
        let dt_s = 1.0 / PROBE_RATE_HZ;
        let width = wake_width(&self.frames, crop.i1 - crop.i0, crop.ny, crop.station)
            .map(|w| w * crop.spacing_m);
        let frames: Vec<&[f32]> = self.frames.iter().map(Vec::as_slice).collect();
        let bin_hz = 1.0 / (self.frames.len() as f64 * dt_s);
        let mut harmonics = None;
        let frequencies = match dmd(&frames, dt_s, &DmdOptions::default()) {
            Ok(d) => {
                if let Some(f_flap) = flapping_frequency_hz.filter(|f| f.is_finite() && *f > 0.0) {
                    harmonics = Some(harmonic_modes(&d.modes, f_flap, bin_hz));
                }
                // by the energy over the window: |b| alone weighs the first frame only
                let mut modes: Vec<_> = d
                    .modes
                    .iter()
                    .filter(|m| m.frequency_hz >= bin_hz)
                    .collect();
                modes.sort_by_key(|m| m.energy_rank);
                let mut f: Vec<f64> = modes.iter().map(|m| m.frequency_hz).collect();
                f.truncate(FREQUENCIES_KEPT);
                Ok(f)
            }
            Err(e) => Err(e.to_string()),
        };
        let dominant = frequencies.as_ref().ok().and_then(|f| f.first().copied());
        WakeMetrics {
            wake_frames: Some(self.frames.len()),
            wake_dominant_hz: dominant,
            wake_frequencies_hz: frequencies.as_ref().ok().cloned(),
            wake_station_x_m: Some(crop.station_x_m),
            wake_width_m: width,
            wake_strouhal: match (dominant, width) {
                (Some(f), Some(a)) if flow_speed_m_s > 0.0 => Some(f * a / flow_speed_m_s),
                _ => None,
            },
            wake_harmonic_frequencies_hz: harmonics
                .as_ref()
                .map(|h| h.iter().map(|m| m.map(|m| m.0)).collect()),
            wake_harmonic_amplitudes_1_s: harmonics
                .map(|h| h.iter().map(|m| m.map(|m| m.1)).collect()),
            wake_note: frequencies.err(),
        }
    }
}

/// For k = 1..[`HARMONICS_KEPT`], the positive-frequency mode nearest `k f_flap` within
/// `resolution_hz`: (its frequency, twice its `amplitude_rms`).
fn harmonic_modes(
    modes: &[super::dmd::DmdMode],
    f_flap_hz: f64,
    resolution_hz: f64,
) -> Vec<Option<(f64, f64)>> {
    (1..=HARMONICS_KEPT)
        .map(|k| {
            let target = k as f64 * f_flap_hz;
            modes
                .iter()
                .filter(|m| {
                    m.frequency_hz > 0.0 && (m.frequency_hz - target).abs() <= resolution_hz
                })
                .min_by(|a, b| {
                    (a.frequency_hz - target)
                        .abs()
                        .total_cmp(&(b.frequency_hz - target).abs())
                })
                .map(|m| (m.frequency_hz, 2.0 * m.amplitude_rms))
        })
        .collect()
}

/// A_wake in cells: twice the standard deviation of the row index weighted by the time-RMS
/// fluctuation of the frames' column `station` (each frame `nx` wide, `ny` rows); None
/// without fluctuation.
#[must_use]
pub fn wake_width(frames: &[Vec<f32>], nx: usize, ny: usize, station: usize) -> Option<f64> {
    if frames.is_empty() || ny == 0 || station >= nx {
        return None;
    }
    let m = frames.len() as f64;
    let mut w = vec![0.0; ny];
    for (j, wj) in w.iter_mut().enumerate() {
        let at = |f: &Vec<f32>| f64::from(f[j * nx + station]);
        let mean = frames.iter().map(at).sum::<f64>() / m;
        *wj = (frames.iter().map(|f| (at(f) - mean).powi(2)).sum::<f64>() / m).sqrt();
    }
    // the fluctuation the whole section shares (the inflow's turbulence, the tank's own
    // unsteadiness) is no part of the wake: the weight is the excess over its median
    let mut sorted = w.clone();
    sorted.sort_by(f64::total_cmp);
    let floor = sorted[ny / 2];
    for v in &mut w {
        *v = (*v - floor).max(0.0);
    }
    let total: f64 = w.iter().sum();
    if !(total > 0.0 && total.is_finite()) {
        return None;
    }
    let centre = w.iter().enumerate().map(|(j, v)| j as f64 * v).sum::<f64>() / total;
    let var = w
        .iter()
        .enumerate()
        .map(|(j, v)| (j as f64 - centre).powi(2) * v)
        .sum::<f64>()
        / total;
    Some(2.0 * var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;
    use flowtank_seam::{FieldChannel, FieldGrid};
    use std::f64::consts::TAU;

    /// A vortex street: omega = exp(-(y / sigma)^2) sin(2 pi (f t - x / lambda)) on a
    /// 120 x 81 grid of 1 cm cells, the body's tail at x = 0.2 m, body 0.2 m long.
    fn street(f_hz: f64, sigma_m: f64, t: f64) -> FieldFrame {
        let (nx, ny, dx) = (120, 81, 0.01);
        let mut values = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            let y = (j as f64 + 0.5) * dx - 0.405;
            for i in 0..nx {
                let x = (i as f64 + 0.5) * dx;
                let v = (-(y / sigma_m).powi(2)).exp() * (TAU * (f_hz * t - x / 0.3)).sin();
                values.push(v as f32);
            }
        }
        FieldFrame {
            time_s: t,
            grid: FieldGrid {
                cells: [nx, ny, 1],
                spacing_m: dx,
                origin_m: [0.0, -0.405, 0.0],
            },
            channels: vec![FieldChannel {
                name: "vorticity_1_s",
                values,
            }],
        }
    }

    fn run_probe(f_hz: f64, sigma_m: f64, window: [f64; 2]) -> WakeProbe {
        let body: Vec<Vec3> = (0..=10).map(|i| [0.02 * i as f64, 0.0, 0.0]).collect();
        let mut p = WakeProbe::new(window);
        let dt = 1e-3;
        for k in 0..=(window[1] / dt).round() as usize + 5 {
            let t = k as f64 * dt;
            p.tick(Some(t), &body);
            if p.wants() {
                p.frame(&street(f_hz, sigma_m, t));
            }
        }
        p
    }

    #[test]
    fn a_vortex_street_gives_its_frequency_and_width() {
        let p = run_probe(1.2, 0.05, [1.0, 11.0]);
        let m = p.metrics(0.2, Some(1.2));
        // frames every 0.1 s from 1 s to 11 s, the last one where round-off puts it
        assert!(matches!(m.wake_frames, Some(100 | 101)), "{m:?}");
        // a pure travelling wave: DMD's frequency to round-off (the sampling times are exact
        // to the 1 ms tick)
        let f = m.wake_dominant_hz.unwrap_or_else(|| panic!("{m:?}"));
        assert!((f - 1.2).abs() < 1e-6, "{f}");
        // w(y) = exp(-y^2 / sigma^2) / sqrt 2: its weighted std is sigma / sqrt 2, so
        // A_wake = sqrt 2 sigma, within the 1 cm cells' quadrature error
        let a = m.wake_width_m.unwrap_or_else(|| panic!("{m:?}"));
        let expected = 2f64.sqrt() * 0.05;
        assert!(
            (a - expected).abs() < 0.02 * expected,
            "{a} against {expected}"
        );
        assert_eq!(m.wake_station_x_m, Some(0.4));
        let st = m.wake_strouhal.unwrap_or(f64::NAN);
        assert!((st - f * a / 0.2).abs() < 1e-12);
        assert!(p.metrics(0.0, None).wake_strouhal.is_none());
        // the street at f_flap: its mode, and its amplitude the RMS over the plane of the
        // per-cell amplitude exp(-(y / sigma)^2); nothing at 2 and 3 f_flap
        let at = m.wake_harmonic_frequencies_hz.clone().unwrap_or_default();
        assert_eq!(at.len(), HARMONICS_KEPT);
        assert!((at[0].unwrap_or(f64::NAN) - 1.2).abs() < 1e-6, "{m:?}");
        assert_eq!((at[1], at[2]), (None, None), "{m:?}");
        let (ny, dx, sigma) = (81, 0.01, 0.05);
        let mean_sq = (0..ny)
            .map(|j| {
                let y = (j as f64 + 0.5) * dx - 0.405;
                (-(y / sigma).powi(2)).exp().powi(2)
            })
            .sum::<f64>()
            / ny as f64;
        let amplitude = m.wake_harmonic_amplitudes_1_s.unwrap_or_default()[0].unwrap_or(f64::NAN);
        // the frames are f32: 1e-6 of the field's unit amplitude
        assert!(
            (amplitude - mean_sq.sqrt()).abs() < 1e-5 * mean_sq.sqrt(),
            "{amplitude} against {}",
            mean_sq.sqrt()
        );
        // without a flapping frequency, no harmonics
        assert_eq!(p.metrics(0.2, None).wake_harmonic_amplitudes_1_s, None);
    }

    #[test]
    fn an_empty_section_has_no_width() {
        assert_eq!(wake_width(&[], 4, 3, 1), None);
        assert_eq!(wake_width(&[vec![]], 4, 0, 1), None);
        assert_eq!(wake_width(&[vec![0.0; 12]], 4, 3, 4), None);
    }

    #[test]
    fn too_few_frames_or_a_field_without_vorticity_give_a_note() {
        let p = run_probe(1.2, 0.05, [1.0, 1.5]);
        let m = p.metrics(0.2, Some(1.2));
        assert!(m.wake_dominant_hz.is_none());
        assert!(m.wake_note.unwrap_or_default().contains("at least"));
        let mut q = WakeProbe::new([0.0, 1.0]);
        q.tick(Some(0.0), &[[0.0; 3], [0.2, 0.0, 0.0]]);
        let mut frame = street(1.0, 0.05, 0.0);
        frame.channels[0].name = "ux_m_s";
        q.frame(&frame);
        assert!(
            q.metrics(0.1, Some(1.0))
                .wake_note
                .unwrap_or_default()
                .contains("vorticity")
        );
    }
}
