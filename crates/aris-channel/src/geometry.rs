//! Directions and incidence angles between the ARIS and a node (19)-(21).

use aris_dynamics::{EulerAngles, Vec3};

/// Unit vector from `node_m` to `ris_m`, e_X = (q - p_X)/‖q - p_X‖, and the distance, metres.
/// `None` when the two points coincide.
pub fn unit_direction(node_m: &Vec3, ris_m: &Vec3) -> Option<(Vec3, f64)> {
    let d = ris_m - node_m;
    let dist = d.norm();
    (dist > 0.0 && dist.is_finite()).then(|| (d / dist, dist))
}

/// Azimuth α and elevation β (radians) of a unit direction (20):
/// `e = (cβ cα, cβ sα, sβ)`.
pub fn azimuth_elevation(direction: &Vec3) -> (f64, f64) {
    let alpha = direction.y.atan2(direction.x);
    let beta = direction.z.clamp(-1.0, 1.0).asin();
    (alpha, beta)
}

/// Cosine of the angle between the signal of a node and the RIS normal, the dot form of (21):
/// `cos γ = -e⊥ · e_X`, with `e_X` pointing from the node to the RIS.
///
/// Positive when the node is in front of the surface; `<= 0` means behind it (no gain).
/// Returns 0 (no gain) when the node sits exactly at the RIS, and NaN when a position or the
/// normal is not finite or the normal is zero: a bad input is never a silent 0.
pub fn cos_incidence(normal: &Vec3, ris_position_m: &Vec3, node_position_m: &Vec3) -> f64 {
    let d = ris_position_m - node_position_m;
    let dist = d.norm();
    if dist == 0.0 {
        return 0.0;
    }
    -normal.dot(&(d / dist)) / normal.norm() // (21); NaN and ∞ propagate to NaN
}

/// The closed form of (21), corrected (specification section 12, item 4: the second term
/// carries sin φ where the paper prints sin θ):
///
/// ```text
/// cos γ = cφ sθ cβ cos(α - ψ) + sφ cβ sin(ψ - α) + sβ cφ cθ
/// ```
pub fn cos_incidence_closed_form(attitude: &EulerAngles, azimuth_rad: f64, elevation_rad: f64) -> f64 {
    let (sr, cr) = attitude.roll.sin_cos();
    let (sp, cp) = attitude.pitch.sin_cos();
    let (sb, cb) = elevation_rad.sin_cos();
    let psi = attitude.yaw;
    cr * sp * cb * (azimuth_rad - psi).cos() + sr * cb * (psi - azimuth_rad).sin() + sb * cr * cp // (21)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;
    use std::f64::consts::{FRAC_PI_2, PI};

    fn point() -> impl Strategy<Value = Vec3> {
        (-200.0f64..200.0, -200.0f64..200.0, -50.0f64..50.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    proptest! {
        #[test]
        fn closed_form_equals_dot_form(r in -PI..PI, p in -FRAC_PI_2..FRAC_PI_2, y in 0.0..2.0 * PI, node in point()) {
            let att = EulerAngles::new(r, p, y);
            let ris = Vec3::new(60.0, 60.0, 100.0);
            let (e, _) = unit_direction(&node, &ris).unwrap();
            let (alpha, beta) = azimuth_elevation(&e);
            let dot = cos_incidence(&att.ris_normal(), &ris, &node);
            let closed = cos_incidence_closed_form(&att, alpha, beta);
            prop_assert!((dot - closed).abs() < 1e-12, "{dot} vs {closed}");
        }

        #[test]
        fn level_ris_gives_sine_of_elevation(node in point()) {
            let ris = Vec3::new(60.0, 60.0, 100.0);
            let (e, _) = unit_direction(&node, &ris).unwrap();
            let (_, beta) = azimuth_elevation(&e);
            let c = cos_incidence(&EulerAngles::LEVEL.ris_normal(), &ris, &node);
            prop_assert!((c - beta.sin()).abs() < 1e-12);
            prop_assert!(c > 0.0); // every node below the RIS is in front of it
        }
    }

    #[test]
    fn node_behind_the_surface() {
        let ris = Vec3::new(0.0, 0.0, 100.0);
        // A node above a level RIS is behind it.
        assert!(cos_incidence(&EulerAngles::LEVEL.ris_normal(), &ris, &Vec3::new(10.0, 0.0, 150.0)) < 0.0);
        // Pitched by 80°, the normal points almost along -x (at yaw 0): a node far along +x at
        // the RIS's height is behind the surface.
        let tilted = EulerAngles::new(0.0, 80f64.to_radians(), 0.0);
        assert!(cos_incidence(&tilted.ris_normal(), &ris, &Vec3::new(500.0, 0.0, 100.0)) < 0.0);
        assert_eq!(cos_incidence(&EulerAngles::LEVEL.ris_normal(), &ris, &ris), 0.0);
        let level = EulerAngles::LEVEL.ris_normal();
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(
                cos_incidence(&level, &ris, &Vec3::new(bad, 0.0, 0.0)).is_nan(),
                "node {bad}"
            );
            assert!(
                cos_incidence(&level, &Vec3::new(0.0, bad, 100.0), &Vec3::zeros()).is_nan(),
                "ris {bad}"
            );
            assert!(
                cos_incidence(&Vec3::new(0.0, 0.0, bad), &ris, &Vec3::zeros()).is_nan(),
                "normal {bad}"
            );
        }
        assert!(cos_incidence(&Vec3::zeros(), &ris, &Vec3::zeros()).is_nan());
        assert_relative_eq!(
            cos_incidence(&EulerAngles::LEVEL.ris_normal(), &ris, &Vec3::new(0.0, 0.0, 0.0)),
            1.0,
            epsilon = 1e-15
        );
    }
}
