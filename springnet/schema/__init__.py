"""The JSON Schema of model and scene files, shipped as springnet.schema.json (made by springnet.io.schema;
regenerate with ``springnet schema > springnet/schema/springnet.schema.json``)."""
