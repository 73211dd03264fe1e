//! Size limits of a NURBS curve: they protect against hostile scenario files.

/// Largest number of control points accepted (protects against hostile scenario files).
pub const MAX_CONTROL_POINTS: usize = 256;

/// Largest curve degree accepted.
pub const MAX_DEGREE: usize = 7;
