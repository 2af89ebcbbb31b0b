#!/usr/bin/env bash
# model_reference_data.sh - tests/data/model_forces.csv, the expected values that
# tests/test_model_reference.c compares the model with, is exactly what its generator
# tests/reference/model_forces.py writes: the script is re-run into a temporary file and
# compared byte for byte, so the committed data cannot drift from the equations in the
# script. Needs Debian's /usr/bin/python3 (standard library only); does not use $HUMPDYN.
set -u
here=$(cd "$(dirname "$0")" && pwd)
data=${HD_TEST_DATA:-$here/../data}
gen=$here/../reference/model_forces.py
py=/usr/bin/python3

if [ ! -x "$py" ]; then
  echo "FAIL - $py not found: the generator needs Debian's python3" >&2
  exit 1
fi
tmp=$(mktemp -d "${TMPDIR:-/tmp}/humpdyn-modelref.XXXXXX")
trap 'rm -rf "$tmp"' EXIT

if ! "$py" "$gen" "$tmp/model_forces.csv"; then
  echo "FAIL - $gen exited with an error"
  exit 1
fi
if cmp "$tmp/model_forces.csv" "$data/model_forces.csv"; then
  echo "ok   - $gen reproduces $data/model_forces.csv byte for byte"
  echo "1 passed, 0 failed"
else
  echo "FAIL - $data/model_forces.csv differs from the output of $gen; differences:"
  diff "$data/model_forces.csv" "$tmp/model_forces.csv" | head -n 20
  echo "0 passed, 1 failed"
  exit 1
fi
