"""pytest configuration shared by the unit tests, the notebooks and the doctests, and the
fixtures of the unit tests.

Every test session gets a code cache of its own (``DHMU_CACHE_DIR`` in a fresh temporary
folder, inherited by subprocesses and notebook kernels), so the code generators run in
every session and no test depends on what an earlier run left in the user's cache.
"""

import contextlib
import os
import shutil
import subprocess
import tempfile

import pytest


def pytest_configure(config):
    folder = tempfile.mkdtemp(prefix="dhmu-test-cache-")
    config._dhmu_cache = folder
    os.environ["DHMU_CACHE_DIR"] = folder


def pytest_unconfigure(config):
    folder = getattr(config, "_dhmu_cache", None)
    if folder:
        shutil.rmtree(folder, ignore_errors=True)


@pytest.fixture
def small_disk(tmp_path):
    """``small_disk(size)``: a tmpfs of ``size`` (``"128k"``) mounted at ``tmp_path/disk``
    for the block, to fill up; skips where mounting needs root."""

    @contextlib.contextmanager
    def mount(size: str):
        where = tmp_path / "disk"
        where.mkdir()
        res = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs",
                              str(where)], capture_output=True, text=True)
        if res.returncode:
            pytest.skip(f"cannot mount a small tmpfs here ({res.stderr.strip() or 'not root'})"
                        "; CI runs this as root")
        try:
            yield where
        finally:
            subprocess.run(["umount", "-l", str(where)], check=False)

    return mount
