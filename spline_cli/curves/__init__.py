"""Building curves: one module per curve type, and the plan that builds any
range of segments of a curve on its own."""
