#!/usr/bin/env bash
# Refreshes ops/constraints.txt, the versions ops/setup.sh installs: sets up with the newest
# versions pyproject.toml allows (MRPOS_UNLOCKED=1), runs the whole test suite, and only if it
# passes writes what is installed. Commit the result with the test run that passed.
#   bash ops/refresh-constraints.sh                # upgrade, test, write
#   bash ops/refresh-constraints.sh --freeze-only  # write what .venv holds now
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "${1:-}" != "--freeze-only" ]; then
  MRPOS_UNLOCKED=1 bash ops/setup.sh
  .venv/bin/python -m pytest
fi
{
  echo "# The versions CI tested: ops/setup.sh installs exactly these (pip -c). Written by"
  echo "# ops/refresh-constraints.sh, which sets up with the newest versions pyproject.toml allows,"
  echo "# runs the tests and writes this from what passed. No hashes: pip checks them only in"
  echo "# --require-hashes mode, which refuses the editable install and llama-cpp-python's source build."
  # locally built wheels (the ROS interfaces) are named by a file path, not a version
  .venv/bin/python -m pip freeze --exclude-editable --disable-pip-version-check | grep -v " @ " | sort -f
} > ops/constraints.txt
echo "refresh-constraints: wrote ops/constraints.txt ($(grep -vc '^#' ops/constraints.txt) packages)"
