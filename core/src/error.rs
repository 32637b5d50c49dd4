//! Every way a call into the engine can be refused.
//!
//! A refused call changes nothing: each operation validates all of its input
//! before it touches the state.

/// Defines [`Error`], [`Error::ALL`], the kinds and the messages from one list:
/// a variant, its doc, its kind and its message are written once.
macro_rules! errors {
    ($($(#[doc = $doc:literal])* $name:ident => $kind:literal, $message:literal,)*) => {
        /// Why the engine refused a call.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        pub enum Error {
            $($(#[doc = $doc])* $name,)*
        }

        impl Error {
            /// Every variant, in code order; lets a binding enumerate them.
            pub const ALL: &'static [Error] = &[$(Error::$name,)*];

            /// Its stable name in snake case: what bindings call this refusal
            /// (Python's `EngineError.kind`). Renaming a variant leaves it as it is.
            pub const fn kind(self) -> &'static str {
                match self {
                    $(Error::$name => $kind,)*
                }
            }

            /// The same explanation as [`Error::message`], NUL-terminated, for bindings.
            pub const fn c_message(self) -> &'static core::ffi::CStr {
                match self {
                    $(Error::$name => $message,)*
                }
            }
        }
    };
}

errors! {
    /// The space kind is not one of the four the engine knows.
    InvalidSpaceKind => "invalid_space_kind", c"space kind must be one_sided_1d, symmetric_1d, symmetric_2d or box",
    /// The strategy is not one of `uniform`, `approach1`, `approach2`, `rmrl_gts`.
    InvalidStrategy => "invalid_strategy", c"strategy must be uniform, approach1, approach2 or rmrl_gts",
    /// The weighting mode is not `paper` or `weighted_mean`.
    InvalidWeightMode => "invalid_weight_mode", c"weight mode must be paper or weighted_mean",
    /// The box is empty, reversed, outside ±[`crate::MAX_COORDINATE`], or not of the kind's shape.
    InvalidBox => "invalid_box", c"task box must lie in [-1e100, 1e100] with tau_min < tau_max (one-sided: 0 <= tau_min; symmetric: tau_min = -tau_max)",
    /// The bin width is outside \[[`crate::MIN_BIN_WIDTH`], [`crate::MAX_BIN_WIDTH`]\], or below
    /// 1e-9 of the box's largest coordinate (its edges would not be resolvable).
    InvalidBinWidth => "invalid_bin_width", c"bin width must lie in [1e-60, 1e60] and be at least 1e-9 of the box's largest coordinate",
    /// The box holds more bins than the engine's capacity (at most
    /// [`crate::MAX_BINS_PER_AXIS`] per axis for any engine).
    TooManyBins => "too_many_bins", c"box / bin width gives more bins than the engine holds (at most MAX_BINS_PER_AXIS per axis)",
    /// δ is not in \[0, 1\].
    InvalidDelta => "invalid_delta", c"delta must lie in [0, 1]",
    /// The number of tasks per epoch is zero.
    InvalidTaskCount => "invalid_task_count", c"tasks per epoch must be at least 1",
    /// The number of tasks per epoch is above the engine's task capacity (at most [`crate::MAX_TASKS`]).
    TaskCountOverCapacity => "task_count_over_capacity", c"tasks per epoch is above the engine's task capacity (at most MAX_TASKS)",
    /// N_epoch is zero.
    InvalidEpochCount => "invalid_epoch_count", c"n_epoch must be at least 1",
    /// n_interval is zero.
    InvalidIntervalCount => "invalid_interval_count", c"n_interval must be at least 1",
    /// `next_tasks` or `record` named an epoch other than the one expected.
    WrongEpoch => "wrong_epoch", c"epoch is not the one the engine expects next",
    /// `record` before `next_tasks`, or `next_tasks` twice without a `record`.
    OutOfOrder => "out_of_order", c"calls must alternate: next_tasks(e), then record(e)",
    /// `record` was given task and score slices of different lengths.
    LengthMismatch => "length_mismatch", c"tasks and scores differ in length",
    /// `record` was given no task.
    EmptyRecord => "empty_record", c"record needs at least one task",
    /// `record` was given more tasks than the engine's task capacity.
    LengthOverCapacity => "length_over_capacity", c"more tasks than the engine's task capacity",
    /// A score is NaN or infinite.
    NonFiniteScore => "non_finite_score", c"a score is NaN or infinite",
    /// A task is not finite or lies outside the box.
    TaskOutsideBox => "task_outside_box", c"a task is not finite or lies outside the task box",
    /// An output buffer is too small for the answer.
    BufferTooSmall => "buffer_too_small", c"output buffer is too small",
    /// A snapshot is truncated, corrupted or not a snapshot.
    BadSnapshot => "bad_snapshot", c"snapshot is truncated, corrupted or not an engine snapshot",
    /// A snapshot was written by an incompatible format version.
    SnapshotVersion => "snapshot_version", c"snapshot format version is not supported",
    /// The strategy restricts no region, or epoch 0 has not been recorded yet.
    NoRegions => "no_regions", c"no regions: the strategy restricts none, or epoch 0 is not recorded yet",
    /// The region code is not `all`, `easy`, `middle` or `difficult`.
    InvalidRegion => "invalid_region", c"region must be all, easy, middle or difficult",
    /// A score's magnitude is above [`crate::MAX_SCORE`], the bound that keeps every sum finite.
    ScoreOutOfRange => "score_out_of_range", c"a score's magnitude is above 1e100",
    /// A record would take a bin's record count past `u32::MAX`.
    CountOverflow => "count_overflow", c"a bin's record count would pass 4294967295",
    /// `next_tasks` for epoch `u32::MAX`: epochs run from 0 to 4294967294, so the
    /// epoch counter never wraps.
    EpochsExhausted => "epochs_exhausted", c"epochs run from 0 to 4294967294: the epoch counter is at its end",
    /// The interpolation is not `natural_spline`, `pchip` or `linear`.
    InvalidInterpolation => "invalid_interpolation", c"interpolation must be natural_spline, pchip or linear",
    /// A box's dimension is not 1, 2 or 3, or an axis past it is not all 0.
    InvalidDimension => "invalid_dimension", c"a box has 1, 2 or 3 axes, and the fields of the axes past them are 0",
    /// A box's easy point lies outside it on some axis, or a scale is not in [1e-60, 1e100].
    InvalidEasyPoint => "invalid_easy_point", c"the easy point must lie in the box and every scale in [1e-60, 1e100]",
}

impl Error {
    /// A one-line, human-readable explanation.
    pub fn message(self) -> &'static str {
        // Every message is an ASCII literal.
        self.c_message().to_str().unwrap_or("")
    }
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.message())
    }
}

impl core::error::Error for Error {}
