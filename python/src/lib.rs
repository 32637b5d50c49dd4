//! `rmrl_gts._native`: the curriculum engine of `rmrl-gts-core` as a Python
//! class, with numpy arrays in and out. The Python package `rmrl_gts`
//! re-exports it with its task-sampler adapter; `_native.pyi` gives the types.
//!
//! Every refusal of the core becomes an exception of its kind carrying the
//! core's message, and, as in the core, a refused call changes nothing: each
//! method converts and checks its arguments before it calls the engine.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyBytes, PyDict, PyTuple};
use rmrl_gts_core::{
    BoxSpace, Config, Engine as Core, Error, Interpolation, MAX_DIM, MAX_SNAPSHOT_LEN, MAX_TASKS, Named, Point, Region, SpaceKind,
    Strategy, WeightMode,
};

create_exception!(
    _native,
    EngineError,
    PyException,
    "The engine refused a call; `kind` names why, the message says it. The engine is unchanged."
);
create_exception!(
    _native,
    ConfigError,
    EngineError,
    "The configuration is invalid (a field out of range, a box of the wrong shape, too many bins or tasks)."
);
create_exception!(
    _native,
    CallOrderError,
    EngineError,
    "A call out of order: the wrong epoch, next_tasks twice, record before next_tasks, or regions before epoch 0 is recorded."
);
create_exception!(
    _native,
    InvalidInputError,
    EngineError,
    "A bad argument: a wrong shape or dtype, NaN or out-of-range scores, tasks outside the box, an unknown region."
);
create_exception!(_native, SnapshotError, EngineError, "A snapshot that is truncated, corrupted, or of another format version.");

/// The exception of a core refusal: its class by kind, the core's message, and
/// `kind`, the core's stable snake-case name of the refusal.
fn raise(py: Python<'_>, error: Error) -> PyErr {
    use Error::*;
    let message = error.message();
    let err = match error {
        InvalidSpaceKind
        | InvalidStrategy
        | InvalidWeightMode
        | InvalidBox
        | InvalidBinWidth
        | TooManyBins
        | InvalidDelta
        | InvalidTaskCount
        | TaskCountOverCapacity
        | InvalidEpochCount
        | InvalidIntervalCount
        | InvalidInterpolation
        | InvalidDimension
        | InvalidEasyPoint => ConfigError::new_err(message),
        WrongEpoch | OutOfOrder | NoRegions | EpochsExhausted => CallOrderError::new_err(message),
        LengthMismatch | EmptyRecord | LengthOverCapacity | NonFiniteScore | TaskOutsideBox | BufferTooSmall | InvalidRegion
        | ScoreOutOfRange | CountOverflow => InvalidInputError::new_err(message),
        BadSnapshot | SnapshotVersion => SnapshotError::new_err(message),
    };
    let kind = error.kind();
    // Setting an attribute on a fresh exception object cannot fail but for memory.
    let _ = err.value(py).setattr("kind", kind);
    err
}

/// An InvalidInputError of the binding's own (shapes, dtypes, names), kind `bad_argument`.
fn bad_argument(py: Python<'_>, message: String) -> PyErr {
    let err = InvalidInputError::new_err(message);
    let _ = err.value(py).setattr("kind", "bad_argument");
    err
}

/// A value by its name in the core's table, or a ConfigError naming the choices.
fn parse<T: Named>(py: Python<'_>, what: &str, name: &str) -> PyResult<T> {
    T::from_name(name).map_err(|_| {
        let err = ConfigError::new_err(format!("{what} must be one of {}, not {name:?}", T::NAMES.join(", ")));
        let _ = err.value(py).setattr("kind", format!("invalid_{what}"));
        err
    })
}

