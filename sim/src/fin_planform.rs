//! The caudal fin's planform (issue 20): two lobes joined at the fin's root chord on the body's
//! axis, the upper lobe reaching `upper_lobe_m` above the axis and the lower `lower_lobe_m`
//! below it, each a trapezoid from the root chord to its tip chord, its leading edge swept back
//! by `sweep_deg` from the vertical. The two parameters of the paper's Strouhal programme
//! follow from it (its section "Shape-driven Strouhal-number modulation"):
//!
//! - the aspect ratio `AR = s^2 / A_fin`, span `s` = upper + lower lobe, `A_fin` the area;
//! - the heterocercal asymmetry `eps = (upper - lower) / (upper + lower)`: 0 for a symmetric
//!   (homocercal) fin, positive when the upper lobe is the longer (heterocercal, as in sharks),
//!   negative when the lower is (hypocercal, as in the ichthyosaurs of Sprumont et al. 2024).
//!   The paper names the asymmetry but does not define it; this lobe-length ratio is the
//!   definition used here.
//!
//! Coordinates of [`FinPlanform::lobes`]: `x` along the body from the root chord's leading
//! edge (downstream positive), `z` up from the body's axis, metres.

use crate::SimError;

/// A two-lobed caudal fin planform. A scenario writes it as `[body.fin_planform]`, either with
/// its six lengths or as a preset of the family (`aspect_ratio`, `asymmetry`, optionally
/// `area_m2`): [`FinPlanformKeys`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(try_from = "FinPlanformKeys")]
pub struct FinPlanform {
    /// Chord at the body's axis (m).
    pub root_chord_m: f64,
    /// Height of the upper lobe's tip above the axis (m).
    pub upper_lobe_m: f64,
    /// Depth of the lower lobe's tip below the axis (m).
    pub lower_lobe_m: f64,
    /// Chord at the upper lobe's tip (m; 0 for a pointed lobe).
    pub upper_tip_chord_m: f64,
    /// Chord at the lower lobe's tip (m).
    pub lower_tip_chord_m: f64,
    /// Leading-edge sweep of both lobes, back from the vertical (degrees, in [0, 75]).
    pub sweep_deg: f64,
}

/// The preset family's taper (tip chord over root chord) and sweep.
pub const PRESET_TAPER: f64 = 0.3;
/// The preset family's leading-edge sweep (degrees).
pub const PRESET_SWEEP_DEG: f64 = 30.0;

/// The presets' aspect ratios, from a paddle to a lunate fin. AR 1 at the default fish's fin
/// area would need a 0.119 m root chord, longer than the fish's 0.10 m fin: 1.5 is the
/// lowest whose root chord (0.097 m) fits it.
pub const PRESET_ASPECT_RATIOS: [f64; 3] = [1.5, 2.0, 4.0];

/// The default fish's fin area (0.10 m x 0.06 m), a preset's area unless `area_m2` is given.
pub const DEFAULT_FIN_AREA_M2: f64 = 0.006;

/// `[body.fin_planform]` as a scenario writes it: the six lengths of [`FinPlanform`], or a
/// preset (`aspect_ratio` and `asymmetry`, `area_m2` default [`DEFAULT_FIN_AREA_M2`]), not
/// both.
#[derive(Debug, Clone, Default, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FinPlanformKeys {
    pub aspect_ratio: Option<f64>,
    pub asymmetry: Option<f64>,
    pub area_m2: Option<f64>,
    pub root_chord_m: Option<f64>,
    pub upper_lobe_m: Option<f64>,
    pub lower_lobe_m: Option<f64>,
    pub upper_tip_chord_m: Option<f64>,
    pub lower_tip_chord_m: Option<f64>,
    pub sweep_deg: Option<f64>,
}

impl TryFrom<FinPlanformKeys> for FinPlanform {
    type Error = String;

