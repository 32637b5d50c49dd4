//! The engine's contract (SPEC §6): call order, bad input, snapshots.

mod common;
use common::*;
use proptest::prelude::*;
use rmrl_gts_core::{
    Config, Engine, Engine1D, EngineOf, Error, MAX_BIN_WIDTH, MAX_BINS_PER_AXIS, MAX_COORDINATE, MAX_SCORE, MAX_TASKS, MIN_BIN_WIDTH,
    Point, Region, SNAPSHOT_VERSION, SpaceKind, Strategy, WeightMode,
};

#[test]
fn invalid_configs_each_have_their_own_error() {
    let ok = Config::paper_velocity();
    let cases: [(Config, Error); 13] = [
        (Config { tau_min: 2.0, tau_max: 1.0, ..ok }, Error::InvalidBox),
        (Config { tau_min: 1.0, tau_max: 1.0, ..ok }, Error::InvalidBox),
        (Config { tau_min: -1.0, ..ok }, Error::InvalidBox),
        (Config { tau_max: f64::NAN, ..ok }, Error::InvalidBox),
        (Config { kind: SpaceKind::Symmetric2D, tau_min: -1.0, tau_max: 2.0, ..ok }, Error::InvalidBox),
        (Config { bin_width: 0.0, ..ok }, Error::InvalidBinWidth),
        (Config { bin_width: f64::INFINITY, ..ok }, Error::InvalidBinWidth),
        (Config { bin_width: 3.0 / (MAX_BINS_PER_AXIS as f64 + 1.0), ..ok }, Error::TooManyBins),
        (Config { delta: 1.5, ..ok }, Error::InvalidDelta),
        (Config { tasks_per_epoch: 0, ..ok }, Error::InvalidTaskCount),
        (Config { tasks_per_epoch: MAX_TASKS as u32 + 1, ..ok }, Error::TaskCountOverCapacity),
        (Config { n_epoch: 0, ..ok }, Error::InvalidEpochCount),
        (Config { n_interval: 0, ..ok }, Error::InvalidIntervalCount),
    ];
    for (config, expected) in cases {
        assert_eq!(Engine::new(config).err(), Some(expected), "{config:?}");
    }
    assert!(Engine::new(Config { bin_width: 3.0 / MAX_BINS_PER_AXIS as f64, ..ok }).is_ok());
    assert_eq!(Config { delta: f64::NAN, ..ok }.validate(), Err(Error::InvalidDelta));
    assert_eq!(SpaceKind::from_code(7), Err(Error::InvalidSpaceKind));
    assert_eq!(Strategy::from_code(-1), Err(Error::InvalidStrategy));
    assert_eq!(WeightMode::from_code(2), Err(Error::InvalidWeightMode));
    assert_eq!(Region::from_code(4), Err(Error::InvalidRegion));
}

/// Asserts that `call` fails with `expected` and leaves the engine's bytes unchanged.
fn refused<const B: usize, const T: usize>(
    engine: &mut EngineOf<B, T>,
    expected: Error,
    call: impl FnOnce(&mut EngineOf<B, T>) -> Result<(), Error>,
) {
    let before = snapshot(engine);
    assert_eq!(call(engine), Err(expected));
    assert_eq!(snapshot(engine), before, "{expected:?} changed the state");
}

