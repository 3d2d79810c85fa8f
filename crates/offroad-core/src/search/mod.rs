//! Generic best-first search over dense arrays (owned by the planners work package).
