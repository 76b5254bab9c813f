"""Writing sampled curves, one module per output format, atomically.

    sampled.py   SampledCurve (what a writer gets), SvgOptions, curve-id quoting
    csv.py       write_csv: the coordinates, or the --fields columns
    json.py      write_json: the coordinates, or the --fields keys
    svg.py       write_svg: the SVG drawing and its overlays
    png.py       write_png: the SVG drawing rendered by resvg (resvg-py)
    overlays.py  Bézier segments, joints, tangents, curvature comb (for svg.py)
    numbers.py   numbers to text, exactly and fast
    colors.py    the safe colour grammar of --stroke / --background
    atomic.py    atomic output files
"""
