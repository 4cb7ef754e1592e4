"""Fixtures of the tests under tests/."""

import contextlib
import subprocess

import pytest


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
