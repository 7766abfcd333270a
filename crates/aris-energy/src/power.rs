//! Motor constants, power coefficients and the flight power (9)-(13).

use crate::error::{EnergyError, non_negative, positive, rule};
use aris_dynamics::{Airframe, EulerAngles};
use std::f64::consts::PI;

/// Rotor and motor constants (paper Table II).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorParams {
    /// Thrust coefficient C_t, N·s² (thrust per rotor = C_t ω²) (3).
    pub thrust_coefficient: f64,
    /// Torque coefficient C_m, N·m·s².
    pub torque_coefficient: f64,
    /// No-load current I_0, amperes.
    pub no_load_current_a: f64,
    /// No-load voltage U_0, volts.
    pub no_load_voltage_v: f64,
    /// Motor winding resistance R_0, ohms.
    pub resistance_ohm: f64,
    /// Motor velocity constant K_v, rpm per volt.
    pub kv_rpm_per_v: f64,
}

impl Default for MotorParams {
    /// The paper's motor: C_t = 4.848e-5, C_m = 8.891e-7, I_0 = 0.3 A, U_0 = 10 V,
    /// R_0 = 0.4 Ω, K_v = 380 rpm/V.
    fn default() -> Self {
        Self {
            thrust_coefficient: 4.848e-5,
            torque_coefficient: 8.891e-7,
            no_load_current_a: 0.3,
            no_load_voltage_v: 10.0,
            resistance_ohm: 0.4,
            kv_rpm_per_v: 380.0,
        }
    }
}

impl MotorParams {
    /// Checks every constant: positive coefficients, non-negative current and resistance,
    /// and `U_0 > I_0 R_0` so that the back-EMF constant K_E is positive.
    pub fn validate(&self) -> Result<(), EnergyError> {
        positive("thrust_coefficient", self.thrust_coefficient)?;
        positive("torque_coefficient", self.torque_coefficient)?;
        non_negative("no_load_current_a", self.no_load_current_a)?;
        positive("no_load_voltage_v", self.no_load_voltage_v)?;
        non_negative("resistance_ohm", self.resistance_ohm)?;
        positive("kv_rpm_per_v", self.kv_rpm_per_v)?;
        if self.no_load_voltage_v <= self.no_load_current_a * self.resistance_ohm {
            return Err(rule(
                "no_load_voltage_v",
                self.no_load_voltage_v,
                "must exceed no_load_current_a * resistance_ohm",
            ));
        }
        Ok(())
    }
}

/// The motor constants folded into the polynomial of (12)-(13).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerCoefficients {
    /// c_0 = I_0² R_0, watts.
    pub c0: f64,
    /// c_1 = 30 K_E I_0 / π.
    pub c1: f64,
    /// c_2 = 2 C_m R_0 I_0 / K_T.
    pub c2: f64,
    /// c_3 = 30 C_m K_E / (π K_T).
    pub c3: f64,
    /// c_4 = C_m² R_0 / K_T².
    pub c4: f64,
    /// Back-EMF constant K_E = (U_0 - I_0 R_0) / (K_v U_0), volts per rpm.
    pub k_e: f64,
    /// Torque constant K_T = 9.55 K_E, N·m per ampere.
    pub k_t: f64,
}

impl PowerCoefficients {
    /// Computes the coefficients from validated motor constants (12).
    pub fn from_motor(motor: &MotorParams) -> Result<Self, EnergyError> {
        motor.validate()?;
        let (i0, u0, r0, kv, cm) = (
            motor.no_load_current_a,
            motor.no_load_voltage_v,
            motor.resistance_ohm,
            motor.kv_rpm_per_v,
            motor.torque_coefficient,
        );
        let k_e = (u0 - i0 * r0) / (kv * u0);
        let k_t = 9.55 * k_e;
        Ok(Self {
            c0: i0 * i0 * r0,
            c1: 30.0 * k_e * i0 / PI,
            c2: 2.0 * cm * r0 * i0 / k_t,
            c3: 30.0 * cm * k_e / (PI * k_t),
            c4: cm * cm * r0 / (k_t * k_t),
            k_e,
            k_t,
        })
    }
}

