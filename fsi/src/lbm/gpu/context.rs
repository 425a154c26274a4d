//! The headless wgpu adapter and device, and the `auto | cpu | gpu` backend choice.
//!
//! No surface is created. The device is requested with the adapter's own limits: the kernels
//! bind 18 population buffers plus 10 auxiliary ones, the moments read-out 2 more (wgpu's
//! default allows 8 storage buffers per stage), and a plane may exceed the 128 MiB default
//! binding size on large lattices. Device errors are captured (never wgpu's default panic) and
//! reported as [`GpuError::Device`].

use crate::profile;
use std::sync::{Arc, Mutex};

/// Why the GPU path could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GpuError {
    /// No adapter at all.
    #[error(
        "no GPU adapter found: wgpu sees no Vulkan, Metal or DirectX 12 device ({cause}). \
         Install the GPU's Vulkan driver (or Mesa's software driver lavapipe, Debian package \
         `mesa-vulkan-drivers`, for tests), or run with `--backend cpu`"
    )]
    NoAdapter {
        /// wgpu's message.
        cause: String,
    },
    /// The adapter refused the device.
    #[error("the GPU adapter `{adapter}` refused a device: {cause}")]
    RequestDevice {
        /// Adapter name.
        adapter: String,
        /// wgpu's message.
        cause: String,
    },
    /// The lattice does not fit the adapter's limits.
    #[error(
        "the lattice needs {needed} of `{limit}` but the adapter `{adapter}` allows {allowed}: \
         use fewer cells (`cells_across`), f16 storage, or `--backend cpu`"
    )]
    Limit {
        /// The limit's wgpu name.
        limit: &'static str,
        /// What the lattice needs.
        needed: u64,
        /// What the adapter allows.
        allowed: u64,
        /// Adapter name.
        adapter: String,
    },
    /// A device error (validation, out of memory, lost device).
    #[error("GPU device error: {0}")]
    Device(String),
    /// The set-up was refused before reaching the device (same checks as the CPU path).
    #[error(transparent)]
    Lbm(#[from] crate::lbm::LbmError),
    /// Asked for the GPU backend in a build without it.
    #[error("this flowtank was built without the `gpu` feature: use `--backend cpu`")]
    NotBuilt,
}

/// What the run summary says about the adapter.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct AdapterSummary {
    /// Adapter name (e.g. `NVIDIA H100 80GB HBM3`, `llvmpipe (LLVM 15.0.6, 256 bits)`).
    pub name: String,
    /// Graphics API (`vulkan`, `metal`, `dx12`).
    pub backend: String,
    /// `discrete-gpu`, `integrated-gpu`, `virtual-gpu`, `cpu` (a software rasteriser such as
    /// lavapipe) or `other`.
    pub device_type: String,
    /// Driver and its version.
    pub driver: String,
}

impl AdapterSummary {
    /// Whether this is real graphics hardware (not a software rasteriser).
    #[must_use]
    pub fn is_hardware(&self) -> bool {
        matches!(
            self.device_type.as_str(),
            "discrete-gpu" | "integrated-gpu" | "virtual-gpu"
        )
    }
}

impl std::fmt::Display for AdapterSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}, {}, driver {})",
            self.name, self.backend, self.device_type, self.driver
        )
    }
}

/// A headless device and its queue, shared by every lattice of a run.
#[derive(Debug)]
pub struct GpuContext {
    pub(crate) device: wgpu::Device,
    pub(crate) queue: wgpu::Queue,
    pub(crate) limits: wgpu::Limits,
    summary: AdapterSummary,
    errors: Arc<Mutex<Vec<String>>>,
}

fn device_type_name(t: wgpu::DeviceType) -> &'static str {
    match t {
        wgpu::DeviceType::DiscreteGpu => "discrete-gpu",
        wgpu::DeviceType::IntegratedGpu => "integrated-gpu",
        wgpu::DeviceType::VirtualGpu => "virtual-gpu",
        wgpu::DeviceType::Cpu => "cpu",
        wgpu::DeviceType::Other => "other",
    }
}

