//! The prescribed body kinematics of the cross-check: the default fish's midline
//! (`FishBodyParams::default()`, 51 nodes over 0.23 m, node heights as `FishPlant` gives
//! them: the foil width 68.1 mm along the cuffs and the active section, the fin height 60 mm
//! on the fin) moves with a backward travelling wave `y(s, t) = r(t) A(s) sin(omega t - k s)`,
//! `A(s) = A_tip (s / L)^2` (zero displacement and slope at the clamp), `A_tip` = 40 mm, `f` =
//! 1.2 Hz (the paper's valve rhythm, `ValveRhythm::paper()`), wavelength 1.5 L, `r(t)` a
//! smooth start over the first period. The streamwise positions keep each element's length
//! exactly (`x_{i+1} = x_i + sqrt(ds^2 - (y_{i+1} - y_i)^2)`), and the velocities are the
//! exact time derivatives of the positions (docs/validation/rom-cross-check.md §2).

use flowtank_fsi::Vec3;
use flowtank_sim::plant::{FishPlant, FishPlantParams};
use std::f64::consts::PI;

/// The prescribed midline motion.
#[derive(Debug, Clone)]
pub struct Motion {
    /// Rest arc length of each node [m].
    pub arc_m: Vec<f64>,
    /// Local body height at each node [m].
    pub heights_m: Vec<f64>,
    /// Tip half-amplitude [m].
    pub tip_amplitude_m: f64,
    /// Flapping frequency [Hz].
    pub frequency_hz: f64,
    /// Wavelength [m].
    pub wavelength_m: f64,
    /// Smooth start of the amplitude over this time [s].
    pub ramp_s: f64,
}

/// The smooth start `r = 3 tau^2 - 2 tau^3`, `tau = t / T_r` clamped to [0, 1], and its
/// time derivative.
fn ramp(t: f64, ramp_s: f64) -> [f64; 2] {
    if t >= ramp_s {
        return [1.0, 0.0];
    }
    let tau = (t / ramp_s).max(0.0);
    [
        tau * tau * (3.0 - 2.0 * tau),
        6.0 * tau * (1.0 - tau) / ramp_s,
    ]
}

impl Motion {
    /// The default fish body (its rod layout and node heights) with the wave of the module
    /// docs.
    ///
    /// # Errors
    /// The plant could not be built (a parameter check).
    pub fn default_fish() -> Result<Self, String> {
        let params = FishPlantParams::default();
        let plant = FishPlant::new(&params).map_err(|e| e.to_string())?;
        let rod = plant.body().rod();
        let arc_m: Vec<f64> = (0..=rod.element_count())
            .map(|i| rod.node_arc_length_m(i))
            .collect();
        let length = rod.length_m();
        let frequency_hz = flowtank_controller::valves::ValveRhythm::paper().flap_frequency_hz;
        Ok(Self {
            arc_m,
            heights_m: plant.node_heights_m().to_vec(),
            tip_amplitude_m: 0.04,
            frequency_hz,
            wavelength_m: 1.5 * length,
            ramp_s: 1.0 / frequency_hz,
        })
    }

    /// Body length [m].
    #[must_use]
    pub fn length_m(&self) -> f64 {
        self.arc_m.last().copied().unwrap_or(0.0)
    }

    /// omega [rad/s].
    #[must_use]
    pub fn omega(&self) -> f64 {
        2.0 * PI * self.frequency_hz
    }

    /// k [rad/m].
    #[must_use]
    pub fn wavenumber(&self) -> f64 {
        2.0 * PI / self.wavelength_m
    }

    /// Period [s].
    #[must_use]
    pub fn period_s(&self) -> f64 {
        1.0 / self.frequency_hz
    }

    fn amplitude(&self, s: f64) -> f64 {
        let l = self.length_m();
        self.tip_amplitude_m * (s / l) * (s / l)
    }

    /// Lateral displacement and velocity of each node at `t`.
    fn lateral(&self, t: f64) -> Vec<[f64; 2]> {
        let [r, rd] = ramp(t, self.ramp_s);
        let (w, k) = (self.omega(), self.wavenumber());
        self.arc_m
            .iter()
            .map(|&s| {
                let a = self.amplitude(s);
                let (sn, cs) = (w * t - k * s).sin_cos();
                [r * a * sn, rd * a * sn + r * a * w * cs]
            })
            .collect()
    }

