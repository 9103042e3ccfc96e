"""pkm: lockstep ROS 2 control graph for parallel kinematic manipulators.

`pkm_ros.core` is pure Python (no rclpy); `pkm_ros.nodes` holds the thin rclpy adapters.

Importing pkm_ros first pins the CPU-dependent kernels of numpy and OpenBLAS (`pin_kernels`):
a run is then bit-identical on every x86-64 CPU with AVX2, so a bag recorded on one machine
regresses bit-identically on another.
"""

import os
import platform

__version__ = "0.1.0"

# numpy's dispatch targets above AVX2 (X86_V3): their float64 pow, sin, exp, ... round
# differently in the last bit (a reference bag recorded on an AVX-512 CPU differed here by
# 4e-16 N*m in VELOCE NPD's commands).
NUMPY_DISABLED_FEATURES = "X86_V4 AVX512_ICL AVX512_SPR"
# OpenBLAS's kernel family for every AVX2 CPU (its own choice on Zen and Haswell..Alder Lake;
# on AVX-512 CPUs it would pick SkylakeX, with a different summation order).
OPENBLAS_KERNELS = "Haswell"


def _has_avx2() -> bool:
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("flags"):
                    flags = line.split()
                    return "avx2" in flags and "fma" in flags
    except OSError:
        pass
    return False


def pin_kernels() -> None:
    """Set ``NPY_DISABLE_CPU_FEATURES`` and ``OPENBLAS_CORETYPE`` (unless already set) so
    that numpy and OpenBLAS, imported after this, use the same kernels on every AVX2 CPU.
    No effect on a library already imported, nor where the CPU is not x86-64 with AVX2."""
    if platform.machine() in ("x86_64", "AMD64") and _has_avx2():
        os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", NUMPY_DISABLED_FEATURES)
        os.environ.setdefault("OPENBLAS_CORETYPE", OPENBLAS_KERNELS)


pin_kernels()
