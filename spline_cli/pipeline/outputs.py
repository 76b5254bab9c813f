"""Where a batch (``convert --out-dir DIR``) writes: one output per input,
``DIR/<stem>.<format>``, named after the input (docs/reference.md section 6).

The stem is the input's file name without its extension, the part that
make's ``%`` matches in ``out/%.svg: data/%.csv``.  One compound extension
counts as a whole: ``.geo.json``, the usual name of GeoJSON files, so
``AFG.geo.json`` gives ``AFG.svg`` as ``out/%.svg: data/%.geo.json`` expects.
Nothing else is: ``pts.v2.csv`` gives ``pts.v2.svg``, and a name without an
extension keeps it whole.  No numpy here: the command line names the
outputs before anything is read.
"""

from __future__ import annotations

import os

#: Extensions of two parts that are stripped whole (compared in lower case).
COMPOUND_EXTENSIONS = (".geo.json",)


def output_stem(path: str) -> str:
    """The name an input's output is given, before ``.<format>``:
    ``data/AFG.geo.json`` -> ``AFG``, ``data/pts.v2.csv`` -> ``pts.v2``."""
    name = os.path.basename(path)
    for extension in COMPOUND_EXTENSIONS:
        if name.lower().endswith(extension) and len(name) > len(extension):
            return name[: -len(extension)]
    return os.path.splitext(name)[0]


def batch_targets(inputs: list[str], out_dir: str, fmt: str) -> list[tuple[str, str]]:
    """(input, output) for every input, in order.  Two inputs that would be
    written to the same output (``a.csv`` and ``a.json``, ``x/a.csv`` and
    ``y/a.csv``, ``AFG.geo.json`` and ``AFG.json``) are a ValueError naming
    both: the second would silently replace the first's output."""
    writers: dict[str, str] = {}
    pairs = []
    for path in inputs:
        target = os.path.join(out_dir, output_stem(path) + "." + fmt)
        if target in writers:
            raise ValueError(f"{writers[target]} and {path} would both be written to {target}")
        writers[target] = path
        pairs.append((path, target))
    return pairs
