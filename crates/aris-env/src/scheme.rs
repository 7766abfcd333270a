//! The schemes of the paper (spec section 10) and which physics each uses. How the phases
//! are chosen is the other axis, [`crate::PhaseDesign`]: the paper's "random phase" baseline
//! is the proposed scheme with `mdp.phases = "random"`.

use aris_channel::RisMount;

/// A scheme: which physics the RIS sees and whether the ARIS flies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Scheme {
    /// Tilt-aware: the true tilted normal and body-frame steering; controls ΔΦ.
    #[default]
    Proposed,
    /// "ARIS without tilting": the RIS is held level (R = I for gain and steering); the
    /// dynamics are unchanged; controls ΔΦ.
    NoTilt,
    /// Trained in the no-tilt physics, evaluated in the true tilted physics (and under
    /// `optimized` phases, its phase search sees the level-RIS channel too).
    IgnoreTilt,
    /// The ARIS hovers level at `scheme.fixed_position_m`; no attitude in the action.
    Fixed,
}

/// The role an environment plays: training or evaluation (not to be confused with the RIS
/// phases). Only `ignore-tilt` tells them apart: it trains in the level-RIS physics and is
/// evaluated in the tilted one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EnvRole {
    /// Training physics.
    #[default]
    Train,
    /// Evaluation physics.
    Evaluate,
}

crate::named_enum!(
    Scheme,
    field = "scheme.name",
    { Proposed => "proposed", NoTilt => "no-tilt", IgnoreTilt => "ignore-tilt", Fixed => "fixed" },
    moved { "random-phase" => "`random-phase` is a phase design now: scheme `proposed` with `mdp.phases = \"random\"`" }
);

impl Scheme {
    /// How the RIS is mounted in the physics of `role`.
    pub fn mount(self, role: EnvRole) -> RisMount {
        match (self, role) {
            (Scheme::NoTilt, _) | (Scheme::IgnoreTilt, EnvRole::Train) => RisMount::Level,
            _ => RisMount::Tilted,
        }
    }

    /// Whether the action carries attitude changes ΔΦ.
    pub fn controls_attitude(self) -> bool {
        self != Scheme::Fixed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for s in Scheme::ALL {
            assert_eq!(s.name().parse::<Scheme>().unwrap(), s);
        }
        let e = "tilted".parse::<Scheme>().unwrap_err().to_string();
        assert!(
            e.contains("`scheme.name` (tilted) must be one of proposed, no-tilt"),
            "{e}"
        );
        assert_eq!(Scheme::IgnoreTilt.mount(EnvRole::Train), RisMount::Level);
        assert_eq!(Scheme::IgnoreTilt.mount(EnvRole::Evaluate), RisMount::Tilted);
        assert_eq!(Scheme::NoTilt.mount(EnvRole::Evaluate), RisMount::Level);
    }
}
