# The documentation site: these pages and the API reference built from the
# docstrings (`make docs`; a test builds it with --strict).
site_name: drake-flex
docs_dir: docs
site_dir: site
strict: true
theme:
  name: mkdocs
nav:
  - Home: index.md
  - Using it:
      - The command line: cli.md
      - From Python: library.md
      - Scenarios: scenarios.md
      - Scenario keys: scenario_keys.md
      - Sweeps: sweeps.md
      - Reproducing the thesis: reproduction.md
      - Thesis tables: thesis_tables.md
      - Reliability: reliability.md
      - Analysis: analysis.md
      - The laws compared: comparison.md
      - A lab device: validation.md
  - Models and laws:
      - The models: models.md
      - Controllers and blocks: controllers.md
  - Inside:
      - Architecture: architecture.md
      - Performance: performance.md
      - Benchmarks: benchmarks.md
      - Developing: developing.md
  - API reference:
      - Plants and models: api/plants.md
      - Controllers and blocks: api/controllers.md
      - Scenarios and runs: api/runs.md
      - Analysis and kinds: api/analysis.md
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            # a template system's Args describe the class the template
            # makes (DynamicController_(T) -> its constructor), not T
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            members_order: source
            filters: ["!^_"]
markdown_extensions:
  - toc:
      permalink: true
