"""Grading a class's answer files against a key: ``dhmu grade``.

A *key* (:mod:`.key`, a TOML file) names the relations an exercise asks for, each with
its points and partial credit; a *submission* is one answer file per student, in the
format of ``dhmu check`` (one relation per line). :func:`~.roster.grade_class` checks
every student's file in a worker process of its own with a time and memory budget
(:mod:`.student`), and writes the grade table (CSV) and one feedback file per student.
"""

from .key import Item, Key, load_key, packaged_key
from .roster import grade_class

__all__ = ["Item", "Key", "load_key", "packaged_key", "grade_class"]
