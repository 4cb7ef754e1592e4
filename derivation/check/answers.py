"""Check a whole answer file within limits and budgets: for ``dhmu check`` and grading.

An answer file holds one relation per line, plain text or LaTeX; blank lines and lines
starting with ``%`` or ``#`` are ignored; a LaTeX environment (``\\begin{aligned}`` ...
``\\end{aligned}``) or a display (``$$`` ... ``$$``, ``\\[`` ... ``\\]``) spread over
several lines is one answer. The file may have at most :data:`MAX_FILE_BYTES` bytes and
:data:`MAX_FILE_LINES` lines; identical answers are checked once; each answer has a
wall-clock budget (``line_budget``) and the whole file another (``file_budget``).

:func:`check_file` (a path) and :func:`check_text` return an :class:`AnswerFile`:
its items (line, text, verdicts), an error if the file as a whole was refused, the
exit status (0 all correct, 1 something wrong, 2 unreadable, refused or too complex)
and ``as_dict()`` for JSON. A grader runs one process per student::

    from derivation.check.answers import check_file
    from derivation.models.modelfile import load_model
    result = check_file("alice.txt", model=load_model("gear_pair.toml"), file_budget=4.0)
    for item in result.items:
        for v in item.verdicts:
            print(item.line, v.status, v.kind, v.reference, v.diagnosis)
"""

from __future__ import annotations

import re
import time
from dataclasses import dataclass

from .diagnosis import check, model_of
from .verdict import Verdict

__all__ = ["AnswerFile", "Item", "check_file", "check_text", "split_answers",
           "MAX_FILE_BYTES", "MAX_FILE_LINES", "LINE_BUDGET", "FILE_BUDGET"]

MAX_FILE_BYTES = 100_000  #: largest answer file
MAX_FILE_LINES = 2000  #: most lines of an answer file
MAX_BLOCK_LINES = 60  #: most lines of one multi-line answer
LINE_BUDGET = 1.0  #: seconds for one answer
FILE_BUDGET = 3.0  #: seconds for the whole file (with start-up, under 5 s)
_BEGIN = re.compile(r"\\begin\s*\{\s*([A-Za-z]+\*?)\s*\}")
_END = re.compile(r"\\end\s*\{\s*([A-Za-z]+\*?)\s*\}")


@dataclass(frozen=True)
class Item:
    """One answer of a file: its first line, its text and the verdicts on it."""

    line: int
    text: str
    verdicts: tuple


@dataclass(frozen=True)
class AnswerFile:
    """The check of one answer file (see the module docstring)."""

    path: str
    items: tuple = ()
    error: str | None = None  #: why the file as a whole was refused
    model: str = ""
    seconds: float = 0.0
    checked: int = 0  #: distinct answers checked (identical ones count once)

    @property
    def verdicts(self) -> list:
        return [v for item in self.items for v in item.verdicts]

    @property
    def correct(self) -> bool:
        return self.error is None and bool(self.items) and all(v.correct for v in self.verdicts)

    @property
    def status(self) -> int:
        """The exit status: 0 all correct, 1 something wrong, 2 unreadable or refused."""
        if self.error is not None or any(v.status in ("unreadable", "refused", "too_complex")
                                         for v in self.verdicts):
            return 2
        return 0 if self.correct else 1

    def as_dict(self) -> dict:
        equations = [dict(v.as_dict(), line=item.line if v.line is None else
                          item.line + v.line - 1) for item in self.items for v in item.verdicts]
        return {"file": self.path, "model": self.model, "correct": self.correct,
                "status": self.status, "error": self.error,
                "errors": [e for e in equations if e["status"] in ("unreadable", "refused")],
                "equations": equations, "checked": self.checked}

    def text(self) -> str:
        if self.error is not None:
            return f"{self.path}: {self.error}"
        out = []
        for item in self.items:
            for v in item.verdicts:
                body = v.text().replace("\n", "\n" + " " * (len(str(item.line)) + 7))
                out.append(f"line {item.line}: {body}")
        right = sum(v.correct for v in self.verdicts)
        out.append(f"{right} of {len(self.verdicts)} relations correct")
        return "\n".join(out)


