"""Chat models: the protocol (``base``), the registry of backends (``registry``: openai,
llamacpp, scripted), one module per backend. Import from the module that defines a name."""
