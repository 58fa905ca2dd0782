# The same structure checks .ci/run runs (tools/check: ruff check, ruff format --check, mypy,
# import-linter), from the project's own pinned tools in .venv: `pre-commit install` once.
repos:
  - repo: local
    hooks:
      - id: tvo-check
        name: tvo structure checks (tools/check)
        entry: tools/check
        language: system
        pass_filenames: false
        types: [python]
