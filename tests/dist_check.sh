#!/usr/bin/env bash
# The packaging check of issue 7 (`make dist-test`, run by .ci/run after `make test`):
# the wheel and sdist that `make dist` built carry the one version of
# spline_cli/__init__.py, and the wheel, installed into a fresh virtual
# environment away from the source tree, runs `spline-cli --version` and a
# conversion whose output is known from the mathematics.
#
#     bash tests/dist_check.sh [DIST_DIR]      (default: dist)
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON=${PYTHON:-python3}
dist=$(cd "${1:-dist}" && pwd)

fail() { echo "dist-test: FAIL: $*" >&2; exit 1; }

version=$(sed -n 's/^__version__ = "\(.*\)"$/\1/p' spline_cli/__init__.py)
[ -n "$version" ] || fail "no __version__ in spline_cli/__init__.py"
wheel="$dist/spline_cli-$version-py3-none-any.whl"
sdist="$dist/spline_cli-$version.tar.gz"
[ -f "$wheel" ] || fail "no wheel $wheel (run make dist)"
[ -f "$sdist" ] || fail "no sdist $sdist (run make dist)"

# The wheel's metadata: the version from __init__.py, the licence, the Python it needs.
metadata=$("$PYTHON" - "$wheel" "$version" <<'EOF'
import sys, zipfile
wheel, version = sys.argv[1:]
with zipfile.ZipFile(wheel) as archive:
    print(archive.read(f"spline_cli-{version}.dist-info/METADATA").decode())
    names = archive.namelist()
    assert f"spline_cli-{version}.dist-info/licenses/LICENSE" in names, "LICENSE missing from the wheel"
EOF
) || fail "cannot read the wheel's metadata"
for line in "Version: $version" "License-Expression: MIT" "Requires-Python: >=3.11"; do
    grep -qxF "$line" <<<"$metadata" || fail "wheel METADATA lacks '$line'"
done
grep -q '^Classifier: ' <<<"$metadata" || fail "wheel METADATA has no classifiers"
grep -q '^Project-URL: ' <<<"$metadata" || fail "wheel METADATA has no project URLs"
contents=$(tar -tzf "$sdist")
grep -qx "spline_cli-$version/LICENSE" <<<"$contents" || fail "LICENSE missing from the sdist"

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$PYTHON" -m venv "$work/venv"
"$work/venv/bin/pip" install --quiet --disable-pip-version-check "$wheel"
cd "$work"  # away from the source tree: only the installed package can be imported

where=$("$work/venv/bin/python" -c 'import spline_cli; print(spline_cli.__file__)')
case "$where" in "$work/venv/"*) ;; *) fail "spline_cli imported from $where, not the fresh venv" ;; esac

got=$("$work/venv/bin/spline-cli" --version)
[ "$got" = "spline-cli, version $version" ] || fail "spline-cli --version printed '$got'"
got=$("$work/venv/bin/python" -m spline_cli --version)
[ "$got" = "spline-cli, version $version" ] || fail "python -m spline_cli --version printed '$got'"

# Straight segments sampled at u = 0, 1/2: the midpoints, then the last point (S*N+1 = 3*2+1 rows).
printf '0 0\n1 2\n3 1\n4 3\n' | "$work/venv/bin/spline-cli" convert --type linear -n 2 -o line.csv
expected=$'x,y\n0.0,0.0\n0.5,1.0\n1.0,2.0\n2.0,1.5\n3.0,1.0\n3.5,2.0\n4.0,3.0'
[ "$(cat line.csv)" = "$expected" ] || fail "the conversion from the installed wheel gave: $(cat line.csv)"

echo "dist-test: ok: spline_cli $version, wheel and sdist checked, installed wheel converts"
