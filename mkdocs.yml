# `make docs` builds these pages into build/site/ with warnings as errors (mkdocs build --strict).
# Their tables of results are generated: `python -m nlhinf docs results` after `make bench`.
site_name: nlhinf
site_description: A MuJoCo benchmark of the nonlinear H-infinity robot controllers of Ortega et al. (2005)
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - toc:
      permalink: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            merge_init_into_class: true
nav:
  - Home: index.md
  - Scenarios: scenarios.md
  - The paper's design and its ablations: design.md
  - Results:
      - The 2-link: results-two-link.md
      - The RM-10: results-rm10.md
      - Real arms: arms.md
  - Bring your own arm: bring-your-own-arm.md
  - Robustness profile: robustness.md
  - The runner: runner.md
  - Reliability: reliability.md
  - Performance: performance.md
  - Deviations from the paper: deviations.md
  - Architecture: architecture.md
  - API reference: api.md
validation:
  nav:
    omitted_files: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
