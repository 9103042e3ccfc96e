"""`import pkm_ros` pins numpy's and OpenBLAS's CPU-dependent kernels before numpy loads, from
any working directory (the repo root has a pkm_ros/ folder that must not shadow the package)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import pkm_ros

REPO = Path(__file__).resolve().parents[2]
PROBE = ("import json, os, sys; import pkm_ros.tools.cli; import numpy; "
         "from numpy._core._multiarray_umath import __cpu_features__ as f; "
         "print(json.dumps([os.environ.get('NPY_DISABLE_CPU_FEATURES'), "
         "os.environ.get('OPENBLAS_CORETYPE'), f['X86_V4'], pkm_ros.__file__]))")


def _probe(cwd: Path, **env: str) -> list:
    clean = {k: v for k, v in os.environ.items()
             if k not in ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE")}
    out = subprocess.run([sys.executable, "-c", PROBE], cwd=cwd, env={**clean, **env},
                         capture_output=True, text=True, check=True, timeout=120)
    return json.loads(out.stdout.strip().splitlines()[-1])


needs_avx2 = pytest.mark.skipif(not pkm_ros._has_avx2(), reason="pins apply to x86-64 AVX2 CPUs")


@needs_avx2
@pytest.mark.parametrize("cwd", [REPO, Path("/")], ids=["repo_root", "elsewhere"])
def test_importing_any_pkm_module_pins_the_kernels_before_numpy_loads(cwd: Path) -> None:
    """A process that imports a pkm_ros module first runs numpy without its AVX-512 targets and
    OpenBLAS with its Haswell kernels, whatever its working directory."""
    disabled, coretype, x86_v4, init_file = _probe(cwd)
    assert disabled == pkm_ros.NUMPY_DISABLED_FEATURES
    assert coretype == pkm_ros.OPENBLAS_KERNELS
    assert x86_v4 is False
    assert init_file == str(REPO / "pkm_ros" / "pkm_ros" / "__init__.py")


@needs_avx2
def test_a_users_own_kernel_choice_is_kept() -> None:
    """Values the user set in the environment are not overridden."""
    disabled, coretype, _, _ = _probe(REPO, NPY_DISABLE_CPU_FEATURES="X86_V3",
                                      OPENBLAS_CORETYPE="Sandybridge")
    assert (disabled, coretype) == ("X86_V3", "Sandybridge")


def test_the_package_init_imports_nothing_that_loads_numpy() -> None:
    """pkm_ros/__init__.py must run before numpy is loaded: it may not import numpy itself."""
    out = subprocess.run([sys.executable, "-c", "import sys, pkm_ros; print('numpy' in "
                          "sys.modules)"], cwd=REPO, capture_output=True, text=True, check=True,
                         timeout=60)
    assert out.stdout.strip() == "False"
