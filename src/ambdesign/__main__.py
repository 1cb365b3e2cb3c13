"""``python -m ambdesign`` runs the command-line interface."""

from ambdesign.cli.app import main

if __name__ == "__main__":
    main()
