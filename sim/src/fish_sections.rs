//! The fish's cross-sections as a flow model that resolves the body's surface sees them (the
//! 3D tank, issue 20), one [`ElementSection`] per rod element at its midpoint's rest arc
//! length:
//!
//! - front cuff: an elliptic hull of the cuff's lateral thickness and the foil's width (the
//!   block that clamps the foil to the mast);
//! - active section: the backbone foil as a sheet of the foil's width (the body's height) and
//!   the two chambers as one elliptic hull around it, `foil / 2 + chamber depth` wide and the
//!   chamber's height tall; the sheet's parts inside the hull are the hull's;
//! - tail cuff: a hull of its lateral thickness and the foil's width;
//! - caudal fin: the planform's vertical extent at the element's station
//!   ([`FinPlanform::extent_at`]), or a sheet of `fin_height_m` centred on the axis.
//!
//! The cuffs' blocks and the chambers' cross-section are drawn as ellipses (the surface's
//! markers need a smooth closed curve; a rectangle of the same width and height has 27 % more
//! area and a few percent more lateral added mass). The chambers' bulge under pressure does not
//! change the hull yet.

use flowtank_seam::ElementSection;

use crate::SimError;
use crate::fin_planform::FinPlanform;
use crate::fish::{ACTIVE, FIN, FRONT_CUFF, FishBody, FishBodyParams, TAIL_CUFF};

/// The water the caudal fin entrains, per unit length: what the body carries as inertia for the
/// explicit coupling's stabilisation and the flow model subtracts again (docs/ibm3d.md §5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FinEntrainedWater {
    /// The strip height whose flat-plate added mass `rho pi h^2 / 4` the fin carries [m].
    pub strip_height_m: f64,
    /// Its added moment of inertia in roll, about the body's axis [kg m].
    pub roll_inertia_kg_m: f64,
    /// The moment of inertia in pitch of the water its sheets entrain
    /// ([`FishBodyParams::hydrodynamic_pitch_entrainment_m`]) [kg m].
    pub pitch_inertia_kg_m: f64,
}

impl FishBodyParams {
    /// The fin's entrained water: for a rectangular fin of height `h` centred on the axis the
    /// flat plate's `rho pi h^2 / 4` and `rho pi h^4 / 128` (Newman 1977, Table 4.2); with a
    /// planform the largest over its stations of the sheets' sums, each sheet of half-height
    /// `a` centred at `c` off the axis contributing `rho pi a^2` and `rho pi (a^4 / 8 + a^2
    /// c^2)` (the plate's roll about its own centre plus its heave at the lever `c`). The
    /// largest station is the stable side of the explicit coupling, `|I_true - I_a| < I_body +
    /// I_a` holds wherever `I_a >= I_true / 2`; a lobe off the axis has many times the roll
    /// inertia of the symmetric fin (the coupling diverged within 11 ms without it).
    #[must_use]
    pub fn fin_entrained_water(&self) -> FinEntrainedWater {
        let rho = self.water_density_kg_m3;
        let pi = std::f64::consts::PI;
        let e = self.hydrodynamic_pitch_entrainment_m;
        match &self.fin_planform {
            None => FinEntrainedWater {
                strip_height_m: self.fin_height_m,
                roll_inertia_kg_m: rho * pi * self.fin_height_m.powi(4) / 128.0,
                pitch_inertia_kg_m: rho * e * self.fin_height_m.powi(3) / 12.0,
            },
            Some(f) => {
                let n = 400;
                let (mut a2, mut roll, mut pitch) = (0.0_f64, 0.0_f64, 0.0_f64);
                for k in 0..n {
                    let x = (k as f64 + 0.5) / n as f64 * f.length_m();
                    let sheets = f.extent_at(x);
                    pitch = pitch.max(
                        sheets
                            .iter()
                            .map(|[lo, hi]| (hi.powi(3) - lo.powi(3)) / 3.0)
                            .sum::<f64>()
                            * rho
                            * e,
                    );
                    let halves = sheets
                        .iter()
                        .map(|[lo, hi]| (0.5 * (hi - lo), 0.5 * (hi + lo)));
                    a2 = a2.max(halves.clone().map(|(a, _)| a * a).sum());
                    roll = roll.max(
                        halves
                            .map(|(a, c)| a.powi(4) / 8.0 + a * a * c * c)
                            .sum::<f64>()
                            * rho
                            * pi,
                    );
                }
                FinEntrainedWater {
                    strip_height_m: 2.0 * a2.sqrt(),
                    roll_inertia_kg_m: roll,
                    pitch_inertia_kg_m: pitch,
                }
            }
        }
    }
}

impl FishBody {
    /// The added moments of inertia each element carries per unit length about its directors
    /// `[d1 (pitch), d2 (yaw), d3 (roll)]` [kg m] (zero without `hydrodynamic_added_mass`):
    /// what a flow model that resolves the body's rotations must give back as `I_a alpha` to
    /// cancel them (the 3D tank).
    #[must_use]
    pub fn rotary_added_inertia_kg_m(&self) -> Vec<[f64; 3]> {
        let p = self.params();
        let rod = self.rod();
        let n = rod.element_count();
        if !p.hydrodynamic_added_mass {
            return vec![[0.0; 3]; n];
        }
        let body = p
            .entrained_water_section(p.foil_width_m())
            .mass_moment_per_length_kg_m;
        let fin = p.fin_entrained_water();
        let fin = [fin.pitch_inertia_kg_m, 0.0, fin.roll_inertia_kg_m];
        let fin_start = rod.segment_span_m(FIN).map_or(f64::INFINITY, |(s0, _)| s0);
        let dl = rod.element_length_m();
        (0..n)
            .map(|k| {
                if (k as f64 + 0.5) * dl >= fin_start {
                    fin
                } else {
                    body
                }
            })
            .collect()
    }

