//! Path metrics (D13) (owned by the smoothing work package).
