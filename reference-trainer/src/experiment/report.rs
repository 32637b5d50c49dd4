//! A comparison of two strategies over seeds, as SPEC §8 reports it: the
//! paper's numbers beside ours (metrics of the seed-averaged scores), then
//! per-seed paired differences, sign agreement, a 95% bootstrap interval and
//! the verdict on the paper's claim.

use crate::algorithm::env::EnvKind;
use crate::algorithm::env::navigation_3d_box;
use crate::error::{Result, invalid};
use crate::experiment::metrics::{
    SeedBand, average_over_seeds, mean_score_over, navigation_3d_summary, navigation_summary, velocity_metrics,
};
use crate::experiment::plots::seeds;
use crate::experiment::stats::{Direction, MIN_INTERVAL_SEEDS, Paired, Verdict, paired};
use crate::train::config::RunConfig;
use crate::train::config::{Label, by_name};
use crate::train::eval::EvalRecord;
use rmrl_gts_core::{Interpolation, Strategy, WeightMode};
use serde::Serialize;

/// Where no test velocity up to 5.0 scores below 0, "the smallest v with a
/// negative score" (either reading) is taken as one grid step past the test range.
const NO_NEGATIVE_V: f64 = 5.05;

/// The paper's numbers for one metric (SPEC §8, N_epoch = 1000; the biases from
/// the paper's Tables 1 and 2).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Reference {
    pub maml: f64,
    pub rmrl_gts: f64,
}

/// What the paper claims of one metric.
#[derive(Clone, Copy, Debug)]
enum Claim {
    /// Its tables (N_epoch 1000): RMRL-GTS against MAML, both numbers given.
    Table(Reference),
    /// Fig. 6 and its text (Ant-Vel, N_epoch 200): of MAML, Approach I, Approach II and
    /// RMRL-GTS, RMRL-GTS "shows the highest scores for high target velocity v (v ≳ 1.5)";
    /// no numbers.
    HighestOfTheFour,
}

impl Claim {
    /// The paper's numbers (its tables give them) and the claim a row answers; `table` is
    /// the benchmark's table.
    fn for_row(self, table: &'static str) -> (Option<Reference>, RowClaim) {
        match self {
            Claim::Table(p) => (Some(p), RowClaim { direction: Direction::of(p.maml, p.rmrl_gts), source: table, setting: "N_epoch 1000" }),
            Claim::HighestOfTheFour => (
                None,
                RowClaim { direction: Direction::Higher, source: "Fig. 6", setting: "Ant-Vel at N_epoch 200, a direction without numbers" },
            ),
        }
    }
}

/// The lowest v of the paper's "high target velocity" (Fig. 6's text: v ≳ 1.5).
const HIGH_V: f64 = 1.5;

/// A claim a row's verdict answers: its direction and where the paper makes it.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct RowClaim {
    pub direction: Direction,
    pub source: &'static str,
    /// The setting the paper makes it in.
    pub setting: &'static str,
}

/// The metrics of one benchmark, by name, with the paper's claim where it makes one.
fn metric_names(env: EnvKind, half_width: f64) -> Vec<(&'static str, Option<Claim>)> {
    let r = |maml, rmrl_gts| Some(Claim::Table(Reference { maml, rmrl_gts }));
    let high_v = ("mean_1.5_5", Some(Claim::HighestOfTheFour));
    match env {
        EnvKind::Navigation => {
            let reference = match half_width {
                0.5 => r(-204.40, -198.27),
                1.0 => r(-173.42, -169.72),
                2.0 => r(-149.85, -141.67),
                _ => None,
            };
            vec![("mean_post", reference)]
        }
        // Beyond the paper: no claim, the statistics only.
        EnvKind::Navigation3d => vec![("mean_post", None)],
        EnvKind::AntVel => vec![
            ("highest_score", r(87.41, 71.71)),
            ("v_at_highest", r(0.65, 0.90)),
            ("mean_0_3", r(44.51, 44.08)),
            ("mean_0_5", r(-33.82, -15.30)),
            high_v,
            ("variance_0_3", r(1168.51, 354.19)),
            ("bias_at_0", r(-60.60, -49.72)),
            ("bias_at_1", r(-22.49, -7.65)),
            ("bias_at_2", r(-47.53, -20.57)),
            ("bias_at_3", r(-115.62, -69.13)),
            ("min_v_negative", r(2.50, 3.05)),
            // The same numbers of the paper's, read as its prose asks (issue 32).
            ("first_v_negative_past_peak", r(2.50, 3.05)),
        ],
        EnvKind::HalfcheetahVel => vec![
            ("highest_score", r(85.16, 73.46)),
            ("v_at_highest", r(0.40, 0.85)),
            ("mean_0_3", r(45.52, 42.73)),
            ("mean_0_5", r(-27.46, -6.12)),
            high_v,
            ("variance_0_3", r(748.09, 195.06)),
            ("bias_at_0", r(-35.78, -60.50)),
            ("bias_at_1", r(-29.69, -8.75)),
            ("bias_at_2", r(-25.92, -31.31)),
            ("bias_at_3", r(-113.05, -45.61)),
            ("min_v_negative", r(2.75, 3.30)),
            ("first_v_negative_past_peak", r(2.75, 3.30)),
        ],
    }
}

