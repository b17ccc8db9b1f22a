"""Build tf2_msgs and nav2_msgs (ops/ros/interfaces/) with rosidl from PyPI; install them as a wheel.

Run with the project's interpreter: .venv/bin/python ops/ros/build_interfaces.py
It expects the ROS wheels (rclpy, the rosidl generators, ament_cmake) in that environment, as
ops/setup.sh installs them, and takes about a minute on 2 cores. Does nothing when the wheel of
this version is installed already (--force rebuilds).
"""

from __future__ import annotations

import argparse
import base64
import csv
import hashlib
import io
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import zipfile
from importlib import metadata
from pathlib import Path

HERE = Path(__file__).resolve().parent
PACKAGES = ["tf2_msgs", "nav2_msgs"]  # build order: neither depends on the other
DIST, VERSION = "mrpos_ros_interfaces", "0.3.0"  # 0.2.0: NavigateThroughPoses; 0.3.0: Jazzy's constants exactly
# The ROS wheels were built under /opt/python/cp311-cp311; their exported CMake files still say so.
BUILD_PYTHON = "/opt/python/cp311-cp311"


def repoint_cmake_exports(prefix: Path) -> int:
    """Point the wheels' CMake exports at this interpreter, its headers and its numpy."""
    import numpy

    include = sysconfig.get_paths()["include"]
    swaps = [
        (f"{BUILD_PYTHON}/include/python3.11", include),
        (f"{BUILD_PYTHON}/lib/python3.11/site-packages/numpy/_core/include", numpy.get_include()),
        (BUILD_PYTHON, str(prefix)),
    ]
    changed = 0
    for path in (prefix / "share").rglob("*"):
        if not path.is_file():
            continue
        try:
            text = path.read_text()
        except (UnicodeDecodeError, OSError):
            continue
        if BUILD_PYTHON in text:
            for old, new in swaps:
                text = text.replace(old, new)
            path.write_text(text)
            changed += 1
    return changed


def build(prefix: Path, stage: Path, work: Path) -> None:
    env = {**os.environ, "AMENT_PREFIX_PATH": str(prefix), "PATH": f"{prefix / 'bin'}{os.pathsep}{os.environ['PATH']}"}
    for pkg in PACKAGES:
        b = work / pkg
        b.mkdir(parents=True)
        cmake = [
            "cmake",
            str(HERE / "interfaces" / pkg),
            f"-DCMAKE_PREFIX_PATH={prefix}",
            f"-DCMAKE_INSTALL_PREFIX={prefix}",
            f"-DPython3_EXECUTABLE={sys.executable}",
            "-DBUILD_TESTING=OFF",
            "-DCMAKE_BUILD_TYPE=Release",
        ]
        for step in (cmake, ["make", f"-j{os.cpu_count() or 2}"], ["make", "install", f"DESTDIR={stage}"]):
            done = subprocess.run(step, cwd=b, env=env, capture_output=True, text=True)
            if done.returncode != 0:
                sys.exit(
                    f"build of {pkg} failed at {' '.join(step[:2])}:\n{done.stdout[-4000:]}\n{done.stderr[-4000:]}"
                )
        print(f"built {pkg}")


def _digest(data: bytes) -> str:
    return "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()


def make_wheel(stage_prefix: Path, out_dir: Path) -> Path:
    """A wheel whose Python packages go to site-packages and libraries/share files to the prefix."""
    site = Path(sysconfig.get_paths()["platlib"]).relative_to(sys.prefix)
    tag = f"cp{sys.version_info.major}{sys.version_info.minor}"
    name = f"{DIST}-{VERSION}-{tag}-{tag}-linux_x86_64.whl"
    dist_info, data = f"{DIST}-{VERSION}.dist-info", f"{DIST}-{VERSION}.data/data"
    entries: list[tuple[str, bytes]] = []
    for path in sorted(stage_prefix.rglob("*")):
        if path.is_dir():
            continue
        rel = path.relative_to(stage_prefix)
        arc = str(rel.relative_to(site)) if rel.is_relative_to(site) else f"{data}/{rel}"
        entries.append((arc, path.read_bytes()))
    requires = ["ros-jazzy-rclpy", "ros-jazzy-geometry-msgs", "ros-jazzy-action-msgs"]
    meta = "Metadata-Version: 2.1\nName: mrpos-ros-interfaces\nVersion: " + VERSION + "\n"
    meta += "Summary: tf2_msgs (TFMessage) and nav2_msgs (NavigateToPose) for ROS 2 Jazzy, built by MRPoS\n"
    meta += "".join(f"Requires-Dist: {r}\n" for r in requires)
    wheel_txt = "Wheel-Version: 1.0\nGenerator: mrpos build_interfaces\nRoot-Is-Purelib: false\n"
    wheel_txt += f"Tag: {tag}-{tag}-linux_x86_64\n"
    entries += [(f"{dist_info}/METADATA", meta.encode()), (f"{dist_info}/WHEEL", wheel_txt.encode())]
    record = io.StringIO()
    writer = csv.writer(record, lineterminator="\n")
    for arc, blob in entries:
        writer.writerow([arc, _digest(blob), len(blob)])
    writer.writerow([f"{dist_info}/RECORD", "", ""])
    out = out_dir / name
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for arc, blob in entries:
            z.writestr(arc, blob)
        z.writestr(f"{dist_info}/RECORD", record.getvalue())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--force", action="store_true", help="rebuild even if the wheel is installed")
    args = ap.parse_args()
    try:
        installed = metadata.version("mrpos-ros-interfaces")
    except metadata.PackageNotFoundError:
        installed = None
    if installed == VERSION and not args.force:
        print(f"mrpos-ros-interfaces {VERSION} is installed")
        return
    prefix = Path(sys.prefix)
    print(f"repointed {repoint_cmake_exports(prefix)} CMake files at {prefix}")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        stage = tmp / "stage"
        build(prefix, stage, tmp / "build")
        wheel = make_wheel(stage / prefix.relative_to(prefix.anchor), tmp)
        subprocess.run(
            [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--force-reinstall", str(wheel)], check=True
        )
        keep = HERE.parent.parent / ".venv" / "wheels"
        if keep.parent.is_dir():
            keep.mkdir(exist_ok=True)
            for older in keep.glob(f"{DIST}-*.whl"):  # one wheel to copy to a robot: this version's
                older.unlink()
            shutil.copy2(wheel, keep / wheel.name)
    print(f"installed mrpos-ros-interfaces {VERSION} into {prefix}")


if __name__ == "__main__":
    main()
