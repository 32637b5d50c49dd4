//! SPEC §8's metrics of evaluated runs: Table 3's navigation means, the
//! velocity benchmarks' scores against v, and the averages over seeds that
//! come before every metric.

use crate::algorithm::env::navigation_3d_box;
use crate::error::{Result, invalid};
use crate::train::eval::EvalRecord;
use serde::{Deserialize, Serialize};

/// The paper's Table 3 metric and its pre-adaptation twin.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NavigationSummary {
    pub tasks: usize,
    /// Mean post-adaptation score over the test grid |x|, |y| ≤ 3.
    pub mean_post: f64,
    pub mean_pre: f64,
    /// The same means inside the training box only.
    pub mean_post_in_box: f64,
    pub mean_pre_in_box: f64,
}

pub fn navigation_summary(records: &[EvalRecord], half_width: f64) -> NavigationSummary {
    navigation_summary_in(records, |r| r.task_x.abs() <= half_width + 1e-9 && r.task_y.abs() <= half_width + 1e-9)
}

/// 3D navigation's means, "in the box" being its goal box
/// ([`navigation_3d_box`]), ends included.
pub fn navigation_3d_summary(half_width: f64, records: &[EvalRecord]) -> NavigationSummary {
    let b = navigation_3d_box(half_width);
    navigation_summary_in(records, |r| {
        let t = [r.task_x, r.task_y, r.task_z.unwrap_or(0.0)];
        (0..3).all(|i| b.low[i] - 1e-9 <= t[i] && t[i] <= b.high[i] + 1e-9)
    })
}

/// A navigation goal's difficulty, its Chebyshev distance from the start:
/// max(|x|, |y|) in 2D, max(|x|, |y|, |z|) in 3D (whose easy point is the start, scale 1).
pub fn goal_difficulty(r: &EvalRecord) -> f64 {
    r.task_x.abs().max(r.task_y.abs()).max(r.task_z.map_or(0.0, f64::abs))
}

/// The same means with the training box `inside` (3D navigation's box).
pub fn navigation_summary_in(records: &[EvalRecord], inside: impl Fn(&EvalRecord) -> bool) -> NavigationSummary {
    let mean = |rs: &[&EvalRecord], f: fn(&EvalRecord) -> f64| rs.iter().map(|r| f(r)).sum::<f64>() / rs.len().max(1) as f64;
    let all: Vec<&EvalRecord> = records.iter().collect();
    let inside: Vec<&EvalRecord> = records.iter().filter(|r| inside(r)).collect();
    NavigationSummary {
        tasks: records.len(),
        mean_post: mean(&all, |r| r.post),
        mean_pre: mean(&all, |r| r.pre),
        mean_post_in_box: mean(&inside, |r| r.post),
        mean_pre_in_box: mean(&inside, |r| r.pre),
    }
}

/// The paper's Tables 1 and 2 metrics over a score-per-velocity curve (SPEC §8).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VelocityMetrics {
    pub highest_score: f64,
    pub v_at_highest: f64,
    pub mean_0_3: f64,
    pub mean_0_5: f64,
    /// Population variance over v ∈ [0, 3].
    pub variance_0_3: f64,
    /// R(v) − max R at v = 0, 1, 2, 3 (negative, as the tables print it).
    pub bias_at_0: f64,
    pub bias_at_1: f64,
    pub bias_at_2: f64,
    pub bias_at_3: f64,
    /// The smallest v whose score is negative, if any (SPEC §8's literal reading).
    pub min_v_negative: Option<f64>,
    /// The smallest v above the peak's whose score is negative, if any: how far good
    /// scores reach into hard tasks, which the paper's prose asks. It differs from
    /// `min_v_negative` only for a curve already below 0 before its peak (at v = 0, say).
    #[serde(default)]
    pub first_v_negative_past_peak: Option<f64>,
}

