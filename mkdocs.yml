site_name: infomotiv
site_description: Information-driven robot learning (Zahedi, Martius & Ay 2013)
docs_dir: docs
strict: true
# the site reads from the file system (file://): page.html links, no folder URLs,
# nothing loaded from the network (tests/test_docs_offline.py)
use_directory_urls: false
hooks:
  - mkdocs_hooks.py
theme:
  name: material
  font: false          # no web fonts: the site builds and reads offline
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Installation: installation.md
  - Quickstart: quickstart.md
  - Concepts: concepts.md
  - "Tutorial: the cart-pole finding": tutorial-cartpole.md
  - Write a plugin: plugins.md
  - Reference:
      - CLI: cli.md
      - API: api.md
  - Components:
      - Estimators: estimators.md
      - k-NN and pairwise estimators: estimators-knn.md
      - "Information dynamics: trials, AIS, TE, higher-order": information-dynamics.md
      - Learners and combiners: learners.md
      - Cart-pole: cartpole.md
      - Hexapod: hexapod.md
      - "Hexapod locomotion: convergence": hexapod_converge.md
      - "Hexapod: the pairwise IRF": hexapod_irf.md
      - "Hexapod rescue: batches to threshold": hexapod_rescue_thresholds.md
  - Experiments:
      - Sweeps, sweep files, clusters: experiments.md
      - Results, statistics, figures: results.md
      - "The paper report: infomotiv report": report.md
      - "The paper's experiments: status": reproduction.md
      - "The paper's hexapod experiments": reproduction-hexapod.md
      - "Beyond the paper: a decaying factor": decaying.md
      - "Intrinsic rewards for Gymnasium": gym.md
  - Benchmarks: benchmarks.md
  - "Testing: references, the kit, mutants": testing.md
  - How the docs are tested: docs-tests.md
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences
  - mkdocs-click
extra:
  # mkdocs-material's offline plugin would load this shim from a CDN; a copy of
  # the npm package's file instead (docs/javascripts/iframe-worker-shim.js)
  polyfills:
    - javascripts/iframe-worker-shim.js
extra_javascript:
  - javascripts/mathjax.js
  - javascripts/mathjax/tex-mml-svg.js   # added by mkdocs_hooks.py from site-packages
plugins:
  - search
  - offline
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_if_no_docstring: false
            members_order: source
            heading_level: 3
            filters: ["!^_"]