/// The named metrics of one evaluation (after adaptation), in `metric_names` order.
fn metrics(config: &RunConfig, records: &[EvalRecord]) -> Vec<f64> {
    match config.env {
        EnvKind::Navigation => vec![navigation_summary(records, config.half_width).mean_post],
        EnvKind::Navigation3d => vec![navigation_3d_summary(config.half_width, records).mean_post],
        _ => {
            let curve: Vec<(f64, f64)> = records.iter().map(|r| (r.task_x, r.post)).collect();
            let m = velocity_metrics(&curve);
            let min_v_negative = m.min_v_negative.unwrap_or(NO_NEGATIVE_V);
            vec![
                m.highest_score,
                m.v_at_highest,
                m.mean_0_3,
                m.mean_0_5,
                mean_score_over(&curve, HIGH_V, 5.0),
                m.variance_0_3,
                m.bias_at_0,
                m.bias_at_1,
                m.bias_at_2,
                m.bias_at_3,
                min_v_negative,
                m.first_v_negative_past_peak.unwrap_or(NO_NEGATIVE_V),
            ]
        }
    }
}

/// SPEC §8's metrics of one evaluation (after adaptation), by name.
pub fn named_metrics(config: &RunConfig, records: &[EvalRecord]) -> Vec<(&'static str, f64)> {
    metric_names(config.env, config.half_width).into_iter().map(|(name, _)| name).zip(metrics(config, records)).collect()
}

/// One metric's row of the report. In JSON, a row where the paper makes no
/// claim carries no direction, agreement, p or verdict: only the differences
/// and their interval, which need no direction.
#[derive(Clone, Debug)]
pub struct Row {
    pub metric: &'static str,
    /// The paper's numbers, where it gives them.
    pub paper: Option<Reference>,
    /// The paper's claim on this pair of strategies, if it makes one.
    pub claim: Option<RowClaim>,
    /// The metric of the per-task mean over seeds, baseline and candidate.
    pub baseline: f64,
    pub candidate: f64,
    pub baseline_per_seed: Vec<f64>,
    pub candidate_per_seed: Vec<f64>,
    /// The paired statistics; their verdict stands only where the paper makes a claim.
    pub stats: Paired,
}

impl Serialize for Row {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        /// `Paired` as a row gives it: the direction-bound fields only where claimed.
        struct Stats<'a>(&'a Paired, bool);
        impl Serialize for Stats<'_> {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> std::result::Result<S::Ok, S::Error> {
                let Stats(p, claimed) = *self;
                let mut out = serializer.serialize_struct("Paired", if claimed { 8 } else { 4 })?;
                out.serialize_field("differences", &p.differences)?;
                out.serialize_field("mean_difference", &p.mean_difference)?;
                out.serialize_field("interval_low", &p.interval_low)?;
                out.serialize_field("interval_high", &p.interval_high)?;
                if claimed {
                    out.serialize_field("agreeing_seeds", &p.agreeing_seeds)?;
                    out.serialize_field("sign_flip_p", &p.sign_flip_p)?;
                    out.serialize_field("claim", &p.claim)?;
                    out.serialize_field("verdict", &p.verdict)?;
                }
                out.end()
            }
        }
        let mut out = serializer.serialize_struct("Row", 8)?;
        out.serialize_field("metric", self.metric)?;
        out.serialize_field("paper", &self.paper)?;
        out.serialize_field("claim", &self.claim)?;
        out.serialize_field("baseline", &self.baseline)?;
        out.serialize_field("candidate", &self.candidate)?;
        out.serialize_field("baseline_per_seed", &self.baseline_per_seed)?;
        out.serialize_field("candidate_per_seed", &self.candidate_per_seed)?;
        out.serialize_field("stats", &Stats(&self.stats, self.claim.is_some()))?;
        out.end()
    }
}

