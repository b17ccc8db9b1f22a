"""The Unity package's layout, as the Unity editor would meet it: .meta files with fixed, unique GUIDs,
a package.json UPM accepts, assembly references that exist, and sample scenes and prefabs whose every
reference resolves. Unity itself cannot run here; these are the checks it would fail on."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "clients" / "unity"
SAMPLES = PACKAGE / "Samples~"

# Assets of other packages that the sample references, by the GUIDs those packages commit: the same in
# MRTK3 input and UX components 3.1.0 to 3.4.0 and on main (read from MixedRealityToolkit-Unity's .meta files).
EXTERNAL_ASSETS = {
    "4d7e2f87fefe0ba468719b15288b46e7": "MRTK3 input: Assets/Prefabs/MRTK XR Rig.prefab",
    "ad5b753b73e311143a85055b15cea562": "MRTK3 input: Simulation/Prefabs/MRTKInputSimulator.prefab",
    "506cbd034c7d76f45b0ef11fe23b8e53": "MRTK3 UX components: HandMenu/HandMenuBase.prefab",
    "0000000000000000f000000000000000": "Unity's built-in resources: the Standard shader (fileID 46)",
}
# Assemblies of Unity and of the packages package.json depends on.
EXTERNAL_ASSEMBLIES = {
    "Unity.TextMeshPro", "Unity.XR.Interaction.Toolkit", "MixedReality.Toolkit.Core", "MixedReality.Toolkit.Input",
    "UnityEngine.TestRunner", "UnityEditor.TestRunner",
    "UnityEngine.UI",  # com.unity.ugui, which TextMeshPro depends on
    # XR Plug-in Management and OpenXR, which MRTK3's set-up installs; the Editor code that uses them is
    # behind versionDefines, so the package compiles without them
    "Unity.XR.Management", "Unity.XR.Management.Editor", "Unity.XR.OpenXR",
}
# The oldest XR Interaction Toolkit the package claims (package.json; MRTK3's own template pins 2.3.x)
# and API it must not use, each newer than that: what was added later, as the XRI changelogs say.
XRI_OLDEST = "2.3.2"
XRI_NEWER_API = {
    r"\.isTracked\b": "XRControllerState.isTracked (2.4.0); read inputTrackingState",
    r"\bNearFarInteractor\b": "NearFarInteractor (3.0.0)",
    r"\bXRInputButtonReader\b|\bXRInputValueReader\b": "input readers (3.0.0)",
    r"\bXRBaseInputInteractor\b": "XRBaseInputInteractor (3.0.0)",
}


def imported(path: Path) -> bool:
    """What Unity imports: not dotfiles, not .meta, nothing in a folder ending in "~", except what a
    sample (a folder inside Samples~) copies into the project."""
    parts = path.relative_to(PACKAGE).parts
    if any(p.startswith(".") for p in parts) or path.suffix == ".meta":
        return False
    if parts[0] == "Samples~":
        return len(parts) > 1 and not any(p.endswith("~") for p in parts[1:])
    return not any(p.endswith("~") for p in parts)


def metas() -> dict[Path, str]:
    found = {}
    for meta in PACKAGE.rglob("*.meta"):
        m = re.search(r"^guid: (\S+)$", meta.read_text(), re.M)
        found[meta] = m.group(1) if m else ""
    return found


def our_guids() -> dict[str, Path]:
    return {g: m.with_suffix("") for m, g in metas().items()}


def test_every_imported_file_and_folder_has_a_meta_and_no_meta_is_orphaned():
    missing = [p.relative_to(PACKAGE) for p in PACKAGE.rglob("*") if imported(p) and not p.with_name(p.name + ".meta").exists()]
    assert missing == [], f"no .meta for {missing}: run python3 'clients/unity/Tools~/write_metas.py'"
    orphans = [m.relative_to(PACKAGE) for m in metas() if not m.with_suffix("").exists() or not imported(m.with_suffix(""))]
    assert orphans == []
    for meta in metas():
        text = meta.read_text()
        assert text.startswith("fileFormatVersion: 2\n"), meta
        assert ("folderAsset: yes" in text) == meta.with_suffix("").is_dir(), meta


def test_guids_are_well_formed_and_unique():
    guids = metas()
    bad = {m.relative_to(PACKAGE): g for m, g in guids.items() if not re.fullmatch(r"[0-9a-f]{32}", g)}
    assert bad == {}
    seen: dict[str, Path] = {}
    for meta, g in guids.items():
        assert g not in seen, f"{meta.relative_to(PACKAGE)} and {seen[g].relative_to(PACKAGE)} share {g}"
        seen[g] = meta


def test_package_json_is_valid_for_upm():
    manifest = json.loads((PACKAGE / "package.json").read_text())
    assert re.fullmatch(r"[a-z0-9-_]+(\.[a-z0-9-_]+){2,}", manifest["name"]) and len(manifest["name"]) <= 214
    assert re.fullmatch(r"\d+\.\d+\.\d+(-[0-9A-Za-z.-]+)?", manifest["version"])
    assert re.fullmatch(r"20\d\d\.\d", manifest["unity"])
    assert manifest["displayName"] and manifest["description"]
    for name, version in manifest["dependencies"].items():
        assert re.fullmatch(r"[a-z0-9-_]+(\.[a-z0-9-_]+)+", name) and re.fullmatch(r"\d+\.\d+\.\d+(-[0-9A-Za-z.-]+)?", version)
    assert "com.unity.textmeshpro" in manifest["dependencies"]  # the runtime assembly references TextMeshPro
    for key in ("documentationUrl", "changelogUrl", "licensesUrl"):
        assert manifest[key].startswith("https://")
    assert (PACKAGE / "CHANGELOG.md").exists() and (PACKAGE / "LICENSE.md").exists()
    assert f"## {manifest['version']}" in (PACKAGE / "CHANGELOG.md").read_text()
    for sample in manifest["samples"]:
        assert sample["path"].startswith("Samples~/") and (PACKAGE / sample["path"]).is_dir()
        assert sample["displayName"] and sample["description"]


def test_assembly_definitions_reference_assemblies_that_exist():
    ours = {json.loads(a.read_text())["name"]: a for a in PACKAGE.rglob("*.asmdef")}
    assert set(ours) == {"MRPoS.Core", "MRPoS.Unity", "MRPoS.Editor", "MRPoS.Core.Tests"}
    for name, path in ours.items():
        asm = json.loads(path.read_text())
        assert "optionalUnityReferences" not in asm, f"{name}: deprecated; reference the test runner assemblies"
        unknown = set(asm.get("references", [])) - set(ours) - EXTERNAL_ASSEMBLIES
        assert unknown == set(), f"{name} references {unknown}"
    assert json.loads(ours["MRPoS.Core"].read_text())["noEngineReferences"] is True  # what run-tests.sh compiles
    assert json.loads(ours["MRPoS.Editor"].read_text())["includePlatforms"] == ["Editor"]


def test_each_script_holds_the_class_unity_looks_for():
    """A MonoBehaviour or ScriptableObject is found by its file name."""
    for cs in (PACKAGE / "Runtime" / "Unity").glob("*.cs"):
        source = cs.read_text()
        if re.search(r"class \w+ : (MonoBehaviour|ScriptableObject)", source):
            assert re.search(rf"public class {cs.stem} : (MonoBehaviour|ScriptableObject)", source), cs.name


def yaml_blocks(path: Path) -> dict[int, tuple[str, str]]:
    text = path.read_text()
    assert text.startswith("%YAML 1.1\n%TAG !u! tag:unity3d.com,2011:\n"), path
    blocks = {}
    for m in re.finditer(r"^--- !u!(\d+) &(\d+)( stripped)?\n(.*?)(?=^--- |\Z)", text, re.S | re.M):
        file_id = int(m.group(2))
        assert file_id not in blocks, f"{path.name}: fileID {file_id} twice"
        blocks[file_id] = (m.group(1), m.group(4))
    return blocks


SAMPLE_FILES = sorted(p for p in SAMPLES.rglob("*") if p.suffix in (".unity", ".prefab", ".asset", ".mat"))


def test_the_sample_has_a_scene_and_the_beacon_label_and_robot_prefabs():
    names = {p.name for p in SAMPLE_FILES}
    assert {"HandMenuScene.unity", "Beacon.prefab", "Label.prefab", "Robot.prefab", "MrposSettings.asset"} <= names


@pytest.mark.parametrize("path", SAMPLE_FILES, ids=lambda p: p.name)
def test_sample_references_resolve(path):
    guids = our_guids()
    blocks = yaml_blocks(path)
    text = path.read_text()
    for m in re.finditer(r"\{fileID: (-?\d+)(?:, guid: ([0-9a-f]{32}), type: (\d))?\}", text):
        file_id, guid = int(m.group(1)), m.group(2)
        if guid is None:
            assert file_id == 0 or file_id in blocks, f"{path.name}: fileID {file_id} is not in the file"
        elif guid in guids:
            target = guids[guid]
            if target.suffix in (".prefab", ".asset", ".unity", ".mat") and file_id != 100100000:
                assert file_id in yaml_blocks(target), f"{path.name}: no object {file_id} in {target.name}"
        else:
            assert guid in EXTERNAL_ASSETS, f"{path.name}: guid {guid} is neither this package's nor a known dependency's"


@pytest.mark.parametrize("path", SAMPLE_FILES, ids=lambda p: p.name)
def test_sample_components_use_our_scripts_and_their_fields(path):
    guids = our_guids()
    for kind, body in yaml_blocks(path).values():
        script = re.search(r"m_Script: \{fileID: 11500000, guid: ([0-9a-f]{32}), type: 3\}", body)
        if kind != "114" or script is None:
            continue
        source = guids.get(script.group(1))
        assert source is not None and source.suffix == ".cs", f"{path.name}: script {script.group(1)} is not one of ours"
        fields = re.findall(r"^  (\w+):", body.split("m_EditorClassIdentifier:", 1)[1], re.M)
        declared = set(re.findall(r"^\s*(?:\[[^\]]*\]\s*)*public [\w.<>\[\]]+ (\w+)(?: = [^;]+)?;", source.read_text(), re.M))
        assert set(fields) <= declared, f"{path.name}: {source.name} has no public field {set(fields) - declared}"


def test_the_package_claims_the_oldest_xri_it_supports_and_uses_nothing_newer():
    manifest = json.loads((PACKAGE / "package.json").read_text())
    assert manifest["dependencies"]["com.unity.xr.interaction.toolkit"] == XRI_OLDEST
    found = [
        f"{cs.relative_to(PACKAGE)}:{n}: {why}"
        for cs in PACKAGE.rglob("*.cs")
        for n, line in enumerate(cs.read_text().splitlines(), 1)
        for pattern, why in XRI_NEWER_API.items()
        if re.search(pattern, line) and not line.lstrip().startswith("//")
    ]
    assert found == [], found


def test_mrtk_packages_are_asked_for_at_versions_that_agree():
    """MRTK input and UX components 3.1.0 need core 3.1.0; asking for core 3.0.1 beside them fails to resolve."""
    deps = json.loads((PACKAGE / "package.json").read_text())["dependencies"]
    mrtk = {k: tuple(map(int, v.split("."))) for k, v in deps.items() if k.startswith("org.mixedrealitytoolkit.")}
    assert mrtk["org.mixedrealitytoolkit.core"] >= max(v for k, v in mrtk.items() if k != "org.mixedrealitytoolkit.core")
    readme = (PACKAGE / "README.md").read_text()
    assert readme.index("Mixed Reality Feature Tool") < readme.index("Add package from git URL")


def test_the_package_link_xml_reaches_the_linker():
    """Unity reads link.xml only under Assets/: an IUnityLinkerProcessor must hand the package's to the linker."""
    guid = re.search(r"^guid: (\S+)$", (PACKAGE / "Runtime" / "link.xml.meta").read_text(), re.M).group(1)
    processors = [cs for cs in (PACKAGE / "Editor").glob("*.cs") if "IUnityLinkerProcessor" in cs.read_text()]
    assert len(processors) == 1 and f'"{guid}"' in processors[0].read_text()
    assert "GenerateAdditionalLinkXmlFile" in processors[0].read_text()


