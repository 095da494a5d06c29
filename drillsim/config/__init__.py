"""Well-plan configuration: pydantic schema, YAML loading with line numbers, overrides."""
