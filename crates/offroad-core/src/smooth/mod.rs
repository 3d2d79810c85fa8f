//! Node filtering (D11) and curvature-bounded smoothing (D12) (owned by the smoothing work package).
