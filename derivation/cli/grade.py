"""``dhmu grade SUBMISSIONS_DIR --key KEY.toml [--model MODEL] | --chapter N``: grade a class.

SUBMISSIONS_DIR holds one answer file per student (the format of ``dhmu check``; the
student's id is the file's name without its suffix). KEY names the relations asked for,
their points and partial credit (:mod:`derivation.grading.key`); ``--chapter N`` takes the
packaged key of chapter N; ``--model`` replaces the key's model. Each file is checked in a
worker process with a time and memory budget (:mod:`derivation.grading.student`). Writes
``OUT/grades.csv`` (student, item, verdict, points, max_points, diagnosis, line) and
``OUT/feedback/STUDENT.txt``; prints one line per student and the class's mean.

Exit status: 0 when every file was checked (whatever its points), 1 when a file could
not be checked (unreadable, refused, its worker lost, a line over its budget: graded 0
with the reason), 2 on bad input (the folder, the key, the model, an option).
"""

from __future__ import annotations


def add_arguments(parser):
    parser.add_argument("submissions", metavar="SUBMISSIONS_DIR",
                        help="folder with one answer file per student")
    which = parser.add_mutually_exclusive_group(required=True)
    which.add_argument("--key", help="the key (TOML): relations, points, partial credit")
    which.add_argument("--chapter", type=int, metavar="N",
                       help="the packaged key of chapter N's answer-file exercises")
    parser.add_argument("--model", default=None,
                        help="model file or packaged model name, instead of the key's")
    parser.add_argument("--out", default="grades",
                        help="folder for grades.csv and feedback/ (default: grades)")
    parser.add_argument("--jobs", type=int, default=None, metavar="N",
                        help="worker processes (default: the cores, at most 8)")
    parser.add_argument("--line-budget", type=float, default=None, metavar="S",
                        help="seconds for one relation (default 2)")
    parser.add_argument("--file-budget", type=float, default=None, metavar="S",
                        help="seconds for one student's file (default 6)")


def run(args) -> int:
    import sys
    from pathlib import Path

    from ..errors import UserError
    from ..grading import grade_class, load_key, packaged_key
    from ..grading.roster import FILE_BUDGET, LINE_BUDGET
    from ..limits import JOBS, check

    for name in ("line_budget", "file_budget"):
        value = getattr(args, name)
        if value is not None and not 0 < value <= 60:
            raise UserError(f"--{name.replace('_', '-')}: expected seconds between 0 and 60")
    if args.jobs is not None:
        if args.jobs < 1:
            raise UserError("--jobs: expected a number of worker processes >= 1")
        check(JOBS, args.jobs, "--jobs")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: not a folder")
    key = load_key(args.key if args.key else packaged_key(args.chapter), model=args.model)
    graded = grade_class(args.submissions, key, out, jobs=args.jobs,
                         line_budget=args.line_budget or LINE_BUDGET,
                         file_budget=args.file_budget or FILE_BUDGET)
    totals: dict = {}
    for row in graded.rows:
        got, most = totals.get(row.student, (0.0, 0.0))
        totals[row.student] = (got + row.points, most + row.max_points)
    for student in graded.students:
        got, most = totals[student]
        mark = "  (not checked)" if student in graded.not_checked else ""
        print(f"{student}: {got:g} of {most:g}{mark}")
    mean = sum(got for got, _ in totals.values()) / len(totals)
    print(f"{len(graded.students)} students, mean {mean:.2f} of {key.points:g} points; "
          f"{out / 'grades.csv'}, {out / 'feedback'}/")
    if graded.not_checked:
        print(f"dhmu grade: {len(graded.not_checked)} file(s) could not be checked: "
              f"{', '.join(graded.not_checked[:10])}", file=sys.stderr)
        return 1
    return 0
