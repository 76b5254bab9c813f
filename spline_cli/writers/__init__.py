"""Writing sampled curves: CSV, JSON and SVG, atomically."""