#[test]
fn bad_calls_are_refused_and_change_nothing() {
    let mut e = engine(Config::paper_navigation(1.0));
    refused(&mut e, Error::OutOfOrder, |e| e.record(0, &[[0.0; 3]], &[1.0]));
    refused(&mut e, Error::WrongEpoch, |e| e.next_tasks(1).map(drop));
    let tasks = e.next_tasks(0).unwrap().to_vec();
    let scores = vec![-1.0; tasks.len()];
    refused(&mut e, Error::OutOfOrder, |e| e.next_tasks(0).map(drop));
    refused(&mut e, Error::WrongEpoch, |e| e.record(1, &tasks, &scores));
    refused(&mut e, Error::LengthMismatch, |e| e.record(0, &tasks, &scores[1..]));
    refused(&mut e, Error::EmptyRecord, |e| e.record(0, &[], &[]));
    let many = vec![[0.0; 3]; MAX_TASKS + 1];
    refused(&mut e, Error::LengthOverCapacity, |e| e.record(0, &many, &vec![0.0; MAX_TASKS + 1]));
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let mut s = scores.clone();
        s[7] = bad;
        refused(&mut e, Error::NonFiniteScore, |e| e.record(0, &tasks, &s));
    }
    for bad in [[1.01, 0.0, 0.0], [0.0, -1.5, 0.0], [f64::NAN, 0.0, 0.0], [0.0, f64::INFINITY, 0.0]] {
        let mut t = tasks.clone();
        t[3] = bad;
        refused(&mut e, Error::TaskOutsideBox, |e| e.record(0, &t, &scores));
    }
    let mut small = [0u8; 16];
    assert_eq!(e.save(&mut small), Err(Error::BufferTooSmall));
    let mut p = [0.0; 3];
    assert_eq!(e.probabilities(None, &mut p), Err(Error::BufferTooSmall));
    e.record(0, &tasks, &scores).unwrap();
    assert_eq!(e.epoch(), 1);
}

#[test]
fn the_box_edges_are_inside() {
    let mut e = engine(Config::paper_velocity());
    e.next_tasks(0).unwrap();
    e.record(0, &[[0.0; 3], [3.0, 0.0, 0.0]], &[-1.0, -2.0]).unwrap();
}

#[test]
fn corrupted_snapshots_are_refused() {
    let mut e = engine(Config::paper_velocity());
    run(&mut e, 5, synthetic_score);
    let good = snapshot(&e);
    assert_eq!(Engine::restore(&good).unwrap(), e);
    assert_eq!(Engine::restore(&good[..good.len() - 1]).err(), Some(Error::BadSnapshot));
    assert_eq!(Engine::restore(&[]).err(), Some(Error::BadSnapshot));
    let mut longer = good.clone();
    longer.push(0);
    assert_eq!(Engine::restore(&longer).err(), Some(Error::BadSnapshot));
    for at in [0, 20, 100, good.len() / 2, good.len() - 1] {
        let mut bad = good.clone();
        bad[at] ^= 0x40;
        assert!(Engine::restore(&bad).is_err(), "flip at byte {at} accepted");
    }
    // Another format version is refused with its own status, before the checksum is read:
    // a version-1 snapshot (engine v1's draws) and a future one alike.
    // This snapshot (a paper space, the natural spline) is written in version 2, which
    // builds before the box spaces read too; version 3 is this build's newest.
    assert_eq!((SNAPSHOT_VERSION, u32::from_le_bytes(good[8..12].try_into().unwrap())), (3, 2));
    for version in [1u32, 4] {
        let mut other = good.clone();
        other[8..12].copy_from_slice(&version.to_le_bytes());
        assert_eq!(Engine::restore(&other).err(), Some(Error::SnapshotVersion), "version {version}");
    }
}

#[test]
fn every_error_has_a_distinct_message() {
    let mut seen = std::collections::HashSet::new();
    for e in Error::ALL {
        assert!(!e.message().is_empty());
        assert!(seen.insert(e.message()), "{e:?} repeats a message");
    }
}

fn any_config() -> impl Strategy2<Value = Config> {
    (0..3i32, 0..4i32, 0..2i32, 0.05f64..3.0, 0.02f64..0.5, 0.0f64..=1.0, 1u32..=64, 1u32..=60, 1u32..=12, any::<u64>()).prop_map(
        |(kind, strategy, mode, top, width, delta, n, n_epoch, n_interval, seed)| {
            let kind = SpaceKind::from_code(kind).unwrap();
            let tau_min = if kind == SpaceKind::OneSided1D { 0.0 } else { -top };
            Config {
                kind,
                strategy: Strategy::from_code(strategy).unwrap(),
                weight_mode: WeightMode::from_code(mode).unwrap(),
                tau_min,
                tau_max: top,
                bin_width: width.max((top - tau_min) / MAX_BINS_PER_AXIS as f64),
                delta,
                tasks_per_epoch: n,
                n_epoch,
                n_interval,
                seed,
                ..Config::paper_velocity()
            }
        },
    )
}

