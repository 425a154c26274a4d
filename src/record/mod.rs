//! Recordings of simulated trials: MCAP files that Foxglove opens (scalar signals as JSON with
//! a JSON schema, the body midline as `foxglove.SceneUpdate`, resolved flow fields as
//! `foxglove.Grid`), plus CSV and .npy helpers (the .npy reader takes NumPy's own files too).
//! Only the CLI and this module write files; the simulation hands signals over.

pub mod field_stack;
pub mod grid_stack;
pub mod mcap_file;
pub mod npy;
pub mod npy_read;
pub mod snapshots;
pub mod trial;

pub use mcap_file::{ChannelId, GridFrame, McapRecorder, Polyline, RecordError};
pub use npy::{NpyDtype, NpyStackWriter, write_npy};
pub use npy_read::{NpyArray, NpyError, NpyValues, parse_npy, read_npy};
pub use snapshots::{
    SnapshotFiles, SnapshotGrid, SnapshotSeries, SnapshotStackFiles, SnapshotWriter,
};
pub use trial::{FLOW_FIELDS, TrialRecorder};
