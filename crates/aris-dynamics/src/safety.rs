//! A constraint-respecting action layer: the attitude change nearest to a requested one whose
//! slot keeps the acceleration and speed limits (1), (2).
//!
//! The paper adjusts actions only to keep the attitude limits (30e)-(30g) and charges a penalty
//! when (1) ‖v‖ <= v_max or (2) ‖a‖ <= a_max is broken. [`SlotDynamics::safe_change`] goes one
//! step further, in the same spirit: it replaces the requested change by one whose slot meets
//! (1) and (2) wherever that is reachable within the attitude limits. It works in acceleration
//! space, where the safe set of a slot is the intersection of two discs,
//!
//! ```text
//! ‖a‖ <= a_max                       (2)
//! ‖v + a δ‖ <= v_max                 (1), judged on v[l+1] = v[l] + a δ (38)
//! ```
//!
//! projects the requested slot's acceleration onto it (the nearest safe acceleration), and
//! inverts (7)-(8) at the requested yaw, drag included, to the roll and pitch that produce it.
//! Actions whose slot is already safe are returned unchanged. Because drag is part of the
//! inversion, a fast ARIS may hold more tilt than a_max alone would allow at rest.
//!
//! With `keep_region`, each axis adds an interval for its acceleration: the slot must end at a
//! position and velocity from which the ARIS can stop before the boundary ahead, braking at
//! `brake_fraction` a_max after `reaction_slots` slots of reaction (0.6 and 2 by default: the
//! attitude turns at most 15° per slot). The requested
//! acceleration is clipped to those intervals before the disc projection, so the limits (1),
//! (2) win where the three cannot all be met.

use crate::attitude::EulerAngles;
use crate::kinematics::{FlightState, SlotDynamics};
use crate::math::{Real, Vec2};

/// The speed and acceleration limits the safe layer keeps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionLimits {
    /// v_max, m/s (1).
    pub max_speed_mps: Real,
    /// a_max, m/s² (2).
    pub max_accel_mps2: Real,
    /// Also keep the region: the slot must end where the ARIS can still stop before every
    /// boundary, braking at `brake_fraction` a_max after `reaction_slots` slots of reaction.
    pub keep_region: bool,
    /// With `keep_region`: the fraction of a_max the braking distance assumes, in (0, 1]
    /// ([`BRAKE_FRACTION`] by default).
    pub brake_fraction: Real,
    /// With `keep_region`: the slots flown at the new velocity before braking starts, >= 0
    /// ([`REACTION_SLOTS`] by default).
    pub reaction_slots: Real,
}

/// What [`SlotDynamics::safe_change`] decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafeChange {
    /// The attitude change to apply (equal to the request when `adjusted` is false).
    pub delta: EulerAngles,
    /// Whether the request was changed.
    pub adjusted: bool,
}