/// The scores of (v, score) pairs with lo ≤ v ≤ hi (ends included, on the 0.05 grid).
fn scores_within(curve: &[(f64, f64)], lo: f64, hi: f64) -> impl Iterator<Item = f64> + '_ {
    curve.iter().filter(move |(v, _)| *v >= lo - 1e-9 && *v <= hi + 1e-9).map(|&(_, s)| s)
}

fn mean(values: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = values.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    sum / n.max(1) as f64
}

/// The mean score over lo ≤ v ≤ hi of (v, score) pairs.
pub fn mean_score_over(curve: &[(f64, f64)], lo: f64, hi: f64) -> f64 {
    mean(scores_within(curve, lo, hi))
}

/// Metrics of (v, score) pairs, v on the 0.05 grid.
pub fn velocity_metrics(curve: &[(f64, f64)]) -> VelocityMetrics {
    let (v_at_highest, highest_score) = curve.iter().copied().fold((f64::NAN, f64::NEG_INFINITY), |b, p| if p.1 > b.1 { p } else { b });
    let mean_0_3 = mean_score_over(curve, 0.0, 3.0);
    let variance_0_3 = mean(scores_within(curve, 0.0, 3.0).map(|s| (s - mean_0_3).powi(2)));
    let at = |v: f64| curve.iter().find(|(x, _)| (x - v).abs() < 1e-9).map_or(f64::NAN, |&(_, s)| s - highest_score);
    VelocityMetrics {
        highest_score,
        v_at_highest,
        mean_0_3,
        mean_0_5: mean_score_over(curve, 0.0, 5.0),
        variance_0_3,
        bias_at_0: at(0.0),
        bias_at_1: at(1.0),
        bias_at_2: at(2.0),
        bias_at_3: at(3.0),
        min_v_negative: curve.iter().filter(|(_, s)| *s < 0.0).map(|&(v, _)| v).reduce(f64::min),
        first_v_negative_past_peak: curve.iter().filter(|&&(v, s)| v > v_at_highest && s < 0.0).map(|&(v, _)| v).reduce(f64::min),
    }
}

/// The velocity evaluation's summary: metrics after and before adaptation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct VelocitySummary {
    pub tasks: usize,
    pub after_adaptation: VelocityMetrics,
    pub before_adaptation: VelocityMetrics,
}

pub fn velocity_summary(records: &[EvalRecord]) -> VelocitySummary {
    let curve = |f: fn(&EvalRecord) -> f64| records.iter().map(|r| (r.task_x, f(r))).collect::<Vec<_>>();
    VelocitySummary {
        tasks: records.len(),
        after_adaptation: velocity_metrics(&curve(|r| r.post)),
        before_adaptation: velocity_metrics(&curve(|r| r.pre)),
    }
}

/// Per-task mean over several runs' evaluations of the same tasks, with the
/// per-task minimum and maximum over runs (SPEC §8: average over seeds first).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SeedBand {
    pub task_x: f64,
    pub task_y: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task_z: Option<f64>,
    pub pre: f64,
    pub post: f64,
    pub post_min: f64,
    pub post_max: f64,
}

pub fn average_over_seeds(runs: &[Vec<EvalRecord>]) -> Result<Vec<SeedBand>> {
    let first = runs.first().ok_or_else(|| invalid!("no runs"))?;
    if runs.iter().any(|r| {
        r.len() != first.len() || r.iter().zip(first).any(|(a, b)| (a.task_x, a.task_y, a.task_z) != (b.task_x, b.task_y, b.task_z))
    }) {
        return Err(invalid!("the runs were evaluated on different tasks"));
    }
    let n = runs.len() as f64;
    Ok((0..first.len())
        .map(|i| {
            let posts = runs.iter().map(|r| r[i].post);
            SeedBand {
                task_x: first[i].task_x,
                task_y: first[i].task_y,
                task_z: first[i].task_z,
                pre: runs.iter().map(|r| r[i].pre).sum::<f64>() / n,
                post: posts.clone().sum::<f64>() / n,
                post_min: posts.clone().fold(f64::INFINITY, f64::min),
                post_max: posts.fold(f64::NEG_INFINITY, f64::max),
            }
        })
        .collect())
}