impl Row {
    pub fn verdict(&self) -> Option<Verdict> {
        self.claim.map(|_| self.stats.verdict)
    }
}

/// The whole comparison.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    pub env: EnvKind,
    pub half_width: f64,
    pub epochs: u32,
    #[serde(with = "by_name")]
    pub baseline: Strategy,
    #[serde(with = "by_name")]
    pub candidate: Strategy,
    /// How the report names each side: the strategy's label unless the caller names its arms.
    pub baseline_label: String,
    pub candidate_label: String,
    pub seeds: Vec<u64>,
    pub rows: Vec<Row>,
}

/// Evaluated runs of one strategy: (config, records) per seed.
pub type Runs = Vec<(RunConfig, Vec<EvalRecord>)>;

/// Pairs `baseline` and `candidate` by seed and compares every metric.
pub fn compare(mut baseline: Runs, mut candidate: Runs) -> Result<Report> {
    for runs in [&mut baseline, &mut candidate] {
        runs.sort_by_key(|(c, _)| c.seed);
    }
    let first = &baseline.first().ok_or_else(|| invalid!("no baseline run"))?.0;
    let same_setting = |c: &RunConfig| (c.env, c.epochs, c.half_width) == (first.env, first.epochs, first.half_width);
    if !baseline.iter().chain(&candidate).all(|(c, _)| same_setting(c)) {
        return Err(invalid!("compare runs of one benchmark, N_epoch and training box"));
    }
    let strategy = |runs: &Runs, side: &str| {
        let s = runs.first().ok_or_else(|| invalid!("no {side} run"))?.0.strategy;
        if runs.iter().all(|(c, _)| c.strategy == s) { Ok(s) } else { Err(invalid!("the {side} runs mix strategies")) }
    };
    let (baseline_strategy, candidate_strategy) = (strategy(&baseline, "baseline")?, strategy(&candidate, "candidate")?);
    let seeds: Vec<u64> = baseline.iter().map(|(c, _)| c.seed).collect();
    if candidate.iter().map(|(c, _)| c.seed).ne(seeds.iter().copied()) || seeds.windows(2).any(|w| w[0] == w[1]) {
        return Err(invalid!("baseline and candidate must have the same distinct seeds, one run each"));
    }
    let averaged = |runs: &Runs| -> Result<Vec<f64>> {
        let evals: Vec<Vec<EvalRecord>> = runs.iter().map(|(_, r)| r.clone()).collect();
        let mean: Vec<EvalRecord> = average_over_seeds(&evals)?.iter().map(SeedBand::mean).collect();
        Ok(metrics(first, &mean))
    };
    let per_seed = |runs: &Runs| -> Vec<Vec<f64>> { runs.iter().map(|(c, r)| metrics(c, r)).collect() };
    let (base_mean, cand_mean) = (averaged(&baseline)?, averaged(&candidate)?);
    let (base_seeds, cand_seeds) = (per_seed(&baseline), per_seed(&candidate));
    // The paper's claims are on RMRL-GTS with its epoch weights: its tables against
    // MAML, Fig. 6 against MAML and each approach alone. Other pairs get the statistics only.
    // (and the natural spline: the interpolations of SPEC §9 are not the paper's).
    let rmrl_gts = candidate_strategy == Strategy::RmrlGts
        && candidate.iter().all(|(c, _)| c.weight_mode == WeightMode::Paper && c.interpolation == Interpolation::NaturalSpline);
    let applies = |claim: &Claim| {
        rmrl_gts
            && match claim {
                Claim::Table(_) => baseline_strategy == Strategy::Uniform,
                Claim::HighestOfTheFour => {
                    matches!(baseline_strategy, Strategy::Uniform | Strategy::Approach1 | Strategy::Approach2)
                }
            }
    };
    let source = match first.env {
        EnvKind::AntVel => "Table 1",
        EnvKind::HalfcheetahVel => "Table 2",
        EnvKind::Navigation => "Table 3",
        EnvKind::Navigation3d => "no table: 3D navigation is beyond the paper",
    };
    let rows = metric_names(first.env, first.half_width)
        .into_iter()
        .enumerate()
        .map(|(i, (metric, claim))| {
            let (paper, claim) = claim.filter(applies).map(|c| c.for_row(source)).unzip();
            let paper = paper.flatten();
            let column = |seeds: &[Vec<f64>]| seeds.iter().map(|m| m[i]).collect::<Vec<f64>>();
            let (b, c) = (column(&base_seeds), column(&cand_seeds));
            Row {
                metric,
                paper,
                claim,
                baseline: base_mean[i],
                candidate: cand_mean[i],
                stats: paired(&b, &c, claim.map_or(Direction::Higher, |c| c.direction)),
                baseline_per_seed: b,
                candidate_per_seed: c,
            }
        })
        .collect();
    Ok(Report {
        env: first.env,
        half_width: first.half_width,
        epochs: first.epochs,
        baseline: baseline_strategy,
        candidate: candidate_strategy,
        baseline_label: baseline_strategy.label().into(),
        candidate_label: candidate_strategy.label().into(),
        seeds,
        rows,
    })
}

