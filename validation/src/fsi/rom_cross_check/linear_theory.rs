//! The references of the cross-check: each model's linear (small-amplitude) potential theory
//! of the motion's lateral force, computed from the kinematics ([`Motion::linear_theory`]).
//!
//! The reduced-order model is Lighthill's elongated-body theory (cross-flow in the y-z plane
//! of each section, added mass `rho pi h^2 / 4` per length: the slender-body limit `h << L`)
//! plus resistive drag; the tank resolves the horizontal mid-plane (cross-flow in the x-y
//! plane, the body an infinitely tall wavy plate, the 2D force per depth times the local
//! height: the limit `h >> L`). The two limits bracket the 3D body (h / L = 0.3, nearer the
//! slender limit). So each model is checked against its own limit's theory: Lighthill's
//! small-amplitude elongated-body theory for the strip, and the 2D waving plate (unsteady
//! thin-aerofoil theory, Wu 1961; a discrete-vortex solution with Kutta condition and wake,
//! checked against Theodorsen) for the mid-plane. Their ratio is what the strip assumption
//! alone makes of the two models' lateral forces: 3.78 in still water for this wave, 5.15 at
//! 32.6 cm/s (docs/validation/rom-cross-check.md §3).

use super::kinematics::Motion;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The added mass per length of a strip of height `h`, `rho pi h^2 / 4` [kg/m].
fn strip_added_mass(density: f64, h: f64) -> f64 {
    density * PI * h * h / 4.0
}

/// Solves `a x = b` (complex, partial pivoting); `None` for a singular matrix.
fn solve_complex(mut a: Vec<Vec<Complex64>>, mut b: Vec<Complex64>) -> Option<Vec<Complex64>> {
    let n = b.len();
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[i][col].norm().total_cmp(&a[j][col].norm()))?;
        if a[pivot][col].norm() < f64::MIN_POSITIVE {
            return None;
        }
        a.swap(col, pivot);
        b.swap(col, pivot);
        for row in col + 1..n {
            let f = a[row][col] / a[col][col];
            if f.norm() == 0.0 {
                continue;
            }
            let (upper, lower) = a.split_at_mut(row);
            for (x, &p) in lower[0][col..].iter_mut().zip(&upper[col][col..]) {
                *x -= f * p;
            }
            let bc = b[col];
            b[row] -= f * bc;
        }
    }
    let mut x = vec![Complex64::new(0.0, 0.0); n];
    for row in (0..n).rev() {
        let mut acc = b[row];
        for k in row + 1..n {
            acc -= a[row][k] * x[k];
        }
        x[row] = acc / a[row][row];
    }
    Some(x)
}

/// Linear (small-amplitude) potential-flow lateral forces of the motion's fundamental, as
/// complex amplitudes against `sin(omega t)`: `F(t) = Im(F e^(i omega t))`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTheory {
    /// Slender-body (elongated-body) theory, the reduced-order model's limit [N].
    pub strip: Complex64,
    /// The infinitely tall waving plate, the lattice tank's limit, strip-scaled by the local
    /// height [N].
    pub plate: Complex64,
}

impl LinearTheory {
    /// `|plate| / |strip|`.
    #[must_use]
    pub fn ratio(&self) -> f64 {
        self.plate.norm() / self.strip.norm()
    }

    /// `arg(plate / strip)` [rad].
    #[must_use]
    pub fn phase_rad(&self) -> f64 {
        (self.plate / self.strip).arg()
    }
}