def test_the_controller_connects_from_start_not_awake():
    """Awake is not ordered across objects: a connection begun there showed on a status panel not yet made."""
    source = (PACKAGE / "Runtime" / "Unity" / "MrposController.cs").read_text()
    awake = re.search(r"void Awake\(\)\s*\{(.*?)\n        \}", source, re.S).group(1)
    start = re.search(r"void Start\(\)\s*\{(.*?)\n        \}", source, re.S).group(1)
    assert "ConnectLoop" not in awake and "Show(" not in awake and "ConnectLoop" in start


def test_vuforia_is_optional_behind_a_version_define():
    asm = json.loads((PACKAGE / "Runtime" / "Unity" / "MRPoS.Unity.asmdef").read_text())
    defines = {d["name"]: d["define"] for d in asm.get("versionDefines", [])}
    assert defines.get("com.ptc.vuforia.engine") == "MRPOS_VUFORIA"
    anchor = (PACKAGE / "Runtime" / "Unity" / "ImageTargetAnchor.cs").read_text()
    vuforia_lines = [ln for ln in anchor.splitlines() if "Vuforia." in ln and not ln.lstrip().startswith(("//", "///"))]
    inside = anchor.split("#if MRPOS_VUFORIA", 1)[1].split("#else", 1)[0]
    assert vuforia_lines and all(ln in inside for ln in vuforia_lines)
