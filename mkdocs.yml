site_name: quadtrack
site_description: Robust quadrotor trajectory-tracking control you can reproduce, compare fairly and trust
docs_dir: docs
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.suggest

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            heading_level: 2
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Tutorials:
      - Reproduce the paper in ten lines: tutorials/reproduce.md
      - Fly your own controller: tutorials/own-controller.md
      - A Monte-Carlo study with pandas: tutorials/montecarlo.md
  - Concepts:
      - The controller's mathematics: controller-math.md
      - Robust prescribed performance: robust-funnel.md
      - The lag-aware controller: lag-aware.md
      - The baselines: baselines.md
      - Named controllers: controllers.md
      - Definitions and scenarios: definitions.md
      - Where quadtrack differs from the paper: paper-differences.md
      - Architecture, units and plug-ins: architecture.md
  - How-to guides:
      - Commands: commands.md
      - The Python API and your own controller: python-api.md
      - Tune for your vehicle: tuning.md
      - Monte-Carlo on one machine or a cluster: montecarlo.md
      - Reinforcement learning with Gymnasium: envs.md
      - "Command interfaces: attitude and body rates": interfaces.md
      - RotorPy, both ways: rotorpy.md
      - Crazyflies identified from flight data: vehicles.md
      - Saved runs: saved-runs.md
      - Development: development.md
      - Mutation testing: mutation-testing.md
  - Results:
      - The paper's tables: results/paper.md
      - The realistic vehicle: results/realistic.md
      - Lagging, delayed vehicles: results/realistic-lag.md
      - RotorPy, both ways: results/rotorpy.md
      - Every controller on every vehicle: results/vehicles.md
      - Monte-Carlo studies: results/montecarlo.md
      - Envelope and large starts: results/envelope.md
      - Describing functions: results/describing.md
      - Tuning: results/tuning.md
      - Speed: results/speed.md
  - Reference:
      - Configuration: configuration.md
      - Bad inputs: bad-inputs.md
      - "API: runs and studies": api/runs.md
      - "API: configuration": api/config.md
      - "API: the units": api/units.md
      - "API: Monte-Carlo": api/montecarlo.md
      - "API: Gymnasium environments": api/envs.md
  - Changelog: changelog.md
