//! `EnvConfig::validate`: every field checked once, each error naming the dotted field, the
//! value and the rule.

use super::*;
use crate::error::ConfigError;
use aris_dynamics::{Region, Vec2};

pub(super) fn invalid(field: &'static str, value: impl std::fmt::Display, rule: impl Into<String>) -> ConfigError {
    ConfigError::Invalid {
        field,
        value: value.to_string(),
        rule: rule.into(),
    }
}

pub(super) fn finite(field: &'static str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite"))
    }
}

pub(super) fn positive(field: &'static str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite and positive"))
    }
}

pub(super) fn non_negative(field: &'static str, v: f64) -> Result<(), ConfigError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(invalid(field, v, "must be finite and not negative"))
    }
}

/// A physics crate's error, as the configuration error of `section`.
pub(crate) fn physics_error<E: Into<crate::error::PhysicsError>>(section: &'static str) -> impl Fn(E) -> ConfigError {
    move |e| ConfigError::Physics {
        section,
        source: e.into(),
    }
}

impl EnvConfig {
    /// Checks every field once; the error names the field (dotted path), the value and the rule.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let s = &self.scenario;
        if s.k_users == 0 {
            return Err(invalid("scenario.k_users", 0, "must be at least 1"));
        }
        if s.m_antennas == 0 {
            return Err(invalid("scenario.m_antennas", 0, "must be at least 1"));
        }
        if s.k_users > s.m_antennas {
            return Err(invalid(
                "scenario.k_users",
                s.k_users,
                format!(
                    "must not exceed `scenario.m_antennas` ({}): zero forcing needs K <= M",
                    s.m_antennas
                ),
            ));
        }
        if s.elements_per_subsurface == 0 {
            return Err(invalid("scenario.elements_per_subsurface", 0, "must be at least 1"));
        }
        if s.n_elements == 0 || !s.n_elements.is_multiple_of(s.elements_per_subsurface) {
            return Err(invalid(
                "scenario.n_elements",
                s.n_elements,
                format!(
                    "must be a positive multiple of `scenario.elements_per_subsurface` ({})",
                    s.elements_per_subsurface
                ),
            ));
        }
        positive("scenario.flight_time_s", s.flight_time_s)?;
        if s.slots == 0 {
            return Err(invalid("scenario.slots", 0, "must be at least 1"));
        }
        positive("scenario.height_m", s.height_m)?;
        for v in s.bs_position_m {
            finite("scenario.bs_position_m", v)?;
        }
        let region = self.region();
        region.validate().map_err(physics_error("scenario"))?;
        if s.start_positions_m.len() < self.scheme.n_aris {
            return Err(invalid(
                "scenario.start_positions_m",
                format!("{} entries", s.start_positions_m.len()),
                format!(
                    "must hold a start position for each of the `scheme.n_aris` ({}) ARIS",
                    self.scheme.n_aris
                ),
            ));
        }
        for p in s.start_positions_m.iter().take(self.scheme.n_aris) {
            inside(&region, "scenario.start_positions_m", *p)?;
        }
        if !s.user_positions_m.is_empty() {
            if s.user_positions_m.len() != s.k_users {
                return Err(invalid(
                    "scenario.user_positions_m",
                    format!("{} entries", s.user_positions_m.len()),
                    format!("must be empty or hold `scenario.k_users` ({}) positions", s.k_users),
                ));
            }
            for p in &s.user_positions_m {
                inside(&region, "scenario.user_positions_m", *p)?;
            }
        }

        let u = &self.uav;
        self.airframe().validate().map_err(physics_error("uav"))?;
        self.limits().validate().map_err(physics_error("uav"))?;
        self.motor().validate().map_err(physics_error("uav"))?;
        positive("uav.max_speed_mps", u.max_speed_mps)?;
        positive("uav.max_accel_mps2", u.max_accel_mps2)?;
        positive("uav.energy_budget_j", u.energy_budget_j)?;

        let c = &self.channel;
        non_negative("channel.bs_power_w", c.bs_power_w)?;
        finite("channel.noise_dbm", c.noise_dbm)?;
        self.channel_params().validate().map_err(physics_error("channel"))?;

        let r = &self.reward;
        for (field, v) in [
            ("reward.penalty_region", r.penalty_region),
            ("reward.penalty_region_per_rate", r.penalty_region_per_rate),
            ("reward.penalty_speed", r.penalty_speed),
            ("reward.penalty_accel", r.penalty_accel),
            ("reward.energy_weight_per_j", r.energy_weight_per_j),
            ("reward.penalty_separation", r.penalty_separation),
            ("reward.multiplier_lr", r.multiplier_lr),
            ("reward.multiplier_cost_limit", r.multiplier_cost_limit),
            ("reward.multiplier_initial", r.multiplier_initial),
        ] {
            non_negative(field, v)?;
        }
        positive("reward.multiplier_max", r.multiplier_max)?;
        if r.multiplier_initial > r.multiplier_max {
            return Err(invalid(
                "reward.multiplier_initial",
                r.multiplier_initial,
                "must not exceed `reward.multiplier_max`",
            ));
        }
        positive("reward.rate_scale_bps_hz", r.rate_scale_bps_hz)?;

        let sc = &self.scheme;
        if sc.n_aris == 0 {
            return Err(invalid("scheme.n_aris", 0, "must be at least 1"));
        }
        non_negative("scheme.min_separation_m", sc.min_separation_m)?;
        non_negative("scheme.position_error_std_m", sc.position_error_std_m)?;
        inside(&region, "scheme.fixed_position_m", sc.fixed_position_m)?;

        let m = &self.mdp;
        if !(m.safety_margin.is_finite() && (0.0..0.5).contains(&m.safety_margin)) {
            return Err(invalid("mdp.safety_margin", m.safety_margin, "must lie in [0, 0.5)"));
        }
        if !(m.region_brake_fraction.is_finite() && m.region_brake_fraction > 0.0 && m.region_brake_fraction <= 1.0) {
            return Err(invalid(
                "mdp.region_brake_fraction",
                m.region_brake_fraction,
                "must lie in (0, 1]",
            ));
        }
        non_negative("mdp.region_reaction_slots", m.region_reaction_slots)?;
        non_negative("mdp.shaping_slots", m.shaping_slots)?;
        if !(0.0..=1.0).contains(&m.shaping_gamma) {
            return Err(invalid("mdp.shaping_gamma", m.shaping_gamma, "must lie in [0, 1]"));
        }
        if m.phase_search.levels == 0 {
            return Err(invalid("mdp.phase_search.levels", 0, "must be at least 1"));
        }
        if let crate::SearchOrder::RefineBest(0) | crate::SearchOrder::ScreenBest(0) = m.phase_search.order {
            return Err(invalid(
                "mdp.phase_search.order",
                "0 best starts",
                "must keep at least 1",
            ));
        }
        Ok(())
    }
}

fn inside(region: &Region, field: &'static str, p: [f64; 2]) -> Result<(), ConfigError> {
    if p.iter().all(|v| v.is_finite()) && region.contains(Vec2::new(p[0], p[1])) {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("[{}, {}]", p[0], p[1]),
            "must lie inside the region",
        ))
    }
}
