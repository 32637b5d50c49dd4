//! The status every entry point returns, its messages, and the one mapping
//! from the core's errors to it.

use core::ffi::CStr;
use rmrl_gts_core::Error;

/// The status every entry point returns: `RMRL_GTS_OK` (0) or the reason the
/// call was refused, in which case nothing was changed. Each value's comment
/// is the message `rmrl_gts_status_str` gives for it.
#[repr(i32)]
#[allow(non_camel_case_types)] // The C names, spelled as hyper's `hyper_code` spells its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RmrlGtsStatus {
    /// ok
    RMRL_GTS_OK = 0,
    /// a required pointer is NULL
    RMRL_GTS_ERR_NULL_POINTER = 1,
    /// a pointer is not aligned for its type
    RMRL_GTS_ERR_MISALIGNED = 2,
    /// internal error caught at the ABI boundary; the engine is unchanged
    RMRL_GTS_ERR_INTERNAL = 3,
    /// space kind must be one_sided_1d, symmetric_1d, symmetric_2d or box
    RMRL_GTS_ERR_INVALID_SPACE_KIND = 10,
    /// strategy must be uniform, approach1, approach2 or rmrl_gts
    RMRL_GTS_ERR_INVALID_STRATEGY = 11,
    /// weight mode must be paper or weighted_mean
    RMRL_GTS_ERR_INVALID_WEIGHT_MODE = 12,
    /// task box must lie in [-1e100, 1e100] with tau_min < tau_max (one-sided: 0 <= tau_min; symmetric: tau_min = -tau_max)
    RMRL_GTS_ERR_INVALID_BOX = 13,
    /// bin width must lie in [1e-60, 1e60] and be at least 1e-9 of the box's largest coordinate
    RMRL_GTS_ERR_INVALID_BIN_WIDTH = 14,
    /// box / bin width gives more bins than the engine holds (at most MAX_BINS_PER_AXIS per axis)
    RMRL_GTS_ERR_TOO_MANY_BINS = 15,
    /// delta must lie in [0, 1]
    RMRL_GTS_ERR_INVALID_DELTA = 16,
    /// tasks per epoch must be at least 1
    RMRL_GTS_ERR_INVALID_TASK_COUNT = 17,
    /// tasks per epoch is above the engine's task capacity (at most MAX_TASKS)
    RMRL_GTS_ERR_TASK_COUNT_OVER_CAPACITY = 18,
    /// n_epoch must be at least 1
    RMRL_GTS_ERR_INVALID_EPOCH_COUNT = 19,
    /// n_interval must be at least 1
    RMRL_GTS_ERR_INVALID_INTERVAL_COUNT = 20,
    /// epoch is not the one the engine expects next
    RMRL_GTS_ERR_WRONG_EPOCH = 21,
    /// calls must alternate: next_tasks(e), then record(e)
    RMRL_GTS_ERR_OUT_OF_ORDER = 22,
    /// tasks and scores differ in length
    RMRL_GTS_ERR_LENGTH_MISMATCH = 23,
    /// record needs at least one task
    RMRL_GTS_ERR_EMPTY_RECORD = 24,
    /// more tasks than the engine's task capacity
    RMRL_GTS_ERR_LENGTH_OVER_CAPACITY = 25,
    /// a score is NaN or infinite
    RMRL_GTS_ERR_NON_FINITE_SCORE = 26,
    /// a task is not finite or lies outside the task box
    RMRL_GTS_ERR_TASK_OUTSIDE_BOX = 27,
    /// output buffer is too small
    RMRL_GTS_ERR_BUFFER_TOO_SMALL = 28,
    /// snapshot is truncated, corrupted or not an engine snapshot
    RMRL_GTS_ERR_BAD_SNAPSHOT = 29,
    /// snapshot format version is not supported
    RMRL_GTS_ERR_SNAPSHOT_VERSION = 30,
    /// no regions: the strategy restricts none, or epoch 0 is not recorded yet
    RMRL_GTS_ERR_NO_REGIONS = 31,
    /// region must be all, easy, middle or difficult
    RMRL_GTS_ERR_INVALID_REGION = 32,
    /// a score's magnitude is above 1e100
    RMRL_GTS_ERR_SCORE_OUT_OF_RANGE = 33,
    /// a bin's record count would pass 4294967295
    RMRL_GTS_ERR_COUNT_OVERFLOW = 34,
    /// epochs run from 0 to 4294967294: the epoch counter is at its end
    RMRL_GTS_ERR_EPOCHS_EXHAUSTED = 35,
    /// interpolation must be natural_spline, pchip or linear
    RMRL_GTS_ERR_INVALID_INTERPOLATION = 36,
    /// a box has 1, 2 or 3 axes, and the fields of the axes past them are 0
    RMRL_GTS_ERR_INVALID_DIMENSION = 37,
    /// the easy point must lie in the box and every scale in [1e-60, 1e100]
    RMRL_GTS_ERR_INVALID_EASY_POINT = 38,
}

