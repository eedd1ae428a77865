//! The toolkit's own planners and wrappers. Adding one: its line here.

use std::marker::PhantomData;

use apf_wilschut::WilschutConfig;
use dwa::DwaConfig;
use guidance::GuidanceConfig;
use khatib::KhatibConfig;
use mppi::MppiConfig;
use newton_mouton::MoutonConfig;
use orca::OrcaConfig;
use safety::SafetyConfig;
use spacetime::SpaceTimeConfig;
use world::planner::StraightLineConfig;

use super::table::{PlannerId, PlannerSlot, Registered, WrapperId, WrapperRegistered, WrapperSlot};

/// Declares the built-in planners from one list: a constant of [`PlannerId`], its name in
/// files and on the command line, and its configuration type.
macro_rules! planners {
    ($($(#[$doc:meta])* $konst:ident => $name:literal, $config:ty;)*) => {
        #[allow(non_camel_case_types, clippy::upper_case_acronyms, reason = "the constants' own names, as indices")]
        enum Index { $($konst),* }

        impl PlannerId {
            $($(#[$doc])* pub const $konst: PlannerId = PlannerId(&PlannerSlot {
                index: Index::$konst as usize,
                name: $name,
                entry: &Registered::<$config>(PhantomData),
            });)*
        }

        pub(super) fn planners() -> &'static [PlannerId] {
            &[$(PlannerId::$konst),*]
        }
    };
}

/// Declares the built-in wrappers: a constant of [`WrapperId`], its suffix, the key of its
/// settings, what a planner without it lacks, and its configuration type.
macro_rules! wrappers {
    ($($(#[$doc:meta])* $konst:ident => $suffix:literal, $key:literal, $lacking:literal, $config:ty;)*) => {
        #[allow(non_camel_case_types, clippy::upper_case_acronyms, reason = "the constants' own names, as indices")]
        enum WrapperIndex { $($konst),* }

        impl WrapperId {
            $($(#[$doc])* pub const $konst: WrapperId = WrapperId(&WrapperSlot {
                index: WrapperIndex::$konst as usize,
                suffix: $suffix,
                key: $key,
                lacking: $lacking,
                entry: &WrapperRegistered::<$config>(PhantomData),
            });)*
        }

        pub(super) fn wrappers() -> &'static [WrapperId] {
            &[$(WrapperId::$konst),*]
        }
    };
}

planners! {
    /// Mouton's Newton-direction baseline (report chapter 3, `newton-mouton`).
    MOUTON => "mouton", MoutonConfig;
    /// Wilschut's planner (report chapters 4-6, `apf-wilschut`), in either profile.
    WILSCHUT => "wilschut", WilschutConfig;
    /// Full force straight at the target: the trivial planner, a yardstick.
    STRAIGHT_LINE => "straight-line", StraightLineConfig;
    /// The dynamic window approach (Fox, Burgard & Thrun 1997; `dwa`).
    DWA => "dwa", DwaConfig;
    /// ORCA (van den Berg et al. 2011) through `dodgy_2d` (`orca`).
    ORCA => "orca", OrcaConfig;
    /// Khatib's (1986) artificial potential field (`khatib`).
    KHATIB => "khatib", KhatibConfig;
    /// A receding-horizon search over space and time among predicted obstacles (`spacetime`).
    SPACETIME => "spacetime", SpaceTimeConfig;
    /// Nav2's model-predictive path-integral controller (`mppi`).
    MPPI => "mppi", MppiConfig;
}

wrappers! {
    /// Guided along a global path (`+guided`, the `guidance` crate).
    GUIDED => "guided", "guidance", "is not guided", GuidanceConfig;
    /// Behind the safety filter (`+safe`, the `safety` crate).
    SAFE => "safe", "safety", "has no safety filter", SafetyConfig;
}
