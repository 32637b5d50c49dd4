//! A run's configuration: SPEC §7's defaults, overridable from a TOML file and the CLI.

use crate::algorithm::env::EnvKind;
use crate::algorithm::maml::Hyper;
use crate::error::{Error, Result, engine, invalid};
use rmrl_gts_core::{Config, Interpolation, SpaceKind, Strategy, WeightMode};
use serde::{Deserialize, Serialize};

/// The name the paper's figures give a strategy.
pub trait Label {
    fn label(self) -> &'static str;
}

impl Label for Strategy {
    fn label(self) -> &'static str {
        match self {
            Strategy::Uniform => "MAML (uniform)",
            Strategy::Approach1 => "Approach I",
            Strategy::Approach2 => "Approach II",
            Strategy::RmrlGts => "RMRL-GTS",
        }
    }
}

/// Serde of the engine's enums by their names in the core's one table
/// ([`Named`](rmrl_gts_core::Named)): `#[serde(with = "by_name")]`. An unknown name is refused
/// with the names it may be, as serde's derived enums refuse it.
pub mod by_name {
    use rmrl_gts_core::Named;
    use serde::de::Error as _;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<T: Named, S: Serializer>(value: &T, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(value.name())
    }

    pub fn deserialize<'de, T: Named, D: Deserializer<'de>>(deserializer: D) -> Result<T, D::Error> {
        let name = String::deserialize(deserializer)?;
        T::from_name(&name).map_err(|_| D::Error::unknown_variant(&name, T::NAMES))
    }
}

/// Everything that determines a run. Same config, same results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    pub env: EnvKind,
    /// How each epoch's tasks are drawn.
    #[serde(with = "by_name")]
    pub strategy: Strategy,
    /// How a bin's scores are weighted by epoch.
    #[serde(with = "by_name")]
    pub weight_mode: WeightMode,
    /// How bins without records are filled (SPEC §9): the paper's natural spline,
    /// `pchip` or `linear`. Left out of a written config when it is the paper's, so
    /// configs written before the field existed read and write back unchanged.
    #[serde(with = "by_name", skip_serializing_if = "is_natural_spline")]
    pub interpolation: Interpolation,
    /// N_epoch: meta-iterations, and the length of Approach I's schedule.
    pub epochs: u32,
    /// N: tasks per epoch.
    pub tasks: u32,
    /// N_samples: episodes per task and phase.
    pub episodes: usize,
    pub horizon: usize,
    /// L of the [−L, L]² box (navigation) or the top velocity (velocity tasks).
    pub half_width: f64,
    pub hidden: Vec<usize>,
    pub n_interval: u32,
    pub bin_width: f64,
    pub delta: f64,
    pub seed: u64,
    pub checkpoint_every: u32,
    pub hyper: Hyper,
}

fn is_natural_spline(mode: &Interpolation) -> bool {
    *mode == Interpolation::NaturalSpline
}

impl Default for RunConfig {
    fn default() -> Self {
        RunConfig {
            env: EnvKind::Navigation,
            strategy: Strategy::RmrlGts,
            weight_mode: WeightMode::Paper,
            interpolation: Interpolation::NaturalSpline,
            epochs: 200,
            tasks: 20,
            episodes: 20,
            horizon: 100,
            half_width: 0.5,
            hidden: vec![64, 64],
            n_interval: 10,
            bin_width: 0.1,
            delta: 0.1,
            seed: 0,
            checkpoint_every: 10,
            hyper: Hyper::default(),
        }
    }
}

impl RunConfig {
    /// SPEC §7's defaults for a benchmark: 20 tasks in [−0.5, 0.5]² for navigation,
    /// 40 tasks with v ∈ [0, 3] for the velocity tasks.
    pub fn for_env(env: EnvKind) -> Self {
        match env {
            EnvKind::Navigation => RunConfig::default(),
            EnvKind::Navigation3d => RunConfig { env, ..RunConfig::default() },
            _ => RunConfig { env, tasks: 40, half_width: 3.0, ..RunConfig::default() },
        }
    }

