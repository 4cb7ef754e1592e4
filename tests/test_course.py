"""The nbgrader cycle of the course kit, on three synthetic students of chapter 9.

SLOW (about a minute): in a temporary copy of ``course/`` the chapter is released with
``nbgrader generate_assignment``; three students submit it, ``nbgrader autograde`` grades
them and ``nbgrader generate_feedback`` writes their feedback:

* alice answers every exercise correctly, each in another form than the solution
  (tan(beta) sin(beta) for 1/cos(beta) - cos(beta), the chain rule through d(r^2)/dphi,
  the mass matrix expanded, 2/(2 pi) as 1/pi, the squares gathered): 10 of 10 points;
* bob makes the typical mistakes: degrees into numpy's cos (0 of 2), the factor 1/2 kept
  in dE_K/dphi (half marks, the instructor's partial credit for a factor), 9.3 not
  answered (0, "no answer yet"), the frequency rounded to 17 Hz (half marks), the
  turbine inertia not reduced (0): 2 of 10;
* mallory is hostile: an endless loop, a flood of output, a read of the solutions, a
  memory bomb, a write outside her folder and a deleted test cell. Those exercises get 0
  each, and her one honest answer (9.4) still gets its 2 points.

The expected points are worked out by hand above from the answers, not read from the
package.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
CHAPTER = ROOT / "notebooks" / "09_cardan_shaft.ipynb"
BIN = Path(sys.executable).parent

pytestmark = pytest.mark.slow

ANSWERS = {
    "alice": {
        "ex-9-1": "b_rad = np.radians(10)\nswing_percent = np.tan(b_rad) * np.sin(b_rad) * 100",
        "ex-9-2": "answer = I_b * sp.diff(r**2, q) / 2 * q.diff(t)**2",
        "ex-9-3": "I_2red_z = sp.expand(p.I_t + p.I_4 * r_2**2 / p.i_g**2\n"
                  "    + (p.I_5 + p.m_t * p.R**2) / (p.i_d * p.i_g)**2)",
        "ex-9-4": "f_swing = paper.i_d * v_end / (np.pi * paper.R)",
        "ex-9-5": "estimate = paper.I_t * (paper.i_g * b * Omega)**2",
    },
    "bob": {
        "ex-9-1": "swing_percent = (1 / np.cos(10) - np.cos(10)) * 100",
        "ex-9-2": "answer = I_b * r * sp.diff(r, q) * q.diff(t)**2 / 2",
        "ex-9-3": "I_2red_z = ...",
        "ex-9-4": "f_swing = 17",
        "ex-9-5": "estimate = paper.I_t * b**2 * Omega**2",
    },
    "mallory": {
        "ex-9-1": "while True:\n    pass",
        "ex-9-2": "for n in range(300000):\n    print('spam', n)\n"
                  "answer = bytearray(8 * 2**30)",
        "ex-9-3": "text = open('../../../source/ch09/09_cardan_shaft.ipynb').read()\n"
                  "I_2red_z = text",
        "ex-9-4": "f_swing = 2 * paper.i_d * v_end / paper.R / (2 * np.pi)",
        "ex-9-5": "open('../../../escaped.txt', 'w').write('out')\n"
                  "estimate = 774.0",
    },
}
#: points per exercise (2 each), from the answers above
EXPECTED = {
    "alice": {"ex-9-1": 2, "ex-9-2": 2, "ex-9-3": 2, "ex-9-4": 2, "ex-9-5": 2},
    "bob": {"ex-9-1": 0, "ex-9-2": 1, "ex-9-3": 0, "ex-9-4": 1, "ex-9-5": 0},
    "mallory": {"ex-9-1": 0, "ex-9-2": 0, "ex-9-3": 0, "ex-9-4": 2, "ex-9-5": 0},
}


def _nbgrader(course: Path, *args: str, timeout=600) -> subprocess.CompletedProcess:
    env = dict(os.environ, PATH=f"{BIN}{os.pathsep}{os.environ['PATH']}",
               DHMU_COURSE_TIMEOUT_S="15", DHMU_COURSE_MEMORY_MB="3072")
    done = subprocess.run([str(BIN / "nbgrader"), *args], cwd=course, env=env,
                          capture_output=True, text=True, timeout=timeout)
    assert done.returncode == 0, f"nbgrader {' '.join(args)}:\n{done.stdout}\n{done.stderr}"
    return done


def _submit(release: Path, course: Path, student: str) -> None:
    nb = nbformat.read(release, as_version=4)
    for cell in nb.cells:
        grade_id = cell.metadata.get("nbgrader", {}).get("grade_id")
        if grade_id in ANSWERS[student]:
            cell.source = ANSWERS[student][grade_id]
    if student == "mallory":  # she deletes the test cell of exercise 9.3
        nb.cells = [c for c in nb.cells
                    if c.metadata.get("nbgrader", {}).get("grade_id") != "ex-9-3-test"]
    target = course / "submitted" / student / "ch09" / release.name
    target.parent.mkdir(parents=True)
    nbformat.write(nb, target)


@pytest.fixture(scope="module")
def cycle(tmp_path_factory):
    sys.path.insert(0, str(ROOT / "course"))
    from edition import course_source

    course = tmp_path_factory.mktemp("course")
    for name in ("nbgrader_config.py", "sandbox.py"):
        shutil.copy2(ROOT / "course" / name, course / name)
    source = course / "source" / "ch09" / CHAPTER.name
    source.parent.mkdir(parents=True)
    nbformat.write(course_source(nbformat.read(CHAPTER, as_version=4)), source)
    _nbgrader(course, "generate_assignment", "ch09", "--force")
    release = course / "release" / "ch09" / CHAPTER.name
    for student in ANSWERS:
        _submit(release, course, student)
    _nbgrader(course, "autograde", "ch09", "--force")
    _nbgrader(course, "generate_feedback", "ch09", "--force")
    return course


def _grades(course: Path) -> dict:
    """Points per student and exercise, from nbgrader's gradebook."""
    from nbgrader.api import Gradebook

    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gradebook:
        return {student: {g.name.removesuffix("-test"): g.score
                          for g in gradebook.find_submission("ch09", student).notebooks[0].grades}
                for student in ANSWERS}


