"""aquachat.web."""
