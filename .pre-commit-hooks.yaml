# pre-commit hooks of apo-kb (https://pre-commit.com): validate a repository's catalogue.
# By default the changed files under catalog/ are checked in the context of that folder
# and of the bundled catalogue; override `files` and `args` where the catalogue lives
# elsewhere (docs/ci.md).
- id: apo-kb-validate
  name: apo-kb validate
  description: Check apo-kb catalogue files (schema, geometry, cross-entry rules).
  entry: apo-kb validate
  language: python
  args: [--catalog, catalog]
  files: ^catalog/.*\.ya?ml$
  require_serial: true
