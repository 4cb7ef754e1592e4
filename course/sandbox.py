"""The grading kernel's guard: a submission keeps to its own folder and starts no program.

nbgrader's kernel runs this before the first cell of a submission (course/nbgrader_config.py,
``Execute.extra_arguments``). It caps the kernel's address space (``RLIMIT_AS``) and adds
an audit hook (PEP 578, which cannot be removed again) that refuses, with PermissionError:

* opening, listing, renaming, removing or linking anything in the course folder outside
  the submission's own folder (the kernel's working directory): the source with its
  solutions, the gradebook, the other students' submissions;
* writing anywhere outside the submission's folder, the temporary folder and the user's
  cache folder (where the package's generated code is cached);
* starting programs (``os.system``, ``subprocess``, ``os.exec*``, ``os.spawn*``).

An audit hook is no sandbox against a determined attacker (ctypes can reach the C library
directly); for a class, run nbgrader as a user of its own, in a container
(book/instructor_guide.md).
"""

import os
import resource
import sys
import tempfile

_PROGRAMS = ("os.system", "subprocess.Popen", "os.exec", "os.posix_spawn", "os.spawn",
             "pty.spawn", "os.startfile")
_PATHS = ("os.listdir", "os.scandir", "os.rename", "os.remove", "os.rmdir", "os.mkdir",
          "os.symlink", "os.link", "os.chmod", "os.chown", "os.truncate", "shutil.rmtree",
          "shutil.copyfile", "shutil.move", "glob.glob", "os.utime")
_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_APPEND | os.O_TRUNC


def _inside(path: str, folder: str) -> bool:
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


def install(course_root: str, memory_bytes: int) -> None:
    """Limit this process to ``memory_bytes`` and guard the course at ``course_root``."""
    resource.setrlimit(resource.RLIMIT_AS, (memory_bytes, memory_bytes))
    root = os.path.realpath(course_root)
    own = os.path.realpath(os.getcwd())
    writable = (own, os.path.realpath(tempfile.gettempdir()),
                os.path.realpath(os.environ.get("XDG_CACHE_HOME")
                                 or os.path.expanduser("~/.cache")))
    realpath, fspath = os.path.realpath, os.fspath

    def resolve(path):
        path = fspath(path)
        if isinstance(path, bytes):
            path = path.decode(errors="replace")
        return realpath(path)

    def refuse_outside(path, write: bool) -> None:
        if isinstance(path, int) or path is None:
            return
        where = resolve(path)
        if _inside(where, root) and not _inside(where, own):
            raise PermissionError(f"grading: {path} is outside this submission's folder")
        if write and not any(_inside(where, folder) for folder in writable):
            raise PermissionError(f"grading: no writing outside this submission's folder "
                                  f"({path})")

    def hook(event, args):
        if event == "open":
            path, mode, flags = args
            write = (isinstance(mode, str) and any(m in mode for m in "wax+")) or bool(
                (flags or 0) & _WRITE_FLAGS)
            refuse_outside(path, write)
        elif event.startswith(_PROGRAMS):
            raise PermissionError("grading: a submission may not start programs")
        elif event in _PATHS:
            for path in args[:2]:
                if isinstance(path, (str, bytes, os.PathLike)):
                    refuse_outside(path, write=event not in ("os.listdir", "os.scandir",
                                                             "glob.glob"))

    sys.addaudithook(hook)