/// A float64 array of `value`: numpy arrays of float64 as they are, anything
/// else through `numpy.asarray(value, dtype=float64)`.
fn float_array<'py>(py: Python<'py>, what: &str, value: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(array) = value.cast::<PyArrayDyn<f64>>() {
        return Ok(array.clone());
    }
    static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let asarray = ASARRAY.get_or_try_init(py, || -> PyResult<Py<PyAny>> { Ok(py.import("numpy")?.getattr("asarray")?.unbind()) })?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    let converted = asarray
        .bind(py)
        .call((value,), Some(&kwargs))
        .map_err(|e| bad_argument(py, format!("{what} must be numbers convertible to float64: {e}")))?;
    converted.cast_into::<PyArrayDyn<f64>>().map_err(|e| bad_argument(py, format!("{what}: {e}")))
}

/// A ConfigError of the binding's own (arguments that do not go together), kind `bad_argument`.
fn bad_config(py: Python<'_>, message: String) -> PyErr {
    let err = ConfigError::new_err(message);
    let _ = err.value(py).setattr("kind", "bad_argument");
    err
}

/// Per-axis values of a box: `value` a number (every axis) or one per axis, as [f64; 3].
fn per_axis(py: Python<'_>, what: &str, value: &Bound<'_, PyAny>, dim: usize) -> PyResult<[f64; MAX_DIM]> {
    let array = float_array(py, what, value)?;
    let readonly = array.try_readonly()?;
    let values: Vec<f64> = readonly.as_array().iter().copied().collect();
    let mut out = [0.0; MAX_DIM];
    match (array.ndim(), values.len()) {
        (0, 1) => out[..dim].fill(values[0]),
        (1, n) if n == dim => out[..dim].copy_from_slice(&values),
        _ => {
            return Err(bad_config(
                py,
                format!("{what} must be a number or {dim} numbers (one per axis of low), not shape {:?}", array.shape()),
            ));
        }
    }
    Ok(out)
}

/// A box's per-axis values as a Python list of its `dim` axes.
fn axes_list(values: &[f64; MAX_DIM], dim: usize) -> Vec<f64> {
    values[..dim].to_vec()
}

/// The curriculum engine (SPEC §3–§6): `next_tasks(e)`, then `record(e, …)`,
/// for e = 0, 1, 2, … A refused call raises an `EngineError` subclass and
/// changes nothing.
#[pyclass(module = "rmrl_gts._native", name = "Engine")]
pub struct Engine {
    /// Boxed: the engine that holds every config is a value of some 150 KB.
    core: Box<Core>,
}

impl Engine {
    fn from_core(core: Box<Core>) -> Self {
        Engine { core }
    }

    /// An engine of `config`, built in place in its box (no engine-sized stack value).
    fn build(py: Python<'_>, config: Config) -> PyResult<Self> {
        let mut core = Box::new(Core::PLACEHOLDER);
        core.reset(config).map_err(|e| raise(py, e))?;
        Ok(Engine::from_core(core))
    }

    fn dim(&self) -> usize {
        self.core.space().dim()
    }

    /// Per-bin values as an array: (bins,) in 1D, (ny, nx) in 2D (bin iy·nx + ix at
    /// [iy, ix]), (nz, ny, nx) in 3D (bin ix + nx·(iy + ny·iz) at [iz, iy, ix]).
    fn per_bin<'py>(&self, py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyAny>> {
        let space = self.core.space();
        let flat = PyArray1::from_slice(py, values);
        let [nx, ny, nz] = space.bins_per_axis();
        match space.dim() {
            1 => Ok(flat.into_any()),
            2 => Ok(flat.reshape([ny, nx])?.into_any()),
            _ => Ok(flat.reshape([nz, ny, nx])?.into_any()),
        }
    }
}

