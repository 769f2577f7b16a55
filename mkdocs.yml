site_name: cradle
site_description: "Stokes' cradle: normal two- and three-body collisions between wetted particles (Donahue et al. 2010)"
copyright: Copyright (c) 2026 cradle developers, BSD-3-Clause
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy

# docs/gen_results.py is the generator of the Results pages, not a page; docs/generated/ holds
# files the pages embed (pymdownx.snippets), not pages.
exclude_docs: |
  gen_results.py
  generated/

nav:
  - Home: index.md
  - Installation: installation.md
  - Quick start: quickstart.md
  - Model:
      - The model: model.md
      - Formal EHD model: ehd.md
      - Piezoviscous EHD model: ehd_pv.md
      - Chains of N bodies: chains.md
  - Using the workflow:
      - Workflow: workflow.md
      - Configuration: configuration.md
      - Datasets: datasets.md
      - Running on a cluster: cluster.md
  - Results:
      - Results: results/index.md
      - Reproduction report: results/reproduction.md
      - EHD models, discretisation error: results/ehd.md
      - Reproduction: reproduction.md
  - Performance:
      - Performance: performance.md
      - Measured performance: results/performance.md
  - Development: development.md
  - API reference: api.md
  - Changelog: changelog.md

markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
  # embeds committed generated files (docs/generated/, regenerated and compared by a test);
  # a missing file fails the build
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - gen-files:
      scripts:
        - docs/gen_results.py
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy   # the package writes numpy-style docstrings (Parameters, Returns, ...)
            show_source: false
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: true
            filters: ["!^_[^_]", "!^__all__$"]

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn
