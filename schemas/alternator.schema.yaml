$schema: "https://json-schema.org/draft/2020-12/schema"
title: alternator.yaml - drive of an alternator
description: Optional inputs/alternators/<id>/alternator.yaml; the map itself comes from iso8854_points.csv.
type: object
additionalProperties: false
properties:
  name: {type: string}
  synthetic: {type: boolean, default: false}
  pulley_ratio: {type: number, exclusiveMinimum: 0, maximum: 10, default: 3.0, description: alternator speed / engine speed}
  belt_efficiency: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.95, description: "belt drive efficiency (V-belt 0.95, toothed belt 0.98; seed §4.3.4.2)"}
  max_current:
    type: array
    minItems: 2
    description: >
      output capacity [[alternator_speed_rpm, max_current_a], ...] (speeds strictly increasing, currents > 0;
      linear, constant beyond the table) at regulated_voltage_v; overrides the capacity taken from the highest
      ISO 8854 current of each measured speed (used by the electrical-system component)
    items:
      type: array
      minItems: 2
      maxItems: 2
      items: {type: number, minimum: 0}
  regulated_voltage_v: {type: number, exclusiveMinimum: 0, maximum: 100, description: "regulated output voltage for max_current [V] (28 V when not given)"}