def split_answers(text: str) -> list:
    """(first line, text) of every answer of a file (see the module docstring)."""
    out, block, start, closing = [], [], 0, None
    for number, raw in enumerate(text.split("\n"), start=1):
        line = raw.strip()
        if closing is None:
            if not line or line.startswith(("%", "#")):
                continue
            closing = _opens(line)
            if closing is None:
                out.append((number, line))
                continue
            block, start = [line], number
        else:
            block.append(raw.rstrip())
        if _closes(block, closing) or len(block) >= MAX_BLOCK_LINES:
            out.append((start, "\n".join(block)))
            block, closing = [], None
    if block:
        out.append((start, "\n".join(block)))
    return out


def _opens(line: str):
    """What closes a multi-line answer that starts on ``line`` (None: it is one line)."""
    begins, ends = _BEGIN.findall(line), _END.findall(line)
    if len(begins) > len(ends):
        return ("env", begins[0])
    if line.startswith("$$") and line.count("$$") == 1:
        return ("text", "$$")
    if line.startswith("\\[") and "\\]" not in line:
        return ("text", "\\]")
    return None


def _closes(block: list, closing) -> bool:
    text = "\n".join(block)
    if closing[0] == "env":
        return len(_END.findall(text)) >= len(_BEGIN.findall(text))
    return text.count(closing[1]) >= (2 if closing[1] == "$$" else 1)


def _decode(data: bytes, path: str):
    """(text, None) or (None, the reason the file is refused)."""
    if len(data) > MAX_FILE_BYTES:
        return None, f"the file has {len(data)} bytes, more than the limit of {MAX_FILE_BYTES}"
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        return None, f"not UTF-8 text: line {line} holds the byte 0x{data[exc.start]:02x}"
    lines = text.count("\n") + 1
    if lines > MAX_FILE_LINES:
        return None, f"the file has {lines} lines, more than the limit of {MAX_FILE_LINES}"
    return text.replace("\r\n", "\n").replace("\r", "\n"), None


def check_file(path, *, model=None, line_budget: float = LINE_BUDGET,
               file_budget: float = FILE_BUDGET, memo: dict | None = None) -> AnswerFile:
    """Check the answer file at ``path`` (``"-"``: standard input)."""
    name = str(path)
    try:
        if name == "-":
            import sys

            data = sys.stdin.buffer.read(MAX_FILE_BYTES + 1)
        else:
            with open(path, "rb") as fh:
                data = fh.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        return AnswerFile(name, error=f"cannot read the file: {exc.strerror}")
    text, error = _decode(data, name)
    if error is not None:
        return AnswerFile(name, error=error)
    return check_text(text, path=name, model=model, line_budget=line_budget,
                      file_budget=file_budget, memo=memo)


def check_text(text: str, *, path: str = "<answers>", model=None,
               line_budget: float = LINE_BUDGET, file_budget: float = FILE_BUDGET,
               memo: dict | None = None) -> AnswerFile:
    """Check the answers in ``text`` (see :func:`check_file`). ``memo``, kept by a grader
    across the files of one model and budget, holds the verdicts of answers checked
    before (a class writes many identical lines)."""
    start = time.monotonic()
    model = model_of(model)
    if len(text) > MAX_FILE_BYTES or text.count("\n") >= MAX_FILE_LINES:
        return AnswerFile(path, error="the text is longer than the limits of an answer file "
                          f"({MAX_FILE_BYTES} bytes, {MAX_FILE_LINES} lines)", model=model.name)
    answers = split_answers(text.lstrip("\ufeff"))
    if not answers:
        return AnswerFile(path, error="no equation found (blank lines and lines starting with "
                          "% or # are ignored)", model=model.name)
    seen: dict = {}
    items = []
    for line, answer in answers:
        key = " ".join(answer.split())
        if key not in seen and memo is not None and key in memo:
            seen[key] = memo[key]
        elif key not in seen:
            left = file_budget - (time.monotonic() - start)
            if left <= 0.01:
                seen[key] = (Verdict(answer, "", "too_complex", f"not checked: the file's budget "
                                     f"of {file_budget:g} s ran out", kind="too_complex"),)
            else:
                seen[key] = check(answer, model=model, budget=min(line_budget, left)).verdicts
                if memo is not None and left >= line_budget and not any(
                        v.status == "too_complex" for v in seen[key]):  # a verdict, not a
                    memo[key] = seen[key]  # budget run out on a loaded machine
        items.append(Item(line, answer, seen[key]))
    return AnswerFile(path, tuple(items), None, model.name, time.monotonic() - start, len(seen))