#[pymethods]
impl Engine {
    /// A fresh engine. Every argument is keyword-only and defaults to the
    /// paper's velocity setting, `rmrl_gts_config_default` of the C ABI:
    /// kind "one_sided_1d", strategy "rmrl_gts", weight_mode "paper",
    /// interpolation "natural_spline", tau_min 0.0, tau_max 3.0, bin_width
    /// 0.1, delta 0.1, tasks_per_epoch 40, n_epoch 200, n_interval 10, seed 0.
    /// The names are the Rust `Config`'s.
    ///
    /// kind "box" (SPEC §9) takes `low`, `high` and `easy` (one number per
    /// axis, 1 to 3 axes), `scale` (default 1 on every axis) and `bin_width`
    /// (a number for every axis, or one per axis) instead of tau_min and
    /// tau_max. A box that is one of the paper's spaces is that space, and
    /// `config` then names it so.
    #[new]
    #[pyo3(signature = (*, kind=None, strategy=None, weight_mode=None, interpolation=None, tau_min=None, tau_max=None, bin_width=None,
                        low=None, high=None, easy=None, scale=None, delta=None, tasks_per_epoch=None, n_epoch=None, n_interval=None, seed=None))]
    #[allow(clippy::too_many_arguments)] // one keyword per Config field, as Python callers expect
    fn new(
        py: Python<'_>,
        kind: Option<&str>,
        strategy: Option<&str>,
        weight_mode: Option<&str>,
        interpolation: Option<&str>,
        tau_min: Option<f64>,
        tau_max: Option<f64>,
        bin_width: Option<&Bound<'_, PyAny>>,
        low: Option<&Bound<'_, PyAny>>,
        high: Option<&Bound<'_, PyAny>>,
        easy: Option<&Bound<'_, PyAny>>,
        scale: Option<&Bound<'_, PyAny>>,
        delta: Option<f64>,
        tasks_per_epoch: Option<u32>,
        n_epoch: Option<u32>,
        n_interval: Option<u32>,
        seed: Option<u64>,
    ) -> PyResult<Self> {
        let d = Config::paper_velocity();
        let kind: SpaceKind = kind.map_or(Ok(d.kind), |k| parse(py, "kind", k))?;
        let mut config = Config {
            kind,
            strategy: strategy.map_or(Ok(d.strategy), |s| parse(py, "strategy", s))?,
            weight_mode: weight_mode.map_or(Ok(d.weight_mode), |w| parse(py, "weight_mode", w))?,
            interpolation: interpolation.map_or(Ok(d.interpolation), |m| parse(py, "interpolation", m))?,
            delta: delta.unwrap_or(d.delta),
            tasks_per_epoch: tasks_per_epoch.unwrap_or(d.tasks_per_epoch),
            n_epoch: n_epoch.unwrap_or(d.n_epoch),
            n_interval: n_interval.unwrap_or(d.n_interval),
            seed: seed.unwrap_or(d.seed),
            ..d
        };
        if kind == SpaceKind::Box {
            if tau_min.is_some() || tau_max.is_some() {
                return Err(bad_config(py, "kind 'box' takes low, high and easy, not tau_min and tau_max".into()));
            }
            let (Some(low), Some(high), Some(easy)) = (low, high, easy) else {
                return Err(bad_config(py, "kind 'box' needs low, high and easy (one number per axis)".into()));
            };
            let lows = float_array(py, "low", low)?;
            let dim = lows.len();
            if lows.ndim() != 1 || !(1..=MAX_DIM).contains(&dim) {
                return Err(bad_config(py, format!("low must have 1 to {MAX_DIM} numbers, one per axis, not shape {:?}", lows.shape())));
            }
            let one = 1.0f64.into_pyobject(py)?.into_any();
            let width = 0.1f64.into_pyobject(py)?.into_any();
            config.boxed = BoxSpace {
                dim: dim as u32,
                low: per_axis(py, "low", low, dim)?,
                high: per_axis(py, "high", high, dim)?,
                easy: per_axis(py, "easy", easy, dim)?,
                scale: per_axis(py, "scale", scale.unwrap_or(&one), dim)?,
                bin_width: per_axis(py, "bin_width", bin_width.unwrap_or(&width), dim)?,
            };
            (config.tau_min, config.tau_max, config.bin_width) = (0.0, 0.0, 0.0);
        } else {
            if low.is_some() || high.is_some() || easy.is_some() || scale.is_some() {
                return Err(bad_config(
                    py,
                    format!("low, high, easy and scale are for kind 'box'; {} takes tau_min and tau_max", kind.name()),
                ));
            }
            config.tau_min = tau_min.unwrap_or(d.tau_min);
            config.tau_max = tau_max.unwrap_or(d.tau_max);
            config.bin_width = match bin_width {
                None => d.bin_width,
                Some(w) => w.extract::<f64>().map_err(|_| bad_config(py, format!("bin_width of {} is one number", kind.name())))?,
            };
        }
        Engine::build(py, config)
    }

    /// The configuration, as the keyword arguments that make this engine.
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.core.config();
        let d = PyDict::new(py);
        d.set_item("kind", c.kind.name())?;
        d.set_item("strategy", c.strategy.name())?;
        d.set_item("weight_mode", c.weight_mode.name())?;
        d.set_item("interpolation", c.interpolation.name())?;
        if c.kind == SpaceKind::Box {
            let (b, dim) = (&c.boxed, c.boxed.dim as usize);
            d.set_item("low", axes_list(&b.low, dim))?;
            d.set_item("high", axes_list(&b.high, dim))?;
            d.set_item("easy", axes_list(&b.easy, dim))?;
            d.set_item("scale", axes_list(&b.scale, dim))?;
            d.set_item("bin_width", axes_list(&b.bin_width, dim))?;
        } else {
            d.set_item("tau_min", c.tau_min)?;
            d.set_item("tau_max", c.tau_max)?;
            d.set_item("bin_width", c.bin_width)?;
        }
        d.set_item("delta", c.delta)?;
        d.set_item("tasks_per_epoch", c.tasks_per_epoch)?;
        d.set_item("n_epoch", c.n_epoch)?;
        d.set_item("n_interval", c.n_interval)?;
        d.set_item("seed", c.seed)?;
        Ok(d)
    }

    /// The epoch the next `next_tasks` (or the pending `record`) is for.
    #[getter]
    fn epoch(&self) -> u32 {
        self.core.epoch()
    }

    /// True between `next_tasks(e)` and `record(e, …)`.
    #[getter]
    fn awaiting_record(&self) -> bool {
        self.core.awaiting_record()
    }

    /// Coordinates per task: 1 to 3.
    #[getter(dim)]
    fn py_dim(&self) -> usize {
        self.dim()
    }

    /// Bins along each axis: (nx,) in 1D, (ny, nx) in 2D, (nz, ny, nx) in 3D, the
    /// shape of `f`, `f_bar` and `p`.
    #[getter]
    fn bins<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let [nx, ny, nz] = self.core.space().bins_per_axis();
        match self.dim() {
            1 => PyTuple::new(py, [nx]),
            2 => PyTuple::new(py, [ny, nx]),
            _ => PyTuple::new(py, [nz, ny, nx]),
        }
    }

    /// The tasks of `epoch`, an array of shape (N, dim).
    fn next_tasks<'py>(&mut self, py: Python<'py>, epoch: u32) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.core.next_tasks(epoch).map_err(|e| raise(py, e))?;
        self.tasks(py)
    }

    /// The tasks of the last `next_tasks` (the pending ones while `awaiting_record`), shape (N, dim).
    #[getter]
    fn tasks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let dim = self.dim();
        let tasks = self.core.tasks();
        let coords: Vec<f64> = tasks.iter().flat_map(|t| t[..dim].iter().copied()).collect();
        let array = Array2::from_shape_vec((tasks.len(), dim), coords).map_err(|e| bad_argument(py, e.to_string()))?;
        Ok(array.into_pyarray(py))
    }

    /// Records the post-adaptation score of each of `epoch`'s tasks. `tasks`
    /// has shape (N, dim), or (N,) in 1D; `scores` has shape (N,). Numpy
    /// arrays or sequences of numbers.
    fn record(&mut self, py: Python<'_>, epoch: u32, tasks: &Bound<'_, PyAny>, scores: &Bound<'_, PyAny>) -> PyResult<()> {
        let dim = self.dim();
        let tasks = float_array(py, "tasks", tasks)?;
        let scores = float_array(py, "scores", scores)?;
        let shape = tasks.shape();
        let n = shape.first().copied().unwrap_or(0);
        let shaped = match shape.len() {
            1 => dim == 1,
            2 => shape[1] == dim,
            _ => false,
        };
        if !shaped {
            return Err(bad_argument(
                py,
                format!("tasks must have shape (N, {dim}){}, not {shape:?}", if dim == 1 { " or (N,)" } else { "" }),
            ));
        }
        if scores.ndim() != 1 {
            return Err(bad_argument(py, format!("scores must have shape (N,), not {:?}", scores.shape())));
        }
        if n > MAX_TASKS {
            return Err(raise(py, Error::LengthOverCapacity));
        }
        let (tasks, scores) = (tasks.try_readonly()?, scores.try_readonly()?);
        let (coords, scores) = (tasks.as_array(), scores.as_array());
        let mut points: [Point; MAX_TASKS] = [[0.0; MAX_DIM]; MAX_TASKS];
        for (i, point) in points[..n].iter_mut().enumerate() {
            for (k, c) in point[..dim].iter_mut().enumerate() {
                *c = if shape.len() == 1 { coords[[i]] } else { coords[[i, k]] };
            }
        }
        let scores: Vec<f64> = scores.iter().copied().collect();
        self.core.record(epoch, &points[..n], &scores).map_err(|e| raise(py, e))
    }

    /// Approach I's regions in force: a dict of m1, m2, expansions and tau_mean.
    /// CallOrderError (kind no_regions) before epoch 0 is recorded or for a
    /// strategy without regions.
    fn regions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let regions = self.core.regions().map_err(|e| raise(py, e))?;
        let tau_mean = self.core.tau_mean().map_err(|e| raise(py, e))?;
        let d = PyDict::new(py);
        d.set_item("m1", regions.m1)?;
        d.set_item("m2", regions.m2)?;
        d.set_item("expansions", regions.expansions)?;
        d.set_item("tau_mean", tau_mean)?;
        Ok(d)
    }

    /// The region ("easy", "middle" or "difficult") a task lies in now.
    fn region_of(&self, py: Python<'_>, task: &Bound<'_, PyAny>) -> PyResult<&'static str> {
        let array = float_array(py, "task", task)?;
        let dim = self.dim();
        let readonly = array.try_readonly()?;
        let values: Vec<f64> = readonly.as_array().iter().copied().collect();
        if values.len() != dim {
            return Err(bad_argument(py, format!("task must have {dim} coordinate(s), not {}", values.len())));
        }
        let mut point = [0.0; MAX_DIM];
        point[..dim].copy_from_slice(&values);
        Ok(self.core.region_of(point).name())
    }

    /// Per-bin f, the epoch-weighted score filled by the spline: shape `bins`.
    fn f<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.per_bin(py, self.core.f())
    }

    /// Per-bin f̄, f min-max normalised: shape `bins`.
    fn f_bar<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut out = vec![0.0; self.core.space().bin_count()];
        self.core.f_bar(&mut out).map_err(|e| raise(py, e))?;
        self.per_bin(py, &out)
    }

    /// The distribution over bins of a prioritised draw from `region`
    /// ("all", "easy", "middle" or "difficult"): shape `bins`, summing to 1
    /// (or all 0 for a region of zero measure).
    #[pyo3(signature = (region="all"))]
    fn p<'py>(&self, py: Python<'py>, region: &str) -> PyResult<Bound<'py, PyAny>> {
        let region = Region::selection_from_name(region).map_err(|e| raise(py, e))?;
        let mut out = vec![0.0; self.core.space().bin_count()];
        self.core.probabilities(region, &mut out).map_err(|e| raise(py, e))?;
        self.per_bin(py, &out)
    }

    /// The difficulty of each bin's centre: shape `bins`.
    fn bin_difficulty<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let space = self.core.space();
        let values: Vec<f64> = (0..space.bin_count()).map(|b| space.bin_difficulty(b)).collect();
        self.per_bin(py, &values)
    }

    /// The engine's snapshot (SPEC §6): `Engine.restore(engine.save())` continues bit for bit.
    fn save<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut buffer = [0u8; MAX_SNAPSHOT_LEN];
        let n = self.core.save(&mut buffer).map_err(|e| raise(py, e))?;
        Ok(PyBytes::new(py, &buffer[..n]))
    }

    /// An engine from a snapshot of `save`; SnapshotError if it is not a valid one.
    #[staticmethod]
    fn restore(py: Python<'_>, snapshot: &[u8]) -> PyResult<Self> {
        let mut core = Box::new(Core::PLACEHOLDER);
        core.restore_in_place(snapshot).map_err(|e| raise(py, e))?;
        Ok(Engine::from_core(core))
    }

    /// Pickling goes through the snapshot.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyBytes>,))> {
        let restore = py.get_type::<Engine>().getattr("restore")?;
        Ok((restore, (self.save(py)?,)))
    }

    fn __copy__(&self) -> Self {
        Engine::from_core(self.core.clone())
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        Engine::from_core(self.core.clone())
    }

    /// Equal engines draw the same tasks from here on.
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<Engine>().is_ok_and(|o| *o.borrow().core == *self.core)
    }

    fn __repr__(&self) -> String {
        let c = self.core.config();
        let space = if c.kind == SpaceKind::Box {
            let dim = c.boxed.dim as usize;
            format!("low={:?}, high={:?}, easy={:?}", &c.boxed.low[..dim], &c.boxed.high[..dim], &c.boxed.easy[..dim])
        } else {
            format!("tau_min={:?}, tau_max={:?}", c.tau_min, c.tau_max)
        };
        format!(
            "Engine(kind={:?}, strategy={:?}, {space}, tasks_per_epoch={}, n_epoch={}, seed={}; epoch {}{})",
            c.kind.name(),
            c.strategy.name(),
            c.tasks_per_epoch,
            c.n_epoch,
            c.seed,
            self.core.epoch(),
            if self.core.awaiting_record() { ", awaiting its record" } else { "" }
        )
    }
}

