"""Request and response models of the REST API (they make up the OpenAPI document)."""
