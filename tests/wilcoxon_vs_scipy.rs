//! The Wilcoxon signed-rank test against scipy.stats.wilcoxon (scipy 1.17.1, defaults) on
//! vectors written here. Each case exercises one of scipy's "auto" branches.

use flowtank::analysis::wilcoxon::{WilcoxonMethod, wilcoxon_signed_rank};

struct Reference {
    name: &'static str,
    x: &'static [f64],
    y: &'static [f64],
    statistic: f64,
    p_value: f64,
    method: WilcoxonMethod,
}

const CASES: &[Reference] = &[
    Reference {
        name: "n = 25, no ties: exact",
        x: &[
            0.03001, 0.03179, 0.02836, 0.02466, 0.02727, 0.02405, 0.03036, 0.03804, 0.02705,
            0.02628, 0.03294, 0.03214, 0.03063, 0.02442, 0.02982, 0.03417, 0.02193, 0.02725,
            0.01859, 0.02226, 0.01895, 0.02859, 0.0224, 0.03163, 0.03094,
        ],
        y: &[
            0.01913, 0.03489, 0.01959, 0.01295, 0.01459, 0.02123, 0.02123, 0.03191, 0.0199,
            0.00791, 0.02579, 0.02034, 0.01332, 0.01592, 0.01849, 0.02151, 0.00955, 0.0226,
            0.00613, 0.00211, 0.01623, 0.01143, 0.00968, 0.02348, 0.00694,
        ],
        statistic: 3.0,
        p_value: 2.980232238769531e-07,
        method: WilcoxonMethod::Exact,
    },
    Reference {
        name: "n = 10, a tie and a zero: permutation",
        x: &[
            0.021, 0.025, 0.03, 0.025, 0.04, 0.033, 0.021, 0.027, 0.035, 0.029,
        ],
        y: &[
            0.015, 0.02, 0.031, 0.02, 0.03, 0.03, 0.016, 0.027, 0.036, 0.024,
        ],
        statistic: 3.0,
        p_value: 0.01953125,
        method: WilcoxonMethod::Permutation,
    },
    Reference {
        name: "n = 25, ties: normal approximation with tie correction",
        x: &[
            0.038, 0.018, 0.031, 0.036, 0.028, 0.037, 0.029, 0.037, 0.044, 0.023, 0.032, 0.025,
            0.031, 0.018, 0.024, 0.028, 0.039, 0.041, 0.017, 0.022, 0.036, 0.01, 0.025, 0.029,
            0.043,
        ],
        y: &[
            0.026, 0.016, 0.03, 0.034, 0.008, 0.036, 0.027, 0.028, 0.04, 0.02, 0.038, 0.02, 0.03,
            0.001, 0.012, 0.023, 0.027, 0.039, 0.001, 0.017, 0.025, 0.018, 0.017, 0.041, 0.058,
        ],
        statistic: 68.5,
        p_value: 0.01137109931847603,
        method: WilcoxonMethod::NormalApproximation,
    },
    Reference {
        name: "n = 60: normal approximation",
        x: &[
            -0.304477, -0.899928, 0.164053, 2.244757, -0.831723, -0.623944, 0.205404, 0.493013,
            -0.176406, -0.20593, 0.702463, 0.519908, -1.033676, -0.079181, 0.035287, -1.054485,
            0.259839, -0.857956, 0.972067, 0.192746, 0.089306, -0.591028, -0.11861, -1.997746,
            -1.131407, 0.36284, -2.128567, 0.846609, -1.746096, 0.756739, -0.845497, 0.778991,
            0.130951, -1.536835, 1.249149, 1.441707, -0.065805, -0.273916, -0.159867, -0.975152,
            1.098587, -0.542892, -0.05119, -0.793296, -0.626073, -1.277725, 1.257069, -0.154088,
            0.965922, 0.013325, -0.694404, -0.326685, -0.560231, 0.007959, -0.375267, -0.299922,
            -1.378575, -0.806846, 1.654058, -0.671233,
        ],
        y: &[
            0.549617, -1.437254, -1.443219, 3.498781, -0.823201, -0.191891, 1.766423, -0.441913,
            -0.352962, -0.477372, 1.254774, -0.134877, -0.694378, -0.136278, 0.943548, -0.038382,
            -1.275693, -0.550852, 0.480386, 0.026536, 0.330452, -0.283067, -0.948692, -1.895879,
            -1.179964, 0.140618, -3.505075, -0.033902, -2.328697, 1.12031, 0.336472, -0.370539,
            -1.035496, -1.596127, 0.507265, 0.460264, -1.096989, -1.3953, 0.095751, -2.690125,
            2.14518, -1.604615, -0.745122, -1.866916, -2.705081, -2.962171, 2.202246, 1.334584,
            -0.050967, 0.828337, -0.881998, -1.366413, 0.883566, 1.91794, -0.834566, -0.544308,
            -1.332772, -1.045381, 2.314573, 0.642261,
        ],
        statistic: 754.0,
        p_value: 0.2359312319354191,
        method: WilcoxonMethod::NormalApproximation,
    },
    Reference {
        name: "n = 12, no ties: exact",
        x: &[
            0.029167, 0.025141, 0.021783, 0.032528, 0.029693, 0.032033, 0.025054, 0.02671,
            0.025005, 0.025567, 0.030977, 0.026085,
        ],
        y: &[
            0.030591, 0.0265, 0.029884, 0.026957, 0.033245, 0.031675, 0.024998, 0.020911, 0.023164,
            0.02854, 0.030647, 0.026409,
        ],
        statistic: 36.0,
        p_value: 0.85009765625,
        method: WilcoxonMethod::Exact,
    },
];

#[test]
fn wilcoxon_equals_scipy_on_every_branch() {
    for c in CASES {
        let r = match wilcoxon_signed_rank(c.x, c.y) {
            Ok(r) => r,
            Err(e) => panic!("{}: {e}", c.name),
        };
        assert_eq!(r.method, c.method, "{}", c.name);
        assert!(
            (r.statistic - c.statistic).abs() < 1e-12,
            "{}: statistic {} vs {}",
            c.name,
            r.statistic,
            c.statistic
        );
        assert!(
            (r.p_value - c.p_value).abs() <= 1e-12 * c.p_value.max(1e-300) + 1e-15,
            "{}: p {} vs scipy {}",
            c.name,
            r.p_value,
            c.p_value
        );
    }
}

#[test]
fn all_25_pairs_favouring_one_controller_give_the_smallest_exact_p() {
    // Every per-trial RMSE of PID above PID-LRLES: W- = 0, p = 2 / 2^25.
    let pid: Vec<f64> = (0..25).map(|k| 0.03 + 0.0001 * k as f64).collect();
    let lrles: Vec<f64> = (0..25).map(|k| 0.015 + 0.00007 * k as f64).collect();
    let r = wilcoxon_signed_rank(&pid, &lrles).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        r.statistic == 0.0 && r.statistic.is_sign_positive(),
        "{}",
        r.statistic
    );
    assert!((r.p_value - 2.0 / 2f64.powi(25)).abs() < 1e-22);
}
