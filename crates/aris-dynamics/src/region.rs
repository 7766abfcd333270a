//! The rectangular flight region and the projection back onto it.

use crate::error::{DynamicsError, finite};
use crate::math::Vec2;

/// The axis-aligned flight region `[q_l, q_r]` in the horizontal plane, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Region {
    /// Lower-left corner q_l (x, y), metres.
    pub min_m: Vec2,
    /// Upper-right corner q_r (x, y), metres.
    pub max_m: Vec2,
}

impl Default for Region {
    /// The paper's 150 m x 150 m region from (0, 0) to (150, 150).
    fn default() -> Self {
        Self {
            min_m: Vec2::new(0.0, 0.0),
            max_m: Vec2::new(150.0, 150.0),
        }
    }
}

/// The result of projecting a position onto the region.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projection {
    /// The position, inside the region.
    pub position_m: Vec2,
    /// The velocity with the component normal to any boundary that was crossed set to zero.
    pub velocity_mps: Vec2,
    /// Whether the input position was outside the region (reward penalty P_1).
    pub left_region: bool,
}

impl Region {
    /// Checks that the corners are finite and `min < max` on both axes.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        let xmin = finite("region_min_x_m", self.min_m.x)?;
        let ymin = finite("region_min_y_m", self.min_m.y)?;
        let xmax = finite("region_max_x_m", self.max_m.x)?;
        let ymax = finite("region_max_y_m", self.max_m.y)?;
        if xmax <= xmin {
            return Err(DynamicsError::OutOfRange {
                field: "region_max_x_m",
                value: xmax,
                rule: "must exceed region_min_x_m",
            });
        }
        if ymax <= ymin {
            return Err(DynamicsError::OutOfRange {
                field: "region_max_y_m",
                value: ymax,
                rule: "must exceed region_min_y_m",
            });
        }
        Ok(())
    }

    /// Whether a horizontal position lies inside the region (boundary included).
    pub fn contains(&self, position_m: Vec2) -> bool {
        (self.min_m.x..=self.max_m.x).contains(&position_m.x) && (self.min_m.y..=self.max_m.y).contains(&position_m.y)
    }

    /// Projects a position onto the region. On each axis where the position lies outside, it
    /// is moved onto the boundary and the velocity along that axis is set to zero (the ARIS
    /// stops against the boundary; specification section 3).
    pub fn project(&self, position_m: Vec2, velocity_mps: Vec2) -> Projection {
        let mut p = position_m;
        let mut v = velocity_mps;
        let mut left = false;
        for axis in 0..2 {
            let (lo, hi) = (self.min_m[axis], self.max_m[axis]);
            if p[axis] < lo || p[axis] > hi {
                p[axis] = p[axis].clamp(lo, hi);
                v[axis] = 0.0;
                left = true;
            }
        }
        Projection {
            position_m: p,
            velocity_mps: v,
            left_region: left,
        }
    }

    /// Maps a position linearly to `[-1, 1]²` over the region (for observations).
    pub fn normalize(&self, position_m: Vec2) -> Vec2 {
        let span = self.max_m - self.min_m;
        Vec2::new(
            2.0 * (position_m.x - self.min_m.x) / span.x - 1.0,
            2.0 * (position_m.y - self.min_m.y) / span.y - 1.0,
        )
    }

    /// The width and depth of the region, metres.
    pub fn size_m(&self) -> Vec2 {
        self.max_m - self.min_m
    }

    /// Point (i, j) of the n × n lattice spanning the region corner to corner (n >= 2).
    pub fn lattice_point(&self, i: usize, j: usize, n: usize) -> Vec2 {
        let last = (n.max(2) - 1) as f64;
        self.min_m + Vec2::new(self.size_m().x * i as f64 / last, self.size_m().y * j as f64 / last)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn projection_lands_inside(x in -500.0f64..500.0, y in -500.0f64..500.0, vx in -20.0f64..20.0, vy in -20.0f64..20.0) {
            let r = Region::default();
            let p = r.project(Vec2::new(x, y), Vec2::new(vx, vy));
            prop_assert!(r.contains(p.position_m));
            prop_assert_eq!(p.left_region, !r.contains(Vec2::new(x, y)));
            if !p.left_region {
                prop_assert_eq!(p.position_m, Vec2::new(x, y));
                prop_assert_eq!(p.velocity_mps, Vec2::new(vx, vy));
            }
        }
    }

    #[test]
    fn projection_zeroes_normal_velocity_only() {
        let r = Region::default();
        let p = r.project(Vec2::new(160.0, 50.0), Vec2::new(5.0, -2.0));
        assert_eq!(p.position_m, Vec2::new(150.0, 50.0));
        assert_eq!(p.velocity_mps, Vec2::new(0.0, -2.0));
        assert!(p.left_region);
        assert_eq!(r.normalize(Vec2::new(0.0, 150.0)), Vec2::new(-1.0, 1.0));
    }

    #[test]
    fn rejects_empty_region() {
        let r = Region {
            min_m: Vec2::new(0.0, 0.0),
            max_m: Vec2::new(0.0, 10.0),
        };
        assert_eq!(
            r.validate().unwrap_err().to_string(),
            "`region_max_x_m` (0) must exceed region_min_x_m"
        );
    }
}
