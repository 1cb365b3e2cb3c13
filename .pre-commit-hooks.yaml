# Lets a repository of design specs gate its changes with ambdesign:
#   repos:
#     - repo: <this repository>
#       rev: v0.1.0            # the release tag (docs/releasing.md)
#       hooks:
#         - id: ambdesign-check
#           files: ^specs/.*\.ya?ml$
- id: ambdesign-check
  name: ambdesign check
  description: Check changed design specs against every ambdesign gate.
  entry: ambdesign check
  language: python
  types: [yaml]
  pass_filenames: true
  require_serial: true
