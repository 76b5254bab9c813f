"""Reading control points: CSV-like text, JSON, SVG and GeoJSON into ControlCurves.

    files      read_curves, parse_bytes, parse_json: the entry points
    sources    opening a path or stdin, decoding, the format sniffer
    table      CSV, TSV, semicolon and whitespace tables, read in blocks
    jsonin     the JSON loader and the JSON shapes of control points
    shapes     SVG drawings and GeoJSON geometries
    safexml    the safe XML parser (defusedxml)
    store      PointStore: points in memory, or spilled to disk when many
"""
