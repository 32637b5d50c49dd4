//! Every way a call into the engine can be refused.
//!
//! A refused call changes nothing: each operation validates all of its input
//! before it touches the state.

/// Why the engine refused a call.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Error {
    /// The space kind is not one of the three the engine knows.
    InvalidSpaceKind,
    /// The strategy is not one of `uniform`, `approach1`, `approach2`, `rmrl_gts`.
    InvalidStrategy,
    /// The weighting mode is not `paper` or `weighted_mean`.
    InvalidWeightMode,
    /// The box is empty, reversed, not finite, or not of the kind's shape.
    InvalidBox,
    /// The bin width is not a finite positive number.
    InvalidBinWidth,
    /// The box holds more bins per axis than the compile-time capacity.
    TooManyBins,
    /// δ is not in [0, 1].
    InvalidDelta,
    /// The number of tasks per epoch is zero.
    InvalidTaskCount,
    /// The number of tasks per epoch is above the compile-time capacity.
    TaskCountOverCapacity,
    /// N_epoch is zero.
    InvalidEpochCount,
    /// n_interval is zero.
    InvalidIntervalCount,
    /// `next_tasks` or `record` named an epoch other than the one expected.
    WrongEpoch,
    /// `record` before `next_tasks`, or `next_tasks` twice without a `record`.
    OutOfOrder,
    /// `record` was given task and score slices of different lengths.
    LengthMismatch,
    /// `record` was given no task.
    EmptyRecord,
    /// `record` was given more tasks than the capacity.
    LengthOverCapacity,
    /// A score is NaN or infinite.
    NonFiniteScore,
    /// A task is not finite or lies outside the box.
    TaskOutsideBox,
    /// An output buffer is too small for the answer.
    BufferTooSmall,
    /// A snapshot is truncated, corrupted or not a snapshot.
    BadSnapshot,
    /// A snapshot was written by an incompatible format version.
    SnapshotVersion,
    /// The strategy restricts no region, or epoch 0 has not been recorded yet.
    NoRegions,
    /// The region code is not `all`, `easy`, `middle` or `difficult`.
    InvalidRegion,
}

impl Error {
    /// Every variant, in code order; lets a binding enumerate them.
    pub const ALL: [Error; 23] = [
        Error::InvalidSpaceKind,
        Error::InvalidStrategy,
        Error::InvalidWeightMode,
        Error::InvalidBox,
        Error::InvalidBinWidth,
        Error::TooManyBins,
        Error::InvalidDelta,
        Error::InvalidTaskCount,
        Error::TaskCountOverCapacity,
        Error::InvalidEpochCount,
        Error::InvalidIntervalCount,
        Error::WrongEpoch,
        Error::OutOfOrder,
        Error::LengthMismatch,
        Error::EmptyRecord,
        Error::LengthOverCapacity,
        Error::NonFiniteScore,
        Error::TaskOutsideBox,
        Error::BufferTooSmall,
        Error::BadSnapshot,
        Error::SnapshotVersion,
        Error::NoRegions,
        Error::InvalidRegion,
    ];

    /// A one-line, human-readable explanation.
    pub fn message(self) -> &'static str {
        // Every message is an ASCII literal.
        self.c_message().to_str().unwrap_or("")
    }

    /// The same explanation as a NUL-terminated C string, for bindings.
    pub const fn c_message(self) -> &'static core::ffi::CStr {
        match self {
            Error::InvalidSpaceKind => c"space kind must be one_sided_1d, symmetric_1d or symmetric_2d",
            Error::InvalidStrategy => c"strategy must be uniform, approach1, approach2 or rmrl_gts",
            Error::InvalidWeightMode => c"weight mode must be paper or weighted_mean",
            Error::InvalidBox => c"task box must be finite with tau_min < tau_max (one-sided: 0 <= tau_min; symmetric: tau_min = -tau_max)",
            Error::InvalidBinWidth => c"bin width must be finite and > 0",
            Error::TooManyBins => c"box / bin width gives more bins per axis than MAX_BINS_PER_AXIS",
            Error::InvalidDelta => c"delta must lie in [0, 1]",
            Error::InvalidTaskCount => c"tasks per epoch must be at least 1",
            Error::TaskCountOverCapacity => c"tasks per epoch is above MAX_TASKS",
            Error::InvalidEpochCount => c"n_epoch must be at least 1",
            Error::InvalidIntervalCount => c"n_interval must be at least 1",
            Error::WrongEpoch => c"epoch is not the one the engine expects next",
            Error::OutOfOrder => c"calls must alternate: next_tasks(e), then record(e)",
            Error::LengthMismatch => c"tasks and scores differ in length",
            Error::EmptyRecord => c"record needs at least one task",
            Error::LengthOverCapacity => c"more tasks than MAX_TASKS",
            Error::NonFiniteScore => c"a score is NaN or infinite",
            Error::TaskOutsideBox => c"a task is not finite or lies outside the task box",
            Error::BufferTooSmall => c"output buffer is too small",
            Error::BadSnapshot => c"snapshot is truncated, corrupted or not an engine snapshot",
            Error::SnapshotVersion => c"snapshot format version is not supported",
            Error::NoRegions => c"no regions: the strategy restricts none, or epoch 0 is not recorded yet",
            Error::InvalidRegion => c"region must be all, easy, middle or difficult",
        }
    }
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.message())
    }
}

impl core::error::Error for Error {}
