"""``python -m leracs`` runs the ``leracs`` command."""

from leracs.cli import run

if __name__ == "__main__":
    run()
