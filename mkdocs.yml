site_name: primer — CFD-DEM of suspensions, layer by layer
site_description: A teaching-and-verification suite for CFD-DEM of particle-filled suspensions in a parallel-plate rheometer
docs_dir: lessons
site_dir: site
strict: true
theme:
  name: material
  font: false            # no Google Fonts: the site must work offline
  features:
    - navigation.sections
    - content.code.copy
hooks:
  - mkdocs_hooks.py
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
nav:
  - Home: index.md
  - "1 · Exact torque": lesson1.md
  - "2 · Newtonian FEM": lesson2.md
  - "3 · Shear thinning": lesson3.md
  - "4 · Time and inertia": lesson4.md
  - "5 · Contact mechanics": lesson5.md
  - "6 · Many particles": lesson6.md
  - "7 · Fluid–particle forces": lesson7.md
  - "8 · The suspension rheometer": lesson8.md
  - "9 · Beyond the paper": lesson9.md
  - Exercises: exercises.md
  - "Paper → code": paper-map.md
  - Verification: verification.md