impl SlotDynamics {
    /// The attitude change nearest (in acceleration) to `delta` whose slot keeps
    /// ‖a‖ <= `limits.max_accel_mps2` and ‖v + a δ‖ <= `limits.max_speed_mps`.
    ///
    /// The request is first clipped as [`step`](Self::step) would (30e)-(30g); if that slot is
    /// safe it is returned as is. Otherwise its acceleration is projected onto the safe set and
    /// the roll and pitch that give the projected acceleration at the requested yaw are found
    /// by inverting (7)-(8); they are then clipped to the attitude limits again, so when the
    /// safe attitude is out of reach in one slot the result is the nearest reachable one. When
    /// the two discs do not meet (the ARIS is already faster than v_max + a_max δ), the layer
    /// decelerates at a_max. Non-finite inputs are returned unchanged (`step` reports them).
    pub fn safe_change(&self, state: &FlightState, delta: &EulerAngles, limits: &MotionLimits) -> SafeChange {
        let unchanged = SafeChange {
            delta: *delta,
            adjusted: false,
        };
        if state.validate().is_err() || !(delta.roll.is_finite() && delta.pitch.is_finite() && delta.yaw.is_finite()) {
            return unchanged;
        }
        let lim = self.limits();
        let air = self.airframe();
        let (dt, v) = (self.slot_s(), state.velocity_mps);
        let requested = lim.apply(&state.attitude, delta);
        let a_req = air.acceleration(&requested, v);
        let (a_max, v_max) = (limits.max_accel_mps2, limits.max_speed_mps);
        let (c_speed, r_speed) = (-v / dt, v_max / dt);
        let (lo, hi) = if limits.keep_region {
            let r = self.region();
            let brake = limits.brake_fraction * a_max;
            let axis = |k: usize| {
                let (p, v, min, max) = (state.position_m[k], v[k], r.min_m[k], r.max_m[k]);
                let hi = stop_before(p, v, max, brake, limits.reaction_slots, dt);
                let lo = -stop_before(-p, -v, -min, brake, limits.reaction_slots, dt);
                (lo, hi)
            };
            let (x, y) = (axis(0), axis(1));
            (Vec2::new(x.0, y.0), Vec2::new(x.1, y.1))
        } else {
            (Vec2::repeat(Real::NEG_INFINITY), Vec2::repeat(Real::INFINITY))
        };
        let in_box = |a: Vec2| (0..2).all(|k| a[k] >= lo[k] && a[k] <= hi[k]);
        let inside = |a: Vec2| a.norm() <= a_max && (a - c_speed).norm() <= r_speed && in_box(a);
        if inside(a_req) {
            return unchanged;
        }
        let boxed = Vec2::new(
            a_req.x.max(lo.x).min(hi.x.max(lo.x)),
            a_req.y.max(lo.y).min(hi.y.max(lo.y)),
        );
        let target = project_two_discs(boxed, a_max, c_speed, r_speed).unwrap_or_else(|| {
            if v.norm() > 0.0 {
                -v * (a_max / v.norm())
            } else {
                Vec2::zeros()
            }
        });
        // Thrust part of (7)-(8): a + drag, then invert at the requested yaw:
        // tanθ = (cψ t_x + sψ t_y)/g, tanφ/cθ = (sψ t_x - cψ t_y)/g.
        let drag = Vec2::new(
            air.drag_x * v.x * v.x.abs() / air.mass_kg,
            air.drag_y * v.y * v.y.abs() / air.mass_kg,
        );
        let t = target + drag;
        let g = air.gravity_mps2;
        let (sy, cy) = requested.yaw.sin_cos();
        let pitch = ((cy * t.x + sy * t.y) / g).atan();
        let roll = (((sy * t.x - cy * t.y) / g) * pitch.cos()).atan();
        let s = &state.attitude;
        let (roll_lo, roll_hi) = reach(s.roll, lim.max_delta_roll_rad, lim.max_roll_rad);
        let (pitch_lo, pitch_hi) = reach(s.pitch, lim.max_delta_pitch_rad, lim.max_pitch_rad);
        let yaw_change = lim.clip_change(delta).yaw;
        let at = |roll: Real, pitch: Real| EulerAngles::new(roll - s.roll, pitch - s.pitch, yaw_change);
        let accel = |roll: Real, pitch: Real| air.acceleration(&lim.apply(s, &at(roll, pitch)), v);
        let (mut roll, mut pitch) = (roll.clamp(roll_lo, roll_hi), pitch.clamp(pitch_lo, pitch_hi));
        if !inside(accel(roll, pitch)) {
            // The safe attitude is out of reach in one slot: search the reachable box for the
            // safe attitude nearest the target (or, if none is safe, the least unsafe one).
            let excess = |a: Vec2| {
                let outside_box: Real = (0..2).map(|k| (lo[k] - a[k]).max(0.0) + (a[k] - hi[k]).max(0.0)).sum();
                (a.norm() - a_max).max(0.0) + ((a - c_speed).norm() - r_speed).max(0.0) * dt + 1e-3 * outside_box
            };
            let mut best = (Real::INFINITY, Real::INFINITY, roll, pitch);
            const N: usize = 12;
            for i in 0..=N {
                for j in 0..=N {
                    let r = roll_lo + (roll_hi - roll_lo) * i as Real / N as Real;
                    let p = pitch_lo + (pitch_hi - pitch_lo) * j as Real / N as Real;
                    let a = accel(r, p);
                    let key = (excess(a), (a - target).norm());
                    if key.0 < best.0 || (key.0 == best.0 && key.1 < best.1) {
                        best = (key.0, key.1, r, p);
                    }
                }
            }
            (roll, pitch) = (best.2, best.3);
        }
        SafeChange {
            delta: at(roll, pitch),
            adjusted: true,
        }
    }
}

