#!/usr/bin/env bash
# a5 against Mitsuba 3 on the same image (issue 15 item 5): the bunny, one point
# light, a diffuse material, 512², 1 spp at pixel centres. Run from the workspace root:
#
#   bash tests/benches/mitsuba.sh            # ROUNDS=3
#
# Makes a virtual environment under $CARGO_TARGET_DIR/bench-venv/mitsuba with mitsuba
# and numpy from PyPI, builds a5, and runs tests/benches/mitsuba_compare.py, which
# writes both images to $CARGO_TARGET_DIR/mitsuba/ and exits non-zero if they disagree.
set -euo pipefail
cd "$(dirname "$0")/../.."
target=${CARGO_TARGET_DIR:-target}
venv=$target/bench-venv/mitsuba
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import mitsuba, numpy' 2>/dev/null; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q mitsuba numpy
fi
cargo build --release -q -p a5-shadows-reflect
shared=${RT_SHARED_SCENES:-../shared/scenes}
mesh=$shared/obj/bunny/stanford-bunny.obj
[ -f "$mesh" ] || { echo "mitsuba.sh: $mesh not found (set RT_SHARED_SCENES)" >&2; exit 1; }
"$venv/bin/python" tests/benches/mitsuba_compare.py "$target/release/a5-shadows-reflect" "$mesh" "$target/mitsuba"
