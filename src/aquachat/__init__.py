"""aquachat: verified LLM-assisted multi-ROV net-pen inspection planning and simulation."""

__all__ = ["__version__"]

__version__ = "0.1.0"
