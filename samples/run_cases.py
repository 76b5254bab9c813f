"""Convert every case of samples/cases.txt with the real command line.

    python samples/run_cases.py OUTDIR

writes OUTDIR/<case>.<format> for each case and each of its formats (csv and
svg unless the line says otherwise).  `make demo` writes build/, `make golden`
regenerates tests/golden/.  tests/test_golden.py reads the same manifest
through ``read_manifest`` and ``Case.arguments``.

Two runner directives may follow the input on a manifest line; they are not
passed to spline-cli:

    @formats=csv,json   write these formats instead of csv and svg
    @command=info       run ``spline-cli info`` (formats txt, or json for
                        ``info --json``) instead of ``convert``
"""

from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

SAMPLES = Path(__file__).resolve().parent
ROOT = SAMPLES.parent
MANIFEST = SAMPLES / "cases.txt"
#: A case is written in each of these formats unless it says otherwise.
FORMATS = ("csv", "svg")
#: The formats each command can write.
COMMAND_FORMATS = {"convert": ("csv", "svg", "json"), "info": ("txt", "json")}
#: The runner chooses where and in which format a case is written.
RESERVED_OPTIONS = ("-o", "--output", "--to", "--out-dir")
CASE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*\Z")


@dataclass(frozen=True)
class Case:
    """One manifest line: the outputs are <name>.<format> for each format."""

    name: str
    input: Path
    options: tuple[str, ...]
    line: int
    formats: tuple[str, ...] = FORMATS
    command_name: str = "convert"

    def arguments(self, fmt: str, output: str = "-") -> list[str]:
        """The ``spline-cli`` arguments that write this case in ``fmt``
        (``info`` always writes to standard output)."""
        if self.command_name == "info":
            # The report names its input: relative to the repository's root
            # (the runner's working folder), so the golden file does not
            # depend on where the repository was cloned.
            shown = self.input.relative_to(ROOT) if self.input.is_relative_to(ROOT) else self.input
            return ["info", str(shown), *self.options, *(["--json"] if fmt == "json" else [])]
        return ["convert", str(self.input), *self.options, "--to", fmt, "-o", output]

    def command(self, fmt: str) -> str:
        """The command a person can paste to see this case's output."""
        shown = self.input.relative_to(ROOT) if self.input.is_relative_to(ROOT) else self.input
        words = self.arguments(fmt)
        words[1] = str(shown)
        return shlex.join(["spline-cli", *(words[:-2] if words[-2] == "-o" else words)])


def _is_reserved(option: str) -> bool:
    if option.startswith("--"):
        return option.split("=", 1)[0] in RESERVED_OPTIONS
    return option.startswith("-o")


def read_manifest(path: Path = MANIFEST) -> list[Case]:
    """The cases of a manifest: ``<case-name> <input-file> [options...]`` per
    line, split like a shell command, ``#`` comments; inputs relative to the
    manifest's folder.  A malformed line is a ValueError naming it."""
    cases: list[Case] = []
    names: dict[str, int] = {}
    for number, text in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        where = f"{path.name}:{number}"
        try:
            words = shlex.split(text, comments=True)
        except ValueError as error:
            raise ValueError(f"{where}: {error}") from None
        if not words:
            continue
        if len(words) < 2:
            raise ValueError(f"{where}: expected <case-name> <input-file> [options...]")
        name, input_name, *options = words
        directives = dict(word[1:].split("=", 1) for word in options if word.startswith("@") and "=" in word)
        options = [word for word in options if not word.startswith("@")]
        unknown = sorted(set(directives) - {"formats", "command"})
        if unknown or len(directives) != sum(word.startswith("@") for word in words[2:]):
            raise ValueError(f"{where}: runner directives are @formats=... and @command=...")
        command_name = directives.get("command", "convert")
        if command_name not in COMMAND_FORMATS:
            raise ValueError(f"{where}: @command must be one of {', '.join(COMMAND_FORMATS)}")
        default = FORMATS if command_name == "convert" else ("txt",)
        formats = tuple(directives["formats"].split(",")) if "formats" in directives else default
        if not formats or not set(formats) <= set(COMMAND_FORMATS[command_name]):
            raise ValueError(f"{where}: {command_name} writes {', '.join(COMMAND_FORMATS[command_name])}")
        if not CASE_NAME.match(name):
            raise ValueError(f"{where}: case name {name!r} must be letters, digits, '.', '_' or '-'")
        if name in names:
            raise ValueError(f"{where}: case {name!r} is already defined on line {names[name]}")
        input_path = path.parent / input_name
        if not input_path.is_file():
            raise ValueError(f"{where}: input {input_name!r} not found in {path.parent}")
        reserved = [option for option in options if _is_reserved(option)]
        if reserved:
            raise ValueError(f"{where}: {reserved[0]} is set by the runner (every case is written as csv and svg)")
        names[name] = number
        cases.append(Case(name, input_path.resolve(), tuple(options), number, formats, command_name))
    return cases


def run_case(case: Case, fmt: str, out_dir: Path) -> str | None:
    """Write out_dir/<case>.<fmt> with ``python -m spline_cli``; the error
    text if it failed, else None."""
    target = out_dir / f"{case.name}.{fmt}"
    command = [sys.executable, "-m", "spline_cli", *case.arguments(fmt, str(target))]
    result = subprocess.run(command, cwd=ROOT, capture_output=True)
    if result.returncode != 0:
        message = result.stderr.decode("utf-8", "replace").strip().replace("\n", "\n    ") or "no message"
        return f"exit status {result.returncode}:\n    {message}"
    if case.command_name == "info":  # a report on standard output
        target.write_bytes(result.stdout)
    if result.stderr:  # warnings
        sys.stderr.write(f"{case.name}.{fmt}: {result.stderr.decode('utf-8', 'replace')}")
    return None


def main(argv: list[str]) -> int:
    if len(argv) != 1:
        print("usage: python samples/run_cases.py OUTDIR", file=sys.stderr)
        return 2
    out_dir = Path(argv[0])
    try:
        cases = read_manifest()
    except ValueError as error:
        print(f"run_cases: error: {error}", file=sys.stderr)
        return 1
    out_dir.mkdir(parents=True, exist_ok=True)
    jobs = [(case, fmt) for case in cases for fmt in case.formats]
    with ThreadPoolExecutor(max_workers=os.cpu_count() or 1) as pool:
        errors = list(pool.map(lambda job: run_case(*job, out_dir), jobs))
    failures = [
        f"  {case.name}.{fmt} ({MANIFEST.name}:{case.line}): {error}"
        for (case, fmt), error in zip(jobs, errors, strict=True)
        if error is not None
    ]
    if failures:
        print(f"run_cases: {len(failures)} of {len(jobs)} outputs failed:", file=sys.stderr)
        print("\n".join(failures), file=sys.stderr)
        return 1
    print(f"run_cases: wrote {len(jobs)} files for {len(cases)} cases to {out_dir}/")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
