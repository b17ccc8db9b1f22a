#!/usr/bin/env bash
# Compiles MRPoS.Core and its NUnit tests with Mono's mcs and runs them with nunit-console.
# MRPoS.Unity (the MonoBehaviours) needs Unity's assemblies and is not compiled here.
# The contract tests talk to a real `mrpos serve`: set MRPOS_CONTRACT_URL and MRPOS_CONTRACT_TOKEN
# (tests/clients/test_unity_core.py does); without them they are reported as ignored.
set -euo pipefail
cd "$(dirname "$0")"
NUNIT_DLL=$(ls /usr/lib/cli/nunit.framework-2.6*/nunit.framework.dll | head -1)
# mcs knows C# up to 7.2; Unity 2022 compiles C# 9, so what builds here builds there.
LANG=-langversion:7.2
REFS="-r:System.Net.Http -r:System.Runtime.Serialization -r:System.Xml"
mkdir -p build
mcs $LANG -target:library -warnaserror+ -out:build/MRPoS.Core.dll $REFS Runtime/Core/*.cs
mcs $LANG -target:library -out:build/MRPoS.Core.Tests.dll -r:build/MRPoS.Core.dll -r:"$NUNIT_DLL" $REFS Tests/Core/*.cs
cp "$NUNIT_DLL" build/
cd build
nunit-console MRPoS.Core.Tests.dll -nologo -xml=TestResult.xml
