# Redocly CLI's recommended ruleset, as is, for the OpenAPI document Trompe serves. What it still
# reports is listed, each place with its reason, in lint-ignore.yaml.
extends:
  - recommended
