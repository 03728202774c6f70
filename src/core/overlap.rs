//! The stability guard both engines apply: the deepest overlap of a step, against the limit
//! past which a time step is too coarse for the contact stiffness.

/// The deepest overlap a step may reach, as a fraction of the smaller radius, in both engines.
/// Contacts resolved at a stable time step stay near 1 % (a 5 mm POM sphere striking at 2 m/s
/// overlaps by about 3 %); ten percent means the step is too coarse for the stiffness and the
/// contact forces are no longer those of the law, a few steps before particles pass through
/// walls or each other.
pub const OVERLAP_LIMIT: f64 = 0.1;

/// The deepest overlap past [`OVERLAP_LIMIT`] seen so far, as a fraction of the smaller radius,
/// and who overlaps (`W`): what both engines report. Ties keep the first seen, so a fixed
/// visiting and merging order gives a report that does not depend on the thread count.
#[derive(Clone, Copy, Debug)]
pub struct DeepestOverlap<W>(Option<(f64, W)>);

impl<W> Default for DeepestOverlap<W> {
    fn default() -> Self {
        DeepestOverlap(None)
    }
}

impl<W: Copy> DeepestOverlap<W> {
    /// Records an overlap `depth` of spheres whose smaller radius is `smaller`; one comparison
    /// when it is within the limit.
    #[inline]
    pub fn see(&mut self, depth: f64, smaller: f64, who: W) {
        if depth > OVERLAP_LIMIT * smaller {
            *self = self.merge(DeepestOverlap(Some((depth / smaller, who))));
        }
    }

    /// The deeper of the two, `self` on a tie (`later` was seen after it).
    pub fn merge(self, later: DeepestOverlap<W>) -> DeepestOverlap<W> {
        match (self.0, later.0) {
            (Some((a, _)), Some((b, _))) if b > a => later,
            (Some(_), _) => self,
            _ => later,
        }
    }

    /// The fraction and who, if any overlap passed the limit.
    pub fn found(&self) -> Option<(f64, W)> {
        self.0
    }
}