/// The ABI's own statuses; every other one is an engine error.
pub(crate) const ABI_STATUSES: [RmrlGtsStatus; 4] = [
    RmrlGtsStatus::RMRL_GTS_OK,
    RmrlGtsStatus::RMRL_GTS_ERR_NULL_POINTER,
    RmrlGtsStatus::RMRL_GTS_ERR_MISALIGNED,
    RmrlGtsStatus::RMRL_GTS_ERR_INTERNAL,
];

/// The one mapping from the core's errors to the ABI's statuses.
impl From<Error> for RmrlGtsStatus {
    fn from(e: Error) -> Self {
        use RmrlGtsStatus::*;
        match e {
            Error::InvalidSpaceKind => RMRL_GTS_ERR_INVALID_SPACE_KIND,
            Error::InvalidStrategy => RMRL_GTS_ERR_INVALID_STRATEGY,
            Error::InvalidWeightMode => RMRL_GTS_ERR_INVALID_WEIGHT_MODE,
            Error::InvalidBox => RMRL_GTS_ERR_INVALID_BOX,
            Error::InvalidBinWidth => RMRL_GTS_ERR_INVALID_BIN_WIDTH,
            Error::TooManyBins => RMRL_GTS_ERR_TOO_MANY_BINS,
            Error::InvalidDelta => RMRL_GTS_ERR_INVALID_DELTA,
            Error::InvalidTaskCount => RMRL_GTS_ERR_INVALID_TASK_COUNT,
            Error::TaskCountOverCapacity => RMRL_GTS_ERR_TASK_COUNT_OVER_CAPACITY,
            Error::InvalidEpochCount => RMRL_GTS_ERR_INVALID_EPOCH_COUNT,
            Error::InvalidIntervalCount => RMRL_GTS_ERR_INVALID_INTERVAL_COUNT,
            Error::WrongEpoch => RMRL_GTS_ERR_WRONG_EPOCH,
            Error::OutOfOrder => RMRL_GTS_ERR_OUT_OF_ORDER,
            Error::LengthMismatch => RMRL_GTS_ERR_LENGTH_MISMATCH,
            Error::EmptyRecord => RMRL_GTS_ERR_EMPTY_RECORD,
            Error::LengthOverCapacity => RMRL_GTS_ERR_LENGTH_OVER_CAPACITY,
            Error::NonFiniteScore => RMRL_GTS_ERR_NON_FINITE_SCORE,
            Error::TaskOutsideBox => RMRL_GTS_ERR_TASK_OUTSIDE_BOX,
            Error::BufferTooSmall => RMRL_GTS_ERR_BUFFER_TOO_SMALL,
            Error::BadSnapshot => RMRL_GTS_ERR_BAD_SNAPSHOT,
            Error::SnapshotVersion => RMRL_GTS_ERR_SNAPSHOT_VERSION,
            Error::NoRegions => RMRL_GTS_ERR_NO_REGIONS,
            Error::InvalidRegion => RMRL_GTS_ERR_INVALID_REGION,
            Error::ScoreOutOfRange => RMRL_GTS_ERR_SCORE_OUT_OF_RANGE,
            Error::CountOverflow => RMRL_GTS_ERR_COUNT_OVERFLOW,
            Error::EpochsExhausted => RMRL_GTS_ERR_EPOCHS_EXHAUSTED,
            Error::InvalidInterpolation => RMRL_GTS_ERR_INVALID_INTERPOLATION,
            Error::InvalidDimension => RMRL_GTS_ERR_INVALID_DIMENSION,
            Error::InvalidEasyPoint => RMRL_GTS_ERR_INVALID_EASY_POINT,
        }
    }
}

impl RmrlGtsStatus {
    /// The status with this integer code, if any.
    pub(crate) fn from_code(code: i32) -> Option<Self> {
        ABI_STATUSES.into_iter().chain(Error::ALL.iter().map(|&e| e.into())).find(|&s| s as i32 == code)
    }

    /// The status's message, as its comment in the header states it.
    pub(crate) fn message(self) -> &'static CStr {
        match self {
            RmrlGtsStatus::RMRL_GTS_OK => c"ok",
            RmrlGtsStatus::RMRL_GTS_ERR_NULL_POINTER => c"a required pointer is NULL",
            RmrlGtsStatus::RMRL_GTS_ERR_MISALIGNED => c"a pointer is not aligned for its type",
            RmrlGtsStatus::RMRL_GTS_ERR_INTERNAL => c"internal error caught at the ABI boundary; the engine is unchanged",
            engine => Error::ALL.iter().find(|&&e| RmrlGtsStatus::from(e) == engine).map_or(c"", |e| e.c_message()),
        }
    }
}