use proptest::strategy::Strategy as Strategy2;

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn any_run_keeps_tasks_in_the_box_and_probabilities_normalised(
        config in any_config(),
        scores in prop::collection::vec(-1e4f64..1e4, 64 * 8),
        epochs in 1u32..8,
    ) {
        let mut e = engine(config);
        let mut p = vec![0.0; e.space().bin_count()];
        for epoch in 0..epochs {
            let tasks: Vec<Point> = e.next_tasks(epoch).unwrap().to_vec();
            prop_assert_eq!(tasks.len(), config.tasks_per_epoch as usize);
            prop_assert!(tasks.iter().all(|&t| e.space().contains(t)));
            let s = &scores[epoch as usize * 64..][..tasks.len()];
            e.record(epoch, &tasks, s).unwrap();
            for region in [None, Some(Region::Easy), Some(Region::Middle), Some(Region::Difficult)] {
                e.probabilities(region, &mut p).unwrap();
                prop_assert!(p.iter().all(|x| x.is_finite() && *x >= 0.0));
                let sum: f64 = p.iter().sum();
                // A region with a bin centre in it has measure; one of zero measure gets all zeros.
                let occupied = (0..p.len()).any(|b| region.is_none_or(|r| e.region_of(e.space().centre(b)) == r));
                prop_assert!(sum == 0.0 || (sum - 1.0).abs() < 1e-9, "region {:?} sums to {}", region, sum);
                prop_assert!(!occupied || sum > 0.0, "region {:?} holds a bin centre but no mass", region);
            }
            prop_assert!(e.f().iter().chain(&f_bar(&e)).all(|x| x.is_finite()));
            prop_assert!(f_bar(&e).iter().all(|x| (0.0..=1.0).contains(x)));
        }
    }

    #[test]
    fn save_then_restore_continues_identically(
        config in any_config(),
        split in 0u32..6,
        mid_epoch in any::<bool>(),
    ) {
        let mut a = engine(config);
        run(&mut a, split, synthetic_score);
        if mid_epoch {
            a.next_tasks(split).unwrap();
        }
        let mut b = Engine::restore(&snapshot(&a)).unwrap();
        prop_assert_eq!(&a, &b);
        if mid_epoch {
            let tasks = a.tasks().to_vec();
            let scores: Vec<f64> = tasks.iter().map(|&t| synthetic_score(&a, t)).collect();
            a.record(split, &tasks, &scores).unwrap();
            b.record(split, &tasks, &scores).unwrap();
        }
        let resume = if mid_epoch { split + 1 } else { split };
        for epoch in resume..resume + 4 {
            let ta = a.next_tasks(epoch).unwrap().to_vec();
            let tb = b.next_tasks(epoch).unwrap().to_vec();
            prop_assert_eq!(&ta, &tb);
            let scores: Vec<f64> = ta.iter().map(|&t| synthetic_score(&a, t)).collect();
            a.record(epoch, &ta, &scores).unwrap();
            b.record(epoch, &tb, &scores).unwrap();
        }
        prop_assert_eq!(snapshot(&a), snapshot(&b));
    }

    #[test]
    fn random_bytes_never_restore_into_an_engine(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        prop_assert!(Engine::restore(&bytes).is_err());
    }
}

#[test]
fn scores_beyond_the_envelope_are_refused_and_change_nothing() {
    let mut e = engine(Config::paper_velocity());
    let tasks = e.next_tasks(0).unwrap().to_vec();
    for bad in [1.0000001e100, -1e101, f64::MAX] {
        let mut s = vec![-1.0; tasks.len()];
        s[3] = bad;
        refused(&mut e, Error::ScoreOutOfRange, |e| e.record(0, &tasks, &s));
    }
    let mut s = vec![-1.0; tasks.len()];
    s[3] = -1e100;
    e.record(0, &tasks, &s).unwrap();
}

