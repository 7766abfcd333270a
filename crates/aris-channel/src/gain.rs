//! The Lambertian RIS gain (24)-(26), which is also the service factor κ_k of (35).

/// RIS power gain for a BS-RIS-user path (26):
///
/// ```text
/// g = D_m² |cos γ_B cos γ_k|^z   if cos γ_B > 0 and cos γ_k > 0,   else 0
/// ```
///
/// `z` is the Lambertian exponent and `d_m` the maximum directivity (the paper's D_m; with the
/// exponential-Lambertian pattern D_m = 2(z + 1)). A node behind the surface gets gain 0. A
/// NaN cosine also gives 0, so the gain is always finite for finite `z` and `d_m`.
pub fn ris_gain(cos_bs: f64, cos_gu: f64, z: f64, d_m: f64) -> f64 {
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
        assert_eq!(ris_gain(f64::NAN, 0.9, 1.0, 4.0), 0.0);
    }
}
