#!/usr/bin/env bash
# The browser client's API types (clients/web/src/contract.ts), generated from the server's OpenAPI
# document with openapi-typescript. Run after changing an API schema; the tests fail while the
# checked-in file differs from what this makes (tests/clients/test_web.py).
set -euo pipefail
cd "$(dirname "$0")/.."
doc=$(mktemp --suffix .json)
trap 'rm -f "$doc"' EXIT
.venv/bin/mrpos openapi --out "$doc"
(cd clients/web && npx --no-install openapi-typescript "$doc" -o src/contract.ts >/dev/null)
echo "clients/web/src/contract.ts: $(wc -l < clients/web/src/contract.ts) lines"