    fn try_from(k: FinPlanformKeys) -> Result<Self, String> {
        let lengths = [
            ("root_chord_m", k.root_chord_m),
            ("upper_lobe_m", k.upper_lobe_m),
            ("lower_lobe_m", k.lower_lobe_m),
            ("upper_tip_chord_m", k.upper_tip_chord_m),
            ("lower_tip_chord_m", k.lower_tip_chord_m),
            ("sweep_deg", k.sweep_deg),
        ];
        let written: Vec<&str> = lengths
            .iter()
            .filter(|(_, v)| v.is_some())
            .map(|(n, _)| *n)
            .collect();
        let fin = match (k.aspect_ratio, k.asymmetry) {
            (Some(ar), Some(eps)) => {
                if let Some(first) = written.first() {
                    return Err(format!(
                        "body.fin_planform: a preset (aspect_ratio, asymmetry) takes no `{first}` \
                         (give the six lengths instead, or the preset alone)"
                    ));
                }
                Self::preset(ar, eps, k.area_m2.unwrap_or(DEFAULT_FIN_AREA_M2))
            }
            (None, None) => {
                if k.area_m2.is_some() {
                    return Err(
                        "body.fin_planform.area_m2 sizes a preset: give aspect_ratio \
                                and asymmetry with it (the six lengths fix the area)"
                            .into(),
                    );
                }
                let missing: Vec<&str> = lengths
                    .iter()
                    .filter(|(_, v)| v.is_none())
                    .map(|(n, _)| *n)
                    .collect();
                if !missing.is_empty() {
                    return Err(format!(
                        "body.fin_planform: missing {} (a planform is its six lengths, or a \
                         preset: aspect_ratio and asymmetry)",
                        missing.join(", ")
                    ));
                }
                let v = |x: Option<f64>| x.unwrap_or(f64::NAN);
                let fin = Self {
                    root_chord_m: v(k.root_chord_m),
                    upper_lobe_m: v(k.upper_lobe_m),
                    lower_lobe_m: v(k.lower_lobe_m),
                    upper_tip_chord_m: v(k.upper_tip_chord_m),
                    lower_tip_chord_m: v(k.lower_tip_chord_m),
                    sweep_deg: v(k.sweep_deg),
                };
                fin.validate().map(|()| fin)
            }
            (Some(_), None) => {
                return Err("body.fin_planform.aspect_ratio needs asymmetry beside it".into());
            }
            (None, Some(_)) => {
                return Err("body.fin_planform.asymmetry needs aspect_ratio beside it".into());
            }
        };
        fin.map_err(|e| e.to_string())
    }
}
/// The presets' asymmetries, from homocercal to strongly hypocercal.
pub const PRESET_ASYMMETRIES: [f64; 3] = [0.0, -0.25, -0.5];

impl FinPlanform {
    /// The fin of aspect ratio `aspect_ratio` and asymmetry `asymmetry` in the preset family:
    /// area `area_m2` (the default fish's fin, 0.10 m x 0.06 m, is 0.006 m²), span
    /// `sqrt(AR A)` split between the lobes as `(1 + eps) / 2` and `(1 - eps) / 2`, both
    /// lobes tapered by [`PRESET_TAPER`] and swept by [`PRESET_SWEEP_DEG`], the root chord
    /// whatever makes the area: `c_r = 2 A / ((1 + taper) s)`.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming `body.fin_planform.aspect_ratio`, `.asymmetry` or
    /// `.area_m2` outside their ranges, or as [`FinPlanform::validate`].
    pub fn preset(aspect_ratio: f64, asymmetry: f64, area_m2: f64) -> Result<Self, SimError> {
        for (name, v, ok) in [
            (
                "body.fin_planform.aspect_ratio",
                aspect_ratio,
                aspect_ratio > 0.0 && aspect_ratio <= 20.0,
            ),
            (
                "body.fin_planform.asymmetry",
                asymmetry,
                asymmetry.abs() < 1.0,
            ),
            (
                "body.fin_planform.area_m2",
                area_m2,
                area_m2 > 0.0 && area_m2 < 1.0,
            ),
        ] {
            if !(v.is_finite() && ok) {
                return Err(SimError::invalid(
                    name,
                    v,
                    "aspect ratio in (0, 20], asymmetry in (-1, 1), area in (0, 1) m²",
                ));
            }
        }
        let span = (aspect_ratio * area_m2).sqrt();
        let root = 2.0 * area_m2 / ((1.0 + PRESET_TAPER) * span);
        let fin = Self {
            root_chord_m: root,
            upper_lobe_m: span * (1.0 + asymmetry) / 2.0,
            lower_lobe_m: span * (1.0 - asymmetry) / 2.0,
            upper_tip_chord_m: PRESET_TAPER * root,
            lower_tip_chord_m: PRESET_TAPER * root,
            sweep_deg: PRESET_SWEEP_DEG,
        };
        fin.validate()?;
        Ok(fin)
    }

