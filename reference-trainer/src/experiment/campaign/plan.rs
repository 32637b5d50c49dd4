//! A plan file (`configs/paper/*.toml`): a benchmark's shared settings, its
//! arms and seeds, the comparisons and figures; checked whole when read, and
//! expanded to one run folder per arm and seed.

use crate::error::{Error, invalid};
use crate::experiment::io::{Result, io};
use crate::train::config::Label;
use crate::train::config::RunConfig;
use serde::Deserialize;
use std::fs;
use std::path::{Path, PathBuf};

/// A plan file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Plan {
    /// What the experiment is, in one line.
    pub title: String,
    /// The paper's claim this experiment tests, in its words; table.md quotes it.
    #[serde(default)]
    pub claim: String,
    pub seeds: Vec<u64>,
    /// RunConfig fields every arm shares, over SPEC §7's defaults for their `env`.
    #[serde(default)]
    pub base: toml::Table,
    #[serde(rename = "arm")]
    pub arms: Vec<Arm>,
    #[serde(default, rename = "compare")]
    pub comparisons: Vec<Comparison>,
    #[serde(default, rename = "figure")]
    pub figures: Vec<Figure>,
}

/// One setting of the experiment, run once per seed.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arm {
    /// Its folder name (letters, digits, `_`, `-`, `.`).
    pub name: String,
    /// How tables and figures name it (default: its strategy's label).
    pub label: Option<String>,
    /// Runs go by (stage, seed, plan order): a later stage starts when every
    /// run of the earlier ones is done, and within a stage every arm of a seed
    /// is done before the next seed, so a partial campaign is paired by seed.
    #[serde(default)]
    pub stage: u32,
    /// RunConfig fields over the plan's `base` (not `seed`: the plan's seeds are).
    #[serde(default)]
    pub config: toml::Table,
}

/// A paired comparison of two arms over the seeds both have evaluated.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Comparison {
    pub baseline: String,
    pub candidate: String,
}

/// A figure of the plan beyond each arm's own (its scores before and after
/// adaptation with a seed band, or its seed-averaged heat map: Figs. 4, 10).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, tag = "kind", rename_all = "snake_case")]
pub enum Figure {
    /// The training samples of one seed's run of each arm (Fig. 5).
    Samples { name: String, seed: u64, arms: Vec<String> },
    /// The arms' seed-mean scores after adaptation against task difficulty, with seed bands (Figs. 6, 7 and 9).
    Overlay { name: String, title: String, arms: Vec<String> },
    /// Seed-mean scores at the tasks of difficulty `at` against the arms' N_epoch, per strategy (Fig. 8).
    Epochs { name: String, title: String, arms: Vec<String>, at: Vec<f64> },
    /// The arms' training return after adaptation (epochs.csv) against the epoch,
    /// seed mean and range, with where its running mean peaks and how far it falls after.
    Training { name: String, title: String, arms: Vec<String> },
    /// How many epochs so far gave p = 0 only to bins no task had been drawn in
    /// (recomputed from training.csv: [`crate::experiment::curriculum`]), seed mean and range.
    Overshoot { name: String, title: String, arms: Vec<String> },
}

impl Figure {
    pub(crate) fn name(&self) -> &str {
        match self {
            Figure::Samples { name, .. }
            | Figure::Overlay { name, .. }
            | Figure::Epochs { name, .. }
            | Figure::Training { name, .. }
            | Figure::Overshoot { name, .. } => name,
        }
    }

    /// The stems of the files it writes in `figures/` (`STEM.png`, `.svg`, `.csv`):
    /// its name, or for the samples figure one `NAME-ARM` per arm.
    pub(crate) fn stems(&self) -> Vec<String> {
        match self {
            Figure::Samples { name, arms, .. } => arms.iter().map(|arm| format!("{name}-{arm}")).collect(),
            _ => vec![self.name().to_owned()],
        }
    }

    pub(crate) fn arms(&self) -> &[String] {
        match self {
            Figure::Samples { arms, .. }
            | Figure::Overlay { arms, .. }
            | Figure::Epochs { arms, .. }
            | Figure::Training { arms, .. }
            | Figure::Overshoot { arms, .. } => arms,
        }
    }
}

/// One run of the plan: an arm at a seed.
#[derive(Debug)]
pub struct PlannedRun {
    pub arm: usize,
    pub config: RunConfig,
    pub dir: PathBuf,
}

impl PlannedRun {
    pub(crate) fn name(&self, plan: &Plan) -> String {
        format!("{}/seed{}", plan.arms[self.arm].name, self.config.seed)
    }
}

fn folder_safe(name: &str) -> bool {
    !name.is_empty() && name != "." && name != ".." && name.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
}

