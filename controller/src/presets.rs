//! Named controller presets: the paper's gains (Table 2) and learning designs that do learn.
//!
//! The LRLES period T is the reference period; presets carry the paper's T = 30 s and a
//! scenario with another reference period replaces it.

use crate::lrles::LrlesParams;
use crate::pid::{EFormGains, FFormGains};
use alloc::vec;

/// The gains of a preset.
#[derive(Debug, Clone, PartialEq)]
pub enum PresetGains {
    /// PID baseline in e-form (eq. 4).
    Pid(EFormGains),
    /// PID-LRLES: F-form PID (eq. 3) plus the learning filter (eq. 8).
    PidLrles {
        feedback: FFormGains,
        learning: LrlesParams,
    },
}

/// A named preset.
#[derive(Debug, Clone, PartialEq)]
pub struct Preset {
    pub name: &'static str,
    pub description: &'static str,
    pub gains: PresetGains,
}

/// Names accepted by [`preset`].
pub const PRESET_NAMES: [&str; 4] = [
    "paper-pid",
    "paper-pid-lrles",
    "lrles-p3-m15",
    "lrles-p1-m7",
];

/// Looks up a preset by name.
pub fn preset(name: &str) -> Option<Preset> {
    let paper_feedback = FFormGains {
        kp: 0.01,
        ki: 0.3,
        gamma: 4.0,
    };
    let paper = LrlesParams::paper(30.0);
    Some(match name {
        "paper-pid" => Preset {
            name: "paper-pid",
            description: "PID baseline of Table 2: Kp = 3, Ki = 0.28, Kd = 0.15",
            gains: PresetGains::Pid(EFormGains {
                kp: 3.0,
                ki: 0.28,
                kd: 0.15,
            }),
        },
        "paper-pid-lrles" => Preset {
            name: "paper-pid-lrles",
            description: "PID-LRLES of Table 2: kp = 0.01, ki = 0.3, gamma = 4, mu = 0.495, alpha = 0, beta = 0.99, p = 3, m = 7, alpha_i = (0.3, 0.2, 0.5)",
            gains: PresetGains::PidLrles {
                feedback: paper_feedback,
                learning: paper,
            },
        },
        "lrles-p3-m15" => Preset {
            name: "lrles-p3-m15",
            description: "Table 2 with m = 15 (45 states): the Pade approximants then hold the 3T delay at w0, restoring the learning gain mu b/(1-beta) at the fundamental",
            gains: PresetGains::PidLrles {
                feedback: paper_feedback,
                learning: LrlesParams {
                    pade_order: 15,
                    ..paper
                },
            },
        },
        "lrles-p1-m7" => Preset {
            name: "lrles-p1-m7",
            description: "Table 2 with one remembered period (p = 1, alpha_1 = 1, 7 states): learns the fundamental with the paper's Pade order",
            gains: PresetGains::PidLrles {
                feedback: paper_feedback,
                learning: LrlesParams {
                    memory_cycles: 1,
                    cycle_weights: vec![1.0],
                    ..paper
                },
            },
        },
        _ => return None,
    })
}