/// Braking the region keeping plans with, as a fraction of a_max.
pub const BRAKE_FRACTION: Real = 0.6;
/// Slots of reaction before that braking (the attitude turns at most Δθ_max per slot).
pub const REACTION_SLOTS: Real = 2.0;

/// The largest acceleration along an axis that ends the slot (from position `p` and velocity
/// `v`) where the ARIS, moving towards `max`, can still stop before it: `reaction` slots
/// at the new velocity, then braking at `brake`. Solves, for the new velocity
/// w = v + a δ >= 0, `p + (v + w) δ / 2 + reaction w δ + w² / (2 brake) = max`; when even w = 0 overshoots, the answer
/// stops the ARIS within the slot (a = −v/δ), which the disc projection then bounds.
fn stop_before(p: Real, v: Real, max: Real, brake: Real, reaction: Real, dt: Real) -> Real {
    let b = (0.5 + reaction) * dt; // the w-terms: w δ/2 from the slot, w δ per reaction slot
    let c = p + 0.5 * v * dt - max;
    let disc = b * b - 2.0 * c / brake;
    let w = if c <= 0.0 { brake * (-b + disc.sqrt()) } else { 0.0 };
    (w - v) / dt
}

/// The interval of an angle reachable in one slot: `now ± step`, within `±max`.
fn reach(now: Real, step: Real, max: Real) -> (Real, Real) {
    ((now - step).max(-max), (now + step).min(max))
}