/// The lateral force of a flat plate of chord `length` (leading edge at 0) in the plane,
/// moving with the required normal velocity `normal_velocity(x)` (complex amplitude at
/// `omega`) in a stream `speed` along +x, by linear 2D potential flow, each chordwise strip's
/// force per depth weighted by `height_at(x)`; `height_integral_from(x)` is `int_x^L h`.
/// See [`Motion::linear_theory`].
fn plate_force(
    length: f64,
    omega: f64,
    speed: f64,
    density: f64,
    normal_velocity: &dyn Fn(f64) -> Complex64,
    height_at: &dyn Fn(f64) -> f64,
    height_integral_from: &dyn Fn(f64) -> f64,
) -> Complex64 {
    let i = Complex64::i();
    let nan = Complex64::new(f64::NAN, f64::NAN);
    if speed > 0.0 {
        let panels = 400;
        let d = length / panels as f64;
        let xv: Vec<f64> = (0..panels).map(|j| (j as f64 + 0.25) * d).collect();
        let xc: Vec<f64> = (0..panels).map(|j| (j as f64 + 0.75) * d).collect();
        let wake_wavelength = 2.0 * PI * speed / omega;
        let dw = d.min(wake_wavelength / 40.0);
        let wake_length = (60.0 * wake_wavelength).max(20.0 * length);
        let wake_count = (wake_length / dw) as usize;
        let mut a = vec![vec![Complex64::new(0.0, 0.0); panels]; panels];
        let mut rhs = Vec::with_capacity(panels);
        for (row, &x) in a.iter_mut().zip(&xc) {
            // the wake's downwash at x per unit bound circulation
            let mut wake = Complex64::new(0.0, 0.0);
            for m in 0..wake_count {
                let xw = length + 0.25 * d + m as f64 * dw;
                let strength = -(i * omega / speed)
                    * Complex64::from_polar(dw, -omega * (xw - length) / speed);
                wake += strength / (2.0 * PI * (x - xw));
            }
            for (entry, &xj) in row.iter_mut().zip(&xv) {
                *entry = Complex64::new(1.0 / (2.0 * PI * (x - xj)), 0.0) + wake;
            }
            rhs.push(normal_velocity(x));
        }
        solve_complex(a, rhs).map_or(nan, |gamma| {
            -density
                * gamma
                    .iter()
                    .zip(&xv)
                    .map(|(&g, &x)| {
                        g * (i * omega * height_integral_from(x) + speed * height_at(x))
                    })
                    .sum::<Complex64>()
        })
    } else {
        let nodes = 200;
        let b = 0.5 * length;
        let t: Vec<f64> = (1..=nodes)
            .map(|k| ((2 * k - 1) as f64 * PI / (2 * nodes) as f64).cos())
            .collect();
        let mut a = vec![vec![Complex64::new(0.0, 0.0); nodes]; nodes];
        let mut rhs = vec![Complex64::new(0.0, 0.0); nodes];
        for (j, (row, r)) in a.iter_mut().zip(&mut rhs).take(nodes - 1).enumerate() {
            let x = ((j + 1) as f64 * PI / nodes as f64).cos();
            for (entry, &tk) in row.iter_mut().zip(&t) {
                *entry = Complex64::new(1.0 / (nodes as f64 * (tk - x)), 0.0);
            }
            *r = -2.0 * normal_velocity(b + b * x);
        }
        // Kelvin: no net circulation
        a[nodes - 1]
            .iter_mut()
            .for_each(|e| *e = Complex64::new(1.0, 0.0));
        solve_complex(a, rhs).map_or(nan, |g| {
            -density
                * i
                * omega
                * b
                * (PI / nodes as f64)
                * g.iter()
                    .zip(&t)
                    .map(|(&gk, &tk)| gk * height_integral_from(b + b * tk))
                    .sum::<Complex64>()
        })
    }
}

impl Motion {
    /// Complex amplitude of the fluid's required normal velocity `w = (d/dt + U d/ds) y` at
    /// arc length `s` (the small-amplitude wave, after the start).
    fn normal_velocity(&self, s: f64, speed: f64) -> Complex64 {
        let (w, k, l) = (self.omega(), self.wavenumber(), self.length_m());
        let a = self.tip_amplitude_m * (s / l) * (s / l);
        let da = 2.0 * self.tip_amplitude_m * s / (l * l);
        let i = Complex64::i();
        (i * w * a + speed * (da - i * k * a)) * Complex64::from_polar(1.0, -k * s)
    }

