"""aquachat.viz: figures (matplotlib PNGs, Agg; import the submodules, e.g.
``aquachat.viz.control``)."""

__all__: list[str] = []
