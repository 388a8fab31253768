# What Redocly's recommended ruleset reports on the served document, and why each stays. The last
# two rules are Redocly CLI 2's (1.34 is pinned: Debian 12's Node.js is 18), kept for an upgrade.
openapi.json:
  # These GETs take no input a client could get wrong (no parameters, no body, no negotiation):
  # the page, the probes, /metrics and the fixed documents answer 200 (readiness 200 or 503)
  # whatever the request carries, so there is no 4XX to document.
  operation-4xx-response:
    - '#/paths/~1/get/responses'
    - '#/paths/~1healthz/get/responses'
    - '#/paths/~1metrics/get/responses'
    - '#/paths/~1readyz/get/responses'
    - '#/paths/~1v1~1docs~1scene-format/get/responses'
    - '#/paths/~1v1~1examples/get/responses'
    - '#/paths/~1v1~1openapi.json/get/responses'
    - '#/paths/~1v1~1schema/get/responses'
  # The camera is a perspective one (`type` optional, enum ["perspective"]) or an orthographic one
  # (`type` required, const "orthographic"): exclusive, which the rule's heuristic (every
  # alternative must require its discriminating property) cannot see. The format defaults `type`,
  # so requiring it would refuse valid scenes. SchemaAgreementTest checks the schema with a real
  # JSON Schema validator.
  no-illogical-composition-keywords:
    - '#/components/schemas/Scene/$defs/camera/oneOf'
  # "not both views and camera" (format 1.1): the two properties are defined at the scene's top
  # level, not inside the `not`, where the rule looks for them.
  no-required-schema-properties-undefined:
    - '#/components/schemas/Scene/not/required/0'
    - '#/components/schemas/Scene/not/required/1'
