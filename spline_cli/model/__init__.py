"""The curve model: the protocol every built curve satisfies, its piecewise
cubic and barycentric implementations, and the lecture's basis matrices."""
