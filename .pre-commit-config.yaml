# Hooks for contributors: `pip install -e ".[lint]" pre-commit && pre-commit install`.
# The same checks, at the same versions, run in CI (.ci/run, step "lint"); the versions here
# match the `lint` extra of pyproject.toml.
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.8
    hooks:
      - id: ruff-check
        args: [--fix]
      - id: ruff-format
  - repo: https://github.com/snakemake/snakefmt
    rev: v2.1.0
    hooks:
      - id: snakefmt
  - repo: local
    hooks:
      # mypy needs the package's own dependencies (numpy's types): it runs in the contributor's
      # environment, on the modules configured in pyproject.toml ([tool.mypy] files)
      - id: mypy
        name: mypy
        entry: mypy
        language: system
        types: [python]
        pass_filenames: false
