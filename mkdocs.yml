site_name: uav_info_env
site_description: Information-driven multi-UAV search with a Rust engine, PettingZoo/Gymnasium envs and the APF planner baseline
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  # System fonts: the site (and its tests) must work offline, without Google Fonts.
  font: false
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Quickstart: quickstart.md
  - The task and its equations: task.md
  - Scenarios and schema: scenarios.md
  - Environments: environments.md
  - Communication: communication.md
  - Vector engine: vector.md
  - Baselines and leaderboard: baselines.md
  - Full leaderboard: ../results/leaderboard/LEADERBOARD.md
  - Put your policy on the board: benchmark.md
  - Training and learned policies: training.md
  - Training results: training_results.md
  - Benchmarks: benchmarks.md
  - Reliability: reliability.md
  - Visualisation: visualisation.md
  - API reference: api.md
exclude_docs: |
  generated/*.npz
  _hooks/
hooks:
  # The leaderboard's pages and the figures of results/ (beside docs/) as files of the site.
  - docs/_hooks/results_files.py
  # Fails the build on a relative link or image that reaches no file of the built site.
  - docs/_hooks/site_links.py
validation:
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn
markdown_extensions:
  - tables
  - toc:
      permalink: true
  - admonition
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          # Static analysis of the sources; the extension's API comes from its stubs (_core.pyi).
          paths: [.]
          options:
            show_source: false
            show_root_heading: true
            members_order: source
            docstring_style: google
            show_if_no_docstring: false