impl GpuContext {
    /// The best adapter (high-performance preference) and a device with its limits.
    ///
    /// # Errors
    /// [`GpuError::NoAdapter`] naming the missing driver, [`GpuError::RequestDevice`].
    pub fn new() -> Result<Arc<Self>, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        desc.backends = wgpu::Backends::PRIMARY;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| GpuError::NoAdapter {
            cause: e.to_string(),
        })?;
        let info = adapter.get_info();
        let summary = AdapterSummary {
            name: info.name.clone(),
            backend: info.backend.to_str().to_owned(),
            device_type: device_type_name(info.device_type).to_owned(),
            driver: format!("{} {}", info.driver, info.driver_info)
                .trim()
                .to_owned(),
        };
        let limits = adapter.limits();
        let features = adapter.features() & wgpu::Features::SHADER_F16;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("flowtank lbm"),
            required_features: features,
            required_limits: limits.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| GpuError::RequestDevice {
            adapter: summary.name.clone(),
            cause: e.to_string(),
        })?;
        let errors: Arc<Mutex<Vec<String>>> = Arc::default();
        let sink = Arc::clone(&errors);
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
            if let Ok(mut v) = sink.lock() {
                v.push(e.to_string());
            }
        }));
        Ok(Arc::new(Self {
            device,
            queue,
            limits,
            summary,
            errors,
        }))
    }

    /// The adapter.
    #[must_use]
    pub const fn adapter(&self) -> &AdapterSummary {
        &self.summary
    }

    /// The device's limits (the adapter's).
    #[must_use]
    pub const fn limits(&self) -> &wgpu::Limits {
        &self.limits
    }

    /// The first device error since the last call, if any.
    ///
    /// # Errors
    /// [`GpuError::Device`] with wgpu's message.
    pub fn take_error(&self) -> Result<(), GpuError> {
        let mut v = self
            .errors
            .lock()
            .map_err(|_| GpuError::Device("error log poisoned".into()))?;
        if v.is_empty() {
            Ok(())
        } else {
            let msg = v.join("; ");
            v.clear();
            Err(GpuError::Device(msg))
        }
    }

    /// Blocks until the device is idle.
    ///
    /// # Errors
    /// [`GpuError::Device`] when the device is lost or times out.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| GpuError::Device(e.to_string()))?;
        self.take_error()
    }

    /// Copies `size` bytes of `buffer` from `offset` to the host (blocking; one read-back in
    /// the profile).
    ///
    /// # Errors
    /// [`GpuError::Device`].
    pub(crate) fn read(
        &self,
        buffer: &wgpu::Buffer,
        offset: u64,
        size: u64,
    ) -> Result<Vec<u8>, GpuError> {
        profile::count_transfer(profile::Transfer::DeviceToHost, size);
        let staging = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("read-back"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: None });
        enc.copy_buffer_to_buffer(buffer, offset, &staging, 0, size);
        self.queue.submit([enc.finish()]);
        let (tx, rx) = std::sync::mpsc::channel();
        staging.map_async(wgpu::MapMode::Read, .., move |r| {
            let _ = tx.send(r);
        });
        self.wait()?;
        rx.recv()
            .map_err(|e| GpuError::Device(e.to_string()))?
            .map_err(|e| GpuError::Device(e.to_string()))?;
        let bytes = staging
            .get_mapped_range(..)
            .map_err(|e| GpuError::Device(e.to_string()))?
            .to_vec();
        staging.unmap();
        Ok(bytes)
    }
}

/// Writes `data` into `buffer` at `offset` with the next submission (one upload in the
/// profile): every host-to-device write of the GPU path goes through here.
pub(crate) fn upload(queue: &wgpu::Queue, buffer: &wgpu::Buffer, offset: u64, data: &[u8]) {
    profile::count_transfer(profile::Transfer::HostToDevice, data.len() as u64);
    queue.write_buffer(buffer, offset, data);
}

