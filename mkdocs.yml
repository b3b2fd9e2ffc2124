# The documentation site: `pip install -e '.[docs]'` then `mkdocs serve`, or
# `mkdocs build --strict` (CI: warnings are errors).
site_name: fuzzydsl
site_description: A declarative language for fuzzy rule bases, the fuzzyc compiler and linter.
docs_dir: docs
strict: true
theme:
  name: readthedocs
nav:
  - Home: index.md
  - Tutorial: tutorial.md
  - The language: language.md
  - Commands: commands.md
  - Lint rules: lint-rules.md
  - Architecture: architecture.md
  - API reference: api.md
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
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
            members_order: source
            filters: ["!^_"]
validation:
  links:
    not_found: warn
    anchors: warn
