# Table of contents. The book root is the repository root (see book/_config.yml).
# Chapters are picked up by the glob, in file-name order (NN_name.ipynb): a new chapter
# needs nothing but its notebook in notebooks/. tests/test_notebooks.py checks that every
# notebook is in the book and every entry exists.
format: jb-book
root: book/intro
parts:
  - caption: Chapters
    numbered: 1
    chapters:
      - glob: notebooks/*
  - caption: Back matter
    chapters:
      - file: docs/assumptions
      - file: docs/model_files
      - file: book/instructor_guide
      - file: book/references