/// Which path runs a lattice-Boltzmann flow (`--backend`, `[flow.lbm] backend`).
pub use crate::lbm::backend::BackendChoice;

/// The resolved backend.
#[derive(Debug, Clone)]
pub enum Selected {
    /// The CPU path, and why.
    Cpu {
        /// Why the CPU path runs (`--backend cpu`, no adapter, a software adapter only).
        reason: String,
    },
    /// The GPU path on this device.
    Gpu(Arc<GpuContext>),
}

/// Resolves a backend choice: `gpu` needs an adapter (any: lavapipe counts); `auto` takes a
/// hardware adapter and otherwise the CPU path, saying why (a software adapter such as
/// lavapipe is far slower than the CPU kernel).
///
/// # Errors
/// For `gpu` only: [`GpuError::NoAdapter`] / [`GpuError::RequestDevice`].
pub fn select_backend(choice: BackendChoice) -> Result<Selected, GpuError> {
    match choice {
        BackendChoice::Cpu => Ok(Selected::Cpu {
            reason: "the CPU backend was requested".into(),
        }),
        BackendChoice::Gpu => GpuContext::new().map(Selected::Gpu),
        BackendChoice::Auto => Ok(match GpuContext::new() {
            Ok(c) if c.adapter().is_hardware() => Selected::Gpu(c),
            Ok(c) => Selected::Cpu {
                reason: format!(
                    "only a software adapter ({}) was found, slower than the CPU path",
                    c.adapter().name
                ),
            },
            Err(e) => Selected::Cpu {
                reason: match e {
                    GpuError::NoAdapter { .. } => "no GPU adapter was found".into(),
                    other => format!("the GPU could not be used ({other})"),
                },
            },
        }),
    }
}

impl Selected {
    /// Where a lattice of storage `precision` runs on this backend.
    ///
    /// # Errors
    /// [`LbmError::InvalidParameter`](crate::lbm::LbmError) naming `precision` for f64 on a GPU
    /// (WGSL has no f64) or f16 on the CPU.
    pub fn placement(
        &self,
        precision: crate::lbm::Precision,
    ) -> Result<crate::lbm::Placement, crate::lbm::LbmError> {
        use crate::lbm::{LbmError, Placement, Precision};
        match (self, precision) {
            (Self::Cpu { .. }, Precision::F16) => Err(LbmError::InvalidParameter {
                name: "precision",
                value: 16.0,
                expected: "f32 or f64 on the CPU backend (f16 is a GPU storage format)",
            }),
            (Self::Cpu { .. }, p) => Ok(Placement::Cpu(p)),
            (Self::Gpu(_), Precision::F64) => Err(LbmError::InvalidParameter {
                name: "precision",
                value: 64.0,
                expected: "f32 or f16 on the GPU backend (WGSL has no f64; use --backend cpu for f64)",
            }),
            (Self::Gpu(c), Precision::F16) => {
                Ok(Placement::Gpu(Arc::clone(c), super::DeviceStorage::F16))
            }
            (Self::Gpu(c), _) => Ok(Placement::Gpu(Arc::clone(c), super::DeviceStorage::F32)),
        }
    }

    /// `"gpu: <adapter>"` or `"cpu (<why>)"`, for the run's first line and summary.
    #[must_use]
    pub fn describe(&self) -> String {
        match self {
            Self::Cpu { reason } => format!("cpu ({reason})"),
            Self::Gpu(c) => format!("gpu: {}", c.adapter()),
        }
    }

    /// The adapter, on the GPU backend.
    #[must_use]
    pub fn adapter(&self) -> Option<&AdapterSummary> {
        match self {
            Self::Cpu { .. } => None,
            Self::Gpu(c) => Some(c.adapter()),
        }
    }
}
