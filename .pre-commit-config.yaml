# The checks CI runs on the house (issue 12, item 5), before each commit:
#   pip install -e ".[test]" && pre-commit install      (once per clone)
#   pre-commit run --all-files                          (by hand, on everything)
# Local hooks with language: system run the tools of the active virtual
# environment (the versions the test extra pins), so they need no network and
# check with the same settings as CI (pyproject.toml: [tool.ruff], [tool.mypy],
# [tool.importlinter]).
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, pyi, jupyter]
      - id: ruff-format
        name: ruff format --check
        # checks, as CI does; `ruff format FILE` makes the change
        entry: ruff format --check --force-exclude
        language: system
        types_or: [python, pyi, jupyter]
      - id: mypy
        name: mypy (granosc/)
        # the whole package as [tool.mypy] files names it, not the files staged: a
        # change in one module can break the types of another
        entry: mypy
        language: system
        pass_filenames: false
        files: ^granosc/.*\.pyi?$
      - id: lint-imports
        name: lint-imports (the layers)
        entry: lint-imports
        language: system
        pass_filenames: false
        files: ^(granosc|plugins)/.*\.py$