    /// The two linear theories at free stream `speed` [m/s] in water of `density`.
    ///
    /// Strip (Lighthill 1960, small-amplitude elongated-body theory): lateral force per
    /// length `f = -(d/dt + U d/ds)(m_a w)`, integrated over the nodes' dual cells:
    /// `F = -i omega sum m_a w ds - U (m_a w)(L)` (nothing at the clamped head, where y and
    /// y' vanish).
    ///
    /// Plate (2D unsteady thin-aerofoil theory of a waving plate, Wu 1961, J. Fluid Mech.
    /// 10:321, solved numerically): a flat plate of chord L in the mid-plane, bound vortex
    /// sheet `gamma` with `(1/2 pi) int gamma(xi) / (x - xi) dxi + (wake) = w(x)`; the
    /// pressure jump `rho (i omega int_0^x gamma + U gamma)`, weighted by the local height:
    /// `F = -rho sum Gamma_j (i omega H(x_j) + U h(x_j))`, `H(x) = int_x^L h`. At `U > 0`:
    /// 400 lumped vortices at the panels' quarter points, collocation at the three-quarter
    /// points (the Kutta condition at the trailing edge), the wake a vortex sheet
    /// `-(i omega / U) Gamma_b exp(-i omega (x - L) / U)` (Kelvin's theorem) over
    /// `max(60 U / f, 20 L)`; it reproduces Theodorsen's heaving-plate lift to 1 %. At
    /// `U = 0` there is no wake and no circulation: Gauss-Chebyshev quadrature of the
    /// singular integral equation (Erdogan & Gupta 1972, Q. Appl. Math. 29:525) with zero
    /// total circulation (the non-circulatory solution, exact for a heaving plate:
    /// `rho pi (L/2)^2`).
    #[must_use]
    pub fn linear_theory(&self, speed: f64, density: f64) -> LinearTheory {
        let i = Complex64::i();
        let w = self.omega();
        let l = self.length_m();
        let n = self.arc_m.len();
        let mut strip = Complex64::new(0.0, 0.0);
        for j in 0..n {
            let (lo, hi) = self.cell(j);
            let m = strip_added_mass(density, self.heights_m[j]);
            strip -= i * w * m * self.normal_velocity(self.arc_m[j], speed) * (hi - lo);
        }
        strip -= speed
            * strip_added_mass(density, self.heights_m[n - 1])
            * self.normal_velocity(l, speed);
        let plate = plate_force(
            l,
            w,
            speed,
            density,
            &|x| self.normal_velocity(x, speed),
            &|x| self.height_at(x),
            &|x| self.height_integral_from(x),
        );
        LinearTheory { strip, plate }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)] // tests may panic on what they check
mod tests {
    use super::*;

    #[test]
    fn the_plate_theory_gives_the_heaving_plate() {
        let (b, w) = (0.115, 7.54);
        let heave = |_: f64| Complex64::new(0.0, w);
        let one = |_: f64| 1.0;
        let from = |x: f64| 2.0 * b - x;
        // still water: the added mass rho pi b^2
        let f = plate_force(2.0 * b, w, 0.0, 1000.0, &heave, &one, &from);
        let exact = -1000.0 * PI * b * b * Complex64::new(0.0, w) * Complex64::new(0.0, w);
        assert!((f - exact).norm() < 1e-9 * exact.norm(), "{f} {exact}");
        // Theodorsen: F = -rho pi b^2 dw/dt - 2 pi rho U b C(k) w at k = omega b / U = 8.671,
        // C(k) = H1(k) / (H1(k) + i H0(k)) (Hankel functions of the second kind, scipy):
        // 2354.236 - 272.854 i for w = i omega, rho = 1000, U = 0.1
        let f = plate_force(2.0 * b, w, 0.1, 1000.0, &heave, &one, &from);
        let theodorsen = Complex64::new(2354.236, -272.854);
        assert!((f - theodorsen).norm() < 0.01 * theodorsen.norm(), "{f}");
    }

    #[test]
    fn the_linear_theories_of_the_fish_wave() {
        let m = Motion::default_fish().unwrap();
        let still = m.linear_theory(0.0, 998.0);
        // the still-water ratio and phase of the two limits (scripted in numpy, 1e-3)
        assert!((still.ratio() - 3.785).abs() < 0.01, "{}", still.ratio());
        assert!((still.phase_rad().to_degrees() - 11.0).abs() < 0.5);
        let top = m.linear_theory(0.326, 998.0);
        assert!((top.ratio() - 5.15).abs() < 0.05, "{}", top.ratio());
        assert!(top.strip.norm() < still.strip.norm());
    }
}
