//! Wall and CPU time per part of a coupled step, and the host-device transfers of the GPU
//! path: what `flowtank bench fsi --profile` reports.
//!
//! Off unless [`enable`] is called, and then a [`span`] costs one relaxed atomic load. On, a
//! span reads the wall clock and the CPU clock the caller handed to [`enable`] (the process's
//! CPU time, all threads) at its start and its end: a part's CPU time over its wall time is
//! how many cores were busy while it ran, about 1 for a serial part and up to the thread count
//! for a parallel one. Spans are opened only on the thread that drives the step (never inside
//! a parallel loop) and never nest, so the parts are disjoint and their sum is the step's
//! timed share; what no span covers is reported as the rest.
//!
//! Process-wide counters in atomics rather than a tracing subscriber: the parts are a fixed
//! list, one coupled trial is profiled at a time, and the cost when off must be nil in the
//! solvers' inner loops. The solvers only count; the command that enabled the profile reads
//! and prints it.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::{Duration, Instant};

/// One timed part of a coupled step (in step order).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    /// The reduced pneumatics steps between body steps.
    Pneumatics,
    /// Where the rod's polyline puts the markers, and their delta-kernel stencils.
    MarkerPlacement,
    /// The lattice's velocity and density under the markers' kernels (a download on the GPU).
    Interpolation,
    /// The multi-direct forcing iterations on the markers.
    Forcing,
    /// The spread forces handed to the lattice as local forces (an upload on the GPU).
    Spreading,
    /// The stream-collide sweep with what it does to each row while the row is in cache:
    /// the cells with a local force collided under their total force, the boundary cells
    /// through their rules, the absorbing layers' relaxation, the solid reset (on the GPU:
    /// submitting a batch of recorded steps).
    StreamCollide,
    /// The inflow (turbulence) of every row evaluated for the step.
    InflowRefresh,
    /// After the sweep, on one thread: the obstacle forces by momentum exchange and the
    /// convective outlet's memory.
    BoundaryForces,
    /// The markers' forces mapped to the rod's nodes, the momentum balance.
    LoadsToNodes,
    /// The lattice's finiteness check every `check_every_steps`.
    FiniteCheck,
    /// The rod's time step under the loads.
    RodStep,
    /// The controller and the sensors of a control tick.
    Controller,
    /// The observers: recording, progress, the flow field handed to them.
    Observers,
}

impl Part {
    /// Every part, in step order.
    pub const ALL: [Self; 13] = [
        Self::Pneumatics,
        Self::MarkerPlacement,
        Self::Interpolation,
        Self::Forcing,
        Self::Spreading,
        Self::StreamCollide,
        Self::InflowRefresh,
        Self::BoundaryForces,
        Self::LoadsToNodes,
        Self::FiniteCheck,
        Self::RodStep,
        Self::Controller,
        Self::Observers,
    ];

    /// A short name for tables and JSON.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::Pneumatics => "pneumatics",
            Self::MarkerPlacement => "ib_marker_placement",
            Self::Interpolation => "ib_interpolation",
            Self::Forcing => "ib_forcing",
            Self::Spreading => "ib_spreading",
            Self::StreamCollide => "lattice_stream_collide",
            Self::InflowRefresh => "lattice_inflow",
            Self::BoundaryForces => "lattice_boundary_forces",
            Self::LoadsToNodes => "ib_loads_to_nodes",
            Self::FiniteCheck => "lattice_finite_check",
            Self::RodStep => "rod_step",
            Self::Controller => "controller",
            Self::Observers => "observers",
        }
    }

    const fn index(self) -> usize {
        self as usize
    }
}

/// A direction of host-device traffic.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transfer {
    /// A buffer write from the host (queued with the next submission).
    HostToDevice,
    /// A read-back the host waits for (a round trip).
    DeviceToHost,
}

const PARTS: usize = Part::ALL.len();

static ENABLED: AtomicBool = AtomicBool::new(false);
static WALL_NS: [AtomicU64; PARTS] = [const { AtomicU64::new(0) }; PARTS];
static CPU_NS: [AtomicU64; PARTS] = [const { AtomicU64::new(0) }; PARTS];
static CALLS: [AtomicU64; PARTS] = [const { AtomicU64::new(0) }; PARTS];
static TRANSFERS: [AtomicU64; 2] = [const { AtomicU64::new(0) }; 2];
static TRANSFER_BYTES: [AtomicU64; 2] = [const { AtomicU64::new(0) }; 2];
/// The process's CPU time (all threads), where the platform gives it.
pub type CpuClock = fn() -> Option<Duration>;

static CPU_CLOCK: Mutex<Option<CpuClock>> = Mutex::new(None);

/// Starts counting from zero; `cpu_clock` gives the process's CPU time (`None` where the
/// platform has none: the CPU columns then stay zero).
pub fn enable(cpu_clock: Option<CpuClock>) {
    reset();
    *CPU_CLOCK.lock().unwrap_or_else(PoisonError::into_inner) = cpu_clock;
    ENABLED.store(true, Ordering::Relaxed);
}

