"""What a benchmark ran on, printed with its figures: CPU model, cores, load, Python, numpy, thread settings."""

from __future__ import annotations

import os
import platform
from pathlib import Path

import numpy as np


def describe() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return (f"{cpu}; {os.cpu_count()} cpus; load average {os.getloadavg()[0]:.2f}; Python "
            f"{platform.python_version()}; numpy {np.__version__}; {platform.system()} {platform.release()}; "
            f"OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}")
