//! The flow model interface: the body's kinematics in, loads out, in the seam's vocabulary
//! (`flowtank-seam`: [`BodyView`], [`Loads`], [`FieldFrame`]; its frame: x downstream, y
//! lateral, z up). The body is a chain of midline nodes.

pub use flowtank_seam::{
    BodyView, ElementFrame, ElementSection, FieldChannel, FieldFrame, FieldGrid, Loads, Vec3,
};

/// Why a flow model could not produce loads.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FlowError {
    /// A parameter outside its range; `name` is the scenario key.
    #[error("flow parameter `{name}` = {value} is out of range: it must be {expected}")]
    InvalidParameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// The body view is inconsistent (lengths differ, fewer than two nodes).
    #[error("body view: {0}")]
    BadBody(String),
    /// The model produced a non-finite load at `time_s`.
    #[error("the flow model diverged at t = {time_s} s: {cause}")]
    Diverged { time_s: f64, cause: String },
    /// The model could not be set up (a lattice over the memory limit, units that fail their
    /// checks).
    #[error("the flow model could not be set up: {0}")]
    Setup(String),
    /// The model's free stream is fixed for its whole run ([`FlowModel::set_free_stream_m_s`]).
    #[error("the {model} flow model cannot change its speed during a run: {why}")]
    FixedSpeed {
        model: &'static str,
        why: &'static str,
    },
}

/// A flow model: body midline in, loads (force per node, couple per element) out.
pub trait FlowModel {
    /// Short name for reports ("rom", "lbm").
    fn name(&self) -> &'static str;
    /// Free-stream speed U [m/s].
    fn free_stream_m_s(&self) -> f64;
    /// Writes the hydrodynamic loads (world components) into `loads`: the force on each node
    /// [N] and the couple on each element [N m] (zero for a model that gives forces only);
    /// `loads` has one force per node and one couple per element. Called once per flow step,
    /// with time increasing.
    ///
    /// # Errors
    /// A body view that does not fit `loads`, a diverging model, a device error.
    fn compute_loads(&mut self, body: &BodyView<'_>, loads: &mut Loads) -> Result<(), FlowError>;
    /// Forgets the history (start of a new trial).
    fn reset(&mut self);
    /// Changes the free-stream speed U [m/s] between two flow steps and keeps every other
    /// state, so that a continuation in U starts each speed from the previous one's flow.
    /// The default refuses: a model whose set-up depends on one speed must not pretend.
    ///
    /// # Errors
    /// [`FlowError::FixedSpeed`] (the default); a speed the model cannot take.
    fn set_free_stream_m_s(&mut self, u_m_s: f64) -> Result<(), FlowError> {
        let _ = u_m_s;
        Err(FlowError::FixedSpeed {
            model: self.name(),
            why: "its state is set up for the speed it was built with",
        })
    }
    /// The resolved flow field now (velocity, vorticity, pressure in physical units, as named
    /// channels), for models that have one (the lattice-Boltzmann tank); `None` for the others.
    ///
    /// # Errors
    /// The model could not produce it (a device error).
    fn flow_field(&mut self) -> Result<Option<FieldFrame>, FlowError> {
        Ok(None)
    }
}

pub(crate) fn check_body(body: &BodyView<'_>, loads: &Loads) -> Result<(), FlowError> {
    let n = body.positions_m.len();
    if n < 2 {
        return Err(FlowError::BadBody(format!(
            "{n} nodes; at least 2 are needed"
        )));
    }
    if body.velocities_m_s.len() != n
        || body.heights_m.len() != n
        || loads.force_n.len() != n
        || loads.couple_n_m.len() != n - 1
    {
        return Err(FlowError::BadBody(format!(
            "{n} positions, {} velocities, {} heights, {} force slots, {} couple slots: they \
             must agree (one couple per element)",
            body.velocities_m_s.len(),
            body.heights_m.len(),
            loads.force_n.len(),
            loads.couple_n_m.len()
        )));
    }
    Ok(())
}

/// No fluid loads: the body in air (gravity and buoyancy are the body's own).
#[derive(Debug, Clone, Copy, Default)]
pub struct NoFlow;

impl FlowModel for NoFlow {
    fn name(&self) -> &'static str {
        "none"
    }

    fn free_stream_m_s(&self) -> f64 {
        0.0
    }

    fn compute_loads(&mut self, body: &BodyView<'_>, loads: &mut Loads) -> Result<(), FlowError> {
        check_body(body, loads)?;
        loads.clear();
        Ok(())
    }

    fn reset(&mut self) {}

    /// Only U = 0: there is no fluid to move.
    fn set_free_stream_m_s(&mut self, u_m_s: f64) -> Result<(), FlowError> {
        if u_m_s == 0.0 {
            Ok(())
        } else {
            Err(FlowError::InvalidParameter {
                name: "flow.speed",
                value: u_m_s,
                expected: "0 m/s (flow.model = \"none\" has no fluid)",
            })
        }
    }
}
