//! The rectangular free space the robot works in.

use serde::{Deserialize, Serialize};

use crate::math::{Real, Vec2};

/// An axis-aligned rectangle `[left, right] × [bottom, top]`, the report's `Field = [L B R U]`.
///
/// Leaving it is not a failure in itself (the report's robots leave it at speed, section 7.8);
/// the simulator records the time spent outside.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Field {
    pub left: Real,
    pub bottom: Real,
    pub right: Real,
    pub top: Real,
}

impl Field {
    /// The report's 5 m × 5 m field.
    pub const REPORT: Field = Field { left: 0.0, bottom: 0.0, right: 5.0, top: 5.0 };

    /// Whether `p` lies in the closed rectangle.
    #[inline]
    #[must_use]
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.left && p.x <= self.right && p.y >= self.bottom && p.y <= self.top
    }

    #[must_use]
    pub fn width(&self) -> Real {
        self.right - self.left
    }

    #[must_use]
    pub fn height(&self) -> Real {
        self.top - self.bottom
    }

    /// The bounds in the report's order `[L, B, R, U]`, as the wall-ghost code indexes them.
    #[must_use]
    pub fn as_lbru(&self) -> [Real; 4] {
        [self.left, self.bottom, self.right, self.top]
    }
}

impl Default for Field {
    fn default() -> Self {
        Field::REPORT
    }
}