    /// Parses a TOML config; fields it leaves out take `for_env` of its `env`.
    pub fn from_toml(text: &str) -> Result<Self> {
        let file: toml::Table = toml::from_str(text).map_err(|e| Error::Invalid(e.to_string()))?;
        let env: EnvKind = match file.get("env") {
            Some(v) => v.clone().try_into().map_err(|e: toml::de::Error| Error::Invalid(e.to_string()))?,
            None => EnvKind::Navigation,
        };
        let mut merged = toml::Table::try_from(RunConfig::for_env(env)).map_err(|e| Error::Invalid(e.to_string()))?;
        for (key, value) in file {
            match (merged.get_mut(&key), value) {
                (Some(toml::Value::Table(base)), toml::Value::Table(over)) => base.extend(over),
                (_, value) => {
                    merged.insert(key, value);
                }
            }
        }
        merged.try_into().map_err(|e: toml::de::Error| Error::Invalid(e.to_string()))
    }

    /// Checks every field, the engine's config and the hyperparameters
    /// included; the first failure is named in one line.
    pub fn validate(&self) -> Result<()> {
        let counts: [(&str, bool); 6] = [
            ("epochs", self.epochs >= 1),
            ("tasks", self.tasks >= 1),
            ("episodes", self.episodes >= 1),
            ("horizon", self.horizon >= 1),
            ("checkpoint_every", self.checkpoint_every >= 1),
            ("every hidden layer's width", self.hidden.iter().all(|&h| h >= 1)),
        ];
        if let Some((name, _)) = counts.iter().find(|(_, ok)| !ok) {
            return Err(invalid!("{name} must be at least 1"));
        }
        if !(self.half_width.is_finite() && self.half_width > 0.0) {
            return Err(invalid!("half_width must be a finite number > 0"));
        }
        self.engine_config().validate().map_err(engine("engine config"))?;
        self.hyper.validate()
    }

    /// The curriculum engine's configuration for this run (a box's every axis
    /// takes `bin_width`).
    pub fn engine_config(&self) -> Config {
        let mut config = Config {
            strategy: self.strategy,
            weight_mode: self.weight_mode,
            interpolation: self.interpolation,
            bin_width: self.bin_width,
            delta: self.delta,
            tasks_per_epoch: self.tasks,
            n_epoch: self.epochs,
            n_interval: self.n_interval,
            seed: self.seed,
            ..self.env.engine_config(self.half_width)
        };
        if config.kind == SpaceKind::Box {
            let dim = config.boxed.dim as usize;
            config.boxed.bin_width[..dim].fill(self.bin_width);
            config.bin_width = 0.0;
        }
        config
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_config_file_overrides_the_defaults_of_its_environment() {
        let c = RunConfig::from_toml("env = \"halfcheetah-vel\"\nseed = 4\n[hyper]\nmax_kl = 0.02\n").unwrap();
        assert_eq!((c.env, c.tasks, c.half_width, c.seed), (EnvKind::HalfcheetahVel, 40, 3.0, 4));
        assert_eq!((c.hyper.max_kl, c.hyper.fast_lr), (0.02, 0.1));
        let nav = RunConfig::from_toml("epochs = 7").unwrap();
        assert_eq!((nav.env, nav.tasks, nav.epochs), (EnvKind::Navigation, 20, 7));
        assert!(RunConfig::from_toml("colour = 1").is_err(), "unknown fields are refused");
        // A written config reads back to itself.
        let text = toml::to_string_pretty(&c).unwrap();
        assert_eq!(RunConfig::from_toml(&text).unwrap(), c);
        // The interpolation: by name, written only when it is not the paper's.
        assert!(!text.contains("interpolation"));
        let pchip = RunConfig::from_toml("interpolation = \"pchip\"").unwrap();
        assert_eq!((pchip.interpolation, pchip.engine_config().interpolation), (Interpolation::Pchip, Interpolation::Pchip));
        assert!(toml::to_string_pretty(&pchip).unwrap().contains("interpolation = \"pchip\""));
        let unknown = RunConfig::from_toml("interpolation = \"cubic\"").unwrap_err().to_string();
        assert!(unknown.contains("natural_spline, pchip, linear") || unknown.contains("natural_spline`, `pchip`"), "{unknown}");
    }
}
