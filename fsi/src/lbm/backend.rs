//! Which path runs a lattice-Boltzmann flow: `auto` (a hardware GPU adapter if wgpu finds one,
//! else the CPU), `cpu` (rayon), `gpu` (wgpu, any adapter, software ones included: that is how
//! CI tests the kernels on lavapipe). Chosen by `--backend` or `[flow.lbm] backend`; resolved
//! by `gpu::context::select_backend`.

use serde::{Deserialize, Serialize};

/// The requested backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BackendChoice {
    /// A hardware GPU when there is one, else the CPU path (saying why).
    #[default]
    Auto,
    /// The CPU path.
    Cpu,
    /// The GPU path; an error naming the missing driver when there is no adapter.
    Gpu,
}

impl BackendChoice {
    /// `"auto"`, `"cpu"`, `"gpu"`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Auto => "auto",
            Self::Cpu => "cpu",
            Self::Gpu => "gpu",
        }
    }
}

impl std::str::FromStr for BackendChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(Self::Auto),
            "cpu" => Ok(Self::Cpu),
            "gpu" => Ok(Self::Gpu),
            other => Err(format!(
                "unknown backend `{other}`: expected `auto`, `cpu` or `gpu`"
            )),
        }
    }
}
