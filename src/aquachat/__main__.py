"""``python -m aquachat`` runs the command line."""

from aquachat.cli import main

__all__: list[str] = []

if __name__ == "__main__":
    main()