    /// Checks every length (positive, finite; tip chords may be 0) and the sweep.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming the key.
    pub fn validate(&self) -> Result<(), SimError> {
        let length = |v: f64| v > 0.0 && v < 10.0;
        let chord = |v: f64| (0.0..10.0).contains(&v);
        for (name, v, ok) in [
            (
                "body.fin_planform.root_chord_m",
                self.root_chord_m,
                length(self.root_chord_m),
            ),
            (
                "body.fin_planform.upper_lobe_m",
                self.upper_lobe_m,
                length(self.upper_lobe_m),
            ),
            (
                "body.fin_planform.lower_lobe_m",
                self.lower_lobe_m,
                length(self.lower_lobe_m),
            ),
            (
                "body.fin_planform.upper_tip_chord_m",
                self.upper_tip_chord_m,
                chord(self.upper_tip_chord_m),
            ),
            (
                "body.fin_planform.lower_tip_chord_m",
                self.lower_tip_chord_m,
                chord(self.lower_tip_chord_m),
            ),
            (
                "body.fin_planform.sweep_deg",
                self.sweep_deg,
                (0.0..=75.0).contains(&self.sweep_deg),
            ),
        ] {
            if !(v.is_finite() && ok) {
                return Err(SimError::invalid(
                    name,
                    v,
                    "lengths positive (tip chords non-negative) and below 10 m, the sweep in \
                     [0, 75] degrees",
                ));
            }
        }
        Ok(())
    }

    /// Span `s`, tip to tip (m).
    #[must_use]
    pub fn span_m(&self) -> f64 {
        self.upper_lobe_m + self.lower_lobe_m
    }

    /// Planform area (m²): the two trapezoids.
    #[must_use]
    pub fn area_m2(&self) -> f64 {
        0.5 * (self.root_chord_m + self.upper_tip_chord_m) * self.upper_lobe_m
            + 0.5 * (self.root_chord_m + self.lower_tip_chord_m) * self.lower_lobe_m
    }

    /// `AR = s^2 / A`.
    #[must_use]
    pub fn aspect_ratio(&self) -> f64 {
        self.span_m().powi(2) / self.area_m2()
    }

    /// `eps = (upper - lower) / (upper + lower)`.
    #[must_use]
    pub fn asymmetry(&self) -> f64 {
        (self.upper_lobe_m - self.lower_lobe_m) / self.span_m()
    }

    /// The fin's length along the body (m): from the root chord's leading edge to its
    /// aftmost point (a swept lobe's tip may reach behind the root chord).
    #[must_use]
    pub fn length_m(&self) -> f64 {
        self.lobes()
            .iter()
            .flatten()
            .map(|c| c[0])
            .fold(0.0, f64::max)
    }

