"""aquachat.llm."""
