"""The one-line summary that opens ``spline-cli --help``, and the worked
examples that end each ``--help`` (issue 7): a pipeline, a batch and a
golden check, as a user would type them.

Every line that is not a ``#`` comment is a shell command; tests/test_help.py
runs each one from the installed console script in a folder holding pts.csv,
data/*.csv and golden/ (the outputs of default conversions), so an example
that stops working fails the tests.  ``\\b`` keeps click from rewrapping them.
"""

from __future__ import annotations

from spline_cli.common.names import INPUT_FORMATS, OUTPUT_FORMATS

#: How the help spells the format names (others: in capitals).
FORMAT_NAMES = {"csv": "CSV", "json": "JSON", "svg": "SVG", "geojson": "GeoJSON"}


def _listed(formats: tuple[str, ...]) -> str:
    names = [FORMAT_NAMES.get(name, name.upper()) for name in formats]
    return ", ".join(names[:-1]) + " or " + names[-1] if len(names) > 1 else names[0]


#: The first line of ``spline-cli --help``, from the formats the program reads and writes.
SUMMARY = (f"Turn control points ({_listed(INPUT_FORMATS)}) into splines, written as {_listed(OUTPUT_FORMATS)}:"
           " the sampled curve or a drawing.")

SINE = "seq 0 9 | awk '{print $1, sin($1)}'"

EXAMPLES = {
    "spline-cli": f"""\b
Examples:
  # a pipeline: a sine wave from seq and awk, smoothed into 4 points per segment
  {SINE} | spline-cli convert -n 4 > sine.csv
  # a batch: every CSV file in data/ drawn as a B-spline in out/<name>.svg
  spline-cli convert --out-dir out/ --to svg --type bspline data/*.csv
  # a golden check in CI: the same numbers as last time, or fail
  spline-cli convert pts.csv -o out.csv && spline-cli diff golden/pts.csv out.csv
""",
    "convert": f"""\b
Examples:
  # a pipeline: the first rows of a smoothed sine wave
  {SINE} | spline-cli convert --type catmull-rom -n 4 | head -n 3
  # a batch: one SVG per input, with the control polygon drawn over the curve
  spline-cli convert --out-dir out/ --to svg --show control,points data/*.csv
  # a golden check: byte for byte (the output is deterministic)
  spline-cli convert pts.csv -o out.csv && cmp out.csv golden/pts.csv
""",
    "diff": """\b
Examples:
  # a golden check in CI, exactly, then within a relative tolerance (a pipeline)
  spline-cli convert pts.csv -o out.csv && spline-cli diff golden/pts.csv out.csv
  spline-cli convert pts.csv | spline-cli diff golden/pts.csv - --rtol 1e-12
  # a batch: every output rebuilt into out/, then the whole folder against golden/
  spline-cli convert --out-dir out/ --to svg data/*.csv && spline-cli convert pts.csv -o out/pts.csv
  spline-cli diff golden/ out/
""",
    "fit": f"""\b
Examples:
  # a pipeline: a sine wave fitted within 0.05, its control points sampled by convert
  {SINE} | spline-cli fit --tolerance 0.05 --to points | spline-cli convert -t hermite | head -n 3
  # a batch: every CSV file in data/ fitted, one JSON file of control points
  spline-cli fit --tolerance 0.1 --to points -o fits.json data/*.csv
  # a check in CI: the fit's control points read back as a hermite curve with joints
  spline-cli fit pts.csv --tolerance 0.1 --to points | spline-cli info -t hermite | grep -q continuity
""",
    "info": f"""\b
Examples:
  # a pipeline: how smooth is a B-spline through a sine wave?
  {SINE} | spline-cli info --type bspline | grep continuity
  # a batch: one JSON report for every file
  spline-cli info --json data/*.csv > report.json
  # a check in CI: fail unless the curve is C2 at every joint
  spline-cli info pts.csv --type bspline | grep -q 'C2 at every joint'
""",
}