    /// The fin's vertical extent at `x_m` behind the root chord's leading edge, as intervals
    /// `[z_low, z_high]` (m, up from the axis), low first: one interval where the root chord
    /// joins the lobes, one per lobe behind it (a forked fin), none outside the planform. Each
    /// lobe is convex, so a vertical line crosses it in one interval.
    #[must_use]
    pub fn extent_at(&self, x_m: f64) -> Vec<[f64; 2]> {
        let lobe_extent = |corners: &[[f64; 2]; 4]| -> Option<[f64; 2]> {
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for k in 0..4 {
                let (a, b) = (corners[k], corners[(k + 1) % 4]);
                let (x0, x1) = (a[0].min(b[0]), a[0].max(b[0]));
                if x_m < x0 || x_m > x1 {
                    continue;
                }
                let zs = if x1 > x0 {
                    let t = (x_m - a[0]) / (b[0] - a[0]);
                    [a[1] + t * (b[1] - a[1]); 2]
                } else {
                    [a[1], b[1]]
                };
                for z in zs {
                    lo = lo.min(z);
                    hi = hi.max(z);
                }
            }
            (hi > lo).then_some([lo, hi])
        };
        let [upper, lower] = self.lobes();
        match (lobe_extent(&lower), lobe_extent(&upper)) {
            // both lobes reach the axis here: one sheet across it
            (Some(l), Some(u)) if l[1] >= 0.0 && u[0] <= 0.0 => vec![[l[0], u[1]]],
            (l, u) => l.into_iter().chain(u).collect(),
        }
    }