    /// The sections of every element, head first.
    ///
    /// # Errors
    /// [`SimError::InvalidParameter`] naming `body.fin_planform` for a planform longer than
    /// `body.fin_length_m` (its lobes would reach behind the rod's tip) or invalid.
    pub fn element_sections(&self) -> Result<Vec<ElementSection>, SimError> {
        let p = self.params();
        let rod = self.rod();
        let planform: Option<&FinPlanform> = p.fin_planform.as_ref();
        if let Some(f) = planform {
            f.validate()?;
            if f.length_m() > p.fin_length_m * (1.0 + 1e-9) {
                return Err(SimError::invalid(
                    "body.fin_planform",
                    f.length_m(),
                    "a planform no longer than body.fin_length_m along the body (set \
                     fin_length_m to the planform's length: its lobes' aftmost point)",
                ));
            }
        }
        let width = p.foil_width_m();
        let span = |name: &str| rod.segment_span_m(name).unwrap_or((f64::NAN, f64::NAN));
        let (active, tail, fin) = (span(ACTIVE), span(TAIL_CUFF), span(FIN));
        let front = span(FRONT_CUFF);
        let dl = rod.element_length_m();
        let sections = (0..rod.element_count())
            .map(|k| {
                let s = (k as f64 + 0.5) * dl;
                let inside = |(a, b): (f64, f64)| s >= a && s < b;
                if inside(front) {
                    ElementSection {
                        sheets: Vec::new(),
                        hull: Some([0.5 * p.front_cuff_thickness_m, 0.5 * width]),
                    }
                } else if inside(active) {
                    ElementSection {
                        sheets: vec![[-0.5 * width, 0.5 * width]],
                        hull: Some([
                            0.5 * p.foil_thickness_m + p.chamber_depth_m,
                            0.5 * p.chamber_height_m,
                        ]),
                    }
                } else if inside(tail) {
                    ElementSection {
                        sheets: Vec::new(),
                        hull: Some([0.5 * p.tail_cuff_thickness_m, 0.5 * width]),
                    }
                } else {
                    let sheets = match planform {
                        Some(f) => f.extent_at(s - fin.0),
                        None => vec![[-0.5 * p.fin_height_m, 0.5 * p.fin_height_m]],
                    };
                    ElementSection { sheets, hull: None }
                }
            })
            .collect();
        Ok(sections)
    }
}

#[cfg(test)]
mod tests {
    use crate::fin_planform::FinPlanform;
    use crate::fish::{FishBody, FishBodyParams};

    #[test]
    fn each_part_of_the_body_has_its_section() {
        let p = FishBodyParams::default();
        let body = FishBody::new(p.clone()).unwrap();
        let sections = body.element_sections().unwrap();
        assert_eq!(sections.len(), 50);
        let w = p.foil_width_m();
        // element 0 (s = 2.3 mm) in the front cuff, 20 in the chambers, 49 in the fin
        assert_eq!(sections[0].hull, Some([0.006, 0.5 * w]));
        assert!(sections[0].sheets.is_empty());
        assert_eq!(sections[20].sheets, vec![[-0.5 * w, 0.5 * w]]);
        assert_eq!(sections[20].hull, Some([0.00026 + 0.006, 0.01]));
        assert_eq!(sections[49].sheets, vec![[-0.03, 0.03]]);
        assert_eq!(sections[49].hull, None);
    }

    #[test]
    fn a_planform_gives_the_fins_elements_its_lobes() {
        // a hypocercal preset (AR 2, eps = -0.5): the lower lobe three times the upper
        let fin = FinPlanform::preset(2.0, -0.5, 0.006).unwrap();
        let p = FishBodyParams {
            fin_length_m: fin.length_m(),
            fin_planform: Some(fin),
            ..FishBodyParams::default()
        };
        let body = FishBody::new(p.clone()).unwrap();
        let sections = body.element_sections().unwrap();
        let fin_elements: Vec<_> = sections.iter().filter(|s| s.hull.is_none()).collect();
        assert!(!fin_elements.is_empty());
        // every fin sheet lies within the lobes' reach
        for s in &fin_elements {
            for &[lo, hi] in &s.sheets {
                assert!(lo >= -fin.lower_lobe_m - 1e-12 && hi <= fin.upper_lobe_m + 1e-12);
            }
        }
        // the planform's area is the sum of the sheets' heights times the element length, to
        // the midpoint rule's error on a piecewise-linear extent: below one element's strip of
        // the full span (the ends' partial elements, the kinks at the lobes' corners)
        let dl = body.rod().element_length_m();
        let area: f64 = fin_elements
            .iter()
            .flat_map(|s| &s.sheets)
            .map(|[lo, hi]| (hi - lo) * dl)
            .sum();
        assert!(
            (area - fin.area_m2()).abs() < dl * fin.span_m(),
            "{area} vs {}",
            fin.area_m2()
        );
        // a planform longer than the fin is refused by name
        let long = FishBodyParams {
            fin_length_m: 0.5 * fin.length_m(),
            fin_planform: Some(fin),
            ..FishBodyParams::default()
        };
        let err = FishBody::new(long).unwrap().element_sections().unwrap_err();
        assert!(err.to_string().contains("body.fin_planform"), "{err}");
    }
}