/// The electrical state of one rotor at an attitude (9)-(12).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorState {
    /// Angular speed ω, rad/s (9).
    pub omega_rad_s: f64,
    /// Rotor speed N = 30 ω / π, rpm.
    pub rpm: f64,
    /// Motor current I = (C_m / K_T) ω² + I_0, amperes (10).
    pub current_a: f64,
    /// Motor voltage U = K_E N + I R_0, volts (11).
    pub voltage_v: f64,
    /// Electrical power P_i = U I, watts (12).
    pub power_w: f64,
}

/// The flight-power model: airframe weight, motor constants and their coefficients, validated
/// once at construction.
#[derive(Debug, Clone, PartialEq)]
pub struct PowerModel {
    weight_over_ct: f64,
    motor: MotorParams,
    coefficients: PowerCoefficients,
}

impl PowerModel {
    /// Validates the airframe and motor and precomputes c0..c4.
    pub fn new(airframe: &Airframe, motor: MotorParams) -> Result<Self, EnergyError> {
        airframe.validate()?;
        let coefficients = PowerCoefficients::from_motor(&motor)?;
        Ok(Self {
            weight_over_ct: airframe.weight_n() / motor.thrust_coefficient,
            motor,
            coefficients,
        })
    }

    /// The paper's airframe and motor.
    pub fn paper_default() -> Self {
        Self::new(&Airframe::default(), MotorParams::default()).expect("the paper defaults are valid")
    }

    /// The coefficients c0..c4 (12).
    pub fn coefficients(&self) -> &PowerCoefficients {
        &self.coefficients
    }

    /// The motor constants.
    pub fn motor(&self) -> &MotorParams {
        &self.motor
    }

    /// `X = m g / (C_t cφ cθ)`, the sum of ω² over the four rotors (from (5), (6)).
    /// An error for a non-finite attitude or one outside the models' domain
    /// ([`MIN_TILT_COSINE`](aris_dynamics::MIN_TILT_COSINE)).
    fn x(&self, attitude: &EulerAngles) -> Result<f64, EnergyError> {
        Ok(self.weight_over_ct / attitude.checked_tilt_cosine()?)
    }

    /// Total flight power of the four rotors at this attitude, watts (13):
    ///
    /// ```text
    /// P_fly = c4/4 X² + c3/2 X^{3/2} + c2 X + 2 c1 X^{1/2} + 4 c0
    /// ```
    pub fn flight_power_w(&self, attitude: &EulerAngles) -> Result<f64, EnergyError> {
        let x = self.x(attitude)?;
        let c = &self.coefficients;
        let sx = x.sqrt();
        Ok(c.c4 / 4.0 * x * x + c.c3 / 2.0 * x * sx + c.c2 * x + 2.0 * c.c1 * sx + 4.0 * c.c0) // (13)
    }

    /// One rotor's speed, current, voltage and power at this attitude, by (9)-(12) directly
    /// from the motor constants (not through c0..c4). `4 · power_w` equals (13).
    pub fn rotor(&self, attitude: &EulerAngles) -> Result<RotorState, EnergyError> {
        let x = self.x(attitude)?;
        let c = &self.coefficients;
        let omega = (x / 4.0).sqrt(); // (9)
        let rpm = 30.0 * omega / PI;
        let current = self.motor.torque_coefficient / c.k_t * omega * omega + self.motor.no_load_current_a; // (10)
        let voltage = c.k_e * rpm + current * self.motor.resistance_ohm; // (11)
        Ok(RotorState {
            omega_rad_s: omega,
            rpm,
            current_a: current,
            voltage_v: voltage,
            power_w: voltage * current,
        })
    }

    /// Energy of one slot flown at `attitude`, joules: `P_fly(Φ[l+1]) δ`.
    pub fn slot_energy_j(&self, attitude: &EulerAngles, slot_s: f64) -> Result<f64, EnergyError> {
        non_negative("slot_s", slot_s)?;
        Ok(self.flight_power_w(attitude)? * slot_s)
    }
}