    /// Node positions and velocities at `t` (head at the origin, x downstream).
    pub fn state(&self, t: f64, positions: &mut Vec<Vec3>, velocities: &mut Vec<Vec3>) {
        let lat = self.lateral(t);
        let n = lat.len();
        positions.clear();
        velocities.clear();
        positions.push([0.0, lat[0][0], 0.0]);
        velocities.push([0.0, lat[0][1], 0.0]);
        for i in 1..n {
            let ds = self.arc_m[i] - self.arc_m[i - 1];
            let (dy, dv) = (lat[i][0] - lat[i - 1][0], lat[i][1] - lat[i - 1][1]);
            let dx = (ds * ds - dy * dy).max(0.0).sqrt();
            let dxdt = if dx > 0.0 { -dy * dv / dx } else { 0.0 };
            let (p, v) = (positions[i - 1], velocities[i - 1]);
            positions.push([p[0] + dx, lat[i][0], 0.0]);
            velocities.push([v[0] + dxdt, lat[i][1], 0.0]);
        }
    }

    /// Phase of the tip's lateral displacement, `y_tip = A sin(omega t + phase)` [rad].
    #[must_use]
    pub fn tip_phase_rad(&self) -> f64 {
        -self.wavenumber() * self.length_m()
    }
}

impl Motion {
    /// The dual cell `[lo, hi]` of node `i` (midpoints between nodes; the ends at the ends).
    pub(super) fn cell(&self, i: usize) -> (f64, f64) {
        let n = self.arc_m.len();
        let lo = if i == 0 {
            self.arc_m[0]
        } else {
            0.5 * (self.arc_m[i - 1] + self.arc_m[i])
        };
        let hi = if i + 1 == n {
            self.arc_m[n - 1]
        } else {
            0.5 * (self.arc_m[i] + self.arc_m[i + 1])
        };
        (lo, hi)
    }

    /// The body height at arc length `s`: the nearest node's (the nodes' dual cells, as the
    /// reduced-order model integrates them).
    pub(super) fn height_at(&self, s: f64) -> f64 {
        (0..self.arc_m.len())
            .find(|&i| s <= self.cell(i).1)
            .map_or(0.0, |i| self.heights_m[i])
    }

    /// `int_s^L h ds'` [m^2].
    pub(super) fn height_integral_from(&self, s: f64) -> f64 {
        (0..self.arc_m.len())
            .map(|i| {
                let (lo, hi) = self.cell(i);
                self.heights_m[i] * (hi - lo.max(s)).max(0.0)
            })
            .sum()
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on what they check
mod tests {
    use super::*;

    #[test]
    fn the_motion_is_inextensible_and_its_velocity_is_the_derivative() {
        let m = Motion::default_fish().unwrap();
        assert_eq!(m.arc_m.len(), m.heights_m.len());
        let (mut x, mut v) = (Vec::new(), Vec::new());
        let (mut xm, mut vm) = (Vec::new(), Vec::new());
        let (mut xp, mut vp) = (Vec::new(), Vec::new());
        let h = 1e-6;
        for t in [0.1, 0.5, 0.9, 1.3, 2.0] {
            m.state(t, &mut x, &mut v);
            m.state(t - h, &mut xm, &mut vm);
            m.state(t + h, &mut xp, &mut vp);
            for i in 1..x.len() {
                let d = [x[i][0] - x[i - 1][0], x[i][1] - x[i - 1][1]];
                let ds = m.arc_m[i] - m.arc_m[i - 1];
                assert!((d[0].hypot(d[1]) - ds).abs() < 1e-12);
            }
            for i in 0..x.len() {
                for c in 0..2 {
                    let fd = (xp[i][c] - xm[i][c]) / (2.0 * h);
                    assert!((fd - v[i][c]).abs() < 1e-6, "{t} {i} {c}: {fd} {}", v[i][c]);
                }
            }
        }
        m.state(3.0, &mut x, &mut v);
        let tip = x.last().unwrap()[1];
        let expected = m.tip_amplitude_m * (m.omega() * 3.0 + m.tip_phase_rad()).sin();
        assert!((tip - expected).abs() < 1e-12);
    }
}
