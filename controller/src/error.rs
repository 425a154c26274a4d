//! One error type for everything a controller design can reject.
//!
//! Every variant names the parameter (in the paper's notation and the scenario key) or the
//! physical cause, so that the CLI can turn it into a message a researcher can act on.

/// Why a controller, reference, rhythm or learning filter was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControllerError {
    /// A scalar parameter outside its admissible range.
    #[error("parameter `{name}` = {value} is out of range: it must be {expected}")]
    OutOfRange {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// The number of cycle weights alpha_i differs from the memory length p.
    #[error(
        "`cycle_weights` (alpha_i) has {got} entries but `memory_cycles` (p) is {expected}: give one weight per remembered cycle"
    )]
    WeightCount { expected: usize, got: usize },
    /// A cycle weight alpha_i that is not strictly positive.
    #[error(
        "`cycle_weights[{index}]` (alpha_{number}) = {value}: every weight must be > 0 (eq. 7)"
    )]
    NonPositiveWeight {
        index: usize,
        number: usize,
        value: f64,
    },
    /// The cycle weights do not sum to one.
    #[error(
        "`cycle_weights` (alpha_i) sum to {sum}, not 1 (eq. 7): the learning filter would not reproduce a T-periodic signal"
    )]
    WeightSum { sum: f64 },
    /// alpha = 0 with an even Padé order: Padé(inf) = +1, so LC has a huge direct feed-through.
    #[error(
        "`pade_order` (m) = {m} is even while `filter_alpha_s` (alpha) = 0: then Pade(inf) = +1 and LC has the direct feed-through -mu b/(1-beta) = {feedthrough:.1} on F, which destabilises the loop; use an odd m or alpha > 0"
    )]
    EvenPadeOrderWithoutFilter { m: usize, feedthrough: f64 },
    /// q_pi has a root in the closed right half-plane: LC(s) would be unstable.
    #[error(
        "q_pi(s) = (alpha s + 1) d_p(s) - beta n_p(s) has a root with real part {max_real_root:e} >= 0 (eq. 8): the learning filter LC(s) is unstable (beta = 1 puts a root at s = 0); choose `filter_beta` (beta) below 1"
    )]
    UnstableLearningFilter { max_real_root: f64 },
    /// The root finder did not resolve the poles of LC(s) to working accuracy.
    #[error(
        "could not resolve the {degree} poles of LC(s) to working accuracy ({detail}); lower `pade_order` (m) or `memory_cycles` (p)"
    )]
    RootsUnresolved { degree: usize, detail: &'static str },
    /// The discretised learning filter has a pole on or outside the unit circle.
    #[error(
        "the discretised learning filter has pole radius {radius} >= 1 at dt = {dt_s} s: it would diverge"
    )]
    DiscreteUnstable { radius: f64, dt_s: f64 },
    /// The PID gains in (Kp, Ki, Kd) form have no real F-form (eq. 5 inverted).
    #[error(
        "PID gains Kp = {kp}, Ki = {ki}, Kd = {kd} have no real F-form (kp, ki, gamma): Kp^2 < 4 Ki Kd (eq. 5 inverted)"
    )]
    NoRealFForm { kp: f64, ki: f64, kd: f64 },
}

/// Checks `lo < value < hi` style ranges with a message naming the parameter.
pub(crate) fn check_range(
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), ControllerError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ControllerError::OutOfRange {
            name,
            value,
            expected,
        })
    }
}
