//! What counts as a sane number in a robot description or a task: finite, and within ranges
//! no real robot leaves. A NaN that reaches forward kinematics makes every distance NaN, and
//! NaN compares false with delta, so the body would silently drop out of collision checking:
//! every number is checked here before it is used.

/// Largest length accepted anywhere (m): 10 km is larger than any work cell, and small
/// enough that `f64` still resolves nanometres in it.
pub const MAX_LENGTH: f64 = 1.0e4;

/// Smallest size accepted (m): a micrometre. No collision shape is smaller, and below it the
/// geometry's directions (a cylinder's axis, a box's faces) lose their precision.
pub const MIN_SIZE: f64 = 1.0e-6;

/// Largest angle accepted in a description (rad): about 160 turns.
pub const MAX_ANGLE: f64 = 1.0e3;

/// Largest mimic multiplier accepted.
pub const MAX_MULTIPLIER: f64 = 1.0e3;

/// Largest speed or effort limit accepted: 10^9 of any unit is no joint's.
pub const MAX_RATE: f64 = 1.0e9;

/// What a number stands for, which decides its range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A position or size (m), either sign.
    Length,
    /// A strictly positive size (m).
    Size,
    /// An angle (rad).
    Angle,
    /// A unitless factor (a mimic multiplier, a mesh scale).
    Factor,
    /// A speed or effort limit: finite, not negative.
    Rate,
}

/// `Ok` when `v` is a sane value of `quantity`, otherwise why not.
pub fn check(v: f64, quantity: Quantity) -> Result<(), String> {
    if !v.is_finite() {
        return Err(format!("{v} is not a finite number"));
    }
    let (lo, hi, unit) = match quantity {
        Quantity::Length => (-MAX_LENGTH, MAX_LENGTH, " m"),
        Quantity::Size => (0.0, MAX_LENGTH, " m"),
        Quantity::Angle => (-MAX_ANGLE, MAX_ANGLE, " rad"),
        Quantity::Factor => (-MAX_MULTIPLIER, MAX_MULTIPLIER, ""),
        Quantity::Rate => (0.0, MAX_RATE, ""),
    };
    if quantity == Quantity::Size && v <= 0.0 {
        return Err(format!("{v} is not positive"));
    }
    if quantity == Quantity::Size && v < MIN_SIZE {
        return Err(format!("{v} is below the smallest size, {MIN_SIZE} m"));
    }
    if v < lo || v > hi {
        return Err(format!("{v} is outside [{lo}, {hi}]{unit}"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn non_finite_and_huge_values_are_refused() {
        for q in [
            Quantity::Length,
            Quantity::Size,
            Quantity::Angle,
            Quantity::Factor,
            Quantity::Rate,
        ] {
            for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                assert!(check(v, q).is_err(), "{v} {q:?}");
            }
        }
        assert!(check(1e300, Quantity::Length).is_err());
        assert!(check(-2e4, Quantity::Length).is_err());
        assert!(check(0.0, Quantity::Size).is_err());
        assert!(check(1e-200, Quantity::Size).is_err());
        assert!(check(-1.0, Quantity::Rate).is_err());
        assert!(check(0.5, Quantity::Size).is_ok());
        assert!(check(-3.1, Quantity::Angle).is_ok());
    }
}
