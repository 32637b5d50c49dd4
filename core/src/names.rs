//! The names of the engine's enums: one table per enum, written once here
//! and used by every surface that spells them — the trainer's TOML and
//! command line, the Python package, the tests. A C caller uses the integer
//! codes instead (`from_code`), which are the variants' discriminants.

use crate::{Error, Interpolation, Region, SpaceKind, Strategy, WeightMode};

/// A field-less enum whose values have stable snake-case names.
pub trait Named: Sized + Copy + PartialEq + 'static {
    /// Every value, in code order.
    const ALL: &'static [Self];
    /// Their names, in the same order.
    const NAMES: &'static [&'static str];
    /// What a name that is none of [`Named::ALL`]'s is refused with.
    const UNKNOWN: Error;
    /// Its name, as configuration files and bindings spell it.
    fn name(self) -> &'static str;
    /// What it means, in one line (help texts).
    fn summary(self) -> &'static str;
    /// The value called `name`, or [`Named::UNKNOWN`].
    fn from_name(name: &str) -> Result<Self, Error> {
        Self::ALL.iter().copied().find(|v| v.name() == name).ok_or(Self::UNKNOWN)
    }
}

/// Implements [`Named`] from one table of (variant, name, summary).
macro_rules! name_table {
    ($ty:ident, $unknown:expr, [$($variant:ident => $name:literal, $summary:literal;)*]) => {
        impl Named for $ty {
            const ALL: &'static [$ty] = &[$($ty::$variant,)*];
            const NAMES: &'static [&'static str] = &[$($name,)*];
            const UNKNOWN: Error = $unknown;
            fn name(self) -> &'static str {
                match self {
                    $($ty::$variant => $name,)*
                }
            }
            fn summary(self) -> &'static str {
                match self {
                    $($ty::$variant => $summary,)*
                }
            }
        }
    };
}

name_table!(SpaceKind, Error::InvalidSpaceKind, [
    OneSided1D => "one_sided_1d", "[tau_min, tau_max] with 0 <= tau_min; difficulty tau (velocity tasks)";
    Symmetric1D => "symmetric_1d", "[-tau_max, tau_max]; difficulty |tau|";
    Symmetric2D => "symmetric_2d", "[-L, L]^2; difficulty max(|x|, |y|) (2D navigation)";
    Box => "box", "any box of 1 to 3 axes; difficulty max_i |x_i - c_i| / s_i from an easy point c";
]);

name_table!(Interpolation, Error::InvalidInterpolation, [
    NaturalSpline => "natural_spline", "the paper's natural cubic spline between sampled bins (may overshoot)";
    Pchip => "pchip", "Fritsch-Carlson monotone cubic: never outside its neighbouring sampled values";
    Linear => "linear", "straight lines between sampled bins";
]);

name_table!(Strategy, Error::InvalidStrategy, [
    Uniform => "uniform", "MAML's uniform task sampling over the whole box";
    Approach1 => "approach1", "Approach I alone: regions of difficulty that expand from the easy tasks, uniform within each";
    Approach2 => "approach2", "Approach II alone: draws weighted by the epoch-weighted scores over the whole box";
    RmrlGts => "rmrl_gts", "both approaches: RMRL-GTS, the paper's method";
]);

name_table!(WeightMode, Error::InvalidWeightMode, [
    Paper => "paper", "the paper's epoch weights as printed: c_i = i, f = S/n";
    WeightedMean => "weighted_mean", "an epoch-weighted mean: c_i = i + 1, f = S/C (the ablation)";
]);

name_table!(Region, Error::InvalidRegion, [
    Easy => "easy", "T_easy: difficulty below m1";
    Middle => "middle", "T_middle: difficulty in [m1, m2)";
    Difficult => "difficult", "T_difficult: the rest, not drawn from";
]);

impl Region {
    /// The name that selects the whole box where a region may be named
    /// (code 0 of [`Region::from_code`]).
    pub const WHOLE_BOX: &'static str = "all";