impl SeedBand {
    pub fn mean(&self) -> EvalRecord {
        EvalRecord { task_x: self.task_x, task_y: self.task_y, task_z: self.task_z, pre: self.pre, post: self.post }
    }
}

/// One point of a score curve over task difficulty, averaged over seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CurvePoint {
    pub difficulty: f64,
    pub pre: f64,
    pub post: f64,
    /// The smallest and largest of the runs' post-adaptation scores at this difficulty.
    pub post_min: f64,
    pub post_max: f64,
}

/// Scores against difficulty over several runs evaluated on the same tasks:
/// within each run, the tasks of one difficulty (one velocity, or one ring
/// max(|x|, |y|) = d of the 2D grid) are averaged; then the runs are averaged,
/// with their minimum and maximum. Difficulties within 1e-9 are one level.
pub fn difficulty_curve(runs: &[Vec<EvalRecord>], difficulty: impl Fn(&EvalRecord) -> f64) -> Result<Vec<CurvePoint>> {
    average_over_seeds(runs)?; // the same tasks in every run
    let first = &runs[0];
    let mut levels: Vec<f64> = first.iter().map(&difficulty).collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup_by(|a, b| (*a - *b).abs() <= 1e-9);
    let level_of = |r: &EvalRecord| {
        let d = difficulty(r);
        levels.iter().position(|&l| (l - d).abs() <= 1e-9).expect("every task's difficulty is a level")
    };
    // Per run and level: (sum of pre, sum of post, count).
    let per_run: Vec<Vec<(f64, f64, f64)>> = runs
        .iter()
        .map(|run| {
            let mut sums = vec![(0.0, 0.0, 0.0); levels.len()];
            for r in run {
                let s = &mut sums[level_of(r)];
                *s = (s.0 + r.pre, s.1 + r.post, s.2 + 1.0);
            }
            sums
        })
        .collect();
    let n = runs.len() as f64;
    Ok(levels
        .iter()
        .enumerate()
        .map(|(k, &d)| {
            let posts = per_run.iter().map(|s| s[k].1 / s[k].2);
            CurvePoint {
                difficulty: d,
                pre: per_run.iter().map(|s| s[k].0 / s[k].2).sum::<f64>() / n,
                post: posts.clone().sum::<f64>() / n,
                post_min: posts.clone().fold(f64::INFINITY, f64::min),
                post_max: posts.fold(f64::NEG_INFINITY, f64::max),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn navigation_summary_worked_by_hand() {
        let r = |x: f64, y: f64, pre: f64, post: f64| EvalRecord { task_x: x, task_y: y, task_z: None, pre, post };
        let records = [r(0.0, 0.0, -10.0, -4.0), r(0.5, -0.5, -20.0, -8.0), r(2.0, 0.0, -60.0, -30.0)];
        let s = navigation_summary(&records, 0.5);
        assert_eq!((s.tasks, s.mean_post, s.mean_pre), (3, -14.0, -30.0));
        assert_eq!((s.mean_post_in_box, s.mean_pre_in_box), (-6.0, -15.0));
    }

    #[test]
    fn velocity_metrics_worked_by_hand() {
        // Scores 10 − 4·|v − 1| on v = 0, 0.5, …, 5: peak 10 at v = 1; 0 at v = 3.5 (not negative), −2 at v = 4.
        let curve: Vec<(f64, f64)> = (0..=10).map(|i| 0.5 * i as f64).map(|v| (v, 10.0 - 4.0 * (v - 1.0f64).abs())).collect();
        let m = velocity_metrics(&curve);
        assert_eq!((m.highest_score, m.v_at_highest), (10.0, 1.0));
        // v ∈ [0, 3]: 6, 8, 10, 8, 6, 4, 2 → mean 44/7; v ∈ [0, 5] adds 0, −2, −4, −6 → mean 32/11.
        assert!((m.mean_0_3 - 44.0 / 7.0).abs() < 1e-12);
        assert!((m.mean_0_5 - 32.0 / 11.0).abs() < 1e-12);
        let var = [6.0, 8.0, 10.0, 8.0, 6.0, 4.0, 2.0].iter().map(|s: &f64| (s - 44.0 / 7.0).powi(2)).sum::<f64>() / 7.0;
        assert!((m.variance_0_3 - var).abs() < 1e-12);
        assert_eq!((m.bias_at_0, m.bias_at_1, m.bias_at_2, m.bias_at_3), (-4.0, 0.0, -4.0, -8.0));
        assert_eq!(m.min_v_negative, Some(4.0));
        assert_eq!(m.first_v_negative_past_peak, Some(4.0), "no negative score before the peak: the readings agree");
        // v ∈ [1.5, 5]: 8, 6, 4, 2, 0, −2, −4, −6 → mean 1.
        assert_eq!(mean_score_over(&curve, 1.5, 5.0), 1.0);
    }

    #[test]
    fn the_two_readings_of_the_first_negative_score_part_where_v_0_is_below_0() {
        // Scores −1, 5, 9, 4, −3, −6 at v = 0, 1, …, 5: the peak 9 is at v = 2.
        let curve: Vec<(f64, f64)> = [-1.0, 5.0, 9.0, 4.0, -3.0, -6.0].iter().enumerate().map(|(i, &s)| (i as f64, s)).collect();
        let m = velocity_metrics(&curve);
        assert_eq!(m.min_v_negative, Some(0.0), "SPEC §8's literal reading: v = 0 already scores below 0");
        assert_eq!(m.first_v_negative_past_peak, Some(4.0), "past the peak (v = 2), v = 4 is the first below 0");
        let never: Vec<(f64, f64)> = [(0.0, 1.0), (1.0, 2.0)].to_vec();
        assert_eq!(velocity_metrics(&never).first_v_negative_past_peak, None);
    }

    #[test]
    fn averaging_over_seeds_comes_before_the_metrics() {
        let r = |post: f64| vec![EvalRecord { task_x: 0.5, task_y: 0.0, task_z: None, pre: 0.0, post }];
        let band = average_over_seeds(&[r(1.0), r(3.0), r(8.0)]).unwrap();
        assert_eq!((band[0].post, band[0].post_min, band[0].post_max), (4.0, 1.0, 8.0));
        let other = vec![EvalRecord { task_x: 0.55, task_y: 0.0, task_z: None, pre: 0.0, post: 1.0 }];
        assert!(average_over_seeds(&[r(1.0), other]).is_err());
    }

    #[test]
    fn a_difficulty_curve_averages_each_ring_within_a_run_then_over_runs() {
        let r = |x: f64, y: f64, post: f64| EvalRecord { task_x: x, task_y: y, task_z: None, pre: 2.0 * post, post };
        let ring = |x: &EvalRecord| x.task_x.abs().max(x.task_y.abs());
        // Run A: ring 0 scores −1; ring 1 scores −2 and −4 (mean −3). Run B: −3; −6 and −8 (mean −7).
        let a = vec![r(0.0, 0.0, -1.0), r(1.0, 0.0, -2.0), r(0.0, -1.0, -4.0)];
        let b = vec![r(0.0, 0.0, -3.0), r(1.0, 0.0, -6.0), r(0.0, -1.0, -8.0)];
        let curve = difficulty_curve(&[a.clone(), b], ring).unwrap();
        assert_eq!(curve.len(), 2);
        assert_eq!((curve[0].difficulty, curve[0].post, curve[0].post_min, curve[0].post_max), (0.0, -2.0, -3.0, -1.0));
        assert_eq!((curve[1].difficulty, curve[1].post, curve[1].post_min, curve[1].post_max), (1.0, -5.0, -7.0, -3.0));
        assert_eq!(curve[1].pre, -10.0);
        let moved = vec![r(0.0, 0.0, -1.0), r(2.0, 0.0, -2.0), r(0.0, -1.0, -4.0)];
        assert!(difficulty_curve(&[a, moved], ring).is_err(), "runs on different tasks are refused");
    }
}