/// Stops counting (the totals stay readable).
pub fn disable() {
    ENABLED.store(false, Ordering::Relaxed);
}

fn reset() {
    for a in WALL_NS.iter().chain(&CPU_NS).chain(&CALLS) {
        a.store(0, Ordering::Relaxed);
    }
    for a in TRANSFERS.iter().chain(&TRANSFER_BYTES) {
        a.store(0, Ordering::Relaxed);
    }
}

fn cpu_now() -> Option<Duration> {
    let clock = *CPU_CLOCK.lock().unwrap_or_else(PoisonError::into_inner);
    clock.and_then(|c| c())
}

/// An open span: its part's time is counted when it is dropped.
#[must_use = "a span counts the time until it is dropped"]
pub struct Span(Option<(Part, Instant, Option<Duration>)>);

/// Opens a span of `part` (a no-op unless the profile is enabled).
pub fn span(part: Part) -> Span {
    if ENABLED.load(Ordering::Relaxed) {
        Span(Some((part, Instant::now(), cpu_now())))
    } else {
        Span(None)
    }
}

impl Drop for Span {
    fn drop(&mut self) {
        if let Some((part, start, cpu_start)) = self.0.take() {
            let wall = start.elapsed();
            let i = part.index();
            let ns = |d: Duration| u64::try_from(d.as_nanos()).unwrap_or(u64::MAX);
            WALL_NS[i].fetch_add(ns(wall), Ordering::Relaxed);
            if let (Some(a), Some(b)) = (cpu_start, cpu_now()) {
                CPU_NS[i].fetch_add(ns(b.saturating_sub(a)), Ordering::Relaxed);
            }
            CALLS[i].fetch_add(1, Ordering::Relaxed);
        }
    }
}

/// Counts one host-device transfer of `bytes` (a no-op unless enabled).
pub fn count_transfer(direction: Transfer, bytes: u64) {
    if ENABLED.load(Ordering::Relaxed) {
        let i = direction as usize;
        TRANSFERS[i].fetch_add(1, Ordering::Relaxed);
        TRANSFER_BYTES[i].fetch_add(bytes, Ordering::Relaxed);
    }
}

/// The totals of one part since [`enable`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PartTotal {
    pub part: Part,
    pub wall_s: f64,
    /// The process's CPU time while the part ran (all threads) [s].
    pub cpu_s: f64,
    pub calls: u64,
}

/// The totals since [`enable`].
#[derive(Debug, Clone, PartialEq)]
pub struct Totals {
    /// Every part, in step order (a part never entered has zero calls).
    pub parts: Vec<PartTotal>,
    /// Host-to-device transfers and their bytes.
    pub uploads: (u64, u64),
    /// Device-to-host read-backs and their bytes.
    pub downloads: (u64, u64),
}

/// Reads the totals (counting goes on if enabled).
#[must_use]
pub fn totals() -> Totals {
    let s = |a: &AtomicU64| a.load(Ordering::Relaxed) as f64 * 1e-9;
    Totals {
        parts: Part::ALL
            .iter()
            .map(|&part| {
                let i = part.index();
                PartTotal {
                    part,
                    wall_s: s(&WALL_NS[i]),
                    cpu_s: s(&CPU_NS[i]),
                    calls: CALLS[i].load(Ordering::Relaxed),
                }
            })
            .collect(),
        uploads: (
            TRANSFERS[0].load(Ordering::Relaxed),
            TRANSFER_BYTES[0].load(Ordering::Relaxed),
        ),
        downloads: (
            TRANSFERS[1].load(Ordering::Relaxed),
            TRANSFER_BYTES[1].load(Ordering::Relaxed),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // one test touches the process-wide counters, so the tests cannot race on them
    #[test]
    fn spans_count_only_while_enabled_and_parts_stay_apart() {
        {
            let _s = span(Part::BoundaryForces);
        }
        assert_eq!(totals().parts[Part::BoundaryForces.index()].calls, 0);
        enable(None);
        {
            let _s = span(Part::BoundaryForces);
            std::thread::sleep(Duration::from_millis(20));
        }
        {
            let _s = span(Part::RodStep);
        }
        count_transfer(Transfer::DeviceToHost, 64);
        count_transfer(Transfer::DeviceToHost, 36);
        let t = totals();
        disable();
        let reset = t.parts[Part::BoundaryForces.index()];
        assert_eq!(reset.calls, 1);
        assert!(reset.wall_s >= 0.020, "{reset:?}");
        assert_eq!(t.parts[Part::RodStep.index()].calls, 1);
        assert_eq!(t.parts[Part::Forcing.index()].calls, 0);
        assert_eq!(t.downloads, (2, 100));
        assert_eq!(t.uploads, (0, 0));
        {
            let _s = span(Part::BoundaryForces);
        }
        assert_eq!(totals().parts[Part::BoundaryForces.index()].calls, 1);
        for (k, p) in Part::ALL.iter().enumerate() {
            assert_eq!(p.index(), k, "ALL is in declaration order");
        }
    }
}