/// Flight power of the ARIS at an attitude, watts (13). See [`PowerModel::flight_power_w`].
pub fn flight_power(model: &PowerModel, attitude: &EulerAngles) -> Result<f64, EnergyError> {
    model.flight_power_w(attitude)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn hover_check_value() {
        let m = PowerModel::paper_default();
        let p = m.flight_power_w(&EulerAngles::LEVEL).unwrap();
        assert!((p - 274.46).abs() < 0.01, "hover power {p}");
        assert_relative_eq!(
            m.slot_energy_j(&EulerAngles::LEVEL, 30.0).unwrap(),
            8234.0,
            epsilon = 1.0
        );
        // Hand values of the per-rotor path: ω = 389.57 rad/s, I = 5.734 A, U = 11.966 V.
        let r = m.rotor(&EulerAngles::LEVEL).unwrap();
        assert_relative_eq!(r.omega_rad_s, 389.57, epsilon = 0.01);
        assert_relative_eq!(r.current_a, 5.734, epsilon = 0.001);
        assert_relative_eq!(r.voltage_v, 11.966, epsilon = 0.001);
    }

    proptest! {
        #[test]
        fn polynomial_equals_rotor_path(r in -1.5f64..1.5, p in -1.5f64..1.5, y in 0.0f64..6.3) {
            let m = PowerModel::paper_default();
            let a = EulerAngles::new(r, p, y);
            // Inside the domain a finite power, outside it an error, never a huge number.
            let inside = a.tilt_cosine() >= aris_dynamics::MIN_TILT_COSINE;
            prop_assert_eq!(m.flight_power_w(&a).is_ok(), inside);
            prop_assume!(inside);
            let poly = m.flight_power_w(&a).unwrap();
            let rotor = m.rotor(&a).unwrap();
            prop_assert!((poly - 4.0 * rotor.voltage_v * rotor.current_a).abs() <= 1e-9 * poly);
        }

        #[test]
        fn power_grows_with_tilt(r in 0.0f64..1.4, p in 0.0f64..1.4, dr in 0.001f64..0.1, dp in 0.001f64..0.1, y in 0.0f64..6.3) {
            let m = PowerModel::paper_default();
            prop_assume!(EulerAngles::new(r + dr, p + dp, y).tilt_cosine() >= aris_dynamics::MIN_TILT_COSINE);
            let base = m.flight_power_w(&EulerAngles::new(r, p, y)).unwrap();
            prop_assert!(m.flight_power_w(&EulerAngles::new(r + dr, p, y)).unwrap() > base);
            prop_assert!(m.flight_power_w(&EulerAngles::new(-r - dr, p, y)).unwrap() > base);
            prop_assert!(m.flight_power_w(&EulerAngles::new(r, p + dp, y)).unwrap() > base);
            prop_assert!(m.flight_power_w(&EulerAngles::new(r, -p - dp, y)).unwrap() > base);
            // Yaw costs nothing.
            prop_assert!((m.flight_power_w(&EulerAngles::new(r, p, 0.0)).unwrap() - base).abs() < 1e-9 * base);
        }
    }

    #[test]
    fn rejects_bad_input() {
        let m = PowerModel::paper_default();
        let e = m.flight_power_w(&EulerAngles::new(f64::NAN, 0.0, 0.0)).unwrap_err();
        assert_eq!(e.to_string(), "`roll_rad` (NaN) must be finite");
        let e = m.flight_power_w(&EulerAngles::new(2.0, 0.0, 0.0)).unwrap_err();
        assert!(e.to_string().starts_with("`tilt_cosine`"));
        // At f64's π/2 the cosine is 6e-17, not 0: still outside the domain, not 1.3e34 W.
        let e = m
            .flight_power_w(&EulerAngles::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0))
            .unwrap_err();
        assert!(e.to_string().starts_with("`tilt_cosine`"), "{e}");
        let bad = MotorParams {
            kv_rpm_per_v: 0.0,
            ..Default::default()
        };
        assert_eq!(
            PowerModel::new(&Airframe::default(), bad).unwrap_err().to_string(),
            "`kv_rpm_per_v` (0) must be positive"
        );
        let bad = MotorParams {
            no_load_voltage_v: 0.1,
            ..Default::default()
        };
        assert!(
            PowerModel::new(&Airframe::default(), bad)
                .unwrap_err()
                .to_string()
                .contains("no_load_voltage_v")
        );
        let bad = Airframe {
            mass_kg: f64::NAN,
            ..Default::default()
        };
        assert_eq!(
            PowerModel::new(&bad, MotorParams::default()).unwrap_err().to_string(),
            "`mass_kg` (NaN) must be finite"
        );
        assert!(m.slot_energy_j(&EulerAngles::LEVEL, -1.0).is_err());
    }
}
