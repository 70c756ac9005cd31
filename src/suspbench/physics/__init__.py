"""Pure, vectorised physics: no I/O, no config parsing, no pydantic."""