impl Report {
    /// The report as a Markdown table.
    pub fn markdown(&self) -> String {
        let box_name = match self.env {
            EnvKind::Navigation => format!("[-{0}, {0}]²", self.half_width),
            EnvKind::Navigation3d => {
                let b = navigation_3d_box(self.half_width);
                format!("[{}, {}] × [{}, {}] × [{}, {}]", b.low[0], b.high[0], b.low[1], b.high[1], b.low[2], b.high[2])
            }
            _ => format!("v ∈ [0, {}]", self.half_width),
        };
        let (b, c) = (&self.baseline_label, &self.candidate_label);
        // The paper's columns are its strategies at its N_epoch, whatever the arms are called.
        let (pb, pc) = (self.baseline.label(), self.candidate.label());
        let mut sources: Vec<String> = Vec::new();
        for row in &self.rows {
            let Some(claim) = row.claim else { continue };
            let source = format!("{}, {}", claim.source, claim.setting);
            if !sources.contains(&source) {
                sources.push(source);
            }
        }
        let paper =
            if sources.is_empty() { "The paper makes no claim on this pair".into() } else { format!("Paper: {}", sources.join("; ")) };
        let mut out = format!(
            "{}, training box {box_name}, N_epoch {}: {c} against {b}, seeds {:?}.\n\
             Ours: the metric of the per-task mean over seeds (SPEC §8). {paper}.\n\
             Differences are {c} − {b} per seed (same seed, same evaluation streams); the interval is a\n\
             95% percentile bootstrap of their mean, drawn from {MIN_INTERVAL_SEEDS} seeds on (below, it is only their\n\
             range, and nothing is settled); the verdict is SPEC §8's. Beside it, p is the exact\n\
             one-sided sign-flip test's in the paper's direction: the share of the 2ⁿ sign choices for the\n\
             n differences whose sum goes at least as far that way (never below 1/2ⁿ: 1/32 for five seeds).\n\n",
            self.env.label(),
            self.epochs,
            self.seeds
        );
        // Where the paper says nothing on the pair, its columns would be empty (and, for two
        // arms of one strategy, both headed by that strategy's name): leave them out.
        let claims = !sources.is_empty();
        out += &if claims {
            format!(
                "| metric | paper {pb} | paper {pc} | ours {b} | ours {c} | per-seed differences | seeds agreeing | 95% interval | sign-flip p | verdict |\n|---|---|---|---|---|---|---|---|---|---|\n"
            )
        } else {
            format!(
                "| metric | ours {b} | ours {c} | per-seed differences | seeds agreeing | 95% interval | sign-flip p | verdict |\n|---|---|---|---|---|---|---|---|\n"
            )
        };
        for row in &self.rows {
            let paper = |f: fn(&Reference) -> f64| row.paper.map_or("—".into(), |p| format!("{:.2}", f(&p)));
            // A claim without numbers says its direction in the candidate's column.
            let paper_candidate = match (row.paper, row.claim) {
                (None, Some(claim)) => format!("{} ({})", claim.direction.word(), claim.source),
                _ => paper(|p| p.rmrl_gts),
            };
            let differences: Vec<String> = row.stats.differences.iter().map(|d| format!("{d:+.2}")).collect();
            let n = row.stats.differences.len();
            let interval = if row.stats.interval_low.is_nan() {
                format!("— ({})", seeds(n))
            } else {
                format!("[{:+.2}, {:+.2}]", row.stats.interval_low, row.stats.interval_high)
            };
            let (agreeing, p, verdict) = match row.verdict() {
                Some(v) => (format!("{} of {n}", row.stats.agreeing_seeds), sign_flip_text(row.stats.sign_flip_p, n), v.label()),
                None => ("—".into(), "—".into(), "no claim"),
            };
            let paper_columns = if claims { format!(" {} | {} |", paper(|p| p.maml), paper_candidate) } else { String::new() };
            out += &format!(
                "| {} |{paper_columns} {:.2} | {:.2} | {} | {agreeing} | {interval} | {p} | {verdict} |\n",
                row.metric,
                row.baseline,
                row.candidate,
                differences.join(" ")
            );
        }
        out
    }
}

