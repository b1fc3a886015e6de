"""aquachat.bench: the paper's experiments, reproducible from the command line."""

__all__: list[str] = []
