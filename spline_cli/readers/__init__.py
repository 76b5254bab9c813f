"""Reading control points: CSV-like text, JSON, SVG and GeoJSON into ControlCurves.

    files         read_curves, parse_bytes, parse_json: the entry points
    sources       opening a path or stdin, decoding, the format sniffer
    table         CSV, TSV, semicolon and whitespace tables, read in blocks
    jsonin        the JSON loader and the JSON shapes of control points
    shapes        SVG and GeoJSON in: the entry point, and GeoJSON geometries
    svgdrawing    SVG drawings as a browser draws them (groups, viewports, <use>)
    svgtransform  SVG transforms, lengths and viewports as affine maps
    outlines      number lists, path data as straight runs, the closing-point rule
    safexml       the safe XML parser (defusedxml)
    store         PointStore: points in memory, or spilled to disk when many
"""