    /// A region or the whole box ([`Region::WHOLE_BOX`]) by name.
    pub fn selection_from_name(name: &str) -> Result<Option<Region>, Error> {
        if name == Self::WHOLE_BOX { Ok(None) } else { Region::from_name(name).map(Some) }
    }

    /// The name of a region or of the whole box.
    pub fn selection_name(region: Option<Region>) -> &'static str {
        region.map_or(Self::WHOLE_BOX, Region::name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip<T: Named + core::fmt::Debug>() {
        for (i, &v) in T::ALL.iter().enumerate() {
            assert_eq!(T::from_name(v.name()), Ok(v));
            assert_eq!(T::NAMES[i], v.name());
            assert!(!v.summary().is_empty());
            assert!(v.name().bytes().all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_'), "{}", v.name());
            assert!(T::ALL[..i].iter().all(|w| w.name() != v.name()), "{} twice", v.name());
        }
        assert_eq!(T::NAMES.len(), T::ALL.len());
        assert_eq!(T::from_name("Uniform "), Err(T::UNKNOWN));
    }

    #[test]
    fn every_name_table_round_trips_and_refuses_the_rest() {
        round_trip::<SpaceKind>();
        round_trip::<Strategy>();
        round_trip::<WeightMode>();
        round_trip::<Region>();
        round_trip::<Interpolation>();
    }

    #[test]
    fn names_worked_by_hand_and_in_code_order() {
        assert_eq!(
            Strategy::ALL.iter().map(|s| s.name()).collect::<heapless::Vec<_, 4>>(),
            ["uniform", "approach1", "approach2", "rmrl_gts"]
        );
        for (code, s) in Strategy::ALL.iter().enumerate() {
            assert_eq!(Strategy::from_code(code as i32), Ok(*s));
        }
        for (code, k) in SpaceKind::ALL.iter().enumerate() {
            assert_eq!(SpaceKind::from_code(code as i32), Ok(*k));
        }
        for (code, w) in WeightMode::ALL.iter().enumerate() {
            assert_eq!(WeightMode::from_code(code as i32), Ok(*w));
        }
        for (code, m) in Interpolation::ALL.iter().enumerate() {
            assert_eq!(Interpolation::from_code(code as i32), Ok(*m));
            assert_eq!(m.code(), code as i32);
        }
        assert_eq!(Interpolation::from_name("pchip"), Ok(Interpolation::Pchip));
        assert_eq!(SpaceKind::from_name("box"), Ok(SpaceKind::Box));
        assert_eq!(SpaceKind::from_name("symmetric_2d"), Ok(SpaceKind::Symmetric2D));
        assert_eq!(WeightMode::from_name("weighted_mean"), Ok(WeightMode::WeightedMean));
        assert_eq!(Region::selection_from_name("all"), Ok(None));
        assert_eq!(Region::selection_from_name("middle"), Ok(Some(Region::Middle)));
        assert_eq!(Region::selection_from_name("sideways"), Err(Error::InvalidRegion));
        assert_eq!(Region::selection_name(Some(Region::Difficult)), "difficult");
        for code in 0..4 {
            let selection = Region::from_code(code).unwrap();
            assert_eq!(Region::selection_from_name(Region::selection_name(selection)), Ok(selection));
        }
    }

    #[test]
    fn every_error_has_a_distinct_snake_case_kind_from_its_variant_name() {
        extern crate std;
        use std::format;
        use std::string::String;
        for (i, e) in Error::ALL.iter().enumerate() {
            // The kinds were written from the variant names; this keeps them in step
            // until a variant is renamed on purpose (then the kind stays).
            let mut snake = String::new();
            for (j, c) in format!("{e:?}").chars().enumerate() {
                if c.is_ascii_uppercase() && j > 0 {
                    snake.push('_');
                }
                snake.push(c.to_ascii_lowercase());
            }
            assert_eq!(e.kind(), snake);
            assert!(Error::ALL[..i].iter().all(|f| f.kind() != e.kind()));
        }
    }
}