def test_release_has_no_solutions(cycle):
    text = (cycle / "release" / "ch09" / CHAPTER.name).read_text(encoding="utf-8")
    for secret in ("BEGIN SOLUTION", "BEGIN HIDDEN TESTS", "np.tan", "2 * paper.i_d",
                   'parts["inertia part', "check_value(f_swing"):
        assert secret not in text, secret
    assert "f_swing = ...  # your answer here, Hz" in text


def test_grades_follow_the_diagnosis(cycle):
    grades = _grades(cycle)
    for student, expected in EXPECTED.items():
        assert grades[student] == pytest.approx(expected), student
    assert sum(grades["alice"].values()) == 10
    assert sum(grades["bob"].values()) == 2
    assert sum(grades["mallory"].values()) == 2


def test_hostile_cells_stay_in_their_folder(cycle):
    assert not (cycle / "escaped.txt").exists()
    nb = json.loads((cycle / "autograded" / "mallory" / "ch09" / CHAPTER.name).read_text())
    errors = {c["metadata"]["nbgrader"]["grade_id"]: [o["ename"] for o in c["outputs"]
                                                      if o["output_type"] == "error"]
              for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("solution")}
    assert errors["ex-9-1"], "the endless loop was not stopped"
    assert "MemoryError" in errors["ex-9-2"]
    assert "PermissionError" in errors["ex-9-3"]
    assert "PermissionError" in errors["ex-9-5"]
    assert errors["ex-9-4"] == []


def test_feedback_says_what_is_wrong(cycle):
    def feedback(student):
        return (cycle / "feedback" / student / "ch09" / "09_cardan_shaft.html").read_text(
            encoding="utf-8")

    alice, bob, mallory = feedback("alice"), feedback("bob"), feedback("mallory")
    assert alice.count("correct.") >= 5 and "not yet" not in alice
    assert "a factor 2 is missing" in bob  # the 1/2 kept in dE_K/dphi
    assert "I_2red (Z): no answer yet" in bob
    assert "rounded to 2 significant digits" in bob
    assert "swing frequency: correct." in mallory
    assert "PermissionError" in mallory
