# pre-commit hooks that fuzzydsl provides to other repositories:
#   - repo: <this repository>
#     rev: <tag>
#     hooks:
#       - id: fuzzyc-lint
#       - id: fuzzyc-fmt
- id: fuzzyc-lint
  name: fuzzyc lint
  description: "Lint .fz fuzzy rule bases: input coverage, rule-base completeness, partitions, contradictions"
  entry: fuzzyc lint
  language: python
  files: \.fz$
  types: [file]
  require_serial: false
- id: fuzzyc-fmt
  name: fuzzyc fmt
  description: "Format .fz fuzzy rule bases in place (canonical layout, every comment kept)"
  entry: fuzzyc fmt
  language: python
  files: \.fz$
  types: [file]
  require_serial: false
