"""What the benchmarks ran on, and how much memory they took."""

from __future__ import annotations

import os
import platform
import resource
from pathlib import Path


def machine() -> str:
    model = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (
        f"{model}, {os.cpu_count()} cores, Python {platform.python_version()}, {platform.system()} {platform.release()}"
    )


def peak_rss_mb(pid: int | None = None) -> float:
    """Peak resident set size of ``pid`` (this process when None), in MiB."""
    if pid is None:
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def table(rows: list[tuple[str, ...]], title: str) -> str:
    """A text table; the first row is the header."""
    widths = [max(len(r[i]) for r in rows) for i in range(len(rows[0]))]
    line = "+".join("-" * (w + 2) for w in widths)
    out = [title, line]
    for i, r in enumerate(rows):
        out.append(" | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)))
        if i == 0:
            out.append(line)
    out.append(line)
    return "\n".join(out)


def markdown_table(rows: list[tuple[str, ...]], title: str) -> str:
    """The same table in Markdown (a documentation page includes it); the first row is the header.
    A cell's leading spaces, which indent a sub-row, become em spaces: Markdown would drop them."""

    def cell(c: str) -> str:
        body = c.lstrip(" ")
        return "&emsp;" * ((len(c) - len(body)) // 2) + body.replace("|", "\\|")

    out = [f"**{title}**", "", "| " + " | ".join(cell(c) for c in rows[0]) + " |"]
    out.append("|" + "|".join(" --- " for _ in rows[0]) + "|")
    out += ["| " + " | ".join(cell(c) for c in r) + " |" for r in rows[1:]]
    return "\n".join(out)


def cpu_seconds(pid: int | None = None) -> float:
    """User + system CPU time used so far by ``pid`` (this process when None)."""
    if pid is None:
        r = resource.getrusage(resource.RUSAGE_SELF)
        return r.ru_utime + r.ru_stime
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