#[test]
fn every_state_inside_the_envelope_stays_finite_and_restores() {
    // The envelope's corners: bin widths 1e-60 and 1e60 (and their boxes), scores of
    // ±1e100 in every bin, over enough epochs for the epoch weights to count.
    let corners = [
        Config { tau_max: 30.0 * MIN_BIN_WIDTH, bin_width: MIN_BIN_WIDTH, ..Config::paper_velocity() },
        Config { tau_max: 3.0 * MAX_BIN_WIDTH, bin_width: MAX_BIN_WIDTH, ..Config::paper_velocity() },
        Config { tau_min: -32.0 * MIN_BIN_WIDTH, tau_max: 32.0 * MIN_BIN_WIDTH, bin_width: MIN_BIN_WIDTH, ..Config::paper_navigation(1.0) },
        Config { tau_min: -32.0 * MAX_BIN_WIDTH, tau_max: 32.0 * MAX_BIN_WIDTH, bin_width: MAX_BIN_WIDTH, ..Config::paper_navigation(1.0) },
        // A box as far from 0 as its bins allow (width 1e-9 of its largest coordinate).
        Config { tau_min: 9e7, tau_max: 9e7 + 3.0, ..Config::paper_velocity() },
    ];
    for config in corners {
        assert_eq!(config.validate(), Ok(()), "{config:?}");
        for mode in [WeightMode::Paper, WeightMode::WeightedMean] {
            let mut e = engine(Config { weight_mode: mode, ..config });
            for epoch in 0..40 {
                let tasks = e.next_tasks(epoch).unwrap().to_vec();
                let scores: Vec<f64> =
                    (0..tasks.len()).map(|i| if (i + epoch as usize).is_multiple_of(3) { MAX_SCORE } else { -MAX_SCORE }).collect();
                e.record(epoch, &tasks, &scores).unwrap();
                let mut p = vec![0.0; e.space().bin_count()];
                e.probabilities(None, &mut p).unwrap();
                assert!(e.f().iter().chain(&f_bar(&e)).chain(&p).all(|x| x.is_finite()), "{config:?} {mode:?} epoch {epoch}");
            }
            assert_eq!(Engine::restore(&snapshot(&e)).unwrap(), e);
        }
    }
    let outside = Config { bin_width: MIN_BIN_WIDTH / 2.0, tau_max: 1e-60, ..Config::paper_velocity() };
    assert_eq!(outside.validate(), Err(Error::InvalidBinWidth));
    assert_eq!(Config { tau_max: 2.0 * MAX_COORDINATE, bin_width: 1e60, ..Config::paper_velocity() }.validate(), Err(Error::InvalidBox));
    // Bins of 1e70 at 1e80: their edges would be resolved to only 1e64 / 1e70 of a bin.
    let far = Config { tau_min: 1e80, tau_max: 1e80 + 3e71, bin_width: 1e70, ..Config::paper_velocity() };
    assert_eq!(far.validate(), Err(Error::InvalidBinWidth));
    assert_eq!(Config { tau_min: 1e9, tau_max: 1e9 + 3.0, ..Config::paper_velocity() }.validate(), Err(Error::InvalidBinWidth));
}

/// FNV-1a, the snapshot's checksum, to seal crafted snapshots.
fn seal(bytes: &mut [u8]) {
    let body = bytes.len() - 8;
    let sum = bytes[..body].iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3));
    bytes[body..].copy_from_slice(&sum.to_le_bytes());
}

