//! The Lambertian RIS gain (24)-(26), which is also the service factor κ_k of (35).

/// RIS power gain for a BS-RIS-user path (26):
///
/// ```text
/// g = D_m² |cos γ_B cos γ_k|^z   if cos γ_B > 0 and cos γ_k > 0,   else 0
/// ```
///
/// `z` is the Lambertian exponent and `d_m` the maximum directivity (the paper's D_m; with the
/// exponential-Lambertian pattern D_m = 2(z + 1)). A node behind the surface gets gain 0, so
/// 0 ≤ g ≤ D_m² (up to the rounding of the cosines).
///
/// Domain: `z ≥ 0` and `d_m > 0`, both finite (what [`ChannelParams::validate`] checks), and
/// cosines in [-1, 1] (an excess of up to 1e-9, which the dot products of unit vectors give by
/// rounding, is accepted). Outside it, and for a NaN input, the gain is NaN: a bad input is
/// never a silent 0, and z < 0 cannot give a gain above D_m².
///
/// [`ChannelParams::validate`]: crate::ChannelParams::validate
pub fn ris_gain(cos_bs: f64, cos_gu: f64, z: f64, d_m: f64) -> f64 {
    const COS_ROUNDING: f64 = 1e-9;
    // Every comparison with a NaN is false, so a NaN anywhere fails this test.
    let in_domain = z >= 0.0
        && z.is_finite()
        && d_m > 0.0
        && d_m.is_finite()
        && cos_bs.abs() <= 1.0 + COS_ROUNDING
        && cos_gu.abs() <= 1.0 + COS_ROUNDING;
    if !in_domain {
        return f64::NAN;
    }
    if cos_bs > 0.0 && cos_gu > 0.0 {
        d_m * d_m * (cos_bs * cos_gu).abs().powf(z) // (26)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn gain_cases() {
        assert_relative_eq!(ris_gain(1.0, 1.0, 1.0, 4.0), 16.0);
        assert_relative_eq!(ris_gain(0.5, 0.8, 1.0, 4.0), 16.0 * 0.4);
        assert_relative_eq!(ris_gain(0.5, 0.8, 2.0, 6.0), 36.0 * 0.16, epsilon = 1e-12);
        assert_eq!(ris_gain(-0.1, 0.9, 1.0, 4.0), 0.0);
        assert_eq!(ris_gain(0.9, 0.0, 1.0, 4.0), 0.0);
        // Bad inputs are NaN, not 0 and not a gain above D_m².
        assert!(ris_gain(f64::NAN, 0.9, 1.0, 4.0).is_nan());
        assert!(ris_gain(0.9, f64::NAN, 1.0, 4.0).is_nan());
        assert!(ris_gain(0.5, 0.5, -1.0, 4.0).is_nan());
        assert!(ris_gain(0.5, 0.5, f64::INFINITY, 4.0).is_nan());
        assert!(ris_gain(0.5, 0.5, 1.0, -4.0).is_nan());
        assert!(ris_gain(0.5, 0.5, 1.0, 0.0).is_nan());
        assert!(ris_gain(1.5, 0.5, 1.0, 4.0).is_nan());
        assert!(ris_gain(0.5, -1.5, 1.0, 4.0).is_nan());
        // A rounding excess of the cosines is accepted.
        assert!(ris_gain(1.0 + 1e-15, 1.0, 1.0, 4.0).is_finite());
    }

    proptest::proptest! {
        /// Inside the domain, 0 ≤ g ≤ D_m² (1 + rounding); outside it, NaN.
        #[test]
        fn gain_is_bounded_or_nan(cb in -1.2f64..1.2, cg in -1.2f64..1.2, z in -2.0f64..10.0, d in -2.0f64..20.0) {
            let g = ris_gain(cb, cg, z, d);
            let inside = z >= 0.0 && d > 0.0 && cb.abs() <= 1.0 && cg.abs() <= 1.0;
            if inside {
                proptest::prop_assert!((0.0..=d * d).contains(&g), "g = {}", g);
            } else {
                proptest::prop_assert!(g.is_nan(), "g = {}", g);
            }
        }
    }
}