/// The engine's capacities and version, as the C header states them.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Engine>()?;
    m.add("EngineError", py.get_type::<EngineError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("CallOrderError", py.get_type::<CallOrderError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    m.add("SnapshotError", py.get_type::<SnapshotError>())?;
    m.add("MAX_TASKS", MAX_TASKS)?;
    m.add("MAX_BINS_PER_AXIS", rmrl_gts_core::MAX_BINS_PER_AXIS)?;
    m.add("MAX_BINS", rmrl_gts_core::MAX_BINS)?;
    m.add("MAX_DIM", MAX_DIM)?;
    m.add("MAX_SNAPSHOT_LEN", MAX_SNAPSHOT_LEN)?;
    m.add("SNAPSHOT_VERSION", rmrl_gts_core::SNAPSHOT_VERSION)?;
    m.add("VERSION", rmrl_gts_core::VERSION)?;
    // The names the engine accepts, from the core's one table of each.
    m.add("SPACE_KINDS", PyTuple::new(py, SpaceKind::NAMES)?)?;
    m.add("STRATEGIES", PyTuple::new(py, Strategy::NAMES)?)?;
    m.add("WEIGHT_MODES", PyTuple::new(py, WeightMode::NAMES)?)?;
    m.add("INTERPOLATIONS", PyTuple::new(py, Interpolation::NAMES)?)?;
    let mut regions = vec![Region::WHOLE_BOX];
    regions.extend_from_slice(Region::NAMES);
    m.add("REGIONS", PyTuple::new(py, regions)?)?;
    m.add("ERROR_KINDS", PyTuple::new(py, Error::ALL.iter().map(|e| e.kind()))?)?;
    Ok(())
}
