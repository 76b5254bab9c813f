"""Analysis over the model: info (continuity, bounding box, arc length),
per-sample fields, and diff of two outputs."""
