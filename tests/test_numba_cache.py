"""The compiled kernels' cache: a folder per version of every kernel source, so no stale compilation survives."""

import re
import shutil
from pathlib import Path

import numba

from cmsim.dynamics import _kernels  # noqa: F401  (imports every kernel module)
from cmsim.dynamics._numba_cache import KERNEL_SOURCES, kernel_cache_dir, kernel_digest

DYNAMICS = Path(_kernels.__file__).parent


def test_every_module_with_compiled_functions_is_a_kernel_source_and_sets_the_cache_first():
    """numba checks a cached function against its own file only: every file that compiles, or whose
    constants a compiled function reads (``_layout``), must enter the digest; and the cache folder must
    be set before the first decorator runs."""
    compiling = {p.name for p in DYNAMICS.glob("*.py") if "@njit" in p.read_text()}
    assert compiling | {"_layout.py"} == set(KERNEL_SOURCES)
    for name in compiling:
        text = (DYNAMICS / name).read_text()
        first_decorator = text.index("@njit")
        assert re.search(r"^from \. import _numba_cache", text[:first_decorator], re.M), name


def test_a_change_to_any_kernel_source_moves_the_cache(tmp_path):
    for name in KERNEL_SOURCES:
        shutil.copy(DYNAMICS / name, tmp_path / name)
    before = kernel_digest(tmp_path)
    assert before == kernel_digest(DYNAMICS)
    for name in KERNEL_SOURCES:
        original = (tmp_path / name).read_bytes()
        (tmp_path / name).write_bytes(original + b"\n# changed\n")
        assert kernel_digest(tmp_path) != before, name
        (tmp_path / name).write_bytes(original)


def test_the_cache_folder_is_numbas_and_follows_the_environment(tmp_path):
    assert numba.config.CACHE_DIR == str(kernel_cache_dir())
    assert kernel_cache_dir({"NUMBA_CACHE_DIR": str(tmp_path)}) == tmp_path / kernel_digest()
    assert kernel_cache_dir({"XDG_CACHE_HOME": str(tmp_path)}) == tmp_path / "cmsim" / "numba" / kernel_digest()