/// `over` put over `base`, one level of sub-tables deep (as config files merge).
fn merged(base: &toml::Table, over: &toml::Table) -> toml::Table {
    let mut table = base.clone();
    for (key, value) in over {
        match (table.get_mut(key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => b.extend(o.clone()),
            _ => {
                table.insert(key.clone(), value.clone());
            }
        }
    }
    table
}

impl Plan {
    pub fn read(path: &Path) -> Result<Plan> {
        let text = fs::read_to_string(path).map_err(io(path))?;
        Plan::parse(&text).map_err(|e| e.context(path.display()))
    }

    /// Parses and checks a plan: every arm's config valid at every seed, one
    /// benchmark, names that are folders, references to arms that exist.
    pub fn parse(text: &str) -> Result<Plan> {
        let plan: Plan = toml::from_str(text).map_err(|e| Error::Invalid(e.to_string()))?;
        if plan.seeds.is_empty() || plan.arms.is_empty() {
            return Err(invalid!("a plan needs at least one seed and one [[arm]]"));
        }
        let mut seeds = plan.seeds.clone();
        seeds.sort_unstable();
        if seeds.windows(2).any(|w| w[0] == w[1]) {
            return Err(invalid!("the plan's seeds must be distinct"));
        }
        for (i, arm) in plan.arms.iter().enumerate() {
            if !folder_safe(&arm.name) {
                return Err(invalid!("arm name {:?}: use letters, digits, '_', '-' and '.'", arm.name));
            }
            if plan.arms[..i].iter().any(|a| a.name == arm.name) {
                return Err(invalid!("two arms are named {:?}", arm.name));
            }
        }
        if plan.base.contains_key("seed") || plan.arms.iter().any(|a| a.config.contains_key("seed")) {
            return Err(invalid!("`seed` is set by the plan's `seeds`, not in a config table"));
        }
        let configs = plan.arms.iter().map(|arm| plan.config(arm, plan.seeds[0])).collect::<Result<Vec<_>>>()?;
        if configs.iter().any(|c| c.env != configs[0].env) {
            return Err(invalid!("a plan is one benchmark: every arm must have the same env"));
        }
        for c in &plan.comparisons {
            let (b, k) = (plan.arm_index(&c.baseline)?, plan.arm_index(&c.candidate)?);
            let setting = |c: &RunConfig| (c.epochs, c.half_width);
            if b == k || setting(&configs[b]) != setting(&configs[k]) {
                return Err(invalid!("compare {} against {}: two arms of one N_epoch and training box", c.candidate, c.baseline));
            }
        }
        let mut stems: Vec<String> = Vec::new();
        for (i, figure) in plan.figures.iter().enumerate() {
            if !folder_safe(figure.name()) || plan.figures[..i].iter().any(|f| f.name() == figure.name()) {
                return Err(invalid!("figure name {:?}: distinct names of letters, digits, '_', '-' and '.'", figure.name()));
            }
            // Two figures writing one file would overwrite each other, and a
            // report pruning one figure would delete the other's.
            for stem in figure.stems() {
                if stems.contains(&stem) {
                    return Err(invalid!("figure {}: figures/{stem}.png would be written twice; name the figures apart", figure.name()));
                }
                stems.push(stem);
            }
            if figure.arms().is_empty() {
                return Err(invalid!("figure {}: name at least one arm", figure.name()));
            }
            for arm in figure.arms() {
                plan.arm_index(arm)?;
            }
            match figure {
                Figure::Samples { seed, name, .. } if !plan.seeds.contains(seed) => {
                    return Err(invalid!("figure {name}: seed {seed} is not one of the plan's"));
                }
                Figure::Epochs { at, name, .. } if at.is_empty() => return Err(invalid!("figure {name}: `at` names no task")),
                _ => {}
            }
        }
        Ok(plan)
    }

    pub(crate) fn arm_index(&self, name: &str) -> Result<usize> {
        self.arms.iter().position(|a| a.name == name).ok_or_else(|| invalid!("no arm is named {name:?}"))
    }

    /// The run config of `arm` at `seed`: SPEC §7's defaults, the plan's base, the arm's config.
    pub(crate) fn config(&self, arm: &Arm, seed: u64) -> Result<RunConfig> {
        let mut table = merged(&self.base, &arm.config);
        table.insert("seed".into(), toml::Value::Integer(i64::try_from(seed).map_err(|_| invalid!("seed {seed} is too large"))?));
        let text = toml::to_string(&table).map_err(|e| Error::Invalid(e.to_string()))?;
        let config = RunConfig::from_toml(&text).map_err(|e| e.context(format!("arm {}", arm.name)))?;
        config.validate().map_err(|e| e.context(format!("arm {}", arm.name)))?;
        Ok(config)
    }

    pub(crate) fn label(&self, arm: usize) -> String {
        let a = &self.arms[arm];
        a.label.clone().unwrap_or_else(|| self.config(a, self.seeds[0]).map_or_else(|_| a.name.clone(), |c| c.strategy.label().into()))
    }

    /// Every run, in the order a campaign trains them.
    pub fn expand(&self, out: &Path) -> Result<Vec<PlannedRun>> {
        let mut order: Vec<(u32, usize, usize)> = Vec::new();
        for (a, arm) in self.arms.iter().enumerate() {
            for s in 0..self.seeds.len() {
                order.push((arm.stage, s, a));
            }
        }
        order.sort_unstable();
        order
            .into_iter()
            .map(|(_, s, a)| {
                let arm = &self.arms[a];
                let seed = self.seeds[s];
                Ok(PlannedRun {
                    arm: a,
                    config: self.config(arm, seed)?,
                    dir: out.join("runs").join(&arm.name).join(format!("seed{seed}")),
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const PLAN: &str = r#"
title = "test"
seeds = [3, 1]
[base]
env = "navigation"
epochs = 4
[[arm]]
name = "uniform"
config = { strategy = "uniform" }
[[arm]]
name = "rmrl_gts-weighted_mean"
stage = 1
config = { strategy = "rmrl_gts", weight_mode = "weighted_mean", hyper = { max_kl = 0.02 } }
[[compare]]
baseline = "uniform"
candidate = "rmrl_gts-weighted_mean"
[[figure]]
kind = "samples"
name = "fig5"
seed = 1
arms = ["uniform"]
"#;

    #[test]
    fn a_plan_expands_to_one_run_per_arm_and_seed_in_stage_then_seed_order() {
        let plan = Plan::parse(PLAN).unwrap();
        let runs = plan.expand(Path::new("out")).unwrap();
        let names: Vec<String> = runs.iter().map(|r| r.name(&plan)).collect();
        assert_eq!(names, ["uniform/seed3", "uniform/seed1", "rmrl_gts-weighted_mean/seed3", "rmrl_gts-weighted_mean/seed1"]);
        let c = &runs[2].config;
        assert_eq!((c.epochs, c.seed, c.tasks, c.hyper.max_kl, c.hyper.fast_lr), (4, 3, 20, 0.02, 0.1));
        assert_eq!(runs[2].dir, Path::new("out/runs/rmrl_gts-weighted_mean/seed3"));
        assert_eq!(plan.label(0), "MAML (uniform)");
    }

    #[test]
    fn a_plan_with_a_mistake_is_refused_with_its_reason() {
        let cases = [
            (PLAN.replace("seeds = [3, 1]", "seeds = [3, 3]"), "distinct"),
            (PLAN.replace("name = \"uniform\"\n", "name = \"../x\"\n"), "letters"),
            (PLAN.replace("epochs = 4", "epochs = 4\nseed = 2"), "seed"),
            (PLAN.replace("candidate = \"rmrl_gts-weighted_mean\"", "candidate = \"nope\""), "no arm"),
            (PLAN.replace("seed = 1\n", "seed = 9\n"), "not one of"),
            (PLAN.replace("epochs = 4", "epochs = 0"), "epochs"),
            (PLAN.replace("stage = 1", "stage = 1\ncolour = 2"), "colour"),
            (PLAN.replace("kind = \"samples\"", "kind = \"samples\"\nextra = 1"), "extra"),
            (PLAN.replace("weight_mode = \"weighted_mean\"", "env = \"ant-vel\""), "one benchmark"),
            (format!("{PLAN}[[figure]]\nkind = \"training\"\nname = \"fig5\"\ntitle = \"t\"\narms = [\"uniform\"]\n"), "distinct names"),
            // The samples figure writes fig5-uniform.png: no other figure may be named so.
            (
                format!("{PLAN}[[figure]]\nkind = \"training\"\nname = \"fig5-uniform\"\ntitle = \"t\"\narms = [\"uniform\"]\n"),
                "written twice",
            ),
            // A samples figure naming an arm twice would write its panel twice.
            (PLAN.replace("arms = [\"uniform\"]", "arms = [\"uniform\", \"uniform\"]"), "written twice"),
            (PLAN.replace("name = \"fig5\"", "name = \"fig/5\""), "letters"),
        ];
        for (text, reason) in cases {
            let e = Plan::parse(&text).unwrap_err();
            assert!(e.to_string().contains(reason), "{reason}: {e}");
        }
    }
}
