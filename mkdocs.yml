# The documentation site: `pip install -e ".[docs]" && mkdocs build --strict` (or `mkdocs serve`).
# Pages are the Markdown files in docs/; the API reference is read from the docstrings by mkdocstrings; the
# scene reference is generated from morphsim.scene.schema at build time (docs/hooks/scene_reference.py).
# docs/hooks/sphinx_roles.py shows the docstrings' Sphinx roles (:func:`x`) as code.
site_name: morphsim
site_description: Stitched patterns of spontaneous shape change in active sheets, and their simulation
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.highlight

hooks:
  - docs/hooks/scene_reference.py
  - docs/hooks/sphinx_roles.py

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.details

extra_javascript:
  - javascripts/mathjax.js
  - https://unpkg.com/mathjax@3/es5/tex-mml-chtml.js

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            heading_level: 2
            show_signature_annotations: true
            filters: ["!^_"]

validation:
  nav:
    omitted_files: warn
    not_found: warn
  links:
    not_found: warn
    anchors: warn
    unrecognized_links: warn

exclude_docs: |
  hooks/
  notebooks/.ipynb_checkpoints/

nav:
  - Home: index.md
  - Getting started: getting_started.md
  - Scenes:
      - Scene files: scenes.md
      - Scene reference (from the schema): scene_reference.md
      - JSON schemas and editors: schemas.md
      - Programmed data from files: data_files.md
      - Outputs: outputs.md
  - Physics:
      - Interfaces, cones and creases: physics.md
      - The simulator: simulator.md
  - Inverse design:
      - Overview: inverse_design.md
      - Derivation and checks: design.md
      - Any surface: design_surface.md
      - Results: design_results.md
  - Sweeps:
      - Overview: sweeps.md
      - Guide: sweep.md
  - Gallery: gallery/index.md
  - Validation:
      - Scene validation: validation.md
      - The crease error under one definition: crease_definition_change.md
  - Evidence:
      - Summary: evidence.md
      - Stability: stability.md
      - The clamped plate against beam theory: cantilever.md
      - "finish: dynamic against newton": finish_benchmark.md
      - Error against run time: error_vs_runtime.md
      - Thin sheets: thin_sheets.md
      - Thin sheets, a million triangles: thin_sheets_0.0028.md
      - Thin sheets, session 10 (edges 0.007 to 0.0028): thin_sheets_session10.md
      - Thin sheets (before): thin_sheets_before.md
      - Thin sheets (two levels): thin_sheets_two_level.md
      - Shipped scenes before and after the multilevel start: multilevel_fingerprint.md
      - Extreme contraction (edge 0.04): extreme.md
      - Extreme contraction, stretch auto: extreme_auto.md
      - "Extreme contraction: strain against r / h": extreme_profile.md
      - Extreme contraction (edge 0.02): extreme_fine.md
      - Extreme contraction, springs and neo-Hookean: extreme_stretch_auto.md
      - Time against triangles: scaling.md
      - Time against triangles, h 0.004: scaling_h0.004.md
      - Time against triangles, spirals h 0.004: scaling_spirals_h0.004.md
      - Fine from coarse: coarse_start.md
      - Time to solution: time_to_solution.md
      - Time to solution, every scene: time_to_solution_all.md
      - Sweep engine: sweep_benchmark.md
      - The same mesh on every machine: determinism.md
      - Behaviour through the restructuring: restructure_fingerprint.md
      - Shipped scenes before and after session 9: fingerprint_session9.md
      - Shipped scenes before and after session 11: fingerprint_session11.md
      - Shipped scenes against the issue's main (session 12): fingerprint_session12.md
  - API reference: api.md
  - Development:
      - How it is built: architecture.md
      - Contributing: contributing.md