    /// The two lobes as quadrilaterals `[x, z]` (m): upper then lower, each with its corners
    /// in order root leading edge, root trailing edge, tip trailing edge, tip leading edge.
    #[must_use]
    pub fn lobes(&self) -> [[[f64; 2]; 4]; 2] {
        let back = self.sweep_deg.to_radians().tan();
        let lobe = |height: f64, tip: f64, up: f64| {
            let le = back * height;
            [
                [0.0, 0.0],
                [self.root_chord_m, 0.0],
                [le + tip, up * height],
                [le, up * height],
            ]
        };
        [
            lobe(self.upper_lobe_m, self.upper_tip_chord_m, 1.0),
            lobe(self.lower_lobe_m, self.lower_tip_chord_m, -1.0),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shoelace area of a simple polygon.
    fn shoelace(p: &[[f64; 2]]) -> f64 {
        let n = p.len();
        (0..n)
            .map(|i| p[i][0] * p[(i + 1) % n][1] - p[(i + 1) % n][0] * p[i][1])
            .sum::<f64>()
            .abs()
            / 2.0
    }

    #[test]
    fn every_preset_has_the_aspect_ratio_asymmetry_and_area_it_names() {
        for ar in PRESET_ASPECT_RATIOS {
            for eps in PRESET_ASYMMETRIES {
                let fin = FinPlanform::preset(ar, eps, 0.006).unwrap();
                assert!((fin.aspect_ratio() - ar).abs() < 1e-12, "{ar} {eps}");
                assert!((fin.asymmetry() - eps).abs() < 1e-12);
                assert!((fin.area_m2() - 0.006).abs() < 1e-15);
                // the lobes' polygons enclose the same area
                let [up, down] = fin.lobes();
                let polygons = shoelace(&up) + shoelace(&down);
                assert!((polygons - 0.006).abs() < 1e-15, "{polygons}");
                // the tips lie at the lobes' heights
                assert!((up[2][1] - fin.upper_lobe_m).abs() < 1e-15);
                assert!((down[2][1] + fin.lower_lobe_m).abs() < 1e-15);
            }
        }
    }

    #[test]
    fn bad_planforms_are_refused_by_key() {
        let good = FinPlanform::preset(2.0, 0.0, 0.006).unwrap();
        let name = |e: SimError| match e {
            SimError::InvalidParameter { name, .. } => name,
            other => panic!("unexpected {other}"),
        };
        let name = |e: SimError| -> String { name(e) };
        let mut bad = good;
        bad.lower_lobe_m = 0.0;
        assert_eq!(
            name(bad.validate().unwrap_err()),
            "body.fin_planform.lower_lobe_m"
        );
        let mut bad = good;
        bad.sweep_deg = 80.0;
        assert_eq!(
            name(bad.validate().unwrap_err()),
            "body.fin_planform.sweep_deg"
        );
        let mut bad = good;
        bad.upper_tip_chord_m = f64::NAN;
        assert_eq!(
            name(bad.validate().unwrap_err()),
            "body.fin_planform.upper_tip_chord_m"
        );
        assert_eq!(
            name(FinPlanform::preset(2.0, 1.0, 0.006).unwrap_err()),
            "body.fin_planform.asymmetry"
        );
        assert_eq!(
            name(FinPlanform::preset(0.0, 0.0, 0.006).unwrap_err()),
            "body.fin_planform.aspect_ratio"
        );
    }

    #[test]
    fn the_vertical_extent_integrates_to_the_planforms_area() {
        for ar in PRESET_ASPECT_RATIOS {
            for eps in PRESET_ASYMMETRIES {
                let f = FinPlanform::preset(ar, eps, 0.006).expect("a preset");
                let n = 20_000;
                let dx = f.length_m() / n as f64;
                let area: f64 = (0..n)
                    .flat_map(|k| f.extent_at((k as f64 + 0.5) * dx))
                    .map(|[lo, hi]| (hi - lo) * dx)
                    .sum();
                // the midpoint rule on a piecewise-linear extent: O(dx^2) per kink
                assert!(
                    (area - f.area_m2()).abs() < 1e-6 * f.area_m2(),
                    "AR {ar} eps {eps}"
                );
                // the lobes reach their lengths above and below the axis
                let top = (0..n)
                    .flat_map(|k| f.extent_at((k as f64 + 0.5) * dx))
                    .map(|e| e[1])
                    .fold(f64::NEG_INFINITY, f64::max);
                assert!((top - f.upper_lobe_m).abs() < 1e-3 * f.upper_lobe_m);
            }
        }
        let f = FinPlanform::preset(2.0, 0.0, 0.006).expect("a preset");
        assert!(f.extent_at(-1e-3).is_empty());
        assert!(f.extent_at(f.length_m() + 1e-3).is_empty());
        // on the root chord both lobes meet the axis: one sheet
        assert_eq!(f.extent_at(0.5 * f.root_chord_m).len(), 1);
    }

    #[test]
    fn every_preset_fits_the_default_fishs_fin() {
        // the fish's fin is 0.10 m long behind the tail cuff (`FishBodyParams::fin_length_m`)
        for ar in PRESET_ASPECT_RATIOS {
            for eps in PRESET_ASYMMETRIES {
                let f = FinPlanform::preset(ar, eps, DEFAULT_FIN_AREA_M2).expect("a preset");
                assert!(
                    f.length_m() <= 0.10,
                    "AR {ar} eps {eps}: {} m",
                    f.length_m()
                );
            }
        }
        // AR 1 would not: its root chord alone is 2 A / (1.3 sqrt(A))
        let one = FinPlanform::preset(1.0, 0.0, DEFAULT_FIN_AREA_M2).expect("a preset");
        assert!(one.length_m() > 0.10);
    }

    #[test]
    fn a_scenario_writes_a_planform_as_a_preset_or_its_six_lengths() {
        let preset: FinPlanform =
            toml::from_str("aspect_ratio = 2.0\nasymmetry = -0.25\n").expect("a preset");
        assert_eq!(
            preset,
            FinPlanform::preset(2.0, -0.25, DEFAULT_FIN_AREA_M2).unwrap()
        );
        let sized: FinPlanform =
            toml::from_str("aspect_ratio = 2.0\nasymmetry = 0.0\narea_m2 = 0.004\n").unwrap();
        assert!((sized.area_m2() - 0.004).abs() < 1e-15);
        // what is written back reads back the same
        let text = toml::to_string(&preset).expect("serialises");
        let back: FinPlanform = toml::from_str(&text).expect("reads back");
        assert_eq!(back, preset);
        let refused = |text: &str| toml::from_str::<FinPlanform>(text).unwrap_err().to_string();
        assert!(refused("aspect_ratio = 2.0\n").contains("asymmetry"));
        assert!(
            refused("aspect_ratio = 2.0\nasymmetry = 0.0\nsweep_deg = 10.0\n")
                .contains("sweep_deg")
        );
        assert!(refused("root_chord_m = 0.05\n").contains("upper_lobe_m"));
        assert!(
            refused("aspect_ratio = 2.0\nasymmetry = 1.5\n")
                .contains("body.fin_planform.asymmetry")
        );
        assert!(refused("span_m = 0.1\n").contains("span_m"));
    }
}
