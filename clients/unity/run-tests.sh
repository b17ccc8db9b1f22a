#!/usr/bin/env bash
# Compiles MRPoS.Core and its NUnit tests with Mono's mcs and runs them with nunit-console.
# MRPoS.Unity (the MonoBehaviours) needs Unity's assemblies and is not compiled here.
# Everything is built outside the package (Unity would import any DLL inside it), in
# $MRPOS_UNITY_BUILD or <repo>/.build/unity-core.
# The contract tests talk to a real `mrpos serve`: set MRPOS_CONTRACT_URL and MRPOS_CONTRACT_TOKEN
# (tests/clients/test_unity_core.py does). Without them they are not run, and this says so.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
build="${MRPOS_UNITY_BUILD:-$repo/.build/unity-core}"
NUNIT_DLL=$(ls /usr/lib/cli/nunit.framework-2.6*/nunit.framework.dll | head -1)
# mcs knows C# up to 7.2; Unity 2022 compiles C# 9, so what builds here builds there.
LANG=-langversion:7.2
REFS="-r:System.Net.Http -r:System.Runtime.Serialization -r:System.Xml"
mkdir -p "$build"
mcs $LANG -target:library -warnaserror+ -out:"$build/MRPoS.Core.dll" $REFS "$here"/Runtime/Core/*.cs
mcs $LANG -target:library -out:"$build/MRPoS.Core.Tests.dll" -r:"$build/MRPoS.Core.dll" -r:"$NUNIT_DLL" $REFS "$here"/Tests/Core/*.cs
cp "$NUNIT_DLL" "$build/"
export MRPOS_SPEECH_DIR="${MRPOS_SPEECH_DIR:-$repo/../shared/speech}"
cd "$build"
if [ -z "${MRPOS_CONTRACT_URL:-}" ] || [ -z "${MRPOS_CONTRACT_TOKEN:-}" ]; then
  echo "run-tests.sh: NOT running the contract tests: no server (set MRPOS_CONTRACT_URL and MRPOS_CONTRACT_TOKEN," >&2
  echo "             or run python -m pytest tests/clients/test_unity_core.py, which starts one)" >&2
  nunit-console MRPoS.Core.Tests.dll -nologo -xml=TestResult.xml -exclude=Contract
else
  nunit-console MRPoS.Core.Tests.dll -nologo -xml=TestResult.xml
fi
