"""Reading control points: CSV-like text, JSON, SVG and GeoJSON into ControlCurves."""
