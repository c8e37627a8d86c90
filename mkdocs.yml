# The documentation site: `make docs` builds it into site/ with `mkdocs build --strict`.
# The pages are the Markdown files of docs/ as they are; the home page (the README), the proof
# notes, the changelog, the licence, the citation and one API reference page per public module
# are added at build time by scripts/mkdocs_hooks.py, which also appends the reference to the nav.
site_name: gametheory · marl · soccer
site_description: A formally tested toolkit for game theory and multi-agent learning, with simulated robot soccer as its case study.
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  font: false  # no web fonts: the site builds and reads offline
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - search.highlight

hooks:
  - scripts/mkdocs_hooks.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_root_heading: true
            show_root_full_path: true
            show_source: false
            show_submodules: false
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
            heading_level: 1

markdown_extensions:
  - admonition
  - attr_list
  - footnotes
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.superfences

extra_javascript:
  # MathJax typesets the arithmatex spans. The site serves its own copy (scripts/mkdocs_hooks.py
  # adds it from the docs extra), so the formulas render offline.
  - javascripts/mathjax.js
  - javascripts/mathjax/tex-mml-chtml.js

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Tutorials:
      - Property-based tests of equilibria: tutorial_property_tests.md
      - Comparing learners on a matrix game and a Markov game: tutorial_compare.md
      - Running and reading the soccer case study: tutorial_case_study.md
  - How-to guides:
      - Read and write Gambit .nfg files: nfg_format.md
      - Certify an equilibrium exactly: howto_certify.md
      - Add a solver: howto_add_solver.md
      - Add a learner, operator, game or exploration rule: extending.md
      - Run on a cluster: distributed.md
      - Resume an interrupted run: howto_resume.md
      - Use the PettingZoo environment with another library: howto_pettingzoo.md
  # The API reference of every public module is appended here by scripts/mkdocs_hooks.py.
  - Reference:
      - "The compare job: options, metrics, learners": compare_learners.md
      - Markov games, planning and joint-action Q-learning: markov_games.md
      - The soccer world: soccer_world.md
  - Explanation:
      - Architecture: architecture.md
      - The soccer case study: case_study.md
      - "Performance: what is measured, and how": performance.md
      - Proof notes:
          - proofs_notes/README.md
          - proofs_notes/equilibrium_gaps.md
          - proofs_notes/verification.md
          - proofs_notes/two_player_nash.md
          - proofs_notes/n_player_nash.md
          - proofs_notes/correlated_equilibria.md
          - proofs_notes/certificates.md
          - proofs_notes/regret_accounting.md
          - proofs_notes/no_regret.md
          - proofs_notes/markov_learning.md
          - proofs_notes/experiments.md
          - proofs_notes/soccer_world.md
          - proofs_notes/case_study.md
  - About:
      - Changelog: changelog.md
      - Licence: license.md
      - Citing: citation.md