/// A snapshot of `e` with bin `b`'s accumulators replaced, checksum sealed.
fn crafted(e: &Engine, b: usize, sum: f64, total: f64, count: u32) -> Vec<u8> {
    let mut bytes = snapshot(e);
    let bins = e.space().bin_count();
    let bin_at = bytes.len() - 8 - bins * 20 + b * 20;
    bytes[bin_at..bin_at + 8].copy_from_slice(&sum.to_le_bytes());
    bytes[bin_at + 8..bin_at + 16].copy_from_slice(&total.to_le_bytes());
    bytes[bin_at + 16..bin_at + 20].copy_from_slice(&count.to_le_bytes());
    seal(&mut bytes);
    bytes
}

#[test]
fn crafted_snapshots_outside_reachable_states_are_refused() {
    let mut e = engine(Config { weight_mode: WeightMode::WeightedMean, ..Config::paper_velocity() });
    run(&mut e, 5, synthetic_score);
    assert_eq!(Engine::restore(&crafted(&e, 3, -12.0, 4.0, 1)).map(|_| ()), Ok(()), "a reachable bin is accepted");
    for (sum, total, count, why) in [
        (f64::MAX, 5.0, u32::MAX, "sums of DBL_MAX"),
        (-1.0, 0.0, 0, "a sum without a record"),
        (0.0, 3.0, 0, "a weight without a record"),
        (-1.0, 0.5, 1, "weighted mean: a record's weight below 1"),
        (-1.0, 6.0, 1, "a record's weight above the epoch"),
        (2e101, 2.0, 1, "a score beyond the envelope"),
    ] {
        assert_eq!(Engine::restore(&crafted(&e, 3, sum, total, count)).err(), Some(Error::BadSnapshot), "{why}");
    }
}

/// The byte offset of the engine's epoch in a snapshot: magic, version, four
/// codes, four f64 and three u32 of the config, its seed, the RNG's two words.
const EPOCH_AT: usize = 8 + 4 + 4 + 4 * 8 + 3 * 4 + 8 + 2 * 8;

/// `crafted`, with the engine's epoch set to `epoch` too.
fn crafted_at(e: &Engine, epoch: u32, b: usize, sum: f64, total: f64, count: u32) -> Vec<u8> {
    let mut bytes = crafted(e, b, sum, total, count);
    assert_eq!(bytes[EPOCH_AT..EPOCH_AT + 4], e.epoch().to_le_bytes(), "the epoch field's offset");
    bytes[EPOCH_AT..EPOCH_AT + 4].copy_from_slice(&epoch.to_le_bytes());
    seal(&mut bytes);
    bytes
}

#[test]
fn restore_bounds_each_count_by_what_the_epochs_so_far_could_record() {
    // Paper weighting with zero sums: only the count itself can be unreachable.
    let mut e = engine(Config::paper_velocity());
    run(&mut e, 2, synthetic_score);
    // Two epochs of at most MAX_TASKS (256) tasks each: at most 512 records in all.
    assert_eq!(Engine::restore(&crafted(&e, 7, 0.0, 0.0, u32::MAX)).err(), Some(Error::BadSnapshot), "u32::MAX at epoch 2");
    assert_eq!(Engine::restore(&crafted(&e, 7, 0.0, 0.0, 600)).err(), Some(Error::BadSnapshot), "600 records in two epochs");
    assert!(Engine::restore(&crafted(&e, 7, 0.0, 0.0, 400)).is_ok(), "the 80 recorded elsewhere and these 400 fit in 512");
}

#[test]
fn a_record_that_would_wrap_a_count_is_refused_per_bin_before_anything_changes() {
    // Bin 7 holds 2³² − 4 records at epoch 2²⁴ + 1, which 256 tasks an epoch allow.
    let mut e = engine(Config::paper_velocity());
    run(&mut e, 1, synthetic_score);
    let epoch = (1u32 << 24) + 1;
    let at_edge = crafted_at(&e, epoch, 7, 0.0, 0.0, u32::MAX - 3);
    let record_into_7 = |k: usize| {
        let mut e = Engine::restore(&at_edge).unwrap();
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        // k tasks in bin 7, the others in bin 3.
        let placed: Vec<_> = (0..tasks.len()).map(|i| e.space().centre(if i < k { 7 } else { 3 })).collect();
        (e, placed)
    };
    // Three more reach exactly u32::MAX: accepted (the old check counted the record's 40 tasks).
    let (mut e3, placed) = record_into_7(3);
    assert_eq!(e3.record(epoch, &placed, &vec![-1.0; placed.len()]), Ok(()));
    // Four would pass it: refused, the engine unchanged.
    let (mut e4, placed) = record_into_7(4);
    refused(&mut e4, Error::CountOverflow, |e| e.record(epoch, &placed, &vec![-1.0; placed.len()]));
}

