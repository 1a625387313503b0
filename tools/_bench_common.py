"""Small helpers shared by the benchmark scripts in ``tools/``.

Machine and version facts for a report header, percentiles, the cost of the
timer itself, and a garbage-collection fence before timed sections. Nothing
here imports CLARC, so any tool can use it.
"""

from __future__ import annotations

import datetime
import gc
import importlib.metadata
import os
import platform
import statistics
import sys
import time
from typing import Any, Callable, Sequence

now_ns = time.perf_counter_ns


def machine_info() -> dict[str, Any]:
    """Date, platform, CPU and Python facts for the header of a report."""
    u = platform.uname()
    cpu_model = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as f:
            cpu_model = next((line.split(":", 1)[1].strip() for line in f
                              if line.startswith("model name")), "")
    except OSError:
        pass
    return {
        "date": datetime.datetime.now().astimezone().isoformat(timespec="seconds"),
        "python": sys.version.split()[0],
        "implementation": platform.python_implementation(),
        "platform": platform.platform(),
        "machine": u.machine,
        "cpu_model": cpu_model or platform.processor() or u.machine,
        "cpu_count": os.cpu_count(),
        "loadavg_at_start": list(os.getloadavg()) if hasattr(os, "getloadavg") else None,
    }


def dist_version(name: str) -> str | None:
    """The installed version of a distribution, or ``None``."""
    try:
        return importlib.metadata.version(name)
    except importlib.metadata.PackageNotFoundError:
        return None


def dist_description(name: str) -> str:
    """The summary and long description of an installed distribution ('' if unknown)."""
    try:
        md = importlib.metadata.metadata(name)
    except importlib.metadata.PackageNotFoundError:
        return ""
    msg: Any = md  # an email.message.Message underneath; the protocol does not say so
    return f"{msg.get('Summary', '')}\n{msg.get_payload() or msg.get('Description', '') or ''}"


def percentile(sorted_values: Sequence[float], p: float) -> float:
    """Nearest-rank percentile of already sorted values (``p`` in 0..1)."""
    n = len(sorted_values)
    if n == 0:
        return float("nan")
    return float(sorted_values[min(n - 1, int(round(p * (n - 1))))])


def stats_us(samples_ns: Sequence[int]) -> dict[str, float]:
    """n, mean, p50, p99 and max of nanosecond samples, in microseconds."""
    s = sorted(samples_ns)
    if not s:
        return {"n": 0, "mean_us": float("nan"), "p50_us": float("nan"),
                "p99_us": float("nan"), "max_us": float("nan")}
    return {"n": len(s), "mean_us": statistics.fmean(s) / 1e3, "p50_us": percentile(s, 0.50) / 1e3,
            "p99_us": percentile(s, 0.99) / 1e3, "max_us": s[-1] / 1e3}


def timer_overhead_ns(calls: int = 20000) -> float:
    """The median cost of one ``perf_counter_ns`` pair (not subtracted from figures)."""
    samples = []
    for _ in range(calls):
        t0 = now_ns()
        samples.append(now_ns() - t0)
    return float(statistics.median(samples))


def progress_log(t0: float, quiet: bool = False) -> Callable[[str], None]:
    """A function printing a progress line on stderr, stamped with the seconds
    since ``t0`` (a ``time.perf_counter()``); silent when ``quiet``."""
    def log(msg: str) -> None:
        if not quiet:
            print(f"[{time.perf_counter() - t0:6.1f} s] {msg}", file=sys.stderr, flush=True)
    return log


def fence() -> None:
    """A full collection before a timed section, so it does not pay for earlier garbage."""
    gc.collect()


def fmt_us(us: float | None, digits: int = 1) -> str:
    """Microseconds with a unit that keeps the number short."""
    if us is None or us != us:  # None or NaN
        return "-"
    if us >= 1e6:
        return f"{us / 1e6:.2f} s"
    if us >= 1e4:
        return f"{us / 1e3:.1f} ms"
    if us >= 100:
        return f"{us:,.0f} µs"
    return f"{us:.{digits}f} µs"


def fmt_s(seconds: float | None) -> str:
    if seconds is None or seconds != seconds:
        return "-"
    return f"{seconds * 1e3:.1f} ms" if seconds < 1 else f"{seconds:.2f} s"


def fmt_ratio(r: float | None) -> str:
    if r is None or r != r:
        return "-"
    if r >= 100:
        return f"{r:,.0f}x"
    return f"{r:.1f}x" if r >= 10 else f"{r:.2f}x"


def fmt_bytes(b: float) -> str:
    if b >= 2**20:
        return f"{b / 2**20:.1f} MiB"
    return f"{b / 2**10:.1f} KiB"
