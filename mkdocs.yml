site_name: primer — CFD-DEM of suspensions, layer by layer
site_description: A teaching-and-verification suite for CFD-DEM of particle-filled suspensions in a parallel-plate rheometer
docs_dir: lessons
site_dir: site
strict: true
# a lesson's intermediate files (lesson 11's sweep cases) come along with its outputs; they are not pages
exclude_docs: |
  img/generated/*/atlas-cases/
theme:
  name: material
  font: false            # no Google Fonts: the site must work offline
  features:
    - navigation.sections
    - content.code.copy
hooks:
  - mkdocs_hooks.py
plugins:
  - search               # listed because a plugins: key replaces the default list
  - mkdocs-jupyter:      # the lessons' notebooks, executed by mkdocs_hooks.py (cached), shown with outputs
      include: ["notebooks/*.ipynb"]
      execute: false
      include_source: true
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            extensions:
              - mkdocs_griffe.py:PrimerDocstrings   # Sphinx roles → links, prose parameter lines (rendering only)
            docstring_style: numpy
            show_source: false
            members_order: source
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            merge_init_into_class: true
            line_length: 88
            filters: ["!^_"]
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
  - pymdownx.details
extra_javascript:
  - js/mathjax-config.js
  - js/mathjax/tex-chtml.js
nav:                     # the lessons, their notebooks and teacher's notes are inserted by mkdocs_hooks.py
  - Home: index.md         # from primer.registry (one list of lessons)
  - Exercises: exercises.md
  - "Paper → code": paper-map.md
  - "API reference":
      - Overview: api/index.md
      - "Exact answers, laws, geometry": api/foundations.md
      - "Finite elements": api/fem.md
      - "DEM": api/dem.md
      - "Coupling": api/coupling.md
      - "Shear cell": api/shearcell.md
      - "Drivers and outputs": api/tools.md
  - Verification:
      - "Solvers and layers": verification.md
      - "The sector": verification-sector.md
      - "The long run": verification-long-run.md
      - "The paper's stiffness": verification-stiffness.md
  - Benchmarks: benchmarks.md