/// An exact sign-flip p as the count of sign choices it is: "2/32".
fn sign_flip_text(p: f64, n: usize) -> String {
    if p.is_nan() {
        return "—".into();
    }
    let patterns = 1u64 << n;
    format!("{}/{patterns}", (p * patterns as f64).round())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn runs(strategy: Strategy, seeds: &[u64], offset: f64) -> Runs {
        seeds
            .iter()
            .map(|&seed| {
                let config = RunConfig { strategy, seed, ..RunConfig::for_env(EnvKind::Navigation) };
                // Two test goals scoring (−10 − seed + offset, −20 − seed + offset): mean −15 − seed + offset.
                let r = |x: f64, post: f64| EvalRecord { task_x: x, task_y: 0.0, task_z: None, pre: 0.0, post };
                (config, vec![r(0.0, -10.0 - seed as f64 + offset), r(1.0, -20.0 - seed as f64 + offset)])
            })
            .collect()
    }

    #[test]
    fn a_uniform_gain_of_two_over_five_seeds_is_reproduced() {
        let report = compare(runs(Strategy::Uniform, &[0, 1, 2, 3, 4], 0.0), runs(Strategy::RmrlGts, &[4, 3, 2, 1, 0], 2.0)).unwrap();
        let row = &report.rows[0];
        assert_eq!(row.metric, "mean_post");
        // Seed-averaged: −15 − 2 = −17 for MAML, −15 for RMRL-GTS; paper at L = 0.5.
        assert_eq!((row.baseline, row.candidate), (-17.0, -15.0));
        assert_eq!(row.stats.differences, vec![2.0; 5]);
        assert_eq!(row.verdict(), Some(Verdict::Reproduced));
        assert!(report.markdown().contains(
            "| mean_post | -204.40 | -198.27 | -17.00 | -15.00 | +2.00 +2.00 +2.00 +2.00 +2.00 | 5 of 5 | [+2.00, +2.00] | 1/32 | reproduced |"
        ));
    }

    /// Velocity runs scoring `level` + 20 on v < 1.5 and `level` + `high` on v ≥ 1.5 (v = 0, 0.5, …, 5), per seed.
    fn velocity_runs(strategy: Strategy, high: &[f64], level: f64) -> Runs {
        high.iter()
            .enumerate()
            .map(|(seed, &h)| {
                let config = RunConfig { strategy, seed: seed as u64, ..RunConfig::for_env(EnvKind::HalfcheetahVel) };
                let records = (0..=10)
                    .map(|i| 0.5 * f64::from(i))
                    .map(|v| EvalRecord { task_x: v, task_y: 0.0, task_z: None, pre: 0.0, post: level + if v < HIGH_V { 20.0 } else { h } })
                    .collect();
                (config, records)
            })
            .collect()
    }

    #[test]
    fn fig6s_claim_is_judged_against_each_approach_and_maml_on_high_velocities_only() {
        let row = |report: &Report, metric: &str| report.rows.iter().find(|r| r.metric == metric).unwrap().clone();
        // RMRL-GTS 3, 1, 2, 2 above Approach II on v ≥ 1.5 (8 of the 11 tasks), the same below.
        let report =
            compare(velocity_runs(Strategy::Approach2, &[0.0; 4], 0.0), velocity_runs(Strategy::RmrlGts, &[3.0, 1.0, 2.0, 2.0], 0.0))
                .unwrap();
        let high = row(&report, "mean_1.5_5");
        assert_eq!(high.stats.differences, vec![3.0, 1.0, 2.0, 2.0]);
        assert_eq!((high.baseline, high.candidate), (0.0, 2.0));
        assert_eq!(high.verdict(), Some(Verdict::Reproduced));
        assert!(report.rows.iter().filter(|r| r.metric != "mean_1.5_5").all(|r| r.verdict().is_none()), "Table 2 is on MAML only");
        let markdown = report.markdown();
        assert!(markdown.contains("| mean_1.5_5 | — | higher (Fig. 6) | 0.00 | 2.00 | +3.00 +1.00 +2.00 +2.00 | 4 of 4 |"), "{markdown}");
        assert!(markdown.contains("Paper: Fig. 6, Ant-Vel at N_epoch 200, a direction without numbers."), "{markdown}");
        // Against MAML both the table's claims and Fig. 6's stand: RMRL-GTS 0.5 higher below
        // v = 1.5 and 0.5 lower from there does not reproduce Fig. 6's.
        let report = compare(velocity_runs(Strategy::Uniform, &[0.0; 3], 0.0), velocity_runs(Strategy::RmrlGts, &[-1.0; 3], 0.5)).unwrap();
        assert_eq!(row(&report, "mean_1.5_5").verdict(), Some(Verdict::NotReproduced));
        assert_eq!(row(&report, "mean_0_5").paper.map(|p| p.rmrl_gts), Some(-6.12));
        assert!(report.markdown().contains("Paper: Table 2, N_epoch 1000; Fig. 6, Ant-Vel at N_epoch 200"));
        // Approach I against Approach II: no claim at all.
        let report =
            compare(velocity_runs(Strategy::Approach2, &[0.0; 2], 0.0), velocity_runs(Strategy::Approach1, &[1.0; 2], 0.0)).unwrap();
        assert!(report.rows.iter().all(|r| r.verdict().is_none()));
        let markdown = report.markdown();
        assert!(markdown.contains("The paper makes no claim on this pair."));
        // No paper columns where the paper has nothing to put in them.
        assert!(!markdown.contains("| paper "), "{markdown}");
        assert!(markdown.contains("| metric | ours Approach II | ours Approach I | per-seed differences |"), "{markdown}");
        assert!(markdown.contains("| mean_1.5_5 | 0.00 | 1.00 | +1.00 +1.00 | — |"), "{markdown}");
    }

    #[test]
    fn unpaired_or_mixed_runs_are_refused() {
        let base = || runs(Strategy::Uniform, &[0, 1], 0.0);
        assert!(compare(base(), runs(Strategy::RmrlGts, &[0, 2], 0.0)).is_err());
        let mut mixed = runs(Strategy::RmrlGts, &[0, 1], 0.0);
        mixed[1].0.strategy = Strategy::Approach1;
        assert!(compare(base(), mixed).is_err());
        // A pair without a paper claim gets statistics but no verdict.
        let report = compare(base(), runs(Strategy::Approach1, &[0, 1], 1.0)).unwrap();
        assert_eq!(report.rows[0].verdict(), None);
        assert!(report.markdown().contains("no claim"));
    }
}
