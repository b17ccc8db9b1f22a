"""Writes the missing .meta of every file and folder Unity imports from this package.

GUIDs are derived from the package-relative path, so a .meta written again (or on another machine)
gets the same GUID and scenes, prefabs and assembly references keep pointing at the same asset.
Unity skips folders ending in "~" and dotfiles; the contents of Samples~ are copied into a project
when a sample is imported, so they get .metas too. Run: python3 "clients/unity/Tools~/write_metas.py"
"""

from __future__ import annotations

import hashlib
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent
NAME = "com.mrpos.client"

TAIL = "  userData: \n  assetBundleName: \n  assetBundleVariant: \n"
IMPORTERS = {
    ".cs": "MonoImporter:\n  externalObjects: {}\n  serializedVersion: 2\n  defaultReferences: []\n"
    "  executionOrder: 0\n  icon: {instanceID: 0}\n",
    ".asmdef": "AssemblyDefinitionImporter:\n  externalObjects: {}\n",
    ".prefab": "PrefabImporter:\n  externalObjects: {}\n",
    ".asset": "NativeFormatImporter:\n  externalObjects: {}\n  mainObjectFileID: 11400000\n",
    ".mat": "NativeFormatImporter:\n  externalObjects: {}\n  mainObjectFileID: 2100000\n",
    ".md": "TextScriptImporter:\n  externalObjects: {}\n",
    ".xml": "TextScriptImporter:\n  externalObjects: {}\n",
}
SPECIAL = {"package.json": "PackageManifestImporter:\n  externalObjects: {}\n"}
DEFAULT = "DefaultImporter:\n  externalObjects: {}\n"


def guid(relative: str) -> str:
    return hashlib.md5(f"{NAME}/{relative}".encode()).hexdigest()


def imported(path: Path) -> bool:
    """Whether Unity sees ``path`` (relative to the package) once the package or a sample is installed."""
    parts = path.relative_to(PACKAGE).parts
    if any(p.startswith(".") for p in parts) or path.suffix == ".meta":
        return False
    if parts[0] == "Samples~":  # the folder itself is skipped; what a sample copies into Assets is not
        return len(parts) > 1 and not any(p.endswith("~") for p in parts[1:])
    return not any(p.endswith("~") for p in parts)


def meta_text(path: Path) -> str:
    relative = path.relative_to(PACKAGE).as_posix()
    head = f"fileFormatVersion: 2\nguid: {guid(relative)}\n"
    if path.is_dir():
        return head + "folderAsset: yes\n" + DEFAULT + TAIL
    return head + SPECIAL.get(path.name, IMPORTERS.get(path.suffix, DEFAULT)) + TAIL


def main() -> None:
    for path in sorted(PACKAGE.rglob("*")):
        meta = path.with_name(path.name + ".meta")
        if imported(path) and not meta.exists():
            meta.write_text(meta_text(path))
            print("wrote", meta.relative_to(PACKAGE))


if __name__ == "__main__":
    main()
