//! Helpers shared by the unit tests.

use glam::DVec3;

/// A seeded xorshift generator: reproducible random test data without a dependency.
pub struct Rng(pub u64);

impl Rng {
    /// A uniform value in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A uniform point in the cube [0, 1)^3.
    pub fn point(&mut self) -> DVec3 {
        DVec3::new(self.next(), self.next(), self.next())
    }
}