#[test]
fn the_epoch_counter_ends_with_its_own_error_and_never_wraps() {
    let mut e = engine(Config::paper_velocity());
    run(&mut e, 1, synthetic_score);
    let mut e = Engine::restore(&crafted_at(&e, u32::MAX - 1, 7, 0.0, 0.0, 1)).unwrap();
    let tasks = e.next_tasks(u32::MAX - 1).unwrap().to_vec();
    e.record(u32::MAX - 1, &tasks, &vec![-1.0; tasks.len()]).unwrap();
    assert_eq!(e.epoch(), u32::MAX);
    refused(&mut e, Error::EpochsExhausted, |e| e.next_tasks(u32::MAX).map(|_| ()));
    refused(&mut e, Error::OutOfOrder, |e| e.record(u32::MAX, &tasks, &vec![-1.0; tasks.len()]));
    // Nor can a snapshot make an engine await the record of the last epoch.
    let mut drawn = engine(Config::paper_velocity());
    run(&mut drawn, 1, synthetic_score);
    drawn.next_tasks(1).unwrap();
    let mut bytes = snapshot(&drawn);
    bytes[EPOCH_AT..EPOCH_AT + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    seal(&mut bytes);
    assert_eq!(Engine::restore(&bytes).err(), Some(Error::BadSnapshot));
    bytes[EPOCH_AT..EPOCH_AT + 4].copy_from_slice(&(u32::MAX - 1).to_le_bytes());
    seal(&mut bytes);
    assert!(Engine::restore(&bytes).is_ok(), "awaiting the record of the epoch before it is reachable");
}

#[test]
fn engines_are_made_and_restored_in_place() {
    // reset makes any engine the fresh one of a config, whatever it held.
    let config = Config { seed: 5, ..Config::paper_navigation(1.0) };
    let mut e = engine(Config::paper_velocity());
    run(&mut e, 3, synthetic_score);
    e.reset(config).unwrap();
    assert_eq!(e, engine(config));
    let smallest = Config { tau_max: 0.1, tasks_per_epoch: 1, ..Config::paper_velocity() };
    assert_eq!(Engine::PLACEHOLDER, engine(smallest), "the placeholder is the fresh engine of the smallest config");
    let mut from_placeholder = Engine::PLACEHOLDER;
    from_placeholder.reset(config).unwrap();
    assert_eq!(from_placeholder, e);
    refused(&mut e, Error::InvalidDelta, |e| e.reset(Config { delta: 2.0, ..config }));
    // restore_in_place gives what restore gives; a refused snapshot changes nothing.
    let mut source = engine(Config::paper_velocity());
    run(&mut source, 4, synthetic_score);
    let bytes = snapshot(&source);
    e.restore_in_place(&bytes).unwrap();
    assert_eq!(e, source);
    let mut other = engine(config);
    run(&mut other, 2, synthetic_score);
    let mut corrupt = bytes.clone();
    corrupt[40] ^= 1;
    refused(&mut other, Error::BadSnapshot, |e| e.restore_in_place(&corrupt));
    refused(&mut other, Error::BadSnapshot, |e| e.restore_in_place(&crafted(&source, 2, -1.0, 0.0, 0)));
}

#[test]
fn resealed_mutations_of_snapshots_are_refused_or_restore_to_working_engines() {
    // A deterministic mutation fuzzer of restore: snapshots of engines in every space and
    // strategy, mid-epoch and between epochs, get random byte and field mutations and a
    // fresh checksum, so they reach the checks past it. Each must be refused, or restore
    // to an engine that is finite, saves to the same bytes, and runs on.
    let mut rng = rmrl_gts_core::Pcg32::from_seed_u64(77);
    let mut sources = Vec::new();
    for (i, base) in [
        Config::paper_velocity(),
        Config { kind: SpaceKind::Symmetric1D, tau_min: -3.0, ..Config::paper_velocity() },
        Config::paper_navigation(1.0),
    ]
    .into_iter()
    .enumerate()
    {
        for strategy in [Strategy::Uniform, Strategy::Approach1, Strategy::Approach2, Strategy::RmrlGts] {
            let mut e = engine(Config { strategy, weight_mode: WeightMode::from_code((i % 2) as i32).unwrap(), ..base });
            run(&mut e, 3, synthetic_score);
            sources.push(snapshot(&e));
            e.next_tasks(3).unwrap();
            sources.push(snapshot(&e));
        }
    }
    let (mut accepted, mut refused_count) = (0, 0);
    for round in 0..20_000 {
        let mut bytes = sources[round % sources.len()].clone();
        let body = bytes.len() - 8;
        let at = 12 + (rng.next_unit() * (body - 12) as f64) as usize;
        match round % 4 {
            0 => bytes[at] ^= 1 << (rng.next_unit() * 8.0) as u32,
            1 => bytes[at] = (rng.next_unit() * 256.0) as u8,
            // A whole aligned-looking field: a count, a float, a flag.
            2 => bytes[at..(at + 4).min(body)].copy_from_slice(&u32::MAX.to_le_bytes()[..(at + 4).min(body) - at]),
            _ => bytes[at..(at + 8).min(body)].copy_from_slice(&f64::MAX.to_le_bytes()[..(at + 8).min(body) - at]),
        }
        seal(&mut bytes);
        match Engine::restore(&bytes) {
            Err(_) => refused_count += 1,
            Ok(mut e) => {
                accepted += 1;
                assert_eq!(snapshot(&e), bytes, "round {round}: a restored state saves to other bytes");
                assert!(e.f().iter().chain(&f_bar(&e)).all(|x| x.is_finite()), "round {round}");
                if !e.awaiting_record() {
                    let epoch = e.epoch();
                    let tasks = match e.next_tasks(epoch) {
                        Ok(tasks) => tasks.to_vec(),
                        // A mutated epoch field at the counter's end.
                        Err(Error::EpochsExhausted) if epoch == u32::MAX => continue,
                        Err(other) => panic!("round {round}: {other:?}"),
                    };
                    assert!(tasks.iter().all(|&t| e.space().contains(t)), "round {round}");
                    // A restored count at the edge makes this record refuse, as it must.
                    match e.record(epoch, &tasks, &vec![-1.0; tasks.len()]) {
                        Ok(()) | Err(Error::CountOverflow) => {}
                        Err(other) => panic!("round {round}: {other:?}"),
                    }
                }
            }
        }
    }
    // Both outcomes occur: the mutations reach past the checksum and are not all fatal.
    assert!(accepted > 1000 && refused_count > 1000, "{accepted} accepted, {refused_count} refused");
}

#[test]
fn engines_sized_to_their_problem_draw_what_the_largest_draws() {
    // Same config, same records: the same tasks and snapshots whatever the capacities.
    type Paper1D = EngineOf<30, 40>;
    type Navigation2 = EngineOf<1600, 20>;
    for strategy in [Strategy::Uniform, Strategy::Approach1, Strategy::Approach2, Strategy::RmrlGts] {
        let velocity = Config { strategy, seed: 9, n_epoch: 30, ..Config::paper_velocity() };
        let navigation = Config { strategy, seed: 9, n_epoch: 30, ..Config::paper_navigation(2.0) };
        same_draws(&mut Paper1D::new(velocity).unwrap(), &mut engine(velocity));
        same_draws(&mut Engine1D::new(velocity).unwrap(), &mut engine(velocity));
        same_draws(&mut Navigation2::new(navigation).unwrap(), &mut engine(navigation));
    }
}

fn same_draws<const B: usize, const T: usize>(small: &mut EngineOf<B, T>, large: &mut Engine) {
    for epoch in 0..40 {
        let tasks = small.next_tasks(epoch).unwrap().to_vec();
        assert_eq!(tasks, large.next_tasks(epoch).unwrap(), "epoch {epoch}");
        let scores: Vec<f64> = tasks.iter().map(|&t| synthetic_score(small, t)).collect();
        small.record(epoch, &tasks, &scores).unwrap();
        large.record(epoch, &tasks, &scores).unwrap();
        assert_eq!(small.f(), large.f());
    }
    let (mut a, mut b) = (vec![0u8; small.snapshot_len()], vec![0u8; large.snapshot_len()]);
    small.save(&mut a).unwrap();
    large.save(&mut b).unwrap();
    assert_eq!(a, b, "the snapshot does not depend on the capacities");
    assert!(a.len() <= EngineOf::<B, T>::MAX_SNAPSHOT_LEN);
    assert_eq!(&EngineOf::<B, T>::restore(&b).unwrap(), small);
}

#[test]
fn a_config_or_snapshot_beyond_an_engines_capacities_is_refused_without_change() {
    type Paper1D = EngineOf<30, 40>;
    let paper = Config::paper_velocity();
    assert_eq!(Paper1D::new(Config { tau_max: 3.1, ..paper }), Err(Error::TooManyBins), "31 bins");
    assert_eq!(Paper1D::new(Config { tasks_per_epoch: 41, ..paper }), Err(Error::TaskCountOverCapacity));
    let mut e = Paper1D::new(paper).unwrap();
    run_small(&mut e, 3);
    refused(&mut e, Error::TooManyBins, |e| e.reset(Config::paper_navigation(0.5)));
    let tasks = e.next_tasks(3).unwrap().to_vec();
    let many: Vec<Point> = tasks.iter().chain(&tasks).copied().take(41).collect();
    refused(&mut e, Error::LengthOverCapacity, |e| e.record(3, &many, &[0.0; 41]));
    let mut bigger = engine(Config { tau_max: 3.5, ..paper });
    run(&mut bigger, 2, synthetic_score);
    refused(&mut e, Error::TooManyBins, |e| e.restore_in_place(&snapshot(&bigger)));
}

fn run_small<const B: usize, const T: usize>(e: &mut EngineOf<B, T>, epochs: u32) {
    for epoch in 0..epochs {
        let tasks = e.next_tasks(epoch).unwrap().to_vec();
        let scores: Vec<f64> = tasks.iter().map(|&t| synthetic_score(e, t)).collect();
        e.record(epoch, &tasks, &scores).unwrap();
    }
}

#[test]
fn the_state_is_sized_to_the_problem() {
    // The targets: the paper's 1D setting in 8 KB, 2D navigation at L = 2 in 64 KB.
    // Any 1D config with 256 tasks took 8 KB until tasks had three coordinates (box
    // spaces of up to 3 axes): 6 KB of its 8.6 KB are the 256 tasks.
    let sizes = [
        ("EngineOf<30, 40> (paper 1D)", std::mem::size_of::<EngineOf<30, 40>>(), 8 * 1024),
        ("Engine1D (any 1D config, 256 tasks)", std::mem::size_of::<Engine1D>(), 9 * 1024),
        ("EngineOf<1600, 20> (2D navigation, L = 2)", std::mem::size_of::<EngineOf<1600, 20>>(), 64 * 1024),
        ("Engine (any config)", std::mem::size_of::<Engine>(), 152 * 1024),
    ];
    for (what, size, most) in sizes {
        println!("{what}: {size} bytes");
        assert!(size <= most, "{what}: {size} bytes, more than {most}");
    }
}