/// The point nearest to `p` in {‖a‖ <= r1} ∩ {‖a - c2‖ <= r2}, or `None` when the discs do
/// not meet. Either the projection onto one disc lies in the other, or the nearest point is
/// one of the two points where the circles cross.
fn project_two_discs(p: Vec2, r1: Real, c2: Vec2, r2: Real) -> Option<Vec2> {
    const TOL: Real = 1e-9;
    let onto = |p: Vec2, c: Vec2, r: Real| {
        let d = p - c;
        if d.norm() <= r { p } else { c + d * (r / d.norm()) }
    };
    let in1 = |a: Vec2| a.norm() <= r1 * (1.0 + TOL) + TOL;
    let in2 = |a: Vec2| (a - c2).norm() <= r2 * (1.0 + TOL) + TOL;
    let q1 = onto(p, Vec2::zeros(), r1);
    if in2(q1) {
        return Some(q1);
    }
    let q2 = onto(p, c2, r2);
    if in1(q2) {
        return Some(q2);
    }
    let d = c2.norm();
    if d == 0.0 || d > r1 + r2 || d < (r1 - r2).abs() {
        return None;
    }
    let along = (r1 * r1 - r2 * r2 + d * d) / (2.0 * d);
    let h = (r1 * r1 - along * along).max(0.0).sqrt();
    let u = c2 / d;
    let base = u * along;
    let perp = Vec2::new(-u.y, u.x) * h;
    let (x1, x2) = (base + perp, base - perp);
    Some(if (x1 - p).norm() <= (x2 - p).norm() { x1 } else { x2 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec3;
    use crate::region::Region;
    use proptest::prelude::*;

    const PAPER: MotionLimits = MotionLimits {
        max_speed_mps: 15.0,
        max_accel_mps2: 5.0,
        keep_region: false,
        brake_fraction: BRAKE_FRACTION,
        reaction_slots: REACTION_SLOTS,
    };

    fn slot(d: &SlotDynamics, s: &FlightState, delta: &EulerAngles) -> (Vec2, Vec2, FlightState) {
        let out = d.step(s, delta).unwrap();
        (out.acceleration_mps2, out.unprojected_velocity_mps, out.state)
    }

    #[test]
    fn two_discs_by_hand() {
        // Inside both: unchanged.
        let p = Vec2::new(1.0, 0.0);
        assert_eq!(project_two_discs(p, 2.0, Vec2::new(3.0, 0.0), 3.0), Some(p));
        // Far along +x, the speed disc is the tighter one: projection onto it.
        let q = project_two_discs(Vec2::new(10.0, 0.0), 5.0, Vec2::new(-1.0, 0.0), 4.0).unwrap();
        assert!((q - Vec2::new(3.0, 0.0)).norm() < 1e-12);
        // Disjoint discs.
        assert_eq!(project_two_discs(Vec2::zeros(), 1.0, Vec2::new(5.0, 0.0), 1.0), None);
        // Lens: the nearest point is a crossing of the circles (both radius 1, centres 1 apart).
        let q = project_two_discs(Vec2::new(0.5, 5.0), 1.0, Vec2::new(1.0, 0.0), 1.0).unwrap();
        assert!((q - Vec2::new(0.5, 0.75f64.sqrt())).norm() < 1e-12);
    }

    #[test]
    fn a_hard_pitch_from_rest_is_held_to_a_max() {
        let d = SlotDynamics::paper_default();
        let mut s = FlightState::at_rest(Vec3::new(20.0, 20.0, 100.0));
        // Two slots of the largest pitch change ask for 30°: 5.66 m/s² > 5 at rest.
        let step = EulerAngles::new(0.0, std::f64::consts::PI / 12.0, 0.0);
        let (a, _, next) = slot(&d, &s, &step);
        assert!(a.norm() < 5.0);
        s = next;
        let (a, _, _) = slot(&d, &s, &step);
        assert!(a.norm() > 5.0, "the paper's layer lets 30° through: {}", a.norm());
        let safe = d.safe_change(&s, &step, &PAPER);
        assert!(safe.adjusted);
        let (a, _, n) = slot(&d, &s, &safe.delta);
        assert!((a.norm() - 5.0).abs() < 1e-9, "held at a_max: {}", a.norm());
        assert!(a.x > 4.99 && n.attitude.pitch > s.attitude.pitch);
    }

    #[test]
    fn drag_lets_a_fast_aris_tilt_further() {
        let d = SlotDynamics::paper_default();
        // At 14 m/s along x, drag is 0.11 · 196 / 3 = 7.19 m/s²: holding 40° of pitch gives
        // a = 9.81 tan 40° - 7.19 = 1.05 m/s², within a_max, though 40° at rest would give 8.2.
        let s = FlightState {
            velocity_mps: Vec2::new(14.0, 0.0),
            attitude: EulerAngles::new(0.0, 40f64.to_radians(), 0.0),
            ..FlightState::at_rest(Vec3::new(50.0, 50.0, 100.0))
        };
        let hold = EulerAngles::LEVEL;
        let safe = d.safe_change(&s, &hold, &PAPER);
        assert!(!safe.adjusted, "a safe slot is left alone");
        // Pitching to 45° gives a = 2.62 and v = 15.3 m/s, breaking (1): the layer trims the pitch.
        let more = EulerAngles::new(0.0, 0.26, 0.0);
        let (_, v, _) = slot(&d, &s, &more);
        assert!(v.norm() > 15.0);
        let safe = d.safe_change(&s, &more, &PAPER);
        let (a, v, _) = slot(&d, &s, &safe.delta);
        assert!(safe.adjusted && v.norm() <= 15.0 + 1e-9 && a.norm() <= 5.0 + 1e-9);
    }

    proptest! {
        /// Over random flights, every slot the layer shapes keeps (1) and (2), and a request
        /// whose slot already keeps them passes unchanged.
        #[test]
        fn safe_flights_keep_the_limits(
            deltas in proptest::collection::vec((-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0), 1..120),
        ) {
            // A region too large to reach: a wall zeroes the velocity normal to it (the drag
            // that balanced the tilt vanishes), which no attitude reachable in one slot may
            // undo; the layer does not keep the region (P_1 still applies).
            let big = Region { min_m: Vec2::new(-1e4, -1e4), max_m: Vec2::new(1e4, 1e4) };
            let p = SlotDynamics::paper_default();
            let d = SlotDynamics::new(*p.airframe(), *p.limits(), big, p.slot_s()).unwrap();
            let lim = d.limits();
            let mut s = FlightState::at_rest(Vec3::new(75.0, 75.0, 100.0));
            for (r, p, y) in deltas {
                let req = EulerAngles::new(r * lim.max_delta_roll_rad, p * lim.max_delta_pitch_rad, y * lim.max_delta_yaw_rad);
                let (a0, v0, _) = slot(&d, &s, &req);
                let safe = d.safe_change(&s, &req, &PAPER);
                if a0.norm() <= 5.0 && v0.norm() <= 15.0 {
                    prop_assert!(!safe.adjusted);
                    prop_assert_eq!(safe.delta, req);
                }
                let out = d.step(&s, &safe.delta).unwrap();
                prop_assert!(out.acceleration_mps2.norm() <= 5.0 + 1e-6, "a = {}", out.acceleration_mps2.norm());
                prop_assert!(out.unprojected_velocity_mps.norm() <= 15.0 + 1e-6, "v = {}", out.unprojected_velocity_mps.norm());
                s = out.state;
            }
        }

    }

    /// With `keep_region`, random flights in the paper's region keep (2) in every slot and
    /// leave the region in almost none: random yaw keeps turning the thrust direction, so a
    /// fast ARIS cannot always turn its tilt round in time (braking is planned at 0.6 a_max
    /// after two slots of reaction). The paper's layer, on the same requests, leaves it often.
    #[test]
    fn region_keeping_flights_nearly_always_stay_inside() {
        let d = SlotDynamics::paper_default();
        let lim = *d.limits();
        let keep = MotionLimits {
            keep_region: true,
            ..PAPER
        };
        let (mut left, mut paper_left, mut slots) = (0, 0, 0);
        for seed in 0..200u64 {
            // xorshift64*, uniform in [-1, 1): this crate has no rand dependency.
            let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
            let (mut s, mut p) = (
                FlightState::at_rest(Vec3::new(20.0, 20.0, 100.0)),
                FlightState::at_rest(Vec3::new(20.0, 20.0, 100.0)),
            );
            for _ in 0..120 {
                let mut u = || {
                    x ^= x >> 12;
                    x ^= x << 25;
                    x ^= x >> 27;
                    (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 52) as f64 - 1.0
                };
                let req = EulerAngles::new(
                    u() * lim.max_delta_roll_rad,
                    u() * lim.max_delta_pitch_rad,
                    u() * lim.max_delta_yaw_rad,
                );
                let out = d.step(&s, &d.safe_change(&s, &req, &keep).delta).unwrap();
                assert!(
                    out.acceleration_mps2.norm() <= 5.0 + 1e-6,
                    "seed {seed}: a = {}",
                    out.acceleration_mps2.norm()
                );
                left += out.left_region as usize;
                s = out.state;
                let raw = d.step(&p, &req).unwrap();
                paper_left += raw.left_region as usize;
                p = raw.state;
                slots += 1;
            }
        }
        assert!(left * 100 <= slots, "{left} of {slots} slots outside the region");
        assert!(paper_left > 20 * left.max(1), "paper layer {paper_left}, safe {left}");
    }
}
